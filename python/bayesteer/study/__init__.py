"""A study: scenarios x tracks x controllers x repeats, one drive per cell,
described by one TOML file (``configs/study-*.toml``).

Two runners run the same cells and end with the same merge, so the same
config and seeds give the same ``results.csv`` bytes whichever ran them, and
a study one started resumes under the other:

- local threads (the default; what ``bayesteer study`` runs)::

    rows = bayesteer.study("configs/study-quick.toml", out="studies/quick", jobs=2)

- Ray tasks, one CPU each, on a local Ray or a cluster (``pip install
  'bayesteer[ray]'``)::

    rows = bayesteer.study("configs/study-quick.toml", out="studies/quick", ray="auto")

From the shell: ``python -m bayesteer.study --config FILE --out DIR [--ray
auto|ADDRESS]`` (``--help``). ``bayesteer.study`` is this module and can be
called as the function :func:`run`; type checkers know :func:`run` only.
The multi-node setup and what is shipped to the workers are in docs/ray.md.
"""

from __future__ import annotations

import os
import sys
import types
from typing import Any

from bayesteer import _core
from bayesteer.types import StudyRow

__all__ = ["run"]

StudyConfigArg = str | os.PathLike[str] | dict[str, Any]


def run(
    config: StudyConfigArg,
    *,
    out: str | os.PathLike[str],
    jobs: int = 0,
    force: bool = False,
    resume: bool = False,
    verbose: bool = False,
    ray: str | None = None,
) -> list[StudyRow]:
    """Runs the study ``config`` (a TOML file's path or a dict of its fields)
    into ``out`` and returns its table: one dict per grid, scenario and
    controller; the network-alone rows carry ``curves`` (numpy arrays).

    ``jobs``: cells at once (0: one per core; on a cluster Ray joins, no
    cap). ``force`` replaces a folder's study, ``resume`` keeps its finished
    cells (whichever runner finished them) and runs the rest. ``ray``: none
    runs the cells on threads of this process; ``"auto"`` joins the
    ``RAY_ADDRESS`` cluster if set, else starts a local Ray; any other
    string is the address of a running cluster. A cell that fails is tried
    once more, then recorded as failed: the report lists it and the call
    raises :class:`~bayesteer.BayesteerError` naming it.
    """
    if ray is None:
        return _core.study(config, out=out, jobs=jobs, force=force, resume=resume, verbose=verbose)
    from bayesteer.study._ray import run_ray

    return run_ray(
        config, out=out, address=ray, jobs=jobs, force=force, resume=resume, verbose=verbose
    )


class _CallableModule(types.ModuleType):
    """``bayesteer.study(...)`` is ``bayesteer.study.run(...)``."""

    __call__ = staticmethod(run)


sys.modules[__name__].__class__ = _CallableModule
