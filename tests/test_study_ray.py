"""The study's Ray runner on a local Ray of 2 workers: the same
results.csv bytes as the local runner whatever order the cells finish in,
a killed worker losing no finished cell, a failing cell retried once and
then recorded with its error, resume across runners, and the command line.
Without Ray installed only the install hint is checked."""

import csv
import logging
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import bayesteer
import pytest
from bayesteer.study import _ray

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))
import study_ray_cells as cells  # noqa: E402
from tiny_study import TINY  # noqa: E402

GRID = [f"nominal/longmere/{c}/r{r}" for c in TINY["controllers"] for r in range(2)]


def test_without_ray_the_ray_runner_says_how_to_install_it(tmp_path, monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray raises ImportError
    with pytest.raises(ImportError, match=re.escape("pip install 'bayesteer[ray]'")):
        bayesteer.study(TINY, out=tmp_path / "s", ray="auto")
    assert not (tmp_path / "s").exists(), "nothing ran"


def test_the_extra_pins_the_runners_ray_version() -> None:
    pyproject = tomllib.loads((HERE.parent / "pyproject.toml").read_text())
    assert pyproject["project"]["optional-dependencies"]["ray"] == [f"ray=={_ray.RAY_VERSION}"]


@pytest.fixture(scope="module")
def cluster():
    """A local Ray of 2 worker CPUs whose workers can import study_ray_cells."""
    ray = pytest.importorskip(
        "ray", reason="Ray is not installed (pip install '.[ray]'; ./scripts/venv installs it)"
    )
    old = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in [str(HERE), old] if p)
    ray.init(
        address="local", num_cpus=2, include_dashboard=False, logging_level=logging.WARNING
    )
    try:
        yield ray.get_runtime_context().gcs_address
    finally:
        ray.shutdown()
        if old is None:
            del os.environ["PYTHONPATH"]
        else:
            os.environ["PYTHONPATH"] = old


@pytest.fixture(scope="module")
def local(tmp_path_factory) -> Path:
    """The tiny study on the local runner: the reference."""
    out = tmp_path_factory.mktemp("local") / "s"
    bayesteer.study(TINY, out=out, jobs=2)
    return out


def seeded(local: Path, out: Path) -> Path:
    """A study folder holding only the reference's trained models (same
    bytes as training again), so a runner with resume runs every cell. (A
    copy of a whole study folder would not resume: its cells name the
    model files of the folder they ran in.)"""
    shutil.copytree(local / "models", out / "models")
    return out


def finish_order(stderr: str) -> list[str]:
    return re.findall(r"^\[\d+/\d+\] (\S+): ", stderr, flags=re.M)


def test_ray_gives_the_local_bytes_whatever_the_order_and_a_killed_worker(
    cluster, local, tmp_path, capsys
) -> None:
    out = seeded(local, tmp_path / "s")
    rows = _ray.run_ray(
        TINY, out=out, resume=True, verbose=True, cell_fn=cells.reordered_and_killed
    )
    order = finish_order(capsys.readouterr().err)
    assert sorted(order) == sorted(GRID) and order != GRID, order
    assert (out / "results.csv").read_bytes() == (local / "results.csv").read_bytes()
    assert [r["controller"] for r in rows] == TINY["controllers"]
    # The killed cell ran again; no finished cell was lost or rerun.
    expected = {c: 1 for c in GRID} | {cells.KILLED: 2}
    assert cells.tries(str(out)) == expected
    for c in GRID:
        for f in ["ticks.csv", "result.json"]:
            assert (out / "cells" / c / f).is_file(), f"{c}/{f}"
        ticks = f"cells/{c}/ticks.csv"
        assert (out / ticks).read_bytes() == (local / ticks).read_bytes(), ticks
    # The files record the study folder, not the worker's scratch folder.
    job = (out / "cells" / cells.KILLED / "job.json").read_text()
    assert str(out / "cells" / cells.KILLED) in job and "bayesteer-cell-" not in job


def test_a_failing_cell_is_retried_once_then_recorded_and_resumed_locally(
    cluster, local, tmp_path
) -> None:
    out = seeded(local, tmp_path / "s")
    with pytest.raises(bayesteer.BayesteerError, match=re.escape(cells.BROKEN)):
        _ray.run_ray(TINY, out=out, resume=True, cell_fn=cells.flaky_and_broken)
    tried = cells.tries(str(out))
    assert tried[cells.FLAKY] == 2 and tried[cells.BROKEN] == 2
    assert all(tried[c] == 1 for c in GRID if c not in (cells.FLAKY, cells.BROKEN))
    failed = (out / "cells" / cells.BROKEN / "failed.json").read_text()
    assert "deliberately broken cell" in failed and '"attempts": 2' in failed
    assert not (out / "cells" / cells.BROKEN / "result.json").exists()
    assert (out / "cells" / cells.FLAKY / "result.json").is_file()
    readme = (out / "README.md").read_text()
    assert "## Failed cells" in readme and cells.BROKEN in readme
    with open(out / "results.csv", newline="") as f:
        drives = {r["controller"]: int(r["drives"]) for r in csv.DictReader(f)}
    assert drives == {"bnn-std": 2, "bnn-alone": 1, "expert": 2}
    # The local runner resumes it: only the failed cell runs.
    bayesteer.study(TINY, out=out, resume=True)
    assert not (out / "cells" / cells.BROKEN / "failed.json").exists()
    assert (out / "results.csv").read_bytes() == (local / "results.csv").read_bytes()
    assert "Failed cells" not in (out / "README.md").read_text()


