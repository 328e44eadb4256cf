"""The ``calibrated[:ALPHA]`` trigger and the ``recommended`` controller from
Python: train stores the calibration, a drive resolves it, and what cannot be
answered is a BayesteerError subclass naming the problem."""

import json
import struct
from pathlib import Path

import numpy as np
import pytest

import bayesteer


@pytest.fixture(scope="module")
def models(tmp_path_factory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("calibrated")
    data = d / "d.mcap"
    bayesteer.collect(data, track="oakfield", speeds_mph=[30.0], laps=1,
                      driver="pid", every=10, seed=1)
    out = {}
    for kind in ["bnn", "dnn"]:
        out[kind] = d / f"{kind}.safetensors"
        bayesteer.train(data, out[kind], kind=kind, hidden=[16], epochs=2, seed=0,
                        calibration_samples=10)
    # The BNN's file as written before calibrations were stored.
    raw = out["bnn"].read_bytes()
    (n,) = struct.unpack("<Q", raw[:8])
    header = json.loads(raw[8:8 + n])
    del header["__metadata__"]["calibration"]
    text = json.dumps(header).encode()
    text += b" " * (-len(text) % 8)
    out["old"] = d / "old.safetensors"
    out["old"].write_bytes(struct.pack("<Q", len(text)) + text + raw[8 + n:])
    return out


def drive(model: Path, **kwargs):
    return bayesteer.drive(model, track="longmere", time_limit_s=1.0, samples=10,
                           cruise_mph=30.0, **kwargs)


def test_train_stores_a_calibration_per_estimator(models) -> None:
    cal = bayesteer.Model.load(models["bnn"]).metadata["calibration"]
    assert [e["estimator"] for e in cal["estimators"]] == ["mc", "moments"]
    mc = cal["estimators"][0]
    assert mc["samples"] == 10 and len(mc["sorted"]) == cal["val_rows"] > 0
    assert np.all(np.diff(mc["sorted"]) >= 0)
    assert bayesteer.Model.load(models["dnn"]).metadata["calibration"] is None


def test_a_calibrated_drive_resolves_the_stored_threshold(models) -> None:
    cal = bayesteer.Model.load(models["bnn"]).metadata["calibration"]
    values = cal["estimators"][0]["sorted"]
    n = len(values)
    report, _ = drive(models["bnn"], supervisor={"trigger": "calibrated:0.2"})
    threshold = float(report["trigger"].removeprefix("std:"))
    assert threshold == values[n - 1 - int(0.2 * n)]
    assert sum(v > threshold for v in values) == int(0.2 * n)


def test_the_recommended_controller_drives(models) -> None:
    rec = bayesteer.recommended_controller()
    assert rec["trigger"] == "prefer(any(spread:0.01,risk:1:0.01),calibrated:0.01)"
    assert rec["min_manual_ticks"] == 500
    with pytest.raises(bayesteer.ConfigError, match="10 samples per tick"):
        # recommended keeps the drive's sample count: this file has 10.
        bayesteer.drive(models["bnn"], track="longmere", time_limit_s=1.0,
                        controller="recommended")
    report, _ = drive(models["bnn"], controller="recommended")
    assert report["trigger"].startswith("std:")
    assert report["on_ticks"] == rec["on_ticks"]


def test_what_calibrated_cannot_answer_is_a_clear_error(models) -> None:
    for alpha in ["0", "1", "nan", "abc"]:
        with pytest.raises(bayesteer.ConfigError, match="alpha"):
            drive(models["bnn"], supervisor={"trigger": f"calibrated:{alpha}"})
    with pytest.raises(bayesteer.ModelError, match="no stored calibration"):
        drive(models["old"], supervisor={"trigger": "calibrated"})
    with pytest.raises(bayesteer.ModelError, match="DNN"):
        drive(models["dnn"], supervisor={"trigger": "calibrated"})
    with pytest.raises(bayesteer.ConfigError, match="resolve"):
        bayesteer.Supervisor(trigger="calibrated:0.01")
    with pytest.raises(bayesteer.ConfigError, match="recommended"):
        drive(models["bnn"], controller="best")
    with pytest.raises(bayesteer.ConfigError, match="supervisor"):
        drive(models["bnn"], controller="recommended", supervisor={"trigger": "cov:3"})
    # The old file still loads and drives with another trigger.
    report, _ = drive(models["old"], supervisor={"trigger": "cov:3"})
    assert report["trigger"] == "cov:3"
