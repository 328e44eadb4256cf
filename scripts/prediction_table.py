#!/usr/bin/env python3
"""The failure-prediction AUROC of every signal side by side, read from a
study folder's results.json: one row per (grid, scenario, network-alone
controller) at one horizon, one column per signal (std, |CoV|, the
ensemble's disagreement, the BNN's mutual information, the scan's
novelty), with the number of failing drives the AUROC rests on.

    scripts/prediction_table.py studies/estimators [--horizon 2]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

SIGNALS = [
    "std",
    "abs_cov",
    "disagreement",
    "mutual_information",
    "novelty_mahalanobis",
    "novelty_knn",
]


def table(results: dict, horizon: float) -> str:
    cells: dict[tuple[str, str, str], dict[str, float | None]] = {}
    failures: dict[tuple[str, str, str], int] = {}
    for p in results["table"]["prediction"]:
        if p["horizon_s"] != horizon:
            continue
        key = (p["grid"], p["scenario"], p["controller"])
        cells.setdefault(key, {})[p["signal"]] = p["auroc"]
        failures[key] = p["failures"]
    lines = [
        (
            f'AUROC of "fails within {horizon:g} s" per signal (`-`: the estimator gives no such '
            "signal, or no drive failed)."
        ),
        "",
        "| grid | scenario | controller | failing drives | " + " | ".join(SIGNALS) + " |",
        "|---" * (4 + len(SIGNALS)) + "|",
    ]
    for key in sorted(cells):
        values = [cells[key].get(s) for s in SIGNALS]
        shown = ["-" if v is None else f"{v:.3f}" for v in values]
        lines.append("| " + " | ".join(key) + f" | {failures[key]} | " + " | ".join(shown) + " |")
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study", type=Path)
    ap.add_argument("--horizon", type=float, default=2.0, help="the horizon H, s (default 2)")
    args = ap.parse_args()
    try:
        results = json.loads((args.study / "results.json").read_text())
        out = table(results, args.horizon)
    except (OSError, ValueError, KeyError) as e:
        print(f"prediction_table: cannot read {args.study / 'results.json'}: {e}", file=sys.stderr)
        return 1
    sys.stdout.write(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
