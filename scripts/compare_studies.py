#!/usr/bin/env python3
"""Compares two studies' results.csv row by row (grid, scenario, controller):
drives, crash rate with its Wilson 95 % interval, autonomy and handovers per
km, before and after. Writes a markdown table to stdout.

    scripts/compare_studies.py BEFORE/results.csv AFTER/results.csv \
        [--before-name NAME] [--after-name NAME] [--pair BEFORE_CTL=AFTER_CTL ...]

Only rows present in both files are compared; the numbers are the files'
own, nothing is recomputed. `--pair` compares a controller of BEFORE with
one of another name in AFTER (e.g. the same controller on another network:
`--pair bnn-alone=wide-alone`); with pairs, only they are compared.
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
    p.add_argument(
        "--pair",
        action="append",
        default=[],
        metavar="BEFORE_CTL=AFTER_CTL",
        help="compare BEFORE's controller with AFTER's of another name (repeatable)",
    )
    a = p.parse_args()
    pairs = []
    for x in a.pair:
        left, sep, right = x.partition("=")
        if not (sep and left and right):
            sys.exit(f"compare_studies: --pair {x!r} is not BEFORE_CTL=AFTER_CTL")
        pairs.append((left, right))
    try:
        before, after = rows(a.before), rows(a.after)
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"compare_studies: cannot read the studies: {e}")
    if pairs:
        common = [
            ((g, sc, left), (g, sc, right))
            for (g, sc, ctl) in after
            for left, right in pairs
            if ctl == right and (g, sc, left) in before
        ]
    else:
        common = [(k, k) for k in after if k in before]
    if not common:
        sys.exit("compare_studies: the two studies share no (grid, scenario, controller) row")
    b, n = a.before_name, a.after_name
    print(
        f"| grid | scenario | controller | crashes, {b} | crashes, {n} "
        f"| autonomy, {b} | autonomy, {n} | handovers/km, {b} | handovers/km, {n} |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for kb, ka in common:
        x, y = before[kb], after[ka]
        ctl = kb[2] if kb == ka else f"{kb[2]} / {ka[2]}"
        print(
            f"| {kb[0]} | {kb[1]} | {ctl} | {crashes(x)} | {crashes(y)} "
            f"| {float(x['autonomy_share']):.3f} | {float(y['autonomy_share']):.3f} "
            f"| {float(x['handovers_per_km']):.2f} | {float(y['handovers_per_km']):.2f} |"
        )


if __name__ == "__main__":
    main()
