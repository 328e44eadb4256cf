#!/usr/bin/env python3
"""The takeover table of the safety-driver issue (#14), read from a folder of
`bayesteer takeover-check` outputs (one subfolder per track and speed): for
each run, the grid its track belongs to, how the network drove it, and per
safety driver the states recovered (all, and those the grip bound does not
rule out) with the 95 % Wilson interval; for a run made with `--search`,
each driver's failures within the grip split by whether a fixed manoeuvre of
the search recovers the state (the driver's failure) or none does; then the
states the MPC lost though they were within the grip, one line each; for runs
whose states.csv has `room_needed` (the share of the room to the edge the
grip bound's stop needs), the MPC's outcome by that share, per grid.

    scripts/takeover_table.py FOLDER [--failures N]

Grids: the project's tracks and TORCS's ovals are validation, Forza is the
networks' training track, every other TORCS track is a test track (measured,
never chosen on). Nothing is recomputed from the drives: the counts are each
run's summary.json, the failed states its states.csv.
"""

import argparse
import bisect
import csv
import json
import sys
from pathlib import Path

from goal_table import wilson


def grid(track):
    """validation, training or test, by the project's rule."""
    if not track.startswith("torcs:"):
        return "validation"
    if track.startswith("torcs:oval/"):
        return "validation"
    if track.endswith("/forza"):
        return "training"
    return "test"


def share(k, n):
    lo, hi = wilson(k, n)
    return f"{k}/{n} ({lo:.3f}-{hi:.3f})"


def failed_within_grip(row, driver):
    """Whether `driver` lost the state of this states.csv row though the
    grip bound does not rule it out."""
    return row["driver"] == driver and row["recovered"] == "false" and row["beyond_grip"] == "false"


def search_totals(runs, names, order):
    """Per (grid, mph, driver): the failures within grip and how many of
    them a manoeuvre of the search recovers, for the runs made with
    `--search` (an empty list when none was)."""
    totals = {}
    for s, _, rows in runs:
        if not any(r["manoeuvre"] for r in rows):
            continue
        for d in names:
            failed = [r for r in rows if failed_within_grip(r, d)]
            t = totals.setdefault((grid(s["track"]), s["cruise_mph"], d), [0, 0])
            t[0] += len(failed)
            t[1] += sum(1 for r in failed if r["manoeuvre"] not in ("", "none"))
    return sorted(totals.items(), key=lambda x: (order[x[0][0]], x[0][1:]))


# Bins of `room_needed` for the table of outcomes by closeness to the bound.
ROOM_BINS = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)


