"""What :class:`bayesteer.env.LateralEnv` and
:class:`bayesteer.vector_env.LateralVectorEnv` share: their constructor
arguments (:class:`LateralArgs`), how those map onto the Rust task's
configuration (:func:`engine_kwargs`), and the observation space
(:func:`observation_space`). The defaults live in the Rust task."""

from __future__ import annotations

from typing import Any, TypedDict

import numpy as np
from gymnasium import spaces

from bayesteer._core import ConfigError

__all__ = ["LateralArgs", "engine_kwargs", "observation_space"]


class LateralArgs(TypedDict, total=False):
    """The keyword arguments of both lateral envs; any left out take the
    Rust task's defaults (in brackets)."""

    physics_steps: int
    """Physics steps of 2 ms per env step (1)."""
    target_speed: float
    """The controller's cruise speed, m/s (60 mph)."""
    off_track_penalty: float
    """Metres of progress lost per second off the main track (50)."""
    max_time: float
    """Truncation after this many simulated seconds; 0 for none (120)."""
    max_laps: int
    """Truncation after this many completed laps; 0 for none (1)."""
    random_start: bool
    """Start at a random arc length and offset (True), else at 0, 0."""
    offset_fraction: float
    """Largest random start offset as a fraction of the half width (0.5)."""
    lidar: dict[str, Any]
    """``LidarParams`` fields (``angles_deg``, ``range``, ``noise``, ...)."""
    car: dict[str, Any]
    """``CarParams`` fields."""
    world: dict[str, Any]
    """``WorldParams`` fields."""
    speed: dict[str, Any]
    """``LongitudinalParams`` fields of the speed controller."""


_TASK = ("physics_steps", "off_track_penalty", "max_time", "max_laps")
_START = {"random_start": "random", "offset_fraction": "offset_fraction"}


def engine_kwargs(args: LateralArgs) -> dict[str, Any]:
    """The keyword arguments of ``LateralSim`` / ``WorldBatch`` for
    ``args``; an unknown name is a :class:`bayesteer.ConfigError`."""
    unknown = sorted(set(args) - set(LateralArgs.__annotations__))
    if unknown:
        raise ConfigError(
            f"unknown arguments {unknown}; expected {sorted(LateralArgs.__annotations__)}"
        )
    speed = dict(args.get("speed") or {})
    if args.get("target_speed") is not None:
        speed["cruise_speed"] = float(args["target_speed"])  # type: ignore[arg-type]
    task: dict[str, Any] = {k: args[k] for k in _TASK if k in args}  # type: ignore[literal-required]
    start = {v: args[k] for k, v in _START.items() if k in args}  # type: ignore[literal-required]
    if start:
        task["start"] = start
    return {
        "world": args.get("world"),
        "car": args.get("car"),
        "lidar": args.get("lidar"),
        "speed": speed,
        "task": task,
    }


def observation_space(beams: int, range_m: float, args: LateralArgs) -> spaces.Box:
    """The scan's Box: ranges in [-1, range] m (-1 off the track); unbounded
    when the LIDAR noise is on (it multiplies every reading)."""
    if (args.get("lidar") or {}).get("noise", False):
        return spaces.Box(-np.inf, np.inf, shape=(beams,), dtype=np.float32)
    return spaces.Box(-1.0, float(range_m), shape=(beams,), dtype=np.float32)
