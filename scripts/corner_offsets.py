#!/usr/bin/env python3
"""Where in the corners a study's controllers drive, read from its cells'
ticks.csv: for each (scenario, track, controller), the mean signed trackPos
(+ left, as SCR's) in left-hand corners, in right-hand corners and on the
rest, and the mean drift to the outside of the corners (positive: the car
runs wide, i.e. steers less than the corner needs; negative: it cuts in).
A tick is in a left (right) corner when the study's expert, which keeps to
the centreline, steers more than +0.02 (less than -0.02) at the same
distance along the track in its own drive of that scenario and repeat.
Writes a markdown table to stdout.

    scripts/corner_offsets.py STUDY_FOLDER [--controllers a,b,...] [--repeat r0]

A one-sided mean signed trackPos on a track whose corners mostly turn one
way is what running wide gives; this table tells that from a bias.
"""

import argparse
import bisect
import csv
import sys
from pathlib import Path

# The expert's steer beyond which a tick counts as in a corner.
CORNER_STEER = 0.02


def read_ticks(path):
    """Distance along the track, trackPos and steer per logged tick."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"corner_offsets: cannot read {path}: {e}")
    try:
        return [(float(r["s"]), float(r["track_pos"]), float(r["steer"])) for r in rows]
    except (KeyError, ValueError) as e:
        sys.exit(f"corner_offsets: {path} is not a drive's ticks.csv ({e})")


def corner_of(keys, expert, s):
    """'left', 'right' or 'other': the expert's steer nearest `s` (`keys`
    the expert's distances, ascending)."""
    j = min(bisect.bisect_left(keys, s), len(expert) - 1)
    steer = expert[j][2]
    if steer > CORNER_STEER:
        return "left"
    if steer < -CORNER_STEER:
        return "right"
    return "other"


def offsets(ticks, expert):
    """Mean signed trackPos per corner kind, their tick shares, and the
    mean drift to the outside over the corner ticks."""
    acc = {"left": [], "right": [], "other": []}
    keys = [t[0] for t in expert]
    for s, tp, _ in ticks:
        acc[corner_of(keys, expert, s)].append(tp)
    n = max(len(ticks), 1)
    mean = {k: (sum(v) / len(v) if v else None) for k, v in acc.items()}
    share = {k: len(v) / n for k, v in acc.items()}
    corner = [-tp for tp in acc["left"]] + acc["right"]
    outside = sum(corner) / len(corner) if corner else None
    return mean, share, outside


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("study")
    p.add_argument("--controllers", help="comma separated; default: every one but the expert")
    p.add_argument("--repeat", default="r0", help="the repeat folder to read (default r0)")
    a = p.parse_args()
    cells = Path(a.study) / "cells"
    if not cells.is_dir():
        sys.exit(f"corner_offsets: {cells} is not a study's cells folder")
    wanted = a.controllers.split(",") if a.controllers else None
    print(
        "| scenario | track | controller | left corners | right corners | elsewhere "
        "| outside drift |"
    )
    print("|---|---|---|---|---|---|---|")
    rows = 0
    for track_dir in sorted(cells.glob("*/*")):
        expert_ticks = track_dir / "expert" / a.repeat / "ticks.csv"
        if not expert_ticks.is_file():
            continue
        expert = read_ticks(expert_ticks)
        for ctrl_dir in sorted(track_dir.iterdir()):
            name = ctrl_dir.name
            if name == "expert" or (wanted and name not in wanted):
                continue
            ticks_path = ctrl_dir / a.repeat / "ticks.csv"
            if not ticks_path.is_file():
                continue
            mean, share, outside = offsets(read_ticks(ticks_path), expert)
            cols = [
                "-" if mean[k] is None else f"{mean[k]:+.3f} ({100 * share[k]:.0f} %)"
                for k in ("left", "right", "other")
            ]
            scenario, track = track_dir.parts[-2:]
            drift = "-" if outside is None else f"{outside:+.3f}"
            print(f"| {scenario} | {track} | {name} | {' | '.join(cols)} | {drift} |")
            rows += 1
    if rows == 0:
        sys.exit(f"corner_offsets: no drives with an expert twin under {cells}")


if __name__ == "__main__":
    main()
