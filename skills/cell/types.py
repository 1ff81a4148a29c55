"""What the simulated cell reads of a knowledge model, its hooks (robot state, monitors,
actors) and the results of its motions."""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass, field
from typing import Any, Protocol, TypeVar, runtime_checkable

import numpy as np
from numpy.typing import NDArray


# ----------------------------------------------------------------------------- knowledge duck types
class PartTypeLike(Protocol):
    name: str
    size: tuple[float, float, float]
    mass: float
    color: tuple[float, float, float, float]
    mesh: str | None


class LocationLike(Protocol):
    name: str
    kind: str
    position: tuple[float, float, float] | None


class ModelLike(Protocol):
    """What the cell reads of a knowledge model (``knowledge.model.Model`` fits)."""

    @property
    def parts(self) -> Any: ...  # Mapping[str, PartTypeLike]
    @property
    def locations(self) -> Any: ...  # Mapping[str, LocationLike]
    @property
    def affordances(self) -> Any: ...  # Mapping[str, Mapping[str, frozenset[str]]]
    @property
    def initial_objects(self) -> Any: ...  # tuple[tuple[str, str], ...]


# ----------------------------------------------------------------------------- hooks
@dataclass(frozen=True)
class RobotState:
    """The robot as measured at one control period.

    Attributes:
        sim_time_s: simulation time [s].
        q: joint positions [rad]; dq: joint velocities [rad/s].
        tool_position: TCP position in the cell frame [m].
        tool_velocity: TCP linear velocity [m/s]; tool_speed: its norm [m/s].
        planned_peak_tool_speed: peak TCP speed of the running trajectory as planned [m/s]
            (0 when idle): a monitor that wants speed v returns scale v / this.
        speed_scale: the scale applied in the previous period.
        planned_dq: the running trajectory's planned joint velocities dq/dtau at scale 1
            [rad/s], (k, 6) at k instants over the next part of it, now first (zeros when
            idle): robot point speeds scale with them.
        braking_rate: the rate [1/s] at which the executor's time scale is sure to fall if a
            stop is commanded now (:meth:`skills.motion.online.TimeScaler.braking_rate`; None
            when not given: a monitor then takes its own constant); braking_rate_ahead: the
            least such rate over the rest of the move (what a monitor steers by).
    """

    sim_time_s: float
    q: NDArray[np.float64]
    dq: NDArray[np.float64]
    tool_position: NDArray[np.float64]
    tool_velocity: NDArray[np.float64]
    tool_speed: float
    planned_peak_tool_speed: float = 0.0
    speed_scale: float = 1.0
    planned_dq: NDArray[np.float64] = field(default_factory=lambda: np.zeros((1, 6)))
    braking_rate: float | None = None
    braking_rate_ahead: float | None = None


@runtime_checkable
class Monitor(Protocol):
    """Called once per control period; returns a speed scale in [0, 1] (0 = protective stop).

    May expose ``separation_m`` (float | None) [m] and ``human_in_zone`` (bool | None),
    read by the executor right after each call.
    """

    def __call__(self, sim_time_s: float, state: RobotState) -> float: ...


@runtime_checkable
class Actor(Protocol):
    """Stepped once per control period, before the physics steps (e.g. the simulated human)."""

    def step(self, sim_time_s: float, period_s: float) -> None: ...


@dataclass(frozen=True)
class ExecutionReport:
    """What one executed trajectory did.

    Attributes:
        planner: the trajectory's planner.
        planned_duration_s: duration as planned [s].
        duration_s: executed duration (longer when slowed or stopped) [s].
        peak_velocity_ratio: max |dq_cmd| / v_max over commands and joints.
        peak_acceleration_ratio: max |ddq_cmd| / a_max.
        peak_tool_speed: max commanded TCP speed [m/s] (what the verifier bounds).
        peak_measured_tool_speed: max measured TCP speed [m/s] (includes tracking overshoot).
        max_tracking_error_rad: max |q_measured - q_cmd| [rad].
        max_tool_tracking_error_m: max TCP position error [m].
        min_speed_scale: smallest speed scale applied.
        min_separation: smallest separation a monitor reported [m] (None without a human).
        human_in_zone: whether any monitor reported a human in the zone (None without one).
        start_s / end_s: simulated time at its start and end [s].
        safety: the summary of a monitor with ``trajectory_summary()`` (None without one).
        tool_speed_cap: the tool speed [m/s] the move was planned at when a forecast of the
            speed safety allows capped it (None: the cell's limit).
        allowed_duration_s: how long the move would have taken at exactly the speed scale the
            monitors allowed in each control period [s] (:func:`allowed_period`), at least the
            planned duration: the move's time-optimal duration under the limits that applied.
    """

    planner: str
    planned_duration_s: float
    duration_s: float
    peak_velocity_ratio: float
    peak_acceleration_ratio: float
    peak_tool_speed: float
    peak_measured_tool_speed: float
    max_tracking_error_rad: float
    max_tool_tracking_error_m: float
    min_speed_scale: float
    min_separation: float | None = None
    human_in_zone: bool | None = None
    start_s: float = 0.0
    end_s: float = 0.0
    safety: dict[str, Any] | None = None
    tool_speed_cap: float | None = None
    allowed_duration_s: float | None = None


def allowed_period(advance_s: float, allowed_scale: float, period_s: float) -> float:
    """The time [s] a control period counts in a move's duration under the limits that applied.

    Its advance in trajectory time ``advance_s`` [s] divided by the speed scale the monitors
    allowed in it, as if the robot had run at exactly that scale (without the executor's lag in
    speeding up), but never more than the period ``period_s`` itself, which is what counts where
    the executor ran faster than allowed (still braking from a higher scale); a period in which
    the monitors allowed no motion counts in full (a stop that applied), one with no advance
    under an allowed scale above 0 not at all (the executor's lag).
    """
    if allowed_scale <= 0.0:
        return period_s
    if advance_s <= 0.0:
        return 0.0
    return advance_s / max(allowed_scale, advance_s / period_s)


@dataclass(frozen=True)
class GraspResult:
    """Outcome of closing the gripper on a part.

    Attributes:
        ok: the part is between both closed fingers (and is now carried).
        part: the part aimed at.
        gap_m: finger gap after closing [m].
        expected_gap_m: the part's width along the finger axis [m].
        left_contact / right_contact: each finger touches the part.
        reason: why it failed ("" when ok).
    """

    ok: bool
    part: str
    gap_m: float
    expected_gap_m: float
    left_contact: bool
    right_contact: bool
    reason: str = ""


@dataclass(frozen=True)
class PickPlaceResult:
    """Outcome of a pick or place with every executed trajectory's report."""

    ok: bool
    part: str
    reason: str
    grasp: GraspResult | None
    reports: tuple[ExecutionReport, ...] = field(default_factory=tuple)


T = TypeVar("T")
#: A motion as a generator: yields once per control period, returns its result.
Steps = Generator[None, None, T]
