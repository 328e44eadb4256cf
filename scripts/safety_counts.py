#!/usr/bin/env python3
"""What the safety driver did in a study, read from its cells' result.json:
for each (grid, scenario, controller), the drives, the handovers to the
safety driver, the takeovers whose first plan the MPC replaced by a fixed
steer (its first response; report.json's `safety_first_responses`), the
ticks its PID fallback steered, and the crashes. Writes a markdown table to
stdout.

    scripts/safety_counts.py STUDY_FOLDER [--controllers a,b,...]

A study driven before first responses were counted has no such field: its
column says so ("not counted") instead of 0. Nothing is recomputed: the
numbers are the reports' own.
"""

import sys

from per_track import read_cells, study_args

GRIDS = {"validation": 0, "training": 1, "test": 2}


def main():
    study, wanted = study_args(__doc__)
    groups = {}
    for _, cell in read_cells(study, wanted, "safety_counts", "result.json"):
        try:
            spec, report = cell["spec"], cell["report"]
            key = (spec["grid"], spec["scenario"]["name"], spec["controller"]["name"])
        except (KeyError, TypeError) as e:
            sys.exit(f"safety_counts: a cell's result.json lacks {e}")
        groups.setdefault(key, []).append(report)
    order = {c: i for i, c in enumerate(wanted or [])}
    print(
        "| grid | scenario | controller | drives | handovers | first responses | fallback ticks | crashed |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for (g, scenario, controller), rs in sorted(
        groups.items(),
        key=lambda kv: (GRIDS.get(kv[0][0], 3), kv[0][1], order.get(kv[0][2], 0), kv[0][2]),
    ):
        n = len(rs)
        handovers = sum(r["handover_count"] for r in rs)
        counted = all("safety_first_responses" in r for r in rs)
        responses = str(sum(r["safety_first_responses"] for r in rs)) if counted else "not counted"
        fallbacks = sum(r["safety_fallbacks"] for r in rs)
        crashed = sum(1 for r in rs if r["crashed"])
        print(
            f"| {g} | {scenario} | {controller} | {n} | {handovers} | {responses} "
            f"| {fallbacks} | {crashed}/{n} |"
        )


if __name__ == "__main__":
    main()
