"""The pipelines from Python: collect a dataset, read it, train on it."""

import json

import numpy as np
import pytest

import bayesteer


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> str:
    out = tmp_path_factory.mktemp("data") / "d.mcap"
    summary = bayesteer.collect(out, track="oakfield", speeds_mph=[30.0], laps=1,
                                driver="pid", every=10, seed=1)
    assert summary["samples"] > 100
    return str(out)


def test_read_dataset_gives_numpy_arrays(dataset: str) -> None:
    ds = bayesteer.read_dataset(dataset)
    rows = len(ds["targets"])
    assert ds["inputs"].shape == (rows, 19) and ds["inputs"].dtype == np.float32
    assert ds["targets"].dtype == np.float32
    assert np.all(np.abs(ds["targets"]) <= 1.0)
    assert ds["files"][0]["rows"] == rows
    assert len(ds["sensor"]["angles_deg"]) == 19


def test_train_from_a_file_writes_the_model(dataset: str, tmp_path) -> None:
    out = tmp_path / "m.safetensors"
    o = bayesteer.train(dataset, out, kind="dnn", hidden=[16], epochs=3, seed=0)
    assert o["model"] == str(out) and o["rows"] > 100
    m = bayesteer.Model.load(out)
    assert m.n_inputs == 19
    ds = bayesteer.read_dataset([dataset])
    p = m.predict(ds["inputs"][:5], 3)
    assert p["mean"].shape == (5,)
    with pytest.raises(bayesteer.BayesteerError, match="exists"):
        bayesteer.train(dataset, out, kind="dnn", hidden=[16], epochs=1)


def test_train_resumes_an_interrupted_run_to_the_same_model(dataset: str, tmp_path) -> None:
    whole = tmp_path / "whole.safetensors"
    bayesteer.train(dataset, whole, kind="dnn", hidden=[16], epochs=4, seed=0)
    # an interrupted run leaves its checkpoint folder: not trained over
    # without resume; resumed, the same model
    cut = tmp_path / "cut.safetensors"
    (tmp_path / "cut.checkpoint").mkdir()
    with pytest.raises(bayesteer.BayesteerError, match="--resume"):
        bayesteer.train(dataset, cut, kind="dnn", hidden=[16], epochs=4, seed=0)
    bayesteer.train(dataset, cut, kind="dnn", hidden=[16], epochs=4, seed=0, resume=True)
    assert cut.read_bytes() == whole.read_bytes()
    assert not (tmp_path / "cut.checkpoint").exists()


def test_pipeline_errors(tmp_path) -> None:
    with pytest.raises(FileNotFoundError):
        bayesteer.read_dataset(tmp_path / "none.mcap")
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not an mcap file")
    with pytest.raises(bayesteer.DatasetError):
        bayesteer.read_dataset(bad)
    with pytest.raises(bayesteer.ConfigError, match="lapz"):
        bayesteer.collect(tmp_path / "x.mcap", lapz=3)
    with pytest.raises(bayesteer.BayesteerError):
        bayesteer.collect(tmp_path / "x.mcap", track="no-such-track")


def test_drive_gives_a_report_and_per_tick_arrays(dataset: str, tmp_path) -> None:
    out = tmp_path / "m.safetensors"
    bayesteer.train(dataset, out, kind="bnn", hidden=[16], epochs=2, seed=0)
    report, ticks = bayesteer.drive(out, track="oakfield", laps=1, time_limit_s=1.0,
                                    samples=10, cruise_mph=30.0,
                                    supervisor={"trigger": "cov:3", "on_ticks": 5})
    assert report["track"] == "oakfield" and report["samples"] == 10
    n = report["ticks"]
    assert n > 0 and len(ticks["tick"]) == n
    for key in ["time_s", "s", "steer", "mean", "std", "cov"]:
        assert ticks[key].shape == (n,) and ticks[key].dtype == np.float64
    assert ticks["manual"].dtype == np.bool_
    # The safety driver's fallback and first response ticks are only ever its own.
    for key, count in [("safety_fallback", "safety_fallbacks"),
                       ("safety_first_response", None)]:
        assert ticks[key].shape == (n,) and ticks[key].dtype == np.bool_
        assert not np.any(ticks[key] & ~ticks["manual"])
        if count:
            assert int(np.sum(ticks[key])) == report[count]
    # Every handover in the report is a rise of the per-tick manual flag.
    manual = ticks["manual"].astype(int)
    rises = int(np.sum(np.diff(np.concatenate([[0], manual])) == 1))
    assert report["handover_count"] == rises
    starts = [h["start_tick"] for h in report["handovers"]]
    assert starts == [int(t) for t in ticks["tick"][np.flatnonzero(np.diff(np.concatenate([[0], manual])) == 1)]]
    # The same model in memory drives the same run.
    m = bayesteer.Model.load(out)
    report2, ticks2 = bayesteer.drive(m, track="oakfield", laps=1, time_limit_s=1.0,
                                      samples=10, cruise_mph=30.0,
                                      supervisor={"trigger": "cov:3", "on_ticks": 5})
    assert np.array_equal(ticks["steer"], ticks2["steer"])


