"""The paper's experiment end to end: ``python -m bayesteer.reproduce``.

The same run as ``bayesteer reproduce``: collect PID laps on the training
track, train the BNN and its DNN twin, drive every test track with the
paper's CoV supervisor, our calibrated std supervisor, the BNN alone and the
DNN alone, and write ``README.md`` (the table beside what the paper
reports), ``results.csv``/``results.json``, ``figures/`` and ``plan.json``
into the results folder. TORCS's tracks are used when installed, else the
project's own.

From Python::

    import bayesteer.reproduce
    rows = bayesteer.reproduce.run("results", tracks="project", quick=True)
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from bayesteer import BayesteerError
from bayesteer._core import reproduce as _reproduce

__all__ = ["main", "run"]


def run(
    out: str | os.PathLike[str] = "results",
    *,
    tracks: str = "auto",
    quick: bool = False,
    seed: int = 0,
    jobs: int = 0,
    force: bool = False,
    verbose: bool = False,
    repeats: int = 1,
    keep_datasets: bool = False,
    estimators: bool = False,
) -> list[dict[str, Any]]:
    """Runs the experiment into ``out`` and returns the rows of its table.

    ``repeats`` drives each track and controller that many times with
    different seeds; ``keep_datasets`` keeps the training datasets, which are
    otherwise removed once every drive has run (the same call makes them
    again, byte for byte); ``estimators`` adds a controller per estimator (the
    BNN's moments, MC dropout and a deep ensemble, calibrated and alone).
    """
    return _reproduce(
        out,
        tracks=tracks,
        quick=quick,
        seed=seed,
        jobs=jobs,
        force=force,
        verbose=verbose,
        repeats=repeats,
        keep_datasets=keep_datasets,
        estimators=estimators,
    )


def main(argv: list[str] | None = None) -> int:
    """The command line: the options of ``bayesteer reproduce``."""
    p = argparse.ArgumentParser(
        prog="python -m bayesteer.reproduce", description=__doc__.split("\n")[0]
    )
    p.add_argument("--out", default="results", help="the results folder")
    p.add_argument("--tracks", default="auto", choices=["auto", "torcs", "project"])
    p.add_argument("--quick", action="store_true", help="the small variant (checks the pipeline)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--jobs", type=int, default=0, help="parallel drives (0: one per core)")
    p.add_argument("--force", action="store_true", help="replace results in a non-empty folder")
    p.add_argument("--repeats", type=int, default=1, help="drives per track and controller")
    p.add_argument("--keep-datasets", action="store_true", help="keep the training datasets")
    p.add_argument(
        "--estimators",
        action="store_true",
        help="add a controller per estimator (moments, dropout, ensemble)",
    )
    p.add_argument("-q", "--quiet", action="store_true")
    args = p.parse_args(argv)
    try:
        run(
            args.out,
            tracks=args.tracks,
            quick=args.quick,
            seed=args.seed,
            jobs=args.jobs,
            force=args.force,
            verbose=not args.quiet,
            repeats=args.repeats,
            keep_datasets=args.keep_datasets,
            estimators=args.estimators,
        )
    except (BayesteerError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"results in {os.path.join(args.out, 'README.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