def room_table(runs, order):
    """Per grid and bin of `room_needed`, the MPC's states within grip:
    recovered, lost where a manoeuvre of the search recovers, lost where
    none does (the last two only for runs made with `--search`)."""
    counts = {}
    for s, _, rows in runs:
        for r in rows:
            if r["driver"] != "mpc" or r["beyond_grip"] == "true" or "room_needed" not in r:
                continue
            need = float(r["room_needed"])
            b = min(bisect.bisect_right(ROOM_BINS, need), len(ROOM_BINS) - 1) - 1
            c = counts.setdefault((grid(s["track"]), b), [0, 0, 0, 0])
            c[0] += 1
            if r["recovered"] == "true":
                c[1] += 1
            elif r["manoeuvre"] not in ("", "none"):
                c[2] += 1
            elif r["manoeuvre"] == "none":
                c[3] += 1
    if not counts:
        return
    print(
        "| grid | room needed | states | mpc recovered | lost, a fixed manoeuvre recovers "
        "| lost, none of the search's does |"
    )
    print("|---|---|---|---|---|---|")
    for (g, b), (n, ok, fixable, none) in sorted(
        counts.items(), key=lambda x: (order[x[0][0]], x[0][1])
    ):
        print(
            f"| {g} | {ROOM_BINS[b]:.1f}-{ROOM_BINS[b + 1]:.1f} | {n} | {share(ok, n)} | {fixable} | {none} |"
        )
    print()


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder")
    p.add_argument("--failures", type=int, default=40, help="failed-state lines at most")
    a = p.parse_args()
    runs = []
    for summary in sorted(Path(a.folder).glob("*/summary.json")):
        try:
            s = json.loads(summary.read_text())
            rows = list(csv.DictReader((summary.parent / "states.csv").open()))
            drivers = {d["driver"]: d for d in s["drivers"]}
        except (OSError, ValueError, KeyError) as e:
            sys.exit(f"takeover_table: {summary.parent} is not a takeover-check output: {e}")
        runs.append((s, drivers, rows))
    if not runs:
        sys.exit(f"takeover_table: no */summary.json under {a.folder}")
    order = {"validation": 0, "training": 1, "test": 2}
    runs.sort(key=lambda r: (order[grid(r[0]["track"])], r[0]["track"], r[0]["cruise_mph"]))
    names = [d for d in ("mpc", "pid") if any(d in r[1] for r in runs)]
    head = ["track", "grid", "mph", "network", "states"]
    for d in names:
        head += [f"{d} recovered", f"{d} within grip", f"{d} beyond grip"]
    head += ["mpc fallbacks", "mpc first responses"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    totals = {}
    for s, drivers, _ in runs:
        g = grid(s["track"])
        net = (
            "crashed"
            if s["network_crashed"]
            else ("lapped" if s["network_completed"] else "timed out")
        )
        cells = [s["track"], g, f"{s['cruise_mph']:.0f}", f"{net} {s['network_distance_m']:.0f} m"]
        cells.append(str(s["states"]))
        for d in names:
            r = drivers.get(d)
            if r is None:
                cells += ["", "", ""]
                continue
            within = r["states"] - r["beyond_grip_states"]
            cells += [
                share(r["recovered"], r["states"]),
                share(r["recovered_within_grip"], within),
                str(r["beyond_grip_states"]),
            ]
            t = totals.setdefault((g, s["cruise_mph"], d), [0, 0, 0, 0])
            t[0] += r["recovered"]
            t[1] += r["states"]
            t[2] += r["recovered_within_grip"]
            t[3] += within
        mpc = drivers.get("mpc")
        # summaries written before first responses were counted lack them
        cells += [str(mpc["fallbacks"]), str(mpc.get("first_responses", ""))] if mpc else ["", ""]
        print("| " + " | ".join(cells) + " |")
    print()
    print("| grid | mph | driver | recovered | within grip |")
    print("|---|---|---|---|---|")
    for (g, mph, d), (k, n, kw, nw) in sorted(
        totals.items(), key=lambda x: (order[x[0][0]], x[0][1:])
    ):
        print(f"| {g} | {mph:.0f} | {d} | {share(k, n)} | {share(kw, nw)} |")
    print()
    searched = search_totals(runs, names, order)
    if searched:
        print(
            "| grid | mph | driver | failures within grip | a fixed manoeuvre recovers "
            "| none of the search's does |"
        )
        print("|---|---|---|---|---|---|")
        for (g, mph, d), (n, fixable) in searched:
            print(f"| {g} | {mph:.0f} | {d} | {n} | {fixable} | {n - fixable} |")
        print()
    room_table(runs, order)
    lost = []
    for s, _, rows in runs:
        for r in rows:
            if failed_within_grip(r, "mpc"):
                lost.append((s, r))
    print(f"The MPC's {len(lost)} failures within grip (first {min(len(lost), a.failures)}):")
    print()
    for s, r in lost[: a.failures]:
        how = "crashed" if r["crashed"] == "true" else "left the track"
        fix = ""
        if r["manoeuvre"] == "none":
            fix = "; no manoeuvre of the search recovers it"
        elif r["manoeuvre"]:
            fix = f"; a fixed manoeuvre recovers it: {r['manoeuvre']}"
        # columns of newer runs: the room the grip bound's stop needs, and
        # whether the MPC's first response drove
        extra = ""
        if "room_needed" in r:
            extra += f"; needs {float(r['room_needed']):.2f} of the room"
        if r.get("first_response") == "true":
            extra += "; first response driven"
        print(
            f"- {s['track']} {s['cruise_mph']:.0f} mph, {r['origin']} state at s {float(r['s_m']):.0f} m: "
            f"trackPos {float(r['track_pos']):+.2f}, heading {float(r['heading_error_rad']):+.3f} rad, "
            f"{float(r['speed_mps']):.1f} m/s, yaw {float(r['yaw_rate_radps']):+.3f} rad/s{extra}; {how} "
            f"{float(r['fail_after_s']):.1f} s after the handover{fix}"
        )


if __name__ == "__main__":
    main()
