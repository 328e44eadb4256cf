"""bayesteer: a Bayesian neural network steers a car from LIDAR ranges, and a
supervisor hands the wheel to a safety driver when the network is unsure.

- Tracks and the simulator: :class:`Track`, :func:`list_tracks`,
  :class:`World`, :class:`Driver` (the expert PID, the MPC safety driver or a
  Python callable).
- The pipelines: :func:`collect` (expert laps to a dataset),
  :func:`read_dataset`, :func:`train` and :class:`Model` (BNN or DNN),
  :func:`train_risk` (a learned failure predictor for ``risk:H`` triggers),
  :class:`Supervisor`, :func:`drive`, :class:`DriveSession` (a drive tick by
  tick), :func:`eval`, :mod:`bayesteer.study` (a grid of drives, on threads
  or as Ray tasks; callable as ``bayesteer.study(config, out=...)``) and
  :mod:`bayesteer.reproduce` (the paper's experiment), :func:`animate` (a
  drive log to an animated GIF).
- The Gymnasium environment ``bayesteer/Lateral-v0``:
  :class:`~bayesteer.env.LateralEnv` and its native vectorised form
  :class:`~bayesteer.vector_env.LateralVectorEnv`, sharing the arguments of
  :class:`LateralArgs`. Their Rust engines are in :mod:`bayesteer.engine`.
- The shapes of the dicts returned: :mod:`bayesteer.types`.

The heavy lifting is in the Rust extension :mod:`bayesteer._core`.

Errors: every error bayesteer raises on purpose is a :class:`BayesteerError`
(one subclass per kind; :class:`ConfigError` and :class:`ShapeError` are also
:class:`ValueError`, :class:`ArgumentTypeError` also :class:`TypeError`),
except missing or unreadable files, which raise Python's own
:class:`FileNotFoundError` and the other :class:`OSError` subclasses.
"""

from bayesteer._core import (
    ArgumentTypeError,
    BayesteerError,
    ConfigError,
    DatasetError,
    DriveSession,
    Driver,
    Model,
    ModelError,
    ShapeError,
    SimulationError,
    Supervisor,
    SupervisorError,
    Track,
    TrackError,
    World,
    __version__,
    animate,
    collect,
    dagger,
    drive,
    eval,
    list_tracks,
    read_dataset,
    recommended_controller,
    takeover_check,
    train,
    train_risk,
)
from bayesteer import study
from bayesteer._lateral import LateralArgs
from bayesteer._register import register as _register
from bayesteer.env import LateralEnv
from bayesteer.vector_env import LateralVectorEnv

_register()

__all__ = [
    "ArgumentTypeError",
    "BayesteerError",
    "ConfigError",
    "DatasetError",
    "DriveSession",
    "Driver",
    "LateralArgs",
    "LateralEnv",
    "LateralVectorEnv",
    "Model",
    "ModelError",
    "ShapeError",
    "SimulationError",
    "Supervisor",
    "SupervisorError",
    "Track",
    "TrackError",
    "World",
    "__version__",
    "animate",
    "collect",
    "dagger",
    "drive",
    "eval",
    "list_tracks",
    "read_dataset",
    "recommended_controller",
    "study",
    "takeover_check",
    "train",
    "train_risk",
]
