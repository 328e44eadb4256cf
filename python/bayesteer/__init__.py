"""bayesteer: a Bayesian neural network steers a car from LIDAR ranges, and a
supervisor hands the wheel to a safety driver when the network is unsure.

The heavy lifting is in the Rust extension :mod:`bayesteer._core`; this
package adds the Gymnasium environment (``bayesteer/Lateral-v0``, in
:mod:`bayesteer.env` and :mod:`bayesteer.vector_env`), plots and the paper
reproduction.

Errors: every error bayesteer raises is a :class:`BayesteerError` (one
subclass per kind), except missing files (:class:`FileNotFoundError` and the
other :class:`OSError` subclasses), wrong shapes (:class:`ValueError`) and
wrong types (:class:`TypeError`).
"""

from bayesteer._core import (
    BayesteerError,
    ConfigError,
    DatasetError,
    DriveSession,
    Driver,
    LateralSim,
    Model,
    ModelError,
    SimulationError,
    Supervisor,
    SupervisorError,
    Track,
    TrackError,
    World,
    WorldBatch,
    __version__,
    collect,
    drive,
    eval,
    list_tracks,
    read_dataset,
    study,
    train,
)
from bayesteer._register import register as _register

_register()

__all__ = [
    "BayesteerError",
    "ConfigError",
    "DatasetError",
    "DriveSession",
    "Driver",
    "LateralSim",
    "Model",
    "ModelError",
    "SimulationError",
    "Supervisor",
    "SupervisorError",
    "Track",
    "TrackError",
    "World",
    "WorldBatch",
    "__version__",
    "collect",
    "drive",
    "eval",
    "list_tracks",
    "read_dataset",
    "study",
    "train",
]
