"""No Rust panic reaches Python from any input.

Every public function and method of the extension gets a battery of bad
arguments (wrong types, NaN, infinities, huge and negative numbers, empty and
odd strings, arrays of the wrong shape and dtype). Each call must either
succeed or raise an ordinary exception; pyo3 turns a Rust panic into
``pyo3_runtime.PanicException`` (a ``BaseException``), which fails the test.
"""

from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
import pytest

import bayesteer

BAD_SCALARS: list[Any] = [
    None, float("nan"), float("inf"), -float("inf"), -1, 0, 1e300, -1e300, 2**70,
    -(2**70), True, "", "x" * 10_000, "torcs:", "torcs:../../etc/passwd", "\0",
    "/", b"bytes", [], {}, object(), np.float32("nan"),
]
BAD_ARRAYS: list[Any] = [
    np.zeros(0), np.zeros((3, 3)), np.full(19, np.nan), np.zeros(19, dtype=np.int8),
    np.array(["a", "b"]), np.zeros((2, 0)), np.ones(10**6),
]
BAD_VALUES = BAD_SCALARS + BAD_ARRAYS


def assert_no_panic(fn: Callable[..., Any], argsets: Iterable[tuple[Any, ...]]) -> None:
    for args in argsets:
        try:
            fn(*args)
        except Exception:
            pass
        except BaseException as e:  # PanicException derives from BaseException
            if type(e).__name__ == "PanicException":
                pytest.fail(f"{getattr(fn, '__qualname__', fn)}{args!r} panicked: {e}")
            raise


@pytest.fixture(autouse=True)
def _in_scratch_folder(tmp_path, monkeypatch) -> None:
    """Bad arguments include relative paths ("torcs:", "x" * n): whatever a
    call writes must land in a scratch folder, never in the checkout."""
    monkeypatch.chdir(tmp_path)


def one_arg() -> list[tuple[Any, ...]]:
    return [(v,) for v in BAD_VALUES]


@pytest.fixture(scope="module")
def track() -> bayesteer.Track:
    return bayesteer.Track.load("oakfield")


def test_track_functions(track: bayesteer.Track, tmp_path) -> None:
    odd_files = []
    for name, text in [("a.toml", ""), ("b.toml", "[[segment]]\n"), ("c.xml", "<x>"),
                       ("d.xml", ""), ("e.toml", "width = -1\nclosed = true\n"),
                       ("f.txt", "hello"), ("g.toml", "\xff\xfe")]:
        p = tmp_path / name
        p.write_text(text)
        odd_files.append((p,))
    (tmp_path / "dir.toml").mkdir()
    odd_files.append((tmp_path / "dir.toml",))
    assert_no_panic(bayesteer.Track.load, one_arg() + odd_files)
    assert_no_panic(track.pose_at, one_arg())
    assert_no_panic(bayesteer.list_tracks, [()])
    for method in [track.info, track.stations, track.edges]:
        assert_no_panic(method, [()])


def test_the_harness_catches_a_panic() -> None:
    class PanicException(BaseException):  # stands in for pyo3_runtime's
        pass

    def panics(_: Any) -> None:
        raise PanicException("boom")

    with pytest.raises(pytest.fail.Exception, match="panicked"):
        assert_no_panic(panics, [(1,)])


def test_world_functions(track: bayesteer.Track) -> None:
    W = bayesteer.World
    assert_no_panic(W, one_arg() + [(track, v) for v in BAD_VALUES])
    for key in ["car", "lidar"]:
        assert_no_panic(lambda v, k=key: W(track, **{k: v}), one_arg())
        assert_no_panic(lambda v, k=key: W(track, **{k: {"mass": v, "angles_deg": v,
                                                          "range": v, "noise_std": v}}),
                        one_arg())
    for field in ["dt", "seed", "wall_window", "projection_window"]:
        assert_no_panic(lambda v, f=field: W(track, **{f: v}), one_arg())
    w = W(track)
    for a in BAD_SCALARS:
        assert_no_panic(w.reset, [(a,), (0.0, a), (0.0, 0.0, a), (0.0, 0.0, 0.0, a),
                                  (0.0, 0.0, 0.0, 0.0, a)])
    assert_no_panic(w.step, one_arg() + [(0.0, v) for v in BAD_VALUES]
                    + [(0.0, 0.0, v) for v in BAD_VALUES])
    assert_no_panic(w.step_many, one_arg() + [(np.zeros(3), v) for v in BAD_VALUES]
                    + [(np.zeros((5, 3)), 7), (np.full((5, 3), np.nan),)])
    for method in [w.scan, w.observation, w.state_bytes]:
        assert_no_panic(method, [()])


def test_lateral_and_batch_functions(track: bayesteer.Track) -> None:
    from bayesteer.engine import LateralSim, WorldBatch
    for key in ["world", "car", "lidar", "speed", "task"]:
        assert_no_panic(lambda v, k=key: LateralSim(track, **{k: v}), one_arg())
        assert_no_panic(lambda v, k=key: WorldBatch(track, 2, **{k: v}), one_arg())
    assert_no_panic(lambda v: LateralSim(track, task={"physics_steps": v}), one_arg())
    assert_no_panic(lambda v: LateralSim(track, speed={"cruise_speed": v}), one_arg())
    assert_no_panic(lambda v: WorldBatch(track, v), one_arg())
    for key in ["random", "s", "offset", "offset_fraction"]:
        assert_no_panic(lambda v, k=key: WorldBatch(track, 2, task={"start": {"random": False, k: v}}),
                        one_arg())
        assert_no_panic(lambda v, k=key: LateralSim(track, task={"start": {k: v}}), one_arg())
    assert_no_panic(lambda v: WorldBatch(track, 2, threads=v), one_arg())
    sim = LateralSim(track)
    assert_no_panic(sim.draw_start, one_arg())
    for a in BAD_SCALARS:
        assert_no_panic(sim.reset, [(a,), (0.0, a), (0.0, 0.0, a), (0.0, 0.0, 0.0, a),
                                    (0.0, 0.0, 0.0, None, a)])
    sim.reset()
    assert_no_panic(sim.step, one_arg())
    assert_no_panic(sim.start_speed, one_arg())
    batch = WorldBatch(track, 3)
    assert_no_panic(batch.reset, one_arg())
    batch.reset(0)
    assert_no_panic(batch.step, one_arg() + [(np.full(3, np.nan),), (np.full((3, 1), 1e300),)])


