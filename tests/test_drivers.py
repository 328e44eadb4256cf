"""Drivers from Python: the expert PID, the MPC, and a Python callable."""

import numpy as np
import pytest

import bayesteer
from bayesteer import Driver, World


@pytest.fixture
def world() -> World:
    w = World("oakfield")
    w.reset(speed_mps=20.0)
    return w


@pytest.mark.parametrize("kind", ["pid", "mpc"])
def test_native_drivers_drive_without_crashing(world: World, kind: str) -> None:
    d = Driver(kind, target_speed=20.0)
    assert d.name == kind
    log = d.run(world, 2500)  # 5 s
    assert len(log["s"]) == 2500 and not log["crash"].any()
    assert np.all(np.abs(log["lateral_m"]) < 0.5 * world.track.width)
    assert log["speed_mps"][-1] == pytest.approx(20.0, abs=3.0)
    assert world.progress > 80.0


def test_act_does_not_step(world: World) -> None:
    d = Driver("pid")
    steer, throttle, brake = d.act(world)
    assert -1 <= steer <= 1 and 0 <= throttle <= 1 and 0 <= brake <= 1
    assert world.steps == 0


def test_params_and_errors() -> None:
    with pytest.raises(bayesteer.ConfigError, match="kp_poss"):
        Driver("pid", {"kp_poss": 1.0})
    with pytest.raises(ValueError, match="pid"):
        Driver("human")
    with pytest.raises(TypeError, match="callable"):
        Driver.from_callable(3)


def test_a_python_callable_steers_and_the_speed_controller_drives(world: World) -> None:
    seen = []

    def policy(obs: dict) -> float:
        seen.append(obs["scan"].shape)
        return float(np.clip(-0.5 * obs["track_pos"] + 0.5 * obs["angle_rad"], -1, 1))

    d = Driver.from_callable(policy, name="me", target_speed=25.0)
    assert d.name == "me"
    log = d.run(world, 500)
    assert seen[0] == (19,) and len(seen) == 500
    assert log["throttle"].max() > 0.0
    assert not log["crash"].any()


def test_a_callable_may_return_a_full_action(world: World) -> None:
    d = Driver.from_callable(lambda obs: [0.0, 0.0, 1.0])
    log = d.run(world, 200)
    assert np.all(log["brake"] == 1.0) and log["speed_mps"][-1] < 20.0


def test_exceptions_in_the_callable_reach_python(world: World) -> None:
    def boom(obs: dict) -> float:
        raise KeyError("no such thing")

    with pytest.raises(KeyError, match="no such thing"):
        Driver.from_callable(boom).run(world, 10)
    with pytest.raises(TypeError, match="driver callable returned"):
        Driver.from_callable(lambda obs: "left").run(world, 10)
    with pytest.raises(bayesteer.SimulationError, match="steer"):
        Driver.from_callable(lambda obs: 5.0).run(world, 10)
