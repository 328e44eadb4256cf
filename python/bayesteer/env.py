"""The Gymnasium environment ``bayesteer/Lateral-v0``: steer a car from its
LIDAR scan while the shared longitudinal controller holds the speed."""

from __future__ import annotations

import math
import os
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from bayesteer._core import LateralSim, Track

__all__ = ["LateralEnv", "observation_space_for"]

ObsType = npt.NDArray[np.float32]
ActType = npt.NDArray[np.float32]


def observation_space_for(sim: LateralSim, noisy: bool) -> spaces.Box:
    """The scan's Box: ranges in [-1, range] m (-1 off the track); unbounded
    when the LIDAR noise is on (it multiplies every reading)."""
    if noisy:
        return spaces.Box(-np.inf, np.inf, shape=(sim.beams,), dtype=np.float32)
    return spaces.Box(-1.0, float(sim.range), shape=(sim.beams,), dtype=np.float32)


class LateralEnv(gym.Env[ObsType, ActType]):
    """Lateral control of a race car from SCR-style LIDAR ranges.

    ## Description

    A car drives on a race track (one of the project's own, a TORCS track or
    a track file) in bayesteer's rapier2d world: a dynamic bicycle model with
    saturating tire forces, walls that stop the car, and 19 range finders at
    the SCR client's angles. The agent only steers; throttle and brake come
    from the shared longitudinal controller, which holds a cruise speed
    (60 mph by default) and slows for the curves ahead. This is the task of
    Kumari et al.'s steering network.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``: the steering command, +1 full left. The
    wheel angle is the command times the car's steering lock, rate limited.
    Values outside [-1, 1] are clipped; NaN is an error.

    ## Observation Space

    ``Box(-1, range, (beams,), float32)``: the LIDAR ranges in metres from
    the car to the main track's edges, at the configured angles (default 19
    beams from -90 to 90 degrees, range 200 m); every beam is -1 while the car
    is off the main track. With LIDAR noise on the Box is unbounded.

    ## Rewards

    The progress along the track's centreline during the step, in metres,
    minus ``off_track_penalty`` metres per second spent off the main track.

    ## Starting State

    By default (``random_start=True``) the car starts at an arc length drawn
    uniformly along the track and a lateral offset drawn uniformly within
    ``offset_fraction`` of the half width, heading along the track, at the
    controller's target speed there. ``reset(options=...)`` can fix any of
    ``start_s`` (m), ``offset`` (m, + left), ``heading_error`` (rad),
    ``speed`` (m/s) and change the ``track``.

    ## Episode End

    Terminated when the car touches a wall (a crash) or reaches the end of
    an open track. Truncated after ``max_time`` simulated seconds or
    ``max_laps`` completed laps (0 disables either).

    ## Arguments

    - ``track``: a :class:`bayesteer.Track`, a name (``"oakfield"``,
      ``"torcs:forza"``) or a path; default ``"oakfield"``.
    - ``physics_steps``: physics steps of 2 ms per env step (default 1).
    - ``target_speed``: the controller's cruise speed, m/s (default 60 mph).
    - ``off_track_penalty``: metres of progress per second off track (50).
    - ``max_time`` (120 s), ``max_laps`` (1): the truncation limits.
    - ``random_start`` (True), ``offset_fraction`` (0.5): the start state.
    - ``lidar``, ``car``, ``world``, ``speed``: dicts of ``LidarParams``,
      ``CarParams``, ``WorldParams`` and ``LongitudinalParams`` fields.

    ``info`` holds ``s``, ``speed``, ``lateral``, ``time``, ``laps``,
    ``off_track`` and ``crash``.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        track: Track | str | os.PathLike[str] = "oakfield",
        *,
        physics_steps: int = 1,
        target_speed: float | None = None,
        off_track_penalty: float = 50.0,
        max_time: float = 120.0,
        max_laps: int = 1,
        random_start: bool = True,
        offset_fraction: float = 0.5,
        lidar: dict[str, Any] | None = None,
        car: dict[str, Any] | None = None,
        world: dict[str, Any] | None = None,
        speed: dict[str, Any] | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode: LateralEnv renders nothing, got {render_mode!r}")
        if not (0.0 <= offset_fraction <= 1.0):
            raise ValueError(f"offset_fraction must be in [0, 1], got {offset_fraction}")
        speed = dict(speed or {})
        if target_speed is not None:
            speed["cruise_speed"] = float(target_speed)
        self._kwargs: dict[str, Any] = {
            "world": world,
            "car": car,
            "lidar": lidar,
            "speed": speed,
            "task": {
                "physics_steps": physics_steps,
                "off_track_penalty": off_track_penalty,
                "max_time": max_time,
                "max_laps": max_laps,
            },
        }
        self._sim = LateralSim(track, **self._kwargs)
        self._noisy = bool((lidar or {}).get("noise", False))
        self.random_start = random_start
        self.offset_fraction = offset_fraction
        self.render_mode = render_mode
        space = observation_space_for(self._sim, self._noisy)
        self.observation_space = space  # type: ignore[assignment]
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    @property
    def sim(self) -> LateralSim:
        """The Rust task (world, controller, reward bookkeeping)."""
        return self._sim

    @property
    def track(self) -> Track:
        """The track being driven."""
        return self._sim.track

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[ObsType, dict[str, Any]]:
        super().reset(seed=seed)
        opts = dict(options or {})
        if "track" in opts:
            self._sim = LateralSim(opts.pop("track"), **self._kwargs)
            space = observation_space_for(self._sim, self._noisy)
            if space.shape != self.observation_space.shape:
                raise ValueError("options['track']: the new track changed the observation shape")
        track = self._sim.track
        rng = self.np_random
        if self.random_start:
            span = track.length if track.closed else max(track.length - 50.0, 0.0)
            s = float(rng.uniform(0.0, span))
            half = self.offset_fraction * 0.5 * track.width
            offset = float(rng.uniform(-half, half))
        else:
            s, offset = 0.0, 0.0
        s = float(opts.pop("start_s", s))
        offset = float(opts.pop("offset", offset))
        heading_error = float(opts.pop("heading_error", 0.0))
        speed = opts.pop("speed", None)
        if opts:
            raise ValueError(
                f"options: unknown keys {sorted(opts)}; expected start_s, offset, "
                "heading_error, speed, track"
            )
        noise_seed = int(rng.integers(0, 2**63))
        obs = self._sim.reset(
            s, offset, heading_error, None if speed is None else float(speed), noise_seed
        )
        info = {"s": self._sim.s, "start_s": s, "offset": offset}
        return obs, info

    def step(self, action: ActType) -> tuple[ObsType, SupportsFloat, bool, bool, dict[str, Any]]:
        try:
            steer = float(action[0])  # type: ignore[index]
        except (TypeError, IndexError):
            steer = float(action)  # type: ignore[arg-type]
        if math.isnan(steer):
            raise ValueError("action: steer is NaN")
        return self._sim.step(steer)
