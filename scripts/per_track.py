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


def study_args(doc):
    """The command line of a script over one study: its folder and the
    controllers asked for (`--controllers a,b`; None: every one)."""
    p = argparse.ArgumentParser(description=doc.splitlines()[0])
    p.add_argument("study")
    p.add_argument("--controllers", help="comma separated; default: every one")
    a = p.parse_args()
    return a.study, (a.controllers.split(",") if a.controllers else None)


def read_cells(study, wanted, script, name="report.json"):
    """Every cell's `name` (report.json or result.json) under STUDY/cells, as
    ((scenario, track, controller), parsed JSON), for the controllers in
    `wanted` (all when None); exits naming the file or folder that is wrong."""
    cells = Path(study) / "cells"
    if not cells.is_dir():
        sys.exit(f"{script}: {cells} is not a study's cells folder")
    out = []
    for path in sorted(cells.glob(f"*/*/*/r*/{name}")):
        scenario, track, controller = path.parts[-5:-2]
        if wanted and controller not in wanted:
            continue
        try:
            out.append(((scenario, track, controller), json.loads(path.read_text())))
        except (OSError, ValueError) as e:
            sys.exit(f"{script}: cannot read {path}: {e}")
    if not out:
        sys.exit(f"{script}: no {name} under {cells}")
    return out


def main():
    study, wanted = study_args(__doc__)
    groups = {}
    for key, r in read_cells(study, wanted, "per_track"):
        groups.setdefault(key, []).append(r)
    order = {c: i for i, c in enumerate(wanted or [])}
    print(
        "| scenario | track | controller | drives | laps | crashed | mean abs trackPos | autonomy |"
    )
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
