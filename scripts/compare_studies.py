#!/usr/bin/env python3
"""Compares two studies' results.csv row by row (grid, scenario, controller):
drives, crash rate with its Wilson 95 % interval, autonomy and handovers per
km, before and after. Writes a markdown table to stdout.

    scripts/compare_studies.py BEFORE/results.csv AFTER/results.csv \
        [--before-name NAME] [--after-name NAME]

Only rows present in both files are compared; the numbers are the files'
own, nothing is recomputed.
"""

import argparse
import csv
import sys


def rows(path):
    with open(path, newline="") as f:
        return {(r["grid"], r["scenario"], r["controller"]): r for r in csv.DictReader(f)}


def crashes(r):
    n = int(r["drives"])
    k = round(float(r["crash_rate"]) * n)
    return f"{k}/{n} [{float(r['crash_lo']):.2f}, {float(r['crash_hi']):.2f}]"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("before")
    p.add_argument("after")
    p.add_argument("--before-name", default="before")
    p.add_argument("--after-name", default="after")
    a = p.parse_args()
    try:
        before, after = rows(a.before), rows(a.after)
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"compare_studies: cannot read the studies: {e}")
    common = [k for k in after if k in before]
    if not common:
        sys.exit("compare_studies: the two studies share no (grid, scenario, controller) row")
    b, n = a.before_name, a.after_name
    print(
        f"| grid | scenario | controller | crashes, {b} | crashes, {n} "
        f"| autonomy, {b} | autonomy, {n} | handovers/km, {b} | handovers/km, {n} |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for k in common:
        x, y = before[k], after[k]
        print(
            f"| {k[0]} | {k[1]} | {k[2]} | {crashes(x)} | {crashes(y)} "
            f"| {float(x['autonomy_share']):.3f} | {float(y['autonomy_share']):.3f} "
            f"| {float(x['handovers_per_km']):.2f} | {float(y['handovers_per_km']):.2f} |"
        )


if __name__ == "__main__":
    main()
