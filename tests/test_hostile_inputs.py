"""Property-based hostile input (hypothesis) over the public API: World,
Model, Supervisor, the Gymnasium env and drive options. Whatever the
arguments, a call succeeds or raises one of the errors the package
documents (a ``BayesteerError`` subclass, ``ValueError`` or ``TypeError``);
never a Rust panic, never anything else.

One exception is still let through, and is a known gap: a negative or
oversized Python int passed where the binding takes an unsigned integer
(``Model.predict(x, n=-1)``) raises pyo3's ``OverflowError`` ("can't convert
negative int to unsigned"), which does not name the argument."""

import bayesteer
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

ALLOWED = (bayesteer.BayesteerError, ValueError, TypeError, OverflowError)
SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([0.0, -0.0, 1e-300, 1e300, float("nan"), float("inf")]),
)
hostile = st.one_of(
    numbers, st.none(), st.booleans(), st.text(max_size=40), st.binary(max_size=8),
    st.lists(numbers, max_size=4), st.dictionaries(st.text(max_size=8), numbers, max_size=3),
)
arrays = hnp.arrays(
    dtype=st.sampled_from([np.float32, np.float64, np.int8, np.int64, np.bool_]),
    shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=25),
    elements=None,
)


def allowed(fn, *args, **kwargs) -> None:
    """Calls fn; only the documented errors may come out."""
    try:
        fn(*args, **kwargs)
    except ALLOWED:
        pass
    except BaseException as e:  # noqa: BLE001 (a PanicException derives from BaseException)
        pytest.fail(f"{getattr(fn, '__qualname__', fn)} raised {type(e).__name__}: {e}")


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> bayesteer.Model:
    rng = np.random.default_rng(0)
    x = rng.uniform(0.0, 200.0, size=(256, 19)).astype(np.float32)
    y = np.tanh(x[:, 0] / 100.0 - 1.0).astype(np.float32)
    return bayesteer.Model.fit(x, y, kind="bnn", hidden=[8], config={"epochs": 1})


@given(s=hostile, offset=hostile, heading=hostile, speed=hostile, steer=hostile,
       throttle=hostile, brake=hostile)
@SETTINGS
def test_a_world_takes_any_reset_and_step(s, offset, heading, speed, steer, throttle,
                                          brake) -> None:
    w = bayesteer.World("oakfield")
    allowed(w.reset, s, offset, heading, speed)
    allowed(w.step, steer, throttle, brake)


@given(x=arrays, n=hostile, estimator=st.one_of(st.sampled_from(["mc", "moments"]), hostile))
@SETTINGS
def test_a_model_predicts_or_refuses_any_input(model, x, n, estimator) -> None:
    allowed(model.predict, x, n, estimator=estimator)
    allowed(model.novelty, x)


@given(config=st.dictionaries(
           st.sampled_from(["trigger", "on_ticks", "off_ticks", "hand_back",
                            "min_manual_ticks", "nonsense"]),
           st.one_of(hostile, st.sampled_from(["cov:3", "std:0.02", "agree:0.02",
                                               "any(std:0.1,cov:5)", "never"])),
           max_size=4),
       samples=st.one_of(arrays, hostile), tick=hostile, s=hostile)
@SETTINGS
def test_a_supervisor_is_built_and_ticked_or_refuses(config, samples, tick, s) -> None:
    try:
        sup = bayesteer.Supervisor(config)
    except ALLOWED:
        return
    allowed(sup.tick, tick, s, samples)
    allowed(bayesteer.Supervisor.metrics, samples)


@given(action=st.one_of(arrays, hostile))
@SETTINGS
def test_the_env_steps_on_any_action(action) -> None:
    env = bayesteer.LateralEnv(track="oakfield")
    env.reset(seed=0)
    allowed(env.step, action)


@given(options=st.dictionaries(
    # The time limit stays 0.2 s and the sample count the default, so every
    # drive is short (Model.predict gets hostile sample counts above).
    st.sampled_from(["laps", "cruise_mph", "seed", "trigger", "log_every", "estimator",
                     "safety", "track", "takeover", "bogus"]),
    hostile, min_size=1, max_size=3))
@SETTINGS
def test_drive_options_are_run_or_refused(model, tmp_path, options) -> None:
    path = tmp_path / "m.safetensors"
    if not path.exists():
        model.save(path)
    opts = {"track": "oakfield", **options, "time_limit_s": 0.2}
    allowed(bayesteer.drive, path, **opts)
