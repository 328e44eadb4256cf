"""Cell functions for the Ray runner's tests (tests/test_study_ray.py),
importable on the Ray workers (the tests put this folder on their
PYTHONPATH). Each wraps the Rust cell, counts its tries in
``<out>.tries/`` and misbehaves on purpose for some cells."""

import json
import os
import signal
import time

from bayesteer.study._ray import rust_cell

#: Killed (SIGKILL to its own worker) on its first try.
KILLED = "nominal/longmere/expert/r1"
#: Raises on its first try only.
FLAKY = "nominal/longmere/bnn-std/r0"
#: Raises on every try.
BROKEN = "nominal/longmere/bnn-alone/r1"


def tries_dir(out: str) -> str:
    return out.rstrip("/") + ".tries"


def _count(out: str, cell_id: str) -> int:
    """Records a try of `cell_id`; its number, from 1."""
    folder = tries_dir(out)
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, cell_id.replace("/", "_"))
    with open(path, "a") as f:
        f.write("try\n")
    with open(path) as f:
        return len(f.readlines())


def tries(out: str) -> dict[str, int]:
    """Tries per cell id."""
    folder = tries_dir(out)
    if not os.path.isdir(folder):
        return {}
    counts = {}
    for name in os.listdir(folder):
        with open(os.path.join(folder, name)) as f:
            counts[name.replace("_", "/")] = len(f.readlines())
    return counts


def _id(spec: str) -> tuple[str, int]:
    s = json.loads(spec)
    # The id as CellSpec::id builds it for a project track.
    return f"{s['scenario']['name']}/{s['track']}/{s['controller']['name']}/r{s['repeat']}", s[
        "repeat"
    ]


def counted(spec: str, model: bytes, out: str, scratch: str) -> str:
    _count(out, _id(spec)[0])
    return rust_cell(spec, model, out, scratch)


def _done_marker(out: str, cell_id: str) -> str:
    return os.path.join(out.rstrip("/") + ".done", cell_id.replace("/", "_"))


def reordered_and_killed(spec: str, model: bytes, out: str, scratch: str) -> str:
    """Repeat 0 starts only once its repeat-1 twin has finished (at most
    60 s: a wait on the twin's marker, not a fixed delay, so the cells
    finish out of grid order however loaded the machine is); KILLED's
    worker dies on its first try."""
    cell_id, repeat = _id(spec)
    n = _count(out, cell_id)
    if repeat == 0:
        twin = _done_marker(out, cell_id[: -len("r0")] + "r1")
        deadline = time.monotonic() + 60.0
        while not os.path.exists(twin) and time.monotonic() < deadline:
            time.sleep(0.05)
    if cell_id == KILLED and n == 1:
        os.kill(os.getpid(), signal.SIGKILL)
    result = rust_cell(spec, model, out, scratch)
    if repeat == 1:
        marker = _done_marker(out, cell_id)
        os.makedirs(os.path.dirname(marker), exist_ok=True)
        with open(marker, "w") as f:
            f.write("done\n")
    return result


def flaky_and_broken(spec: str, model: bytes, out: str, scratch: str) -> str:
    cell_id, _ = _id(spec)
    n = _count(out, cell_id)
    if cell_id == FLAKY and n == 1:
        raise RuntimeError("flaky cell: its first try fails")
    if cell_id == BROKEN:
        raise RuntimeError("deliberately broken cell")
    return rust_cell(spec, model, out, scratch)
