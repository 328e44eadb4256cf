#!/usr/bin/env python3
"""Per-track figures of a study, read from its cells' report.json: for each
(scenario, track, controller), the drives, laps completed, crashes, mean
|trackPos| (mean over the drives of each drive's own mean) and the autonomy
share. Writes a markdown table to stdout. What the study's own table pools
over tracks, this keeps apart (e.g. the DAgger issue's goal: every test
track lapped, mean |trackPos| <= 0.15, autonomy on E-Track 4).

    scripts/per_track.py STUDY_FOLDER [--controllers a,b,...]

Nothing is recomputed from the ticks: the numbers are the reports' own.
"""

import argparse
import json
import sys
from pathlib import Path


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("study")
    p.add_argument("--controllers", help="comma separated; default: every one")
    a = p.parse_args()
    cells = Path(a.study) / "cells"
    if not cells.is_dir():
        sys.exit(f"per_track: {cells} is not a study's cells folder")
    wanted = a.controllers.split(",") if a.controllers else None
    groups = {}
    for report in sorted(cells.glob("*/*/*/r*/report.json")):
        scenario, track, controller = report.parts[-5:-2]
        if wanted and controller not in wanted:
            continue
        try:
            r = json.loads(report.read_text())
        except (OSError, ValueError) as e:
            sys.exit(f"per_track: cannot read {report}: {e}")
        groups.setdefault((scenario, track, controller), []).append(r)
    if not groups:
        sys.exit(f"per_track: no drive reports under {cells}")
    order = {c: i for i, c in enumerate(wanted or [])}
    print("| scenario | track | controller | drives | laps | crashed | mean abs trackPos | autonomy |")
    print("|---|---|---|---|---|---|---|---|")
    for (scenario, track, controller), rs in sorted(
        groups.items(), key=lambda kv: (kv[0][0], kv[0][1], order.get(kv[0][2], 0), kv[0][2])
    ):
        n = len(rs)
        laps = sum(r["laps_completed"] for r in rs)
        asked = sum(r["laps_requested"] for r in rs)
        crashed = sum(1 for r in rs if r["crashed"])
        tp = [r["mean_abs_track_pos"] for r in rs]
        auto = sum(r["autonomy_share_distance"] for r in rs) / n
        print(
            f"| {scenario} | {track} | {controller} | {n} | {laps}/{asked} | {crashed}/{n} "
            f"| {sum(tp) / n:.3f} (max {max(tp):.3f}) | {auto:.3f} |"
        )


if __name__ == "__main__":
    main()
