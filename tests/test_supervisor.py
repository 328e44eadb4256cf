"""The supervisor from Python: ticks in, handovers and a summary out."""

import numpy as np
import pytest

import bayesteer
from bayesteer import Supervisor


def test_handover_after_on_ticks_and_back_after_off_ticks() -> None:
    sup = Supervisor(trigger="std:0.05", on_ticks=3, off_ticks=2)
    wide = np.array([0.0, 0.5, -0.5, 0.2])
    narrow = np.array([0.1, 0.1001, 0.0999, 0.1])
    modes = []
    for t in range(10):
        out = sup.tick(t, float(t), wide if t < 5 else narrow)
        modes.append(out["mode"])
    assert modes[:2] == ["autonomous"] * 2 and modes[2] == "manual"
    assert modes[6] == "autonomous" and modes[5] == "manual"
    summary = sup.finish(9, 9.0)
    assert summary["handover_count"] == 1 and summary["ticks"] == 10
    assert len(sup.events) == 2


def test_tick_many_matches_ticks() -> None:
    rng = np.random.default_rng(0)
    samples = rng.normal(0.1, rng.uniform(0.0, 0.2, (200, 1)), (200, 30))
    s = np.arange(200, dtype=float)
    a = Supervisor(trigger="std:0.1", on_ticks=5, off_ticks=5)
    modes = [a.tick(i, s[i], samples[i])["mode"] == "manual" for i in range(200)]
    b = Supervisor(trigger="std:0.1", on_ticks=5, off_ticks=5)
    out = b.tick_many(0, s, samples)
    assert list(out["mode"].astype(bool)) == modes
    assert a.finish(199, 199.0) == b.finish(199, 199.0)


def test_errors() -> None:
    with pytest.raises(bayesteer.ConfigError, match="cov:THRESHOLD"):
        Supervisor(trigger="bogus:1")
    with pytest.raises(bayesteer.ConfigError, match="on_ticks"):
        Supervisor(on_ticks=0)
    sup = Supervisor()
    sup.tick(0, 0.0, [0.1, 0.2])
    with pytest.raises(bayesteer.SupervisorError, match="out of order"):
        sup.tick(5, 0.0, [0.1, 0.2])
    with pytest.raises(ValueError, match="not a finite"):
        sup.tick(1, 0.0, [np.nan, 0.2])
    with pytest.raises(ValueError, match=r"\(n,\)"):
        sup.tick(1, 0.0, np.zeros((2, 2)))
    m = Supervisor.metrics([1.0, 2.0, 3.0])
    assert m["mean"] == pytest.approx(2.0)


def test_agree_hand_back_waits_for_the_network_to_agree_with_the_safety_driver() -> None:
    sup = Supervisor(
        trigger="any(std:0.05,cov:1000)", on_ticks=1, off_ticks=3, hand_back="agree:0.02:0.01"
    )
    wide = np.array([0.0, 0.5, -0.5, 0.2])
    narrow = np.array([0.3, 0.3001, 0.2999, 0.3])
    assert sup.tick(0, 0.0, wide)["mode"] == "manual"
    # Clear, but the safety driver steers 0.1 away from the network: not ready.
    for t in range(1, 6):
        out = sup.tick(t, 0.0, narrow, safety_steer=0.4, curvature_ahead=0.0)
        assert (out["mode"], out["ready"]) == ("manual", False)
    # Agreeing, on a straight: back on the third ready tick.
    modes = [
        sup.tick(t, 0.0, narrow, safety_steer=0.31, curvature_ahead=0.0)["mode"]
        for t in range(6, 9)
    ]
    assert modes == ["manual", "manual", "autonomous"]
    with pytest.raises(ValueError, match="safety_steer"):
        sup.tick(9, 0.0, wide)
        sup.tick(10, 0.0, narrow)
    with pytest.raises(bayesteer.ConfigError, match="hand-back"):
        Supervisor(hand_back="agree:-1")
