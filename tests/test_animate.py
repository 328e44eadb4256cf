"""bayesteer.animate: a drive log from Python to an animated GIF, and its
errors (not a drive log, a window outside the log, bad rates)."""

from pathlib import Path

import pytest

import bayesteer


@pytest.fixture(scope="module")
def drive_log(tmp_path_factory) -> Path:
    """A 1.5 s drive of oakfield whose trigger holds from the start: the
    safety driver takes over after 50 ticks."""
    base = tmp_path_factory.mktemp("anim")
    data = base / "d.mcap"
    bayesteer.collect(data, track="oakfield", speeds_mph=[30.0], laps=1,
                      driver="pid", every=20, seed=1)
    model = base / "m.safetensors"
    bayesteer.train(data, model, kind="bnn", hidden=[8], epochs=1, seed=0)
    run = base / "run"
    report, _ = bayesteer.drive(model, track="oakfield", time_limit_s=1.5, samples=5,
                                out=str(run), supervisor={"trigger": "std:0", "on_ticks": 50})
    assert report["handover_count"] == 1
    return run / "drive.mcap"


def test_animate_writes_a_gif_and_says_what(drive_log: Path, tmp_path: Path) -> None:
    out = tmp_path / "a.gif"
    s = bayesteer.animate(drive_log, out, from_s=0.2, to_s=1.2, fps=10, width=640)
    assert s["out"] == str(out) and s["frames"] == 11
    assert s["width"] == 640 and s["truncated"] is None
    assert s["window_s"] == pytest.approx((0.2, 1.2))
    data = out.read_bytes()
    assert data.startswith(b"GIF89a") and len(data) == s["bytes"]
    with pytest.raises(bayesteer.BayesteerError, match="already exists"):
        bayesteer.animate(drive_log, out)
    again = bayesteer.animate(drive_log, out, from_s=0.2, to_s=1.2, fps=10, width=640,
                              force=True, jobs=1)
    assert again["frames"] == 11 and out.read_bytes() == data


def test_animate_names_bad_input(drive_log: Path, tmp_path: Path) -> None:
    out = tmp_path / "x.gif"
    with pytest.raises(FileNotFoundError):
        bayesteer.animate(tmp_path / "none.mcap", out)
    text = tmp_path / "t.mcap"
    text.write_text("hello")
    with pytest.raises(bayesteer.DatasetError, match="not an MCAP file"):
        bayesteer.animate(text, out)
    with pytest.raises(bayesteer.BayesteerError, match="--from 50 s is outside the log"):
        bayesteer.animate(drive_log, out, from_s=50.0)
    with pytest.raises(bayesteer.BayesteerError, match="invalid fps"):
        bayesteer.animate(drive_log, out, fps=0.0)
    with pytest.raises(bayesteer.BayesteerError, match="invalid speedup"):
        bayesteer.animate(drive_log, out, speedup=float("nan"))
    with pytest.raises(bayesteer.ConfigError, match="width"):
        bayesteer.animate(drive_log, out, width=-5)
    assert not out.exists()
    # the Python module is built without the command line's MP4 encoder
    mp4 = tmp_path / "x.mp4"
    with pytest.raises(bayesteer.BayesteerError, match="writes no .mp4"):
        bayesteer.animate(drive_log, mp4)
    assert not mp4.exists()
