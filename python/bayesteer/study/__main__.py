"""``python -m bayesteer.study``: a study from the shell, on local threads or
as Ray tasks (``--ray auto`` or ``--ray ADDRESS``). The options of
``bayesteer study``, plus ``--ray``."""

from __future__ import annotations

import argparse
import os
import sys

from bayesteer import BayesteerError
from bayesteer.study import run

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit code."""
    p = argparse.ArgumentParser(
        prog="python -m bayesteer.study",
        description="Run a study (scenarios x tracks x controllers x repeats) on local threads "
        "or as Ray tasks. Fields of the config: crates/bayesteer/src/study/config.rs.",
    )
    p.add_argument("--config", required=True, help="the study's TOML file (configs/study-*.toml)")
    p.add_argument("--out", required=True, help="the study folder")
    p.add_argument(
        "--ray",
        metavar="auto|ADDRESS",
        help="run each cell as a Ray task: 'auto' joins the RAY_ADDRESS cluster if set, else "
        "starts a local Ray; or the address of a running cluster (needs pip install "
        "'bayesteer[ray]')",
    )
    p.add_argument(
        "--jobs",
        type=int,
        default=0,
        help="cells at once (0: one per core; with --ray on a cluster: no cap)",
    )
    group = p.add_mutually_exclusive_group()
    group.add_argument("--force", action="store_true", help="replace a folder's study")
    group.add_argument(
        "--resume", action="store_true", help="keep the finished cells (of either runner)"
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    args = p.parse_args(argv)
    if args.jobs < 0:
        p.error(f"--jobs: expected a count >= 0, got {args.jobs}")
    if args.ray is not None and not args.ray.strip():
        p.error("--ray: expected 'auto' or a cluster address")
    try:
        run(
            args.config,
            out=args.out,
            jobs=args.jobs,
            force=args.force,
            resume=args.resume,
            verbose=not args.quiet,
            ray=args.ray,
        )
    except ImportError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except (BayesteerError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"results in {os.path.join(args.out, 'README.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
