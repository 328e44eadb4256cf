"""Property-based hostile input (hypothesis) over the public API: World,
Model, Supervisor, the Gymnasium env and drive options. Whatever the
arguments, a call succeeds or raises one of the errors the package
documents (a ``BayesteerError`` subclass, ``ValueError`` or ``TypeError``);
never a Rust panic, never anything else (``OverflowError`` included: an int
out of an argument's range is a ``ConfigError`` naming the argument and the
range)."""

import bayesteer
import bayesteer._core
import bayesteer.engine
import bayesteer.reproduce
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

ALLOWED = (bayesteer.BayesteerError, ValueError, TypeError)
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


# Every integer argument of the extension, called with a value below and
# one above its range: (call taking the value, argument name, range text).
OUT_OF_RANGE_INTS = [-1, -(2**63), 2**64, 2**70, 10**5000]


@pytest.fixture(scope="module")
def drivable(tmp_path_factory):
    """A model file that records its LIDAR, so drives can load it."""
    rng = np.random.default_rng(0)
    x = rng.uniform(0.0, 200.0, size=(256, 19)).astype(np.float32)
    y = np.tanh(x[:, 0] / 100.0 - 1.0).astype(np.float32)
    m = bayesteer.Model.fit(x, y, kind="bnn", hidden=[8], config={"epochs": 1},
                            sensor_config={})
    path = tmp_path_factory.mktemp("drivable") / "m.safetensors"
    m.save(path)
    return path


def int_arguments(model, path, tmp_path):
    world = bayesteer.World("oakfield")
    sup = bayesteer.Supervisor({"trigger": "std:0.5"})
    lateral = bayesteer.engine.LateralSim("oakfield")
    x = np.zeros((1, 19), dtype=np.float32)
    return [
        (lambda v: model.predict(x, v), "n", "[1, 1000000]"),
        (lambda v: model.predict(x, 2, seed=v), "seed", "[0, 18446744073709551615]"),
        (lambda v: world.reset(0.0, seed=v), "seed", "[0, 18446744073709551615]"),
        (lambda v: world.step_many([0.0, 0.5, 0.0], v), "n", "[0, "),
        (lambda v: lateral.reset(seed=v), "seed", "[0, 18446744073709551615]"),
        (lambda v: bayesteer.engine.WorldBatch("oakfield", v), "n", "[0, "),
        (lambda v: bayesteer.engine.WorldBatch("oakfield", 1, threads=v), "threads", "[0, "),
        (lambda v: bayesteer.engine.WorldBatch("oakfield", 1).reset(v), "seed",
         "[0, 18446744073709551615]"),
        (lambda v: bayesteer.Driver("pid").run(world, v), "steps", "[0, 10000000]"),
        (lambda v: sup.tick(v, 0.0, [0.1, 0.2]), "tick", "[0, 18446744073709551615]"),
        (lambda v: sup.tick_many(v, [0.0], [[0.1, 0.2]]), "first_tick",
         "[0, 18446744073709551615]"),
        (lambda v: sup.finish(v, 0.0), "final_tick", "[0, 18446744073709551615]"),
        (lambda v: bayesteer.DriveSession(path, track="oakfield", time_limit_s=0.2).tick(v),
         "n", "[0, 10000000]"),
        (lambda v: bayesteer.eval(path, ["oakfield"], jobs=v), "jobs", "[0, "),
        (lambda v: bayesteer.study({}, out=tmp_path / "s", jobs=v), "jobs", "[0, "),
        (lambda v: bayesteer.reproduce.run(tmp_path / "r", seed=v), "seed",
         "[0, 18446744073709551615]"),
        (lambda v: bayesteer.reproduce.run(tmp_path / "r", jobs=v), "jobs", "[0, "),
        (lambda v: bayesteer._core.reproduce(tmp_path / "r", repeats=v), "repeats",
         "[0, 4294967295]"),
    ]


def test_an_int_out_of_range_is_a_config_error_naming_the_argument(model, drivable,
                                                                   tmp_path) -> None:
    for call, name, range_text in int_arguments(model, drivable, tmp_path):
        for v in OUT_OF_RANGE_INTS:
            with pytest.raises(bayesteer.ConfigError) as e:
                call(v)
            msg = str(e.value)
            assert msg.startswith(f"{name} = "), msg
            assert range_text in msg, msg
            assert isinstance(e.value, ValueError)


def test_a_non_int_for_an_int_argument_is_a_type_error_naming_it(model, drivable,
                                                                 tmp_path) -> None:
    for call, name, _ in int_arguments(model, drivable, tmp_path):
        for v in [1.5, "3", [1]]:
            with pytest.raises(bayesteer.ArgumentTypeError) as e:
                call(v)
            assert str(e.value).startswith(f"{name}: expected an integer"), str(e.value)
            assert isinstance(e.value, TypeError)


def test_ints_in_range_still_work(model) -> None:
    x = np.zeros((2, 19), dtype=np.float32)
    p = model.predict(x, np.int64(3), seed=2**64 - 1)
    assert p["samples"].shape[-1] == 3
    w = bayesteer.World("oakfield")
    w.reset(0.0, seed=None)
    w.reset(0.0, seed=True)  # a bool is an int in Python


def test_an_option_field_out_of_range_names_the_field_and_range(drivable) -> None:
    path = drivable
    with pytest.raises(bayesteer.ConfigError, match=r"SupervisorConfig\.on_ticks: .*"
                       r"an integer in \[0, 4294967295\]"):
        bayesteer.Supervisor({"trigger": "std:0.5", "on_ticks": -1})
    with pytest.raises(bayesteer.ConfigError, match=r"DriveJob\.laps: .*an integer in \[0, "):
        bayesteer.drive(path, track="oakfield", laps=-3, time_limit_s=0.2)
    with pytest.raises(bayesteer.ConfigError, match=r"DriveJob\.seed: integer out of range"):
        bayesteer.drive(path, track="oakfield", seed=2**70, time_limit_s=0.2)