def test_ray_resumes_a_local_study_running_only_its_unfinished_cells(
    cluster, local, tmp_path
) -> None:
    out = seeded(local, tmp_path / "s")
    bayesteer.study(TINY, out=out, jobs=2, resume=True)
    lost = [GRID[1], GRID[4]]
    for c in lost:
        (out / "cells" / c / "result.json").unlink()
    _ray.run_ray(TINY, out=out, resume=True, cell_fn=cells.counted)
    assert cells.tries(str(out)) == {c: 1 for c in lost}
    assert (out / "results.csv").read_bytes() == (local / "results.csv").read_bytes()


def test_the_command_line_joins_a_cluster_by_address(cluster, local, tmp_path) -> None:
    out = seeded(local, tmp_path / "s")
    bayesteer.study(TINY, out=out, jobs=2, resume=True)
    (out / "cells" / GRID[0] / "result.json").unlink()
    config = tmp_path / "tiny.toml"
    config.write_text((out / "study.toml").read_text())
    cmd = [sys.executable, "-m", "bayesteer.study", "--config", str(config), "--out", str(out)]
    proc = subprocess.run(
        [*cmd, "--resume", "--ray", cluster], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    assert "results in" in proc.stdout
    assert f"[1/1] {GRID[0]}:" in proc.stderr, proc.stderr
    assert (out / "results.csv").read_bytes() == (local / "results.csv").read_bytes()
    # `--ray auto` joins the cluster RAY_ADDRESS names.
    (out / "cells" / GRID[1] / "result.json").unlink()
    proc = subprocess.run(
        [*cmd, "--resume", "--ray", "auto"],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "RAY_ADDRESS": cluster},
    )
    assert proc.returncode == 0, proc.stderr
    assert f"[1/1] {GRID[1]}:" in proc.stderr, proc.stderr
    assert (out / "results.csv").read_bytes() == (local / "results.csv").read_bytes()
    # Refused without overwriting, and bad options, with the reason.
    proc = subprocess.run([*cmd, "--ray", cluster], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1 and "--force" in proc.stderr, proc.stderr
    proc = subprocess.run([*cmd, "--jobs", "-1"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "--jobs" in proc.stderr, proc.stderr


class _FakeRay:
    """What `_connect` asks of Ray: whether it is connected, and init's arguments."""

    def __init__(self) -> None:
        self.calls: list[dict[str, object]] = []

    def is_initialized(self) -> bool:
        return False

    def init(self, **kwargs: object) -> None:
        self.calls.append(kwargs)


def test_auto_joins_ray_address_else_starts_a_local_cluster(monkeypatch) -> None:
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    fake = _FakeRay()
    assert _ray._connect(fake, "auto", 2, False)
    # no RAY_ADDRESS: a local cluster of --jobs CPUs
    assert fake.calls[0]["address"] == "local" and fake.calls[0]["num_cpus"] == 2
    monkeypatch.setenv("RAY_ADDRESS", "10.0.0.1:6379")
    _ray._connect(fake, "auto", 2, False)
    # RAY_ADDRESS set: Ray's own lookup (address None reads it), no local cluster
    assert fake.calls[1]["address"] is None and "num_cpus" not in fake.calls[1]
    _ray._connect(fake, "10.0.0.2:6379", 2, False)
    assert fake.calls[2]["address"] == "10.0.0.2:6379"


def test_bad_ray_arguments_are_refused_before_anything_runs(tmp_path) -> None:
    with pytest.raises(TypeError, match="ray"):
        _ray.run_ray(TINY, out=tmp_path / "s", address="")
    with pytest.raises(ValueError, match="jobs"):
        _ray.run_ray(TINY, out=tmp_path / "s", jobs=-1)
    assert not (tmp_path / "s").exists()


def test_with_shared_models_the_workers_read_the_files_themselves(cluster, local, tmp_path) -> None:
    out = seeded(local, tmp_path / "s")
    config = {**TINY, "ray": {"models": "shared"}}
    _ray.run_ray(config, out=out, resume=True, cell_fn=cells.counted)
    assert cells.tries(str(out)) == {c: 1 for c in GRID}
    assert (out / "results.csv").read_bytes() == (local / "results.csv").read_bytes()
    assert 'models = "shared"' in (out / "study.toml").read_text()
    with pytest.raises(bayesteer.ConfigError, match="ftp"):
        _ray.run_ray({**TINY, "ray": {"models": "ftp"}}, out=tmp_path / "bad")
