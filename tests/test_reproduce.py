"""``python -m bayesteer.reproduce --quick`` runs the whole experiment on the
project's tracks and its table agrees with the drives' reports."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import bayesteer.reproduce


def test_module_runs_quick_reproduction(tmp_path: Path) -> None:
    out = tmp_path / "r"
    done = subprocess.run(
        [sys.executable, "-m", "bayesteer.reproduce", "--quick", "--tracks", "project",
         "--out", str(out), "--keep-datasets", "-q"],
        capture_output=True, text=True, check=False,
    )
    assert done.returncode == 0, done.stderr
    rows = json.loads((out / "results.json").read_text())
    assert rows, "no rows"
    for row in rows:
        report = json.loads((out / row["folder"] / "report.json").read_text())
        assert row["handovers"] == report["handover_count"]
        assert row["completed"] == report["completed"]
    assert (out / "README.md").read_text().startswith("# bayesteer")
    # the module's --keep-datasets reaches the run: the training data stay
    assert (out / "data" / "train.mcap").is_file()


def test_existing_results_are_not_overwritten(tmp_path: Path) -> None:
    (tmp_path / "mine.txt").write_text("keep me")
    try:
        bayesteer.reproduce.run(tmp_path, tracks="project", quick=True)
    except bayesteer.BayesteerError as e:
        assert "--force" in str(e) or "refusing" in str(e)
    else:
        raise AssertionError("a non-empty folder was reused without force")
    assert (tmp_path / "mine.txt").read_text() == "keep me"


def test_unknown_track_set_is_a_config_error() -> None:
    try:
        bayesteer.reproduce.run("unused", tracks="moon")
    except bayesteer.ConfigError as e:
        assert "moon" in str(e)
    else:
        raise AssertionError("no error")
