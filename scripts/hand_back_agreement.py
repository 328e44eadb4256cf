#!/usr/bin/env python3
"""Why a controller does or does not give the wheel back: for each
(scenario, track) of a study, over one controller's drives, the manual
ticks (the safety driver at the wheel), the share of them on which the
network's proposed steering (the MC mean) was within TOL of the safety
driver's, the median |mean - steer| over them, and the share on which the
trigger fired. An `agree:TOL` hand-back needs 50 consecutive agreeing,
untriggered ticks on a straight, so a track whose agreeing share is low
keeps the safety driver at the wheel. Writes a markdown table to stdout.

    scripts/hand_back_agreement.py STUDY_FOLDER --controller NAME [--tol 0.05]

Read from the cells' ticks.csv (every tick of every drive); nothing else.
"""

import argparse
import csv
import statistics
import sys
from pathlib import Path


def manual_ticks(path):
    """(|mean - steer|, triggered) of every manual tick of a ticks.csv."""
    out = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if r["manual"] == "1":
                out.append((abs(float(r["mean"]) - float(r["steer"])), r["triggered"] == "1"))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("study")
    p.add_argument("--controller", required=True)
    p.add_argument("--tol", type=float, default=0.05)
    a = p.parse_args()
    cells = Path(a.study) / "cells"
    if not cells.is_dir():
        sys.exit(f"hand_back_agreement: {cells} is not a study's cells folder")
    print(
        f"| scenario | track | drives | manual ticks | within {a.tol} | "
        "median abs(mean - steer) | triggered |"
    )
    print("|---|---|---|---|---|---|---|")
    found = False
    for scenario in sorted(p.name for p in cells.iterdir() if p.is_dir()):
        for track in sorted(p.name for p in (cells / scenario).iterdir() if p.is_dir()):
            folder = cells / scenario / track / a.controller
            drives = sorted(folder.glob("r*/ticks.csv"))
            if not drives:
                continue
            found = True
            ticks = [t for d in drives for t in manual_ticks(d)]
            if not ticks:
                print(f"| {scenario} | {track} | {len(drives)} | 0 | - | - | - |")
                continue
            within = sum(d < a.tol for d, _ in ticks) / len(ticks)
            median = statistics.median(d for d, _ in ticks)
            triggered = sum(t for _, t in ticks) / len(ticks)
            print(
                f"| {scenario} | {track} | {len(drives)} | {len(ticks)} | {within:.2f} "
                f"| {median:.3f} | {triggered:.2f} |"
            )
    if not found:
        sys.exit(f"hand_back_agreement: no drive of controller {a.controller!r} in {cells}")


if __name__ == "__main__":
    main()
