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
    "AnimateSummary",
    "Calibration",
    "ControllerSettings",
    "CrashInfo",
    "DriveReport",
    "EstimatorCalibration",
    "HandoverEvent",
    "LapEvent",
    "LateralInfo",
    "ManualSpell",
    "Prediction",
    "Rate",
    "ResetInfo",
    "ResultRow",
    "RunLog",
    "StepEvents",
    "StepLog",
    "StudyRow",
    "SupervisorSummary",
    "SweepCurve",
    "TakeoverDriver",
    "TakeoverSummary",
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
    speed_mps: float
    """Speed over ground, m/s."""
    lateral_m: float
    """Offset from the centreline, m (+ left)."""
    time_s: float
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
    offset_m: float
    """The start offset, m (+ left)."""


class WallCrash(TypedDict):
    """A wall contact of :class:`bayesteer.World`: arc length ``s`` (m),
    speed just before (m/s), simulated time (s), which wall."""

    s: float
    speed_mps: float
    time_s: float
    left: bool


class LapEvent(TypedDict):
    """A completed lap: its number, lap time (s) and path length (m)."""

    number: int
    time_s: float
    distance_m: float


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
    lateral_m: _F64
    speed_mps: _F64
    crash: _Bool
    off_track: _Bool
    lap: _Bool


class RunLog(TypedDict):
    """Per-tick arrays of :meth:`bayesteer.Driver.run`."""

    time_s: _F64
    s: _F64
    lateral_m: _F64
    speed_mps: _F64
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


class ManualSpell(TypedDict):
    """A spell of manual driving: the safety driver at the wheel from a
    handover to the network's return (``end_*`` ``None`` when the run ended
    in it), for a ``reason`` as in :class:`HandoverEvent`."""

    start_tick: int
    start_s: float
    end_tick: int | None
    end_s: float | None
    ticks: int
    reason: dict[str, Any]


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
    handovers: list[ManualSpell]
    events: list[HandoverEvent]
    final_mode: Mode
    ended_in_manual: bool
    odd_total: int


class CrashInfo(TypedDict):
    """Where a drive crashed: arc length ``s`` (m), speed (m/s), time (s)."""

    s: float
    speed_mps: float
    time_s: float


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
    takeover: bool
    cruise_speed_mps: float
    seed: int
    laps_requested: int
    laps_completed: int
    completed: bool
    lap_time_s: float | None
    crashed: bool
    crash: CrashInfo | None
    timed_out: bool
    off_track_time_s: float
    distance_m: float
    time_s: float
    ticks: int
    handover_count: int
    handovers: list[ManualSpell]
    autonomy_share_distance: float
    autonomy_share_time: float
    mean_abs_track_pos: float
    max_abs_track_pos: float
    mean_std: float
    max_std: float
    odd_total: int
    safety_fallbacks: int
    # takeovers whose first plan would have left the track, so the MPC drove
    # a fixed steer first
    safety_first_responses: int
    cov_saturated_ticks: int
    # the network alone (trigger never, unreadable_scan "hold"): ticks whose
    # impossible scan made it hold its last command
    held_command_ticks: NotRequired[int]


class TickLog(TypedDict):
    """Per-tick arrays of a drive (:func:`bayesteer.drive`)."""

    tick: npt.NDArray[np.uint64]
    time_s: _F64
    s: _F64
    x: _F64
    y: _F64
    track_pos: _F64
    speed_mps: _F64
    steer: _F64
    mean: _F64
    std: _F64
    cov: _F64
    #: the failure predictor's probability (NaN unless a ``risk`` trigger)
    risk: _F64
    #: the ensemble's disagreement (NaN for the other kinds)
    disagreement: _F64
    #: the BNN's mutual information, nats (NaN for the other kinds)
    mutual_information: _F64
    #: input novelty (NaN unless the drive asked for ``novelty=True``)
    novelty_mahalanobis: _F64
    novelty_knn: _F64
    odd_count: npt.NDArray[np.uint32]
    odd_total: npt.NDArray[np.uint64]
    triggered: _Bool
    manual: _Bool
    #: the MPC's PID fallback steered (its solve failed)
    safety_fallback: _Bool
    #: the MPC's first response steered (a fixed steer after a takeover)
    safety_first_response: _Bool


class ResultRow(TypedDict):
    """One row of :func:`bayesteer.reproduce` (``results.json``)."""

    track: str
    controller: str
    trigger: str
    trigger_planned: str
    model_file: str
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


class EstimatorCalibration(TypedDict):
    """One estimator's entry of a :class:`Calibration`."""

    estimator: Literal["mc", "moments"]
    samples: int
    sorted: list[float]


class Calibration(TypedDict):
    """``Model.metadata["calibration"]``: the std the supervisor compares,
    sorted, on the validation split, per estimator; what ``calibrated[:ALPHA]``
    triggers read (``None`` for a DNN and for files written before it)."""

    signal: str
    val_rows: int
    seed: int
    estimators: list[EstimatorCalibration]


class ControllerSettings(TypedDict):
    """What a named controller sets in a drive
    (:func:`bayesteer.recommended_controller`)."""

    estimator: Literal["mc", "moments"]
    trigger: str
    on_ticks: int
    off_ticks: int
    hand_back: str
    min_manual_ticks: int
    safety: Literal["pid", "mpc"]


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


class Rate(TypedDict):
    """A rate with its 95 % Wilson interval: ``k`` of ``n``."""

    rate: float
    lo: float
    hi: float
    k: int
    n: int


class SweepCurve(TypedDict):
    """A trigger family swept offline over its threshold (one point each)."""

    threshold: _F64
    crash_rate: _F64
    autonomy_share: _F64


class StudyRow(TypedDict):
    """One row of :func:`bayesteer.study` (``results.json``'s table): a
    controller under a scenario, over the tracks of one grid and the
    repeats."""

    grid: Literal["validation", "test"]
    scenario: str
    controller: str
    drives: int
    crash: Rate | None
    off_track: Rate | None
    laps_mean: float
    autonomy_share: float
    handovers_per_km: float
    recall: Rate | None
    recall_recent: Rate | None
    lead_median_s: float | None
    lead_p10_s: float | None
    unneeded_handovers_per_km: float | None
    detected: Rate | None
    detection_median_s: float | None
    detection_max_s: float | None
    curves: NotRequired[dict[str, SweepCurve]]


class TakeoverDriver(TypedDict):
    """One safety driver's figures in :class:`TakeoverSummary`."""

    driver: Literal["mpc", "pid"]
    states: int
    recovered: int
    recovered_fraction: float
    recovered_network_states: int
    network_states: int
    fallbacks: int
    first_responses: int
    failed_states: list[int]
    beyond_grip_states: int
    recovered_within_grip: int
    recovered_within_grip_fraction: float
    failed_recoverable: NotRequired[int]


class AnimateSummary(TypedDict):
    """:func:`bayesteer.animate`'s result: the GIF written, its frames and
    size, the drive time animated, and how the log is cut off (``None``
    for a complete log)."""

    out: str
    frames: int
    width: int
    height: int
    bytes: int
    window_s: tuple[float, float]
    truncated: str | None


class TakeoverSummary(TypedDict):
    """:func:`bayesteer.takeover_check`'s result (``summary.json``): the
    first driver's ``states``, ``recovered`` and ``recovered_fraction``,
    and every driver's figures in ``drivers``."""

    track: str
    model: str
    cruise_mph: float
    horizon_s: float
    friction_scale: float
    network_distance_m: float
    network_crashed: bool
    network_completed: bool
    states: int
    recovered: int
    recovered_fraction: float
    drivers: list[TakeoverDriver]