def test_driver_model_supervisor_and_pipeline_functions(track: bayesteer.Track,
                                                         tmp_path) -> None:
    from bayesteer import Driver, Model, Supervisor
    assert_no_panic(Driver, one_arg() + [("pid", v) for v in BAD_VALUES]
                    + [("mpc", {"horizon": v}) for v in BAD_SCALARS]
                    + [("pid", {"kp_pos": v}) for v in BAD_SCALARS])
    assert_no_panic(lambda v: Driver("mpc", target_speed=v), one_arg())
    assert_no_panic(Driver.from_callable, one_arg())
    w = bayesteer.World(track)
    for ret in BAD_VALUES:
        d = Driver.from_callable(lambda obs, r=ret: r)
        assert_no_panic(d.run, [(w, 3)])
        assert_no_panic(d.act, [(w,)])
    assert_no_panic(Driver("pid").run, [(w, v) for v in BAD_SCALARS] + [(v, 1) for v in BAD_VALUES])

    x = np.random.default_rng(0).uniform(-1, 1, (40, 3))
    y = x[:, 0]
    assert_no_panic(Model.fit, [(v, y) for v in BAD_VALUES] + [(x, v) for v in BAD_VALUES])
    for key in ["epochs", "batch_size", "learning_rate", "prior_std", "mc_samples",
                "val_fraction", "threads", "noise_std", "patience", "posterior_std_init"]:
        assert_no_panic(lambda v, k=key: Model.fit(x, y, hidden=[4], **{k: v}), one_arg())
    assert_no_panic(lambda v: Model.fit(x, y, hidden=v, epochs=1), one_arg() + [([0],), ([],)])
    assert_no_panic(lambda v: Model.fit(x, y, kind=v, epochs=1), one_arg())
    m = Model.fit(x, y, hidden=[4], epochs=1)
    assert_no_panic(m.predict, one_arg() + [(x[0], v) for v in BAD_SCALARS]
                    + [(x[0], 2, v) for v in BAD_SCALARS])
    assert_no_panic(m.save, one_arg() + [(tmp_path / "sub" / "m.safetensors",)])
    assert_no_panic(Model.load, one_arg() + [(tmp_path,)])

    assert_no_panic(Supervisor, one_arg() + [({"trigger": v},) for v in BAD_SCALARS]
                    + [({"on_ticks": v},) for v in BAD_SCALARS])
    sup = Supervisor()
    assert_no_panic(sup.tick, [(v, 0.0, [0.1, 0.2]) for v in BAD_SCALARS]
                    + [(0, v, [0.1, 0.2]) for v in BAD_SCALARS] + [(0, 0.0, v) for v in BAD_VALUES])
    assert_no_panic(sup.tick_many, [(0, v, np.zeros((3, 4))) for v in BAD_VALUES]
                    + [(0, np.zeros(3), v) for v in BAD_VALUES])
    assert_no_panic(Supervisor.metrics, one_arg())
    assert_no_panic(sup.finish, [(v, 0.0) for v in BAD_SCALARS] + [(0, v) for v in BAD_SCALARS])

    assert_no_panic(bayesteer.read_dataset, one_arg() + [([tmp_path],)])
    assert_no_panic(lambda v: bayesteer.collect(tmp_path / "c.mcap", laps=v, track="oakfield"),
                    [(v,) for v in [None, -1, 0, 2**70, "x", float("nan")]])
    assert_no_panic(lambda v: bayesteer.collect(tmp_path / "c.mcap", speeds_mph=v,
                                                track="oakfield", laps=1),
                    [(v,) for v in [[], [float("nan")], [-5.0], [1e9], None, "x"]])
    assert_no_panic(bayesteer.train, [(v, tmp_path / "t.safetensors") for v in BAD_VALUES])


def test_drive_function(tmp_path) -> None:
    x = np.zeros((20, 19), np.float32) + np.arange(20, dtype=np.float32)[:, None]
    m = bayesteer.Model.fit(x, np.zeros(20), hidden=[4], epochs=1)
    assert_no_panic(bayesteer.drive, one_arg() + [(tmp_path,)])
    for key in ["track", "samples", "laps", "time_limit_s", "safety", "cruise_mph", "seed",
                "lidar", "world", "supervisor", "log_every"]:
        assert_no_panic(lambda v, k=key: bayesteer.drive(m, time_limit_s=0.05, **{k: v}),
                        one_arg())


def test_eval_and_session_functions(tmp_path) -> None:
    assert_no_panic(bayesteer.eval, [(v, ["oakfield"]) for v in BAD_VALUES]
                    + [(tmp_path, v) for v in BAD_VALUES])
    assert_no_panic(bayesteer.DriveSession, one_arg())
