"""The learned failure predictor from Python: ``train_risk`` writes the model
with its predictor, a ``risk:H`` drive resolves it to a probability threshold,
the Supervisor reads a tick's risk, and what cannot be answered is a
BayesteerError subclass naming the problem."""

from pathlib import Path

import bayesteer
import numpy as np
import pytest
from safetensors import safe_open


@pytest.fixture(scope="module")
def models(tmp_path_factory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("risk")
    data = d / "d.mcap"
    bayesteer.collect(data, track="oakfield", speeds_mph=[45.0], laps=1,
                      driver="pid", every=10, seed=1)
    bnn = d / "bnn.safetensors"
    bayesteer.train(data, bnn, kind="bnn", hidden=[32, 16], epochs=3, seed=0,
                    calibration_samples=10)
    risky = d / "bnn-risk.safetensors"
    summary = bayesteer.train_risk(
        bnn, out=risky, speeds_mph=[45.0], starts=[[0.0, 0.0], [1.5, 0.0], [-1.5, 0.0]],
        samples=10, every=10, tolerance=0.3, horizon_s=0.5,
        classifier={"epochs": 10})
    return {"bnn": bnn, "risk": risky, "summary": summary}


def test_train_risk_stores_a_predictor_that_ranks_above_chance(models) -> None:
    s = models["summary"]
    assert s["auc_test"] > 0.6, s["auc_test"]
    assert 0.0 < s["rows"]["positive_share"] < 1.0
    assert len(s["runs"]) == 3 and all(r["track"] == "oakfield" for r in s["runs"])
    meta = bayesteer.Model.load(models["risk"]).metadata
    assert meta["risk"]["horizon_s"] == 0.5 and meta["risk"]["samples"] == 10
    # Still a safetensors file the official reader opens.
    with safe_open(str(models["risk"]), framework="numpy") as f:
        assert "risk" in f.metadata()


def test_a_risk_drive_resolves_the_stored_threshold(models) -> None:
    report, ticks = bayesteer.drive(models["risk"], track="longmere", time_limit_s=1.0,
                                    samples=10, cruise_mph=30.0,
                                    supervisor={"trigger": "risk:0.5:0.1", "on_ticks": 1})
    values = bayesteer.Model.load(models["risk"]).metadata["risk"]["sorted_val"]
    n = len(values)
    threshold = float(report["trigger"].removeprefix("riskp:"))
    assert threshold == values[n - 1 - int(0.1 * n)]
    # every tick's probability is logged, and the trigger held exactly above it
    risk = ticks["risk"]
    assert len(risk) == report["ticks"] and ((risk >= 0) & (risk <= 1)).all()
    assert (ticks["triggered"] == (risk > threshold)).all()
    _, ticks = bayesteer.drive(models["risk"], track="longmere", time_limit_s=0.1,
                                   samples=10, cruise_mph=30.0)
    assert np.isnan(ticks["risk"]).all()


def test_the_supervisor_reads_the_risk_of_a_tick() -> None:
    sup = bayesteer.Supervisor(trigger="riskp:0.5", on_ticks=1)
    assert sup.tick(0, 0.0, [0.1, 0.1], risk=0.9)["mode"] == "manual"
    with pytest.raises(bayesteer.ConfigError, match="risk"):
        sup.tick(1, 0.0, [0.1, 0.1])


def test_what_risk_cannot_answer_is_a_clear_error(models, tmp_path) -> None:
    def drive(model, trigger, **kw):
        return bayesteer.drive(model, track="longmere", time_limit_s=1.0, samples=10,
                               cruise_mph=30.0, supervisor={"trigger": trigger}, **kw)

    with pytest.raises(bayesteer.ModelError, match="no failure predictor"):
        drive(models["bnn"], "risk:0.5")
    with pytest.raises(bayesteer.ModelError, match="0.5 s ahead"):
        drive(models["risk"], "risk:1")
    with pytest.raises(bayesteer.ConfigError, match="horizon"):
        drive(models["risk"], "risk:0")
    with pytest.raises(bayesteer.ConfigError, match="resolve"):
        bayesteer.Supervisor(trigger="risk:1")
    with pytest.raises(bayesteer.BayesteerError, match="tolerance"):
        bayesteer.train_risk(models["bnn"], out=tmp_path / "x.safetensors", tolerance=0.0)
    with pytest.raises(bayesteer.ConfigError, match="horizon"):
        bayesteer.train_risk(models["bnn"], out=tmp_path / "x.safetensors", horizon=1.0)
    with pytest.raises(bayesteer.BayesteerError, match="already exists"):
        bayesteer.train_risk(models["bnn"], out=models["risk"])
    assert not (tmp_path / "x.safetensors").exists()
