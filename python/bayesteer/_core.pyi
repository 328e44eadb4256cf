"""Type stubs for the Rust extension module ``bayesteer._core``."""

import os
from collections.abc import Callable, Sequence
from typing import Any, TypeAlias, final

import numpy as np
import numpy.typing as npt

from bayesteer.types import (
    AnimateSummary,
    ControllerSettings,
    DaggerIteration,
    DriveReport,
    LateralInfo,
    Prediction,
    ResultRow,
    RunLog,
    StepEvents,
    StepLog,
    StudyRow,
    TakeoverSummary,
    SupervisorSummary,
    TickLog,
    TickMetrics,
    TickOutcome,
)

__all__ = [
    "ArgumentTypeError",
    "BayesteerError",
    "ConfigError",
    "DatasetError",
    "DriveSession",
    "Driver",
    "LateralSim",
    "Model",
    "ModelError",
    "ShapeError",
    "SimulationError",
    "Supervisor",
    "SupervisorError",
    "Track",
    "TrackError",
    "World",
    "WorldBatch",
    "__version__",
    "animate",
    "collect",
    "dagger",
    "drive",
    "eval",
    "list_tracks",
    "read_dataset",
    "recommended_controller",
    "reproduce",
    "study",
    "study_cell",
    "study_fail",
    "study_finish",
    "study_prepare",
    "takeover_check",
    "train",
    "train_risk",
]

__version__: str

_F64: TypeAlias = npt.NDArray[np.float64]
_F32: TypeAlias = npt.NDArray[np.float32]
_Bool: TypeAlias = npt.NDArray[np.bool_]
_ActionLike: TypeAlias = Sequence[float] | npt.ArrayLike | dict[str, float]

# Errors ---------------------------------------------------------------------

class BayesteerError(Exception):
    """The root of every error bayesteer raises on purpose (besides OSError for files)."""

class TrackError(BayesteerError):
    """A track file is malformed or geometrically wrong, or no track has that name."""

class ConfigError(BayesteerError, ValueError):
    """A parameter or configuration value is out of range, or names nothing bayesteer knows."""

class ShapeError(BayesteerError, ValueError):
    """An array argument has the wrong shape, or entries that are not finite."""

class ArgumentTypeError(BayesteerError, TypeError):
    """An argument has the wrong type."""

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

# World ----------------------------------------------------------------------