def test_drive_errors(tmp_path) -> None:
    with pytest.raises(FileNotFoundError):
        bayesteer.drive(tmp_path / "none.safetensors")
    with pytest.raises(TypeError, match="Model or a model file path"):
        bayesteer.drive(3)
    x = np.zeros((20, 19), np.float32)
    m = bayesteer.Model.fit(x + np.arange(20)[:, None], np.zeros(20), hidden=[4], epochs=1)
    with pytest.raises(bayesteer.BayesteerError, match="sensor"):
        bayesteer.drive(m, track="oakfield", time_limit_s=0.1)
    with pytest.raises(bayesteer.ConfigError, match="lapz"):
        bayesteer.drive(m, lapz=1)


def test_drive_session_ticks_to_the_same_run_as_drive(dataset: str, tmp_path) -> None:
    out = tmp_path / "m.safetensors"
    bayesteer.train(dataset, out, kind="bnn", hidden=[16], epochs=2, seed=0)
    args = dict(track="oakfield", laps=1, time_limit_s=0.5, samples=8, cruise_mph=30.0)
    report, ticks = bayesteer.drive(out, **args)
    sess = bayesteer.DriveSession(out, **args)
    assert sess.tick(100) and sess.ticks == 100
    log = sess.tick_log()
    assert len(log["s"]) == 100
    assert sess.mode == ("manual" if log["manual"][-1] else "autonomous")
    while sess.tick(1000):
        pass
    report2, ticks2 = sess.finish()
    assert np.array_equal(ticks["steer"], ticks2["steer"])
    assert report2["ticks"] == report["ticks"]
    with pytest.raises(bayesteer.SimulationError, match="finished"):
        sess.tick()


def test_drive_session_mode_follows_the_supervisor(dataset: str, tmp_path) -> None:
    out = tmp_path / "m.safetensors"
    bayesteer.train(dataset, out, kind="bnn", hidden=[16], epochs=2, seed=0)
    args = dict(track="oakfield", laps=1, time_limit_s=0.5, samples=8, cruise_mph=30.0)
    never = bayesteer.DriveSession(out, supervisor={"trigger": "never"}, **args)
    never.tick(50)
    assert never.mode == "autonomous"
    # Any spread at all is too much: the wheel goes over after 5 ticks.
    always = bayesteer.DriveSession(out, supervisor={"trigger": "std:1e-9", "on_ticks": 5},
                                    **args)
    always.tick(4)
    assert always.mode == "autonomous"
    always.tick(6)
    assert always.mode == "manual"
    assert list(always.tick_log()["manual"][:4]) == [False] * 4


def test_eval_drives_every_track(dataset: str, tmp_path) -> None:
    out = tmp_path / "m.safetensors"
    bayesteer.train(dataset, out, kind="dnn", hidden=[8], epochs=1, seed=0)
    reports = bayesteer.eval(out, ["oakfield", "longmere"], jobs=2, time_limit_s=0.2,
                             supervisor={"trigger": "never"},
                             samples=4)
    assert [r["track"] for r in reports] == ["oakfield", "longmere"]


def test_dagger_from_python_aggregates_and_refuses_bad_options(tmp_path) -> None:
    small = {
        "collect": {
            "track": "oakfield",
            "speeds_mph": [50.0],
            "every": 40,
            "time_per_lap_s": 30.0,
        },
        "iterations": 2,
        "kind": "dnn",
        "hidden": [16],
        "train": {"epochs": 5, "patience": 0},
        "samples": 1,
        "eval_speed_mph": 50.0,
    }
    rows = bayesteer.dagger(tmp_path / "d", **small)
    assert [r["iteration"] for r in rows] == [0, 1]
    assert rows[0]["beta"] == 1.0 and rows[1]["beta"] == 0.5
    assert rows[1]["rows"] == rows[0]["new_rows"] + rows[1]["new_rows"]
    assert (tmp_path / "d" / "dagger.csv").is_file()
    # warm_start reaches the job (job.json records it) and changes the
    # retraining: iteration 1 starts from iteration 0's weights, so its loss
    # curve differs from the fresh init's (which is lower is not promised:
    # a weak iteration 0 is a worse start than a fresh init, see
    # DaggerJob.warm_start)
    warm = bayesteer.dagger(tmp_path / "w", **small, warm_start=True)
    assert [r["iteration"] for r in warm] == [0, 1]
    assert json.loads((tmp_path / "w" / "job.json").read_text())["warm_start"] is True
    assert json.loads((tmp_path / "d" / "job.json").read_text())["warm_start"] is False

    def curve(folder: str, iteration: int) -> str:
        return (tmp_path / folder / f"iter-{iteration}" / "model.loss.csv").read_text()

    assert curve("w", 0) == curve("d", 0), "iteration 0 is the same plain imitation"
    assert curve("w", 1) != curve("d", 1)
    with pytest.raises(bayesteer.BayesteerError, match="iterations"):
        bayesteer.dagger(tmp_path / "e", **{**small, "iterations": 0})
    with pytest.raises(bayesteer.ConfigError, match="unknown field"):
        bayesteer.dagger(tmp_path / "f", wobble=1)
