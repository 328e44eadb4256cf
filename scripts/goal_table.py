#!/usr/bin/env python3
"""The goal table of the triggers issue (#15), read from a study folder: for
each grid (validation, test) and controller, the crash rate over every track
and scenario with its 95 % Wilson interval, the autonomy share (median over
tracks of each track's mean, and the worst track), handovers per km, and the
recall of the network-alone crashes with its median lead time, each next to
the goal for `recommended`.

    scripts/goal_table.py STUDY_FOLDER [--scenario NAME] [--controllers a,b]

Autonomy, handovers and recall are for one scenario (`nominal` when the
study has it, else its first; --scenario picks another); crashes pool all.
Nothing is recomputed from the ticks: drive figures are the cells'
report.json (in results.json), recall and lead the study's results.csv.
"""

import argparse
import csv
import json
import math
import statistics
import sys
from pathlib import Path

GOALS = {
    "crash": "0 (upper 95 % bound stated)",
    "autonomy": ">= 0.95 median, >= 0.80 worst track",
    "handovers": "<= 0.5",
    "recall": "100 %, median lead >= 2 s",
}


def wilson(k, n, z=1.959964):
    """The 95 % Wilson score interval of k successes in n."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("study")
    p.add_argument("--scenario")
    p.add_argument("--controllers", help="comma separated; default: every supervised one")
    a = p.parse_args()
    folder = Path(a.study)
    try:
        results = json.loads((folder / "results.json").read_text())
        rows = list(csv.DictReader((folder / "results.csv").open()))
    except (OSError, ValueError) as e:
        sys.exit(f"goal_table: {folder} is not a finished study: {e}")
    cells = results["cells"]
    scenarios = [s["name"] for s in results["scenarios"]]
    scenario = a.scenario or ("nominal" if "nominal" in scenarios else scenarios[0])
    if scenario not in scenarios:
        sys.exit(f"goal_table: the study has no scenario {scenario!r}: {', '.join(scenarios)}")
    defs = {c["name"]: c for c in results["controllers"]}
    wanted = a.controllers.split(",") if a.controllers else [
        n for n, c in defs.items() if c["model"] and c["trigger"] != "never"
    ]
    unknown = [c for c in wanted if c not in defs]
    if unknown:
        sys.exit(f"goal_table: no controller {', '.join(unknown)} in {folder}")
    print(f"Scenario for autonomy, handovers and recall: `{scenario}`; crashes over "
          f"{', '.join(f'`{s}`' for s in scenarios)}.\n")
    for grid in ["validation", "test"]:
        here = [c for c in cells if c["grid"] == grid and c.get("report")]
        if not here:
            continue
        print(f"### {grid.capitalize()} grid\n")
        print("| controller | crash rate | autonomy median / worst track | handovers/km | "
              "recall (median lead s) |")
        print("|---|---|---|---|---|")
        for name in wanted:
            mine = [c for c in here if c["controller"] == name]
            if not mine:
                continue
            k = sum(c["report"]["crashed"] for c in mine)
            lo, hi = wilson(k, len(mine))
            at = [c for c in mine if c["scenario"] == scenario]
            per_track = {}
            for c in at:
                per_track.setdefault(c["track"], []).append(c["report"]["autonomy_share_distance"])
            means = {t: sum(v) / len(v) for t, v in per_track.items()}
            worst = min(means, key=means.get)
            km = sum(c["report"]["distance_m"] for c in at) / 1000.0
            hand = sum(c["report"]["handover_count"] for c in at)
            row = next((r for r in rows if r["grid"] == grid and r["scenario"] == scenario
                        and r["controller"] == name), None)
            recall = "-"
            if row and row["recall"]:
                recall = (f"{float(row['recall']):.2f} [{float(row['recall_lo']):.2f}, "
                          f"{float(row['recall_hi']):.2f}] ({row['lead_median_s'] or '-'})")
            print(f"| {name} | {k}/{len(mine)} = {k / len(mine):.2f} [{lo:.2f}, {hi:.2f}] "
                  f"| {statistics.median(means.values()):.3f} / {means[worst]:.3f} ({worst}) "
                  f"| {hand / km if km else 0:.3f} | {recall} |")
        print(f"| goal | {GOALS['crash']} | {GOALS['autonomy']} | {GOALS['handovers']} "
              f"| {GOALS['recall']} |\n")


if __name__ == "__main__":
    main()
