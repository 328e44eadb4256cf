"""The Rust engines under the Gymnasium envs, for those who want to drive
them directly: :class:`LateralSim` (the lateral task on one world, under
:class:`bayesteer.env.LateralEnv`) and :class:`WorldBatch` (N worlds on
persistent worker threads, under
:class:`bayesteer.vector_env.LateralVectorEnv`)."""

from bayesteer._core import LateralSim, WorldBatch

__all__ = ["LateralSim", "WorldBatch"]
