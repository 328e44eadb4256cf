"""Type stubs for the Rust extension module ``bayesteer._core``."""

import os
from typing import Any, TypeAlias, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "BayesteerError",
    "ConfigError",
    "DatasetError",
    "ModelError",
    "SimulationError",
    "SupervisorError",
    "Track",
    "TrackError",
    "__version__",
    "list_tracks",
]

__version__: str

_F64: TypeAlias = npt.NDArray[np.float64]

# Errors ---------------------------------------------------------------------

class BayesteerError(Exception):
    """The root of every error bayesteer raises (besides OSError, ValueError and TypeError)."""

class TrackError(BayesteerError):
    """A track file is malformed or geometrically wrong, or no track has that name."""

class ConfigError(BayesteerError):
    """A parameter or configuration value is out of range."""

class SimulationError(BayesteerError):
    """The world cannot do what was asked (an action out of range, a step before reset)."""

class DatasetError(BayesteerError):
    """A dataset or log file is malformed, truncated or not bayesteer's."""

class ModelError(BayesteerError):
    """A model file cannot be read, or a model cannot be trained or used."""

class SupervisorError(BayesteerError):
    """The supervisor was fed ticks out of order or used after it finished."""

# Tracks ---------------------------------------------------------------------

@final
class Track:
    """A built race track (immutable; shared by the worlds driving on it)."""

    @staticmethod
    def load(name_or_path: str | os.PathLike[str]) -> Track: ...
    @property
    def name(self) -> str: ...
    @property
    def length(self) -> float: ...
    @property
    def width(self) -> float: ...
    @property
    def closed(self) -> bool: ...
    @property
    def friction(self) -> float: ...
    def info(self) -> dict[str, Any]: ...
    def stations(self) -> dict[str, _F64]: ...
    def edges(self) -> dict[str, _F64]: ...
    def pose_at(self, s: float) -> tuple[float, float, float]: ...

def list_tracks() -> list[dict[str, Any]]: ...
