"""A native vectorised ``LateralEnv``: N worlds stepped in Rust in one call
(threads, GIL released) behind Gymnasium's :class:`~gymnasium.vector.VectorEnv`
interface."""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from bayesteer._core import Track, WorldBatch

__all__ = ["LateralVectorEnv"]


class LateralVectorEnv(VectorEnv[npt.NDArray[np.float32], npt.NDArray[np.float32],
                                 npt.NDArray[Any]]):
    """``num_envs`` copies of :class:`bayesteer.env.LateralEnv` stepped in
    Rust: same observation, action, reward and episode end per copy.

    Sub-environments reset themselves at the step after their episode ends
    (``AutoresetMode.NEXT_STEP``): that step returns the first observation of
    the new episode, reward 0 and neither flag. Copy ``i`` draws its starting
    states from a generator seeded by ``(seed, i)``, so results do not depend
    on ``threads``. Arguments are those of ``LateralEnv`` plus ``num_envs``
    and ``threads`` (default: the number of cores).
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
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
        threads: int | None = None,
    ) -> None:
        speed = dict(speed or {})
        if target_speed is not None:
            speed["cruise_speed"] = float(target_speed)
        self.batch = WorldBatch(
            track,
            num_envs,
            world=world,
            car=car,
            lidar=lidar,
            speed=speed,
            task={
                "physics_steps": physics_steps,
                "off_track_penalty": off_track_penalty,
                "max_time": max_time,
                "max_laps": max_laps,
            },
            random_start=random_start,
            offset_fraction=offset_fraction,
            threads=threads,
        )
        self.num_envs = num_envs
        noisy = bool((lidar or {}).get("noise", False))
        if noisy:
            obs = spaces.Box(-np.inf, np.inf, shape=(self.batch.beams,), dtype=np.float32)
        else:
            obs = spaces.Box(-1.0, self.batch.range, shape=(self.batch.beams,),
                             dtype=np.float32)
        self.single_observation_space = obs
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.observation_space = batch_space(obs, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]:
        if options:
            raise ValueError("options: LateralVectorEnv takes its start states at construction")
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, 2**63))
        return self.batch.reset(seed), {}

    def step(
        self, actions: npt.NDArray[np.float32]
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float64], npt.NDArray[np.bool_],
               npt.NDArray[np.bool_], dict[str, Any]]:
        obs, reward, terminated, truncated = self.batch.step(actions)
        return obs, reward, terminated, truncated, {}
