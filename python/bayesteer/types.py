"""The shapes of the dicts bayesteer returns, as :class:`typing.TypedDict`:
drive reports and their per-tick logs, the env's ``info``, the supervisor's
outcomes, reproduction results and the records of batched calls. They mirror
the Rust structs of the same name (serialised field by field), so a type
checker sees every key; at run time they are plain dicts."""

from __future__ import annotations

from typing import Any, Literal, NotRequired, TypedDict

import numpy as np
import numpy.typing as npt

__all__ = [
    "CrashInfo",
    "DriveReport",
    "HandoverEvent",
    "HandoverSpan",
    "LapEvent",
    "LateralInfo",
    "Prediction",
    "ResetInfo",
    "ResultRow",
    "RunLog",
    "StepEvents",
    "StepLog",
    "SupervisorSummary",
    "TickLog",
    "TickMetrics",
    "TickOutcome",
    "WallCrash",
]

_F64 = npt.NDArray[np.float64]
_F32 = npt.NDArray[np.float32]
_Bool = npt.NDArray[np.bool_]
Mode = Literal["autonomous", "manual"]


class LateralInfo(TypedDict):
    """``info`` of :meth:`bayesteer.env.LateralEnv.step`."""

    s: float
    """Arc length of the car, m."""
    speed: float
    """Speed over ground, m/s."""
    lateral: float
    """Offset from the centreline, m (+ left)."""
    time: float
    """Simulated time since the reset, s."""
    laps: int
    """Completed laps."""
    off_track: bool
    """The car is off the main track."""
    crash: bool
    """A wall contact began during the step."""


class ResetInfo(TypedDict):
    """``info`` of :meth:`bayesteer.env.LateralEnv.reset`."""

    s: float
    """Arc length of the car's projection, m."""
    start_s: float
    """The start arc length asked for, m."""
    offset: float
    """The start offset, m (+ left)."""


class WallCrash(TypedDict):
    """A wall contact of :class:`bayesteer.World`."""

    s: float
    speed: float
    time: float
    left: bool


class LapEvent(TypedDict):
    """A completed lap."""

    number: int
    time: float
    distance: float


class StepEvents(TypedDict):
    """What happened during :meth:`bayesteer.World.step`."""

    crash: WallCrash | None
    touching_wall: bool
    off_track: bool
    left_track: bool
    lap: LapEvent | None
    crossed_line: bool
    reached_end: bool


class StepLog(TypedDict):
    """Per-step arrays of :meth:`bayesteer.World.step_many`."""

    s: _F64
    lateral: _F64
    speed: _F64
    crash: _Bool
    off_track: _Bool
    lap: _Bool


class RunLog(TypedDict):
    """Per-tick arrays of :meth:`bayesteer.Driver.run`."""

    time: _F64
    s: _F64
    lateral: _F64
    speed: _F64
    steer: _F64
    throttle: _F64
    brake: _F64
    crash: _Bool
    off_track: _Bool


class Novelty(TypedDict):
    """How far inputs are from the training scans."""

    mahalanobis: float | _F32
    knn: float | _F32


class Prediction(TypedDict):
    """:meth:`bayesteer.Model.predict`: floats for one input, ``(rows,)``
    arrays (and ``(rows, n)`` samples) for many. ``disagreement`` and
    ``mutual_information`` are ``None`` where the estimator has none;
    ``novelty`` is there when asked for."""

    mean: float | _F32
    std: float | _F32
    samples: _F32
    disagreement: float | _F32 | None
    mutual_information: float | _F32 | None
    novelty: NotRequired[Novelty]


class TickMetrics(TypedDict):
    """The uncertainty of one tick's MC samples."""

    mean: float
    std: float
    cov: float
    cov_saturated: bool
    odd_count: int


HandoverEvent = TypedDict(
    "HandoverEvent",
    {"tick": int, "s": float, "from": Mode, "to": Mode, "reason": dict[str, Any]},
)
"""The wheel changing hands at ``tick``, ``s`` m, ``from`` one mode ``to``
the other, for a ``reason`` (``{"kind": "trigger_held", "ticks": 50}``)."""


class TickOutcome(TypedDict):
    """:meth:`bayesteer.Supervisor.tick`."""

    tick: int
    s: float
    metrics: TickMetrics
    triggered: bool
    ready: bool | None
    mode: Mode
    event: HandoverEvent | None
    odd_total: int


class HandoverSpan(TypedDict):
    """A spell of manual driving."""

    start_tick: int
    start_s: float
    end_tick: int | None
    end_s: float | None
    ticks: int


class SupervisorSummary(TypedDict):
    """:meth:`bayesteer.Supervisor.finish`."""

    trigger: str
    on_ticks: int
    off_ticks: int
    ticks: int
    autonomous_ticks: int
    manual_ticks: int
    triggered_ticks: int
    cov_saturated_ticks: int
    handover_count: int
    handovers: list[HandoverSpan]
    events: list[HandoverEvent]
    final_mode: Mode
    ended_in_manual: bool
    odd_total: int


class CrashInfo(TypedDict):
    """Where a drive crashed."""

    s: float
    speed: float
    time: float


class DriveReport(TypedDict):
    """The report of :func:`bayesteer.drive` (``report.json``)."""

    track: str
    track_length_m: float
    model: str
    model_kind: str
    trigger: str
    on_ticks: int
    off_ticks: int
    samples: int
    safety_driver: str
    cruise_speed: float
    seed: int
    laps_requested: int
    laps_completed: int
    completed: bool
    lap_time: float | None
    crashed: bool
    crash: CrashInfo | None
    timed_out: bool
    off_track_time: float
    distance: float
    time: float
    ticks: int
    handover_count: int
    handovers: list[HandoverSpan]
    autonomy_share_distance: float
    autonomy_share_time: float
    mean_abs_track_pos: float
    max_abs_track_pos: float
    mean_std: float
    max_std: float
    odd_total: int
    safety_fallbacks: int


class TickLog(TypedDict):
    """Per-tick arrays of a drive (:func:`bayesteer.drive`)."""

    tick: npt.NDArray[np.uint64]
    time: _F64
    s: _F64
    x: _F64
    y: _F64
    track_pos: _F64
    speed: _F64
    steer: _F64
    mean: _F64
    std: _F64
    cov: _F64
    odd_count: npt.NDArray[np.uint32]
    odd_total: npt.NDArray[np.uint64]
    triggered: _Bool
    manual: _Bool


class ResultRow(TypedDict):
    """One row of :func:`bayesteer.reproduce` (``results.json``)."""

    track: str
    controller: str
    trigger: str
    completed: bool
    crashed_at_s: float | None
    handovers: int
    autonomy_share: float
    mean_abs_track_pos: float
    mean_std: float
    odd_total: int
    lap_time_s: float | None
    paper: str
    matched: bool | None
    folder: str


class DaggerIteration(TypedDict):
    """One row of :func:`bayesteer.dagger`'s result (``dagger.csv``)."""

    iteration: int
    beta: float
    new_rows: int
    rows: int
    val_loss: float
    laps_completed: int
    laps_requested: int
    mean_abs_track_pos: float
    mean_std: float
    model: str
    dataset: str
