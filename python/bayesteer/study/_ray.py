"""The study's Ray runner: each cell a Ray task of one CPU.

The driver (this process) checks the study, trains its models and expands
the grid exactly as the local runner does (``_core.study_prepare``), then
starts or joins a Ray cluster and submits one task per cell left to run.
A task runs the cell, a pure function of its JSON spec and the model's
bytes (``_core.study_cell``, the GIL released while it drives), into a
scratch folder on its worker and returns the cell's files; the driver
writes them into ``<out>/cells/<id>/`` as each task finishes, ``result.json``
last, so a study cut short (or a lost worker) loses no finished cell and
``resume`` works under either runner. The end is the local runner's: one
merge and the same README/CSV/figures (``_core.study_finish``).

What goes to the workers: the cell spec (JSON), the model file's bytes
through Ray's object store, put once per model (or, with ``[ray] models =
"shared"`` in the config, its absolute path, read by the worker from a
shared file system), and the study folder's path, which the files record.
Tracks are loaded by name on the worker (project tracks are built in, TORCS
tracks come from the worker's own ``BAYESTEER_TORCS_DIR``); a track given by
path must exist at that path on every node.

A cell that raises is tried once more (``retry_exceptions``), a cell whose
worker dies is run again on another (``max_retries``); after two tries it
is recorded as failed (``failed.json``) with its error.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from typing import Any

from bayesteer import _core
from bayesteer.types import StudyRow

__all__ = ["ATTEMPTS", "INSTALL_HINT", "RAY_VERSION", "CellFn", "run_ray"]

#: The Ray release the ``ray`` extra pins (pyproject.toml).
RAY_VERSION = "2.61.0"
#: What ``--ray`` says when Ray is not installed.
INSTALL_HINT = (
    "the Ray runner needs Ray, which is not installed: pip install 'bayesteer[ray]' "
    f"(from a checkout: pip install '.[ray]'), or pip install ray=={RAY_VERSION}"
)
#: Tries of a cell before it is recorded as failed (as the local runner).
ATTEMPTS = 2

#: What a worker runs per cell: ``(spec_json, model_bytes, out, scratch)``
#: to the text of the cell's result.json, its files written under
#: ``<scratch>/cells/<id>/``.
CellFn = Callable[[str, bytes, str, str], str]


def rust_cell(spec: str, model: bytes, out: str, scratch: str) -> str:
    """The cell as the local runner runs it (:data:`CellFn`)."""
    return _core.study_cell(spec, model, out=out, scratch=scratch)


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as e:
        raise ImportError(INSTALL_HINT) from e
    return ray


def _on_worker(
    cell_fn: CellFn, cell_id: str, spec: str, model: bytes | None, model_path: str, out: str
) -> tuple[str, dict[str, bytes]]:
    """The body of a cell's task: runs it into a scratch folder and returns
    its result.json text and its other files (paths relative to its
    folder)."""
    if model is None:
        with open(model_path, "rb") as f:
            model = f.read()
    with tempfile.TemporaryDirectory(prefix="bayesteer-cell-") as scratch:
        result = cell_fn(spec, model, out, scratch)
        folder = os.path.join(scratch, "cells", *cell_id.split("/"))
        files: dict[str, bytes] = {}
        for root, _, names in os.walk(folder):
            for name in names:
                path = os.path.join(root, name)
                rel = os.path.relpath(path, folder)
                if rel != "result.json":
                    with open(path, "rb") as f:
                        files[rel] = f.read()
    return result, files


def _write_atomic(path: str, data: bytes) -> None:
    tmp = path + ".partial"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def _store(out: str, cell_id: str, result: str, files: dict[str, bytes]) -> None:
    """Writes a finished cell into the study folder, replacing what an
    earlier try left there; result.json last, which makes it finished."""
    folder = os.path.join(out, "cells", *cell_id.split("/"))
    if os.path.isdir(folder):
        shutil.rmtree(folder)
    for rel, data in sorted(files.items()):
        path = os.path.join(folder, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        _write_atomic(path, data)
    os.makedirs(folder, exist_ok=True)
    _write_atomic(os.path.join(folder, "result.json"), result.encode())


def _error_text(e: BaseException) -> str:
    """A failed task's error as the report records it."""
    ray = _import_ray()
    if isinstance(e, ray.exceptions.RayTaskError) and e.cause is not None:
        cause = e.cause
        return f"{type(cause).__name__}: {cause}"
    if isinstance(e, ray.exceptions.WorkerCrashedError | ray.exceptions.NodeDiedError):
        return f"its worker died on every try ({type(e).__name__})"
    first = str(e).strip().splitlines()
    return f"{type(e).__name__}: {first[0] if first else ''}"


