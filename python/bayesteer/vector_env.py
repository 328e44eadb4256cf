"""A native vectorised ``LateralEnv``: N worlds stepped in Rust in one call
(persistent worker threads, GIL released) behind Gymnasium's
:class:`~gymnasium.vector.VectorEnv` interface."""

from __future__ import annotations

import os
from typing import Any, Unpack

import numpy as np
import numpy.typing as npt
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from bayesteer._core import ConfigError, Track, WorldBatch
from bayesteer._lateral import LateralArgs, engine_kwargs, observation_space

__all__ = ["LateralVectorEnv"]


class LateralVectorEnv(VectorEnv[npt.NDArray[np.float32], npt.NDArray[np.float32],
                                 npt.NDArray[Any]]):
    """``num_envs`` copies of :class:`bayesteer.env.LateralEnv` stepped in
    Rust: same observation, action, reward and episode end per copy.

    Sub-environments reset themselves at the step after their episode ends
    (``AutoresetMode.NEXT_STEP``): that step returns the first observation of
    the new episode, reward 0 and neither flag. Copy ``i`` draws its starting
    states from a generator seeded by ``(seed, i)``, so results do not depend
    on ``threads``. Arguments are those of ``LateralEnv``
    (:class:`bayesteer.LateralArgs`) plus ``num_envs`` and ``threads``
    (default: the number of cores; the threads live as long as the env).
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        track: Track | str | os.PathLike[str] = "oakfield",
        *,
        threads: int | None = None,
        **args: Unpack[LateralArgs],
    ) -> None:
        self.batch = WorldBatch(track, num_envs, threads=threads, **engine_kwargs(args))
        self.num_envs = num_envs
        obs = observation_space(self.batch.beams, self.batch.range, args)
        self.single_observation_space = obs
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.observation_space = batch_space(obs, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[npt.NDArray[np.float32], dict[str, Any]]:
        if options:
            raise ConfigError("options: LateralVectorEnv takes its start states at construction")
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
