"""The type stubs ``bayesteer/_core.pyi`` match the compiled extension.

mypy's stubtest imports ``bayesteer._core`` and compares every name, class,
method and signature in it with the stub file, so that the stubs cannot drift
from the Rust side.
"""

import os
import subprocess
import sys
from pathlib import Path

import bayesteer


def test_py_typed_marker_is_installed() -> None:
    package = Path(bayesteer.__file__).parent
    assert (package / "py.typed").is_file()
    assert (package / "_core.pyi").is_file()


def test_stubtest_finds_no_drift(tmp_path: Path) -> None:
    env = dict(os.environ, MYPY_CACHE_DIR=str(tmp_path / "mypy_cache"))
    proc = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "bayesteer._core"],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
