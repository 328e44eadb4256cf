"""Registers bayesteer's Gymnasium environments (imported by ``bayesteer``)."""

import gymnasium as gym

ENV_ID = "bayesteer/Lateral-v0"


def register() -> None:
    """Registers ``bayesteer/Lateral-v0`` (and its vectorised entry point)."""
    if ENV_ID in gym.registry:
        return
    gym.register(
        id=ENV_ID,
        entry_point="bayesteer.env:LateralEnv",
        vector_entry_point="bayesteer.vector_env:LateralVectorEnv",
    )
