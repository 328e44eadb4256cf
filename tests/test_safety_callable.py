"""A Python callable as the safety driver of a supervised drive: it takes
the wheel when the supervisor hands over, and its errors surface."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import bayesteer


@pytest.fixture(scope="module")
def model() -> bayesteer.Model:
    rng = np.random.default_rng(0)
    x = rng.uniform(1.0, 60.0, size=(300, 19)).astype(np.float32)
    y = (0.005 * (x[:, 0] - x[:, 18])).astype(np.float32)
    # {} is the default sensor configuration (SCR's 19 beams), which drive uses.
    return bayesteer.Model.fit(
        x, y, kind="bnn", hidden=[16, 8], epochs=2, seed=1, sensor_config={}
    )


def _session(model: bayesteer.Model, driver: Any) -> bayesteer.DriveSession:
    return bayesteer.DriveSession(
        model,
        safety_driver=driver,
        track="longmere",
        # Any spread at all triggers: the handover comes after on_ticks.
        supervisor={"trigger": "std:0.000001", "on_ticks": 5, "off_ticks": 5},
        samples=4,
        time_limit_s=1.0,
    )


def test_a_python_callable_takes_the_wheel(model: bayesteer.Model) -> None:
    seen: list[float] = []

    def person(obs: dict[str, Any]) -> float:
        seen.append(obs["track_pos"])
        return -0.5 * obs["track_pos"] - 1.0 * obs["angle_rad"]

    s = _session(model, person)
    while s.tick(100):
        pass
    report, ticks = s.finish()
    assert report["handover_count"] >= 1
    assert report["safety_driver"] == "python"
    manual = int(np.sum(ticks["manual"]))
    assert manual > 0 and len(seen) == manual, "the callable steers every manual tick"


def test_the_callables_exception_is_raised_by_tick(model: bayesteer.Model) -> None:
    def broken(obs: dict[str, Any]) -> float:
        raise RuntimeError("the safety driver fainted")

    s = _session(model, broken)
    with pytest.raises(RuntimeError, match="fainted"):
        for _ in range(100):
            s.tick(10)


def test_a_safety_driver_must_be_callable(model: bayesteer.Model) -> None:
    with pytest.raises(TypeError):
        _session(model, 42)