@final
class World:
    """A car on a track: rapier2d body, tire forces, walls and LIDAR."""

    def __new__(
        cls,
        track: Track | str | os.PathLike[str],
        params: dict[str, Any] | None = None,
        *,
        car: dict[str, Any] | None = None,
        lidar: dict[str, Any] | None = None,
        **kwargs: Any,
    ) -> World: ...
    def reset(
        self,
        s: float = 0.0,
        offset_m: float = 0.0,
        heading_error: float = 0.0,
        speed_mps: float = 0.0,
        seed: int | None = None,
        *,
        offset: float | None = None,
        speed: float | None = None,
    ) -> _F32: ...
    def step(
        self, steer_or_action: float | _ActionLike, throttle: float = 0.0, brake: float = 0.0
    ) -> StepEvents: ...
    def step_many(
        self, actions: npt.ArrayLike, n: int | None = None, *, stop_on_crash: bool = False
    ) -> StepLog: ...
    def scan(self) -> _F32: ...
    def observation(self) -> dict[str, Any]: ...
    def state_bytes(self) -> bytes: ...
    @property
    def track(self) -> Track: ...
    @property
    def params(self) -> dict[str, Any]: ...
    @property
    def time_s(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def s(self) -> float: ...
    @property
    def lateral_m(self) -> float: ...
    @property
    def track_pos(self) -> float: ...
    @property
    def angle_rad(self) -> float: ...
    @property
    def speed_mps(self) -> float: ...
    @property
    def forward_speed_mps(self) -> float: ...
    @property
    def lateral_speed_mps(self) -> float: ...
    @property
    def yaw_rate_rad_s(self) -> float: ...
    @property
    def steer(self) -> float: ...
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def yaw_rad(self) -> float: ...
    @property
    def laps(self) -> int: ...
    @property
    def last_lap_time_s(self) -> float | None: ...
    @property
    def progress(self) -> float: ...
    @property
    def distance_m(self) -> float: ...
    @property
    def time_off_track_s(self) -> float: ...
    @property
    def off_track(self) -> bool: ...
    @property
    def crashed(self) -> bool: ...
    @property
    def crash_count(self) -> int: ...
    @property
    def touching_wall(self) -> bool: ...

# The lateral task (engine of bayesteer.env) ---------------------------------

@final
class LateralSim:
    """The lateral task on one world (the engine of ``LateralEnv``)."""

    def __new__(
        cls,
        track: Track | str | os.PathLike[str],
        *,
        world: dict[str, Any] | None = None,
        car: dict[str, Any] | None = None,
        lidar: dict[str, Any] | None = None,
        speed: dict[str, Any] | None = None,
        task: dict[str, Any] | None = None,
    ) -> LateralSim: ...
    def draw_start(self, seed: int) -> tuple[float, float]: ...
    def reset(
        self,
        s: float = 0.0,
        offset_m: float = 0.0,
        heading_error: float = 0.0,
        speed_mps: float | None = None,
        seed: int = 0,
        *,
        offset: float | None = None,
        speed: float | None = None,
    ) -> _F32: ...
    def step(self, steer: float) -> tuple[_F32, float, bool, bool, LateralInfo]: ...
    def start_speed(self, s: float) -> float: ...
    def state_bytes(self) -> bytes: ...
    @property
    def beams(self) -> int: ...
    @property
    def range(self) -> float: ...
    @property
    def track(self) -> Track: ...
    @property
    def task(self) -> dict[str, Any]: ...
    @property
    def step_time(self) -> float: ...
    @property
    def s(self) -> float: ...

@final
class WorldBatch:
    """N lateral-control worlds stepped together on threads."""

    def __new__(
        cls,
        track: Track | str | os.PathLike[str],
        n: int,
        *,
        world: dict[str, Any] | None = None,
        car: dict[str, Any] | None = None,
        lidar: dict[str, Any] | None = None,
        speed: dict[str, Any] | None = None,
        task: dict[str, Any] | None = None,
        threads: int | None = None,
    ) -> WorldBatch: ...
    def reset(self, seed: int | None = None) -> npt.NDArray[np.float32]: ...
    def step(
        self, actions: npt.ArrayLike
    ) -> tuple[npt.NDArray[np.float32], _F64, _Bool, _Bool]: ...
    def s(self) -> _F64: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def beams(self) -> int: ...
    @property
    def range(self) -> float: ...
    @property
    def step_time(self) -> float: ...
    @property
    def threads(self) -> int: ...

# Drivers --------------------------------------------------------------------

@final
class Driver:
    """A driver: ``Driver("pid")``, ``Driver("mpc")`` or ``Driver.from_callable(f)``."""

    def __new__(
        cls, kind: str = "pid", params: dict[str, Any] | None = None, *,
        target_speed: float | None = None,
    ) -> Driver: ...
    @staticmethod
    def from_callable(
        func: Callable[[dict[str, Any]], Any], *, name: str = "python",
        target_speed: float | None = None,
    ) -> Driver: ...
    @property
    def name(self) -> str: ...
    def reset(self) -> None: ...
    def act(self, world: World) -> tuple[float, float, float]: ...
    def run(self, world: World, steps: int, *, stop_on_crash: bool = True) -> RunLog: ...

# Models and pipelines -------------------------------------------------------

@final
class Model:
    """A trained network with its model-file metadata."""

    @staticmethod
    def fit(
        inputs: npt.ArrayLike,
        targets: npt.ArrayLike,
        *,
        kind: str = "bnn",
        hidden: Sequence[int] | None = None,
        config: dict[str, Any] | None = None,
        sensor_config: Any = None,
        **kwargs: Any,
    ) -> Model: ...
    @staticmethod
    def load(path: str | os.PathLike[str], *, kind: str | None = None) -> Model: ...
    def save(self, path: str | os.PathLike[str], *, force: bool = False) -> None: ...
    def predict(
        self,
        x: npt.ArrayLike,
        n: int = 100,
        *,
        seed: int = 0,
        estimator: str = "mc",
        novelty: bool = False,
    ) -> Prediction: ...
    def novelty(self, x: npt.ArrayLike) -> dict[str, float]: ...
    @property
    def members(self) -> int: ...
    @property
    def dropout_rate(self) -> float: ...
    @property
    def kind(self) -> str: ...
    @property
    def layer_sizes(self) -> list[int]: ...
    @property
    def n_inputs(self) -> int: ...
    @property
    def parameter_count(self) -> int: ...
    @property
    def metadata(self) -> dict[str, Any]: ...
    @property
    def history(self) -> dict[str, Any] | None: ...

def collect(
    out: str | os.PathLike[str], *, force: bool = False, **kwargs: Any
) -> dict[str, Any]: ...
def dagger(
    out: str | os.PathLike[str], *, force: bool = False, **kwargs: Any
) -> list[DaggerIteration]: ...
def takeover_check(
    model: str | os.PathLike[str],
    track: str,
    *,
    out: str | os.PathLike[str],
    force: bool = False,
    **kwargs: Any,
) -> TakeoverSummary:
    """Hand the network's states (and states around them) to each safety driver; summary.json."""

def train_risk(
    model: str | os.PathLike[str],
    *,
    out: str | os.PathLike[str],
    force: bool = False,
    **kwargs: Any,
) -> dict[str, Any]:
    """Train a failure predictor for ``model`` on its training tracks; write the model with it to ``out``."""

def read_dataset(
    paths: str | os.PathLike[str] | Sequence[str | os.PathLike[str]],
) -> dict[str, Any]: ...
def train(
    datasets: str | os.PathLike[str] | Sequence[str | os.PathLike[str]],
    out: str | os.PathLike[str],
    *,
    kind: str = "bnn",
    hidden: Sequence[int] | None = None,
    config: dict[str, Any] | None = None,
    force: bool = False,
    calibration_samples: int = 30,
    resume: bool = False,
    **kwargs: Any,
) -> dict[str, Any]: ...

# Supervisor -----------------------------------------------------------------

@final
class Supervisor:
    """Decides who drives from the spread of the network's MC samples."""

    def __new__(cls, config: dict[str, Any] | None = None, **kwargs: Any) -> Supervisor: ...
    def tick(
        self,
        tick: int,
        s: float,
        samples: npt.ArrayLike,
        *,
        safety_steer: float | None = None,
        curvature_ahead: float | None = None,
        safety_busy: bool = False,
        risk: float | None = None,
    ) -> TickOutcome: ...
    def tick_many(
        self, first_tick: int, s: npt.ArrayLike, samples: npt.ArrayLike
    ) -> dict[str, Any]: ...
    @staticmethod
    def metrics(samples: npt.ArrayLike) -> TickMetrics: ...
    def finish(self, final_tick: int, final_s: float) -> SupervisorSummary: ...
    @property
    def mode(self) -> str: ...
    @property
    def events(self) -> list[dict[str, Any]]: ...
    @property
    def config(self) -> dict[str, Any]: ...
    @property
    def odd_total(self) -> int: ...

# Drive ----------------------------------------------------------------------

def recommended_controller() -> ControllerSettings:
    """The settings ``controller="recommended"`` applies (crates/bayesteer/src/recommended.rs)."""

def drive(
    model: Model | str | os.PathLike[str], **kwargs: Any
) -> tuple[DriveReport, TickLog]:
    """Drive ``model``; keyword arguments are DriveJob fields, or ``controller="recommended"``
    instead of ``supervisor``, ``estimator`` and ``safety``. A ``calibrated[:ALPHA]`` trigger
    reads the model's stored calibration (``ModelError`` without one, ``ConfigError`` for a bad
    alpha or another sample count)."""
def animate(
    log: str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    from_s: float | None = None,
    to_s: float | None = None,
    fps: float = 10.0,
    speedup: float = 1.0,
    width: int = 960,
    history_s: float = 10.0,
    jobs: int = 0,
    force: bool = False,
) -> AnimateSummary:
    """Animate the drive log ``log`` (``drive.mcap``) as the GIF ``out``: the map with the car,
    its rays and the line coloured by who drove, beside the network's statistics scrolling.
    ``DatasetError`` for a file that is not a drive log; a cut-off log is drawn up to the cut
    (``truncated`` says where)."""

def reproduce(
    out: str | os.PathLike[str],
    *,
    tracks: str = "auto",
    quick: bool = False,
    seed: int = 0,
    jobs: int = 0,
    force: bool = False,
    verbose: bool = False,
    repeats: int = 1,
    keep_datasets: bool = False,
    estimators: bool = False,
) -> list[ResultRow]: ...
def study(
    config: str | os.PathLike[str] | dict[str, Any],
    *,
    out: str | os.PathLike[str],
    jobs: int = 0,
    force: bool = False,
    resume: bool = False,
    verbose: bool = False,
) -> list[StudyRow]:
    """Run a study (the fields of configs/study-*.toml) into ``out``; one row per grid, scenario and controller, ``curves`` as numpy arrays."""

def study_prepare(
    config: str | os.PathLike[str] | dict[str, Any],
    *,
    out: str | os.PathLike[str],
    force: bool = False,
    resume: bool = False,
    verbose: bool = False,
) -> dict[str, Any]:
    """A study's checks, models and study.toml: ``plan`` (JSON), ``cells`` (``id``, ``spec`` JSON, ``model_file``, ``model_digest``) and ``pending`` (indices to run)."""

def study_cell(
    spec: str, model: bytes, *, out: str | os.PathLike[str], scratch: str | os.PathLike[str]
) -> str:
    """Run one cell (spec JSON, the model's bytes) into ``<scratch>/cells/<id>/``, recording ``out``; the text of its result.json. Releases the GIL."""

def study_fail(spec: str, error: str, attempts: int, *, out: str | os.PathLike[str]) -> None:
    """Record a cell's failure: ``<out>/cells/<id>/failed.json``."""

def study_finish(plan: str, *, out: str | os.PathLike[str]) -> list[StudyRow]:
    """Merge the cells ``out`` holds for ``plan`` and write the report; the rows, as :func:`study`. Raises, after writing, when some cells failed."""

def eval(
    model: str | os.PathLike[str],
    tracks: Sequence[str],
    *,
    out: str | os.PathLike[str] | None = None,
    jobs: int = 1,
    **kwargs: Any,
) -> list[DriveReport]: ...

@final
class DriveSession:
    """A drive in progress (the arguments of ``drive``)."""

    def __new__(
        cls,
        model: Model | str | os.PathLike[str],
        *,
        safety_driver: Callable[[dict[str, Any]], Any] | None = None,
        **kwargs: Any,
    ) -> DriveSession: ...
    def tick(self, n: int = 1) -> bool: ...
    def tick_log(self) -> TickLog: ...
    def finish(self) -> tuple[DriveReport, TickLog]: ...
    @property
    def ticks(self) -> int: ...
    @property
    def mode(self) -> str: ...
    @property
    def s(self) -> float: ...
