"""The Gymnasium environment ``bayesteer/Lateral-v0``: steer a car from its
LIDAR scan while the shared longitudinal controller holds the speed."""

from __future__ import annotations

import math
import os
from typing import Any, SupportsFloat, Unpack

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium import spaces

from bayesteer._core import ConfigError, LateralSim, ShapeError, Track
from bayesteer._lateral import LateralArgs, engine_kwargs, observation_space
from bayesteer.types import LateralInfo, ResetInfo

__all__ = ["LateralEnv"]

ObsType = npt.NDArray[np.float32]
ActType = npt.NDArray[np.float32]

_OPTIONS = ("start_s", "offset", "heading_error", "speed", "track")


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
    uniformly along the track (on an open track, not within 50 m of its end)
    and a lateral offset drawn uniformly within ``offset_fraction`` of the
    half width, heading along the track, at the controller's target speed
    there; the draw is the Rust task's, from a generator seeded by the env's
    ``np_random``. ``reset(options=...)`` can fix any of
    ``start_s`` (m), ``offset`` (m, + left), ``heading_error`` (rad),
    ``speed`` (m/s) and change the ``track``.

    ## Episode End

    Terminated when the car touches a wall (a crash) or reaches the end of
    an open track. Truncated after ``max_time`` simulated seconds or
    ``max_laps`` completed laps (0 disables either).

    ## Arguments

    - ``track``: a :class:`bayesteer.Track`, a name (``"oakfield"``,
      ``"torcs:forza"``) or a path; default ``"oakfield"``.
    - the keyword arguments of :class:`bayesteer.LateralArgs` (shared with
      :class:`bayesteer.vector_env.LateralVectorEnv`): ``physics_steps``
      (1), ``target_speed`` (m/s, 60 mph), ``off_track_penalty`` (50 m/s),
      ``max_time`` (120 s), ``max_laps`` (1), ``random_start`` (True),
      ``offset_fraction`` (0.5), and ``lidar``, ``car``, ``world``,
      ``speed``: dicts of ``LidarParams``, ``CarParams``, ``WorldParams`` and
      ``LongitudinalParams`` fields.

    ``info`` holds ``s`` (m), ``speed_mps``, ``lateral_m``, ``time_s``,
    ``laps``, ``off_track`` and ``crash``.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        track: Track | str | os.PathLike[str] = "oakfield",
        *,
        render_mode: str | None = None,
        **args: Unpack[LateralArgs],
    ) -> None:
        if render_mode is not None:
            raise ConfigError(f"render_mode: LateralEnv renders nothing, got {render_mode!r}")
        self._args = args
        self._kwargs = engine_kwargs(args)
        self._sim = LateralSim(track, **self._kwargs)
        self.render_mode = render_mode
        space = observation_space(self._sim.beams, self._sim.range, args)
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
    ) -> tuple[ObsType, ResetInfo]:  # type: ignore[override]
        super().reset(seed=seed)
        opts = dict(options or {})
        unknown = sorted(set(opts) - set(_OPTIONS))
        if unknown:
            raise ConfigError(
                f"options: unknown keys {unknown}; expected {', '.join(_OPTIONS)}"
            )
        if "track" in opts:
            self._sim = LateralSim(opts["track"], **self._kwargs)
            space = observation_space(self._sim.beams, self._sim.range, self._args)
            if space.shape != self.observation_space.shape:
                raise ConfigError("options['track']: the new track changed the observation shape")
        rng = self.np_random
        s, offset = self._sim.draw_start(int(rng.integers(0, 2**63)))
        s = float(opts.get("start_s", s))
        offset = float(opts.get("offset", offset))
        heading_error = float(opts.get("heading_error", 0.0))
        speed = opts.get("speed")
        noise_seed = int(rng.integers(0, 2**63))
        obs = self._sim.reset(
            s, offset, heading_error, None if speed is None else float(speed), noise_seed
        )
        info: ResetInfo = {"s": self._sim.s, "start_s": s, "offset_m": offset}
        return obs, info

    def step(self, action: ActType) -> tuple[ObsType, SupportsFloat, bool, bool, LateralInfo]:
        steer = _steer_of(action)
        return self._sim.step(steer)


def _steer_of(action: object) -> float:
    """The steering of an action: a number, or a sequence or array holding
    one. Anything else is a ``ShapeError`` (a ``ValueError``) or a
    ``TypeError`` that says what was given."""
    value = action
    if isinstance(action, (str, bytes, dict)) or action is None:
        raise TypeError(f"action: expected a number or an array of one, got {type(action).__name__}")
    if hasattr(action, "__len__") or hasattr(action, "__getitem__"):
        flat = np.asarray(action, dtype=object).reshape(-1)
        if flat.size != 1:
            raise ShapeError(f"action: expected one steering value, got {flat.size}")
        value = flat[0]
    try:
        steer = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as e:
        raise TypeError(f"action: {value!r} is not a number") from e
    if math.isnan(steer):
        raise ShapeError("action: steer is NaN")
    return steer
