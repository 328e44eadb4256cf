"""Model files are plain safetensors: the official Python `safetensors`
package (with numpy) loads every tensor, and the header metadata describes
the network the tensors hold."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import bayesteer

safetensors_numpy = pytest.importorskip("safetensors.numpy")
safetensors = pytest.importorskip("safetensors")


def _fit(kind: str) -> bayesteer.Model:
    rng = np.random.default_rng(0)
    x = rng.uniform(1.0, 60.0, size=(400, 19)).astype(np.float32)
    y = (0.01 * (x[:, 0] - x[:, 18])).astype(np.float32)
    return bayesteer.Model.fit(x, y, kind=kind, hidden=[16, 8], epochs=2, seed=1)


@pytest.mark.parametrize("kind", ["bnn", "dnn"])
def test_safetensors_loads_our_model_files(tmp_path: Path, kind: str) -> None:
    path = tmp_path / f"{kind}.safetensors"
    _fit(kind).save(path)
    tensors = safetensors_numpy.load_file(str(path))
    with safetensors.safe_open(str(path), framework="np") as f:
        meta = f.metadata()
    assert meta["format"] == "bayesteer-model"
    assert meta["kind"] == kind
    sizes = json.loads(meta["layer_sizes"])
    assert sizes == [19, 16, 8, 1]
    names = (
        ["weight_mu", "weight_rho", "bias_mu", "bias_rho"] if kind == "bnn" else ["weight", "bias"]
    )
    for i, (n_in, n_out) in enumerate(zip(sizes, sizes[1:])):
        for n in names:
            t = tensors[f"layers.{i}.{n}"]
            assert t.dtype == np.float32
            assert t.shape == ((n_in, n_out) if n.startswith("weight") else (n_out,))
            assert np.isfinite(t).all()
    assert tensors["input_mean"].shape == (19,) and tensors["input_std"].shape == (19,)
    assert (tensors["input_std"] > 0).all()
    for key in ["prior", "sensor_config", "train_config", "seed", "epochs_run", "best_val_loss",
                "program_version", "input_standardisation"]:
        assert key in meta, key


def test_the_dnn_forward_pass_from_raw_tensors_matches_predict(tmp_path: Path) -> None:
    """y = relu(x W + b) ... with the stored standardisation: the documented
    layout is the one the network computes with."""
    model = _fit("dnn")
    path = tmp_path / "dnn.safetensors"
    model.save(path)
    t = safetensors_numpy.load_file(str(path))
    x = np.linspace(2.0, 50.0, 19, dtype=np.float32)
    h = (x - t["input_mean"]) / t["input_std"]
    n_layers = len([k for k in t if k.endswith(".weight")])
    for i in range(n_layers):
        h = h @ t[f"layers.{i}.weight"] + t[f"layers.{i}.bias"]
        if i < n_layers - 1:
            h = np.maximum(h, 0.0)
    got = model.predict(x, 2)["mean"]
    assert abs(float(h[0]) - float(got)) < 1e-4


@pytest.mark.parametrize("kind", ["dropout", "ensemble"])
def test_safetensors_loads_the_new_kinds(tmp_path: Path, kind: str) -> None:
    """The dropout network and the ensemble are plain safetensors too, with
    their members, dropout rate and novelty statistics in the file."""
    rng = np.random.default_rng(0)
    x = rng.uniform(1.0, 60.0, size=(400, 19)).astype(np.float32)
    y = (0.01 * (x[:, 0] - x[:, 18])).astype(np.float32)
    model = bayesteer.Model.fit(x, y, kind=kind, hidden=[16, 8], epochs=2, seed=1, members=3,
                                dropout_rate=0.25, novelty_subsample=100)
    path = tmp_path / f"{kind}.safetensors"
    model.save(path)
    tensors = safetensors_numpy.load_file(str(path))
    with safetensors.safe_open(str(path), framework="np") as f:
        meta = f.metadata()
    assert meta["kind"] == kind
    members = 3 if kind == "ensemble" else 1
    assert int(meta["members"]) == members == model.members
    assert abs(float(meta["dropout_rate"]) - (0.25 if kind == "dropout" else 0.0)) < 1e-4
    prefixes = [f"members.{m}." for m in range(3)] if kind == "ensemble" else [""]
    for p in prefixes:
        assert tensors[f"{p}layers.0.weight"].shape == (19, 16)
        assert tensors[f"{p}layers.2.bias"].shape == (1,)
    assert tensors["novelty.scans"].shape == (100, 19)
    assert tensors["novelty.inverse_cholesky"].shape == (19, 19)
    assert json.loads(meta["novelty"])["subsample_rows"] == 100
    back = bayesteer.Model.load(path, kind=kind)
    assert back.kind == kind
    with pytest.raises(bayesteer.ModelError, match="bnn"):
        bayesteer.Model.load(path, kind="bnn")


def test_the_ensemble_from_raw_tensors_matches_predict(tmp_path: Path) -> None:
    """Each member's forward pass from its tensors gives its sample, and the
    prediction's mean is their average."""
    model = bayesteer.Model.fit(
        np.random.default_rng(2).uniform(1.0, 60.0, size=(300, 19)).astype(np.float32),
        np.linspace(-0.5, 0.5, 300, dtype=np.float32), kind="ensemble", hidden=[8], epochs=2,
        members=3)
    path = tmp_path / "e.safetensors"
    model.save(path)
    t = safetensors_numpy.load_file(str(path))
    x = np.linspace(2.0, 50.0, 19, dtype=np.float32)
    outs = []
    for m in range(3):
        h = (x - t["input_mean"]) / t["input_std"]
        h = np.maximum(h @ t[f"members.{m}.layers.0.weight"] + t[f"members.{m}.layers.0.bias"], 0)
        outs.append(float((h @ t[f"members.{m}.layers.1.weight"] + t[f"members.{m}.layers.1.bias"])[0]))
    p = model.predict(x)
    assert np.allclose(p["samples"], outs, atol=1e-4)
    assert abs(float(p["mean"]) - float(np.mean(outs))) < 1e-4
    assert p["disagreement"] is not None and p["mutual_information"] is None
