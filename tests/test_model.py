"""Models from Python: train from numpy, predict, save and load."""

import numpy as np
import pytest

import bayesteer
from bayesteer import Model


def toy(rows: int = 400, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = rng.uniform(-1, 1, (rows, 3)).astype(np.float32)
    y = (0.5 * x[:, 0] - 0.3 * x[:, 1]).astype(np.float32)
    return x, y


@pytest.fixture(scope="module")
def bnn() -> Model:
    x, y = toy()
    return Model.fit(x, y, kind="bnn", hidden=[16], epochs=60, seed=1, learning_rate=0.01,
                     batch_size=32, sensor_config={"beams": 3})


def test_fit_learns_the_toy_function(bnn: Model) -> None:
    assert bnn.kind == "bnn" and bnn.layer_sizes == [3, 16, 1] and bnn.n_inputs == 3
    h = bnn.history
    assert h is not None and len(h["epochs"]) >= 1
    x, y = toy(50, seed=9)
    p = bnn.predict(x, 50, seed=3)
    assert p["mean"].shape == (50,) and p["samples"].shape == (50, 50)
    assert p["mean"].dtype == np.float32
    assert np.mean((p["mean"] - y) ** 2) < 0.5 * np.var(y)
    assert np.all(p["std"] > 0)


def test_single_input_prediction_and_seeds(bnn: Model) -> None:
    x = np.array([0.2, -0.1, 0.5], np.float32)
    a = bnn.predict(x, 20, seed=5)
    b = bnn.predict(x, 20, seed=5)
    c = bnn.predict(x, 20, seed=6)
    assert isinstance(a["mean"], float) and a["samples"].shape == (20,)
    assert np.array_equal(a["samples"], b["samples"])
    assert not np.array_equal(a["samples"], c["samples"])
    assert a["mean"] == pytest.approx(float(np.mean(a["samples"])), abs=1e-5)


def test_save_and_load_round_trip(bnn: Model, tmp_path) -> None:
    path = tmp_path / "m.safetensors"
    bnn.save(path)
    with pytest.raises(FileExistsError):
        bnn.save(path)
    bnn.save(path, force=True)
    m = Model.load(path)
    assert m.layer_sizes == bnn.layer_sizes and m.history is None
    assert m.metadata["sensor_config"] == {"beams": 3}
    x = np.array([0.2, -0.1, 0.5], np.float32)
    assert np.array_equal(m.predict(x, 10, seed=1)["samples"],
                          bnn.predict(x, 10, seed=1)["samples"])


def test_dnn_has_no_spread() -> None:
    x, y = toy(200)
    m = Model.fit(x, y, kind="dnn", hidden=[8], epochs=5, seed=0)
    p = m.predict(x[:4], 7)
    assert np.all(p["std"] == 0)


def test_bad_inputs(bnn: Model, tmp_path) -> None:
    x, y = toy(50)
    with pytest.raises(ValueError, match=r"\(50,\)"):
        Model.fit(x, y[:10])
    with pytest.raises(ValueError, match="rows, n_inputs"):
        Model.fit(y, y)
    with pytest.raises(bayesteer.ConfigError, match="epochz"):
        Model.fit(x, y, epochz=3)
    with pytest.raises(bayesteer.DatasetError):
        Model.fit(np.full_like(x, np.nan), y, hidden=[4], epochs=1)
    with pytest.raises(ValueError, match="the model's inputs"):
        bnn.predict(np.zeros(5))
    with pytest.raises(FileNotFoundError):
        Model.load(tmp_path / "missing.safetensors")
    junk = tmp_path / "junk.safetensors"
    junk.write_bytes(b"\x00" * 20)
    with pytest.raises(bayesteer.ModelError, match="junk"):
        Model.load(junk)


def test_every_estimator_and_the_novelty_score(bnn: Model) -> None:
    """Moments: no samples, deterministic, close to a large MC estimate; the
    novelty score comes with a prediction when asked for."""
    x = np.array([0.2, -0.1, 0.4], dtype=np.float32)
    mom = bnn.predict(x, estimator="moments")
    assert mom["samples"].shape == (0,)
    assert mom == {**mom, "mean": bnn.predict(x, estimator="moments", seed=9)["mean"]}
    mc = bnn.predict(x, 100_000, seed=1)
    assert abs(mom["mean"] - mc["mean"]) < 0.1 * mc["std"] + 1e-3
    assert abs(mom["std"] / mc["std"] - 1.0) < 0.2
    assert mom["mutual_information"] > 0
    batch = bnn.predict(np.stack([x, x + 1]), estimator="moments", novelty=True)
    assert batch["samples"].shape == (2, 0)
    assert batch["novelty"]["mahalanobis"][1] > batch["novelty"]["mahalanobis"][0]
    one = bnn.novelty(x)
    assert set(one) == {"mahalanobis", "knn"}
    with pytest.raises(ValueError, match="estimator"):
        bnn.predict(x, estimator="laplace")
    dnn = Model.fit(np.zeros((20, 3), np.float32) + np.arange(20)[:, None], np.zeros(20),
                    kind="dnn", hidden=[4], epochs=1)
    with pytest.raises(bayesteer.ModelError, match="moments"):
        dnn.predict(x, estimator="moments")
    with pytest.raises(ValueError, match="kind"):
        Model.fit(np.zeros((20, 3)), np.zeros(20), kind="gp")
