"""The car world from Python: parameters, reset, step, scan, state, events."""

import numpy as np
import pytest

import bayesteer
from bayesteer._core import World


@pytest.fixture(scope="module")
def track() -> bayesteer.Track:
    return bayesteer.Track.load("oakfield")


def test_defaults_give_the_scr_scan(track: bayesteer.Track) -> None:
    w = World(track)
    scan = w.scan()
    assert scan.dtype == np.float32
    assert scan.shape == (19,)
    # On the centreline at the start every beam sees the edge within range.
    assert np.all(scan > 0) and np.all(scan <= 200.0)
    assert w.params["dt"] == pytest.approx(0.002)
    assert w.track.name == "oakfield"


def test_params_from_dicts_and_keywords(track: bayesteer.Track) -> None:
    w = World(track, {"seed": 3}, car={"mass": 900.0},
              lidar={"angles_deg": [-45.0, 0.0, 45.0]}, dt=0.004)
    p = w.params
    assert p["seed"] == 3 and p["dt"] == 0.004
    assert p["car"]["mass"] == 900.0
    # Unchanged fields keep their defaults.
    assert p["car"]["width"] == World(track).params["car"]["width"]
    assert w.scan().shape == (3,)


def test_unknown_or_bad_params_are_config_errors(track: bayesteer.Track) -> None:
    with pytest.raises(bayesteer.ConfigError, match="masss"):
        World(track, car={"masss": 1.0})
    with pytest.raises(bayesteer.ConfigError, match="nonsense"):
        World(track, nonsense=1)
    with pytest.raises(bayesteer.ConfigError, match="dt"):
        World(track, dt=-1.0)
    with pytest.raises(TypeError, match="dict"):
        World(track, car=[1, 2])


def test_track_by_name(track: bayesteer.Track) -> None:
    assert World("oakfield").track.length == pytest.approx(track.length)


def test_reset_places_the_car(track: bayesteer.Track) -> None:
    w = World(track)
    scan = w.reset(s=50.0, offset_m=1.0, heading_error=0.05, speed_mps=10.0)
    assert scan.shape == (19,)
    assert w.s == pytest.approx(50.0, abs=1e-6)
    assert w.lateral_m == pytest.approx(1.0, abs=1e-6)
    assert w.speed_mps == pytest.approx(10.0, rel=1e-5)
    assert w.time_s == 0.0 and w.steps == 0 and not w.crashed
    with pytest.raises(bayesteer.ConfigError, match="lateral"):
        w.reset(offset_m=100.0)


def test_step_forms_are_equivalent(track: bayesteer.Track) -> None:
    runs = []
    for form in ["args", "list", "array", "dict"]:
        w = World(track)
        w.reset(speed_mps=10.0)
        for _ in range(100):
            if form == "args":
                w.step(0.2, 0.5, 0.0)
            elif form == "list":
                w.step([0.2, 0.5, 0.0])
            elif form == "array":
                w.step(np.array([0.2, 0.5, 0.0]))
            else:
                w.step({"steer": 0.2, "throttle": 0.5})
        runs.append(w.state_bytes())
    assert all(r == runs[0] for r in runs)


def test_driving_forward_makes_progress_and_steering_left_moves_left(
    track: bayesteer.Track,
) -> None:
    w = World(track)
    w.reset(speed_mps=10.0)
    for _ in range(250):
        ev = w.step(0.1, 0.3, 0.0)
    assert set(ev) >= {"crash", "lap", "off_track", "touching_wall"}
    assert w.time_s == pytest.approx(0.5)
    assert w.steps == 250
    assert w.s > 4.0 and w.progress > 4.0
    assert w.lateral_m > 0.0
    assert w.steer > 0.0


def test_bad_actions_are_simulation_errors_or_shape_errors(track: bayesteer.Track) -> None:
    w = World(track)
    with pytest.raises(bayesteer.SimulationError, match="steer"):
        w.step(float("nan"))
    with pytest.raises(bayesteer.SimulationError, match="throttle"):
        w.step(0.0, 2.0)
    with pytest.raises(ValueError, match=r"\(3,\)"):
        w.step([0.0, 1.0])
    with pytest.raises(TypeError, match="real numbers"):
        w.step(["a", "b", "c"])