def _outcome(result: str) -> str:
    report = json.loads(result)["report"]
    if report["crashed"]:
        return "crashed"
    return "completed" if report["completed"] else "time limit"


def _connect(ray: Any, address: str, jobs: int, verbose: bool) -> bool:
    """Joins or starts the cluster; true when this call started the
    connection (and so ends it)."""
    if ray.is_initialized():
        return False
    quiet = {"logging_level": logging.INFO if verbose else logging.WARNING}
    if address == "auto" and not os.environ.get("RAY_ADDRESS"):
        ray.init(
            address="local",
            num_cpus=jobs if jobs > 0 else (os.cpu_count() or 1),
            include_dashboard=False,
            **quiet,
        )
    else:
        ray.init(address=None if address == "auto" else address, **quiet)
    return True


def _shipping(plan: str) -> str:
    section = json.loads(plan)["config"].get("ray") or {}
    return str(section.get("models", "object-store"))


def run_ray(
    config: str | os.PathLike[str] | dict[str, Any],
    *,
    out: str | os.PathLike[str],
    address: str = "auto",
    jobs: int = 0,
    force: bool = False,
    resume: bool = False,
    verbose: bool = False,
    cell_fn: CellFn | None = None,
) -> list[StudyRow]:
    """Runs the study with one Ray task per cell and returns its rows, as
    :func:`bayesteer.study.run` with ``ray=address``.

    ``jobs``: on a local Ray the CPUs it offers (0: one per core); on a
    cluster the most cells in flight (0: as many as it schedules). A Ray
    connection already open in this process is used as it is, and left open.
    ``cell_fn`` replaces what each worker runs per cell (default: the Rust
    cell); it must be importable on the workers.
    """
    if not isinstance(address, str) or not address:
        raise TypeError(f"ray: expected 'auto' or a cluster address, got {address!r}")
    if not isinstance(jobs, int) or jobs < 0:
        raise ValueError(f"jobs: expected a count >= 0, got {jobs!r}")
    ray = _import_ray()
    out_s = os.fspath(out)
    say: Callable[[str], None] = (
        (lambda line: print(line, file=sys.stderr, flush=True)) if verbose else (lambda _: None)
    )
    prepared = _core.study_prepare(config, out=out, force=force, resume=resume, verbose=verbose)
    cells = prepared["cells"]
    pending: list[int] = prepared["pending"]
    say(f"cells: {len(cells)} in the grid, {len(pending)} to run")
    if pending:
        started = _connect(ray, address, jobs, verbose)
        try:
            _run_cells(ray, prepared, out_s, jobs, cell_fn or rust_cell, say)
        finally:
            if started:
                ray.shutdown()
    return _core.study_finish(prepared["plan"], out=out)


def _run_cells(
    ray: Any,
    prepared: dict[str, Any],
    out: str,
    jobs: int,
    cell_fn: CellFn,
    say: Callable[[str], None],
) -> None:
    cells = prepared["cells"]
    pending: list[int] = prepared["pending"]
    resources = ray.cluster_resources()
    say(f"ray: {resources.get('CPU', 0):g} CPUs on {len(ray.nodes())} node(s)")
    task = ray.remote(num_cpus=1, max_retries=ATTEMPTS - 1, retry_exceptions=True)(_on_worker)
    shared = _shipping(prepared["plan"]) == "shared"
    models: dict[str, Any] = {}
    for i in pending:
        path = cells[i]["model_file"]
        if not shared and path not in models:
            with open(path, "rb") as f:
                models[path] = ray.put(f.read())
    cap = jobs if jobs > 0 else len(pending)
    queue = list(pending)
    flying: dict[Any, int] = {}

    def submit() -> None:
        while queue and len(flying) < cap:
            i = queue.pop(0)
            c = cells[i]
            ref = task.remote(
                cell_fn,
                c["id"],
                c["spec"],
                None if shared else models[c["model_file"]],
                os.path.abspath(c["model_file"]),
                out,
            )
            flying[ref] = i

    start = time.monotonic()
    submit()
    done = 0
    while flying:
        ready, _ = ray.wait(list(flying), num_returns=1)
        for ref in ready:
            i = flying.pop(ref)
            c = cells[i]
            done += 1
            try:
                result, files = ray.get(ref)
            except ray.exceptions.RayError as e:
                error = _error_text(e)
                _core.study_fail(c["spec"], error, ATTEMPTS, out=out)
                what = f"failed: {error}"
            else:
                _store(out, c["id"], result, files)
                what = _outcome(result)
            say(f"[{done}/{len(pending)}] {c['id']}: {what} ({time.monotonic() - start:.1f} s)")
        submit()
