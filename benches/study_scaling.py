"""The quick study on the local runner and on Ray with 1 and 2 workers:
wall times, the speed-up of 2 workers over 1, and Ray's overhead per cell.

    .venv/bin/python benches/study_scaling.py [--config configs/study-quick.toml]

The models are trained once, before any timing, into a base folder; each
run gets a copy of them and resumes, so every run times the same work: the
plan (models reused, calibration included), every cell, the merge and the
report. A Ray cluster is started before its run's clock starts and timed
apart. Ray's overhead per cell is measured directly on the 1-worker run:
its wall time, less the plan and report (a resumed run of the finished
folder, nothing left to run) and the time the Rust cells took inside the
tasks (timed there), over the cells: what one task costs beyond its cell
(submission, the model through the object store, the files back, the
driver writing them). On a busy machine the difference of the local and
Ray walls is noise; this is not.
Targets (#20): < 50 ms per cell; 2 workers >= 1.7x faster than 1 on 2
cores. A figure, not a test; the machine's load is printed beside it.
"""

from __future__ import annotations

import argparse
import logging
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import bayesteer
from bayesteer import _core

ROOT = Path(__file__).resolve().parent.parent


def timed_cell(spec: str, model: bytes, out: str, scratch: str) -> str:
    """The Rust cell, its wall time appended to ``<out>.cell-seconds``
    (run on the Ray workers, which import this file)."""
    from bayesteer.study._ray import rust_cell

    start = time.perf_counter()
    result = rust_cell(spec, model, out, scratch)
    with open(out.rstrip("/") + ".cell-seconds", "a") as f:
        f.write(f"{time.perf_counter() - start}\n")
    return result


def timed(run: Callable[[], object]) -> float:
    start = time.perf_counter()
    run()
    return time.perf_counter() - start


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--config", default=str(ROOT / "configs" / "study-quick.toml"))
    args = p.parse_args()
    import ray

    from bayesteer.study._ray import run_ray

    # The workers import this file for timed_cell.
    here = str(Path(__file__).resolve().parent)
    os.environ["PYTHONPATH"] = os.pathsep.join(
        p for p in [here, os.environ.get("PYTHONPATH")] if p
    )
    import study_scaling

    work = Path(tempfile.mkdtemp(prefix="study-scaling-"))
    try:
        base = work / "base"
        start = time.perf_counter()
        prepared = _core.study_prepare(args.config, out=base)
        cells = len(prepared["cells"])
        print(f"models trained in {time.perf_counter() - start:.1f} s; {cells} cells")
        print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")

        def fresh(name: str) -> Path:
            out = work / name
            shutil.copytree(base / "models", out / "models")
            return out

        walls: dict[str, float] = {}
        csv: dict[str, bytes] = {}
        for jobs in (1, 2):
            name = f"local, {jobs} thread{'s' if jobs > 1 else ''}"
            out = fresh(f"local{jobs}")
            walls[name] = timed(
                lambda out=out, jobs=jobs: bayesteer.study(
                    args.config, out=out, jobs=jobs, resume=True
                )
            )
            csv[name] = (out / "results.csv").read_bytes()
            print(f"{name:<24} {walls[name]:7.1f} s", flush=True)
        for workers in (1, 2):
            name = f"ray, {workers} worker{'s' if workers > 1 else ''}"
            up = timed(
                lambda workers=workers: ray.init(
                    address="local",
                    num_cpus=workers,
                    include_dashboard=False,
                    logging_level=logging.WARNING,
                )
            )
            out = fresh(f"ray{workers}")
            try:
                walls[name] = timed(
                    lambda out=out: run_ray(
                        args.config, out=out, resume=True, cell_fn=study_scaling.timed_cell
                    )
                )
                if workers == 1:
                    ends = timed(lambda out=out: run_ray(args.config, out=out, resume=True))
                    lines = Path(str(out) + ".cell-seconds").read_text().split()
                    in_cells = sum(float(x) for x in lines)
            finally:
                ray.shutdown()
            csv[name] = (out / "results.csv").read_bytes()
            print(f"{name:<24} {walls[name]:7.1f} s   (cluster start {up:.1f} s, not counted)",
                  flush=True)
        print(f"load average after: {os.getloadavg()[0]:.2f}")
        same = len(set(csv.values())) == 1
        print(f"results.csv the same bytes in all four runs: {'yes' if same else 'NO'}")
        overhead = (walls["ray, 1 worker"] - ends - in_cells) / cells
        print(
            f"Ray overhead per cell: {1000 * overhead:.1f} ms (target < 50 ms): 1-worker wall "
            f"{walls['ray, 1 worker']:.1f} s - plan and report {ends:.1f} s - cells inside their "
            f"tasks {in_cells:.1f} s, over {cells} cells"
        )
        speedup = walls["ray, 1 worker"] / walls["ray, 2 workers"]
        print(f"Ray 2 workers vs 1: {speedup:.2f}x (target >= 1.7x on 2 cores)")
        local = walls["local, 1 thread"] / walls["local, 2 threads"]
        print(f"local 2 threads vs 1: {local:.2f}x")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