def test_hard_steer_crashes_into_a_wall_and_reports_it(track: bayesteer.Track) -> None:
    w = World(track)
    w.reset(speed_mps=20.0)
    crashes = []
    left = False
    for _ in range(5000):
        ev = w.step(1.0, 0.5, 0.0)
        left = left or ev["left_track"]
        if ev["crash"] is not None:
            crashes.append(ev["crash"])
            break
    assert crashes, "full left lock at 20 m/s must reach a wall"
    assert left and w.crashed and w.crash_count == 1
    assert crashes[0]["left"] is True
    assert np.all(w.scan() == -1.0)  # off the main track


def test_step_many_matches_single_steps(track: bayesteer.Track) -> None:
    a = World(track)
    b = World(track)
    a.reset(speed_mps=15.0)
    b.reset(speed_mps=15.0)
    actions = np.zeros((300, 3))
    actions[:, 0] = np.linspace(-0.2, 0.2, 300)
    actions[:, 1] = 0.4
    for row in actions:
        a.step(row)
    log = b.step_many(actions)
    assert a.state_bytes() == b.state_bytes()
    assert log["s"].shape == (300,) and log["crash"].dtype == np.bool_
    assert log["s"][-1] == pytest.approx(b.s)
    # One action repeated n times.
    c = World(track)
    c.reset(speed_mps=15.0)
    log = c.step_many([0.0, 0.4, 0.0], 50)
    assert len(log["s"]) == 50 and c.steps == 50
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        c.step_many(np.zeros((4, 2)))


def test_step_many_stops_on_crash(track: bayesteer.Track) -> None:
    w = World(track)
    w.reset(speed_mps=20.0)
    log = w.step_many([1.0, 0.5, 0.0], 20000, stop_on_crash=True)
    assert log["crash"][-1] and log["crash"].sum() == 1
    assert w.steps == len(log["s"]) < 20000


def test_same_seed_same_noisy_scans(track: bayesteer.Track) -> None:
    def scans(seed: int) -> np.ndarray:
        w = World(track, lidar={"noise": True}, seed=seed)
        w.reset(speed_mps=10.0)
        out = []
        for _ in range(5):
            w.step(0.0, 0.3, 0.0)
            out.append(w.scan())
        return np.array(out)
    assert np.array_equal(scans(7), scans(7))
    assert not np.array_equal(scans(7), scans(8))


def test_observation_dict(track: bayesteer.Track) -> None:
    w = World(track)
    w.reset(s=10.0, speed_mps=5.0)
    o = w.observation()
    assert o["s"] == pytest.approx(10.0, abs=1e-6)
    assert o["speed_mps"] == pytest.approx(5.0, rel=1e-4)
    assert np.array_equal(o["scan"], w.scan())


def test_the_old_reset_keywords_still_work_and_say_they_are_deprecated(track) -> None:
    new, old = World(track), World(track)
    want = new.reset(s=30.0, offset_m=0.5, speed_mps=12.0)
    with pytest.warns(DeprecationWarning, match=r"`offset` is deprecated, use `offset_m`"):
        with pytest.warns(DeprecationWarning, match=r"`speed` is deprecated, use `speed_mps`"):
            got = old.reset(s=30.0, offset=0.5, speed=12.0)
    np.testing.assert_array_equal(got, want)
    assert old.state_bytes() == new.state_bytes()
    with pytest.raises(bayesteer.ArgumentTypeError, match="give `speed_mps` only"):
        old.reset(speed=1.0, speed_mps=2.0)


def test_the_lateral_sim_takes_the_old_reset_keywords_too(track) -> None:
    from bayesteer.engine import LateralSim
    new, old = LateralSim(track), LateralSim(track)
    want = new.reset(s=20.0, offset_m=-0.4, speed_mps=9.0, seed=3)
    with pytest.warns(DeprecationWarning):
        got = old.reset(s=20.0, offset=-0.4, speed=9.0, seed=3)
    np.testing.assert_array_equal(got, want)
    with pytest.raises(bayesteer.ArgumentTypeError, match="give `offset_m` only"):
        old.reset(offset=1.0, offset_m=0.5)


def test_the_old_property_names_still_read_and_say_they_are_deprecated(track) -> None:
    w = World(track)
    w.reset(s=10.0, offset_m=0.3, speed_mps=8.0)
    for old, new in [("speed", "speed_mps"), ("time", "time_s"), ("lateral", "lateral_m"),
                     ("yaw", "yaw_rad"), ("distance", "distance_m")]:
        with pytest.warns(DeprecationWarning, match=f"World.{old}` is deprecated, use `{new}`"):
            assert getattr(w, old) == getattr(w, new)
    with pytest.raises(AttributeError, match="no attribute 'nonsense'"):
        _ = w.nonsense
