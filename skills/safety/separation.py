"""The protective separation distance of speed and separation monitoring (SSM) as in ISO 10218-1/-2:2025 (formerly ISO/TS 15066).

The protective separation distance

    S_p = S_h + S_r + S_s + C + Z_d + Z_r

is the separation [m] at which a robot moving at tool speed ``v_r`` [m/s] must begin to stop so
that it stands still before a person reaches it:

- ``S_h = K (T_r + T_s)``: the person's travel during the robot's reaction and stopping time,
  at the approach speed ``K`` of ISO 13855 (2.0 m/s; 1.6 m/s when the distance so computed
  exceeds 0.5 m);
- ``S_r = v_r T_r``: the robot's travel during its reaction time;
- ``S_s = v_r T_s / 2``: the robot's stopping distance at constant deceleration over ``T_s``;
- ``C = 8 (d - 14 mm)``: the intrusion distance for a detection resolution ``d`` <= 40 mm;
- ``Z_d``, ``Z_r``: the position uncertainties of the human sensing and of the robot.

Every constant is a named value below with its source (``../shared/REFERENCE.md`` gathers them;
see ``docs/safety.md``).  A simulation certifies nothing: these are design targets and test
oracles.

The monitors that use it are :mod:`skills.safety.monitor` (whole body, with power and force
limiting) and :mod:`skills.safety.tool_monitor` (tool point).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

Vec = NDArray[np.float64]

# --------------------------------------------------------------------------- constants
#: Approach speed of a person [m/s] beyond 0.5 m (ISO 13855, walking speed).
HUMAN_SPEED_FAR = 1.6
#: Approach speed of a person [m/s] within 0.5 m (ISO 13855, hand/arm speed).
HUMAN_SPEED_NEAR = 2.0
#: Distance [m] at which ISO 13855 switches from K = 2.0 to K = 1.6 m/s.
HUMAN_SPEED_SWITCH_DISTANCE = 0.5
#: Distance [m] beyond the switch over which the whole-body monitor's allowed speed takes K from
#: 2.0 down to 1.6 m/s linearly (ISO 13855 takes 1.6 there at once: this is more conservative).
#: With the switch at once the allowed speed fell by up to 40 % within one control period as a
#: robot point came within 0.5 m of the neck, faster than the executor can slow (one sample
#: 9 % above the allowed speed in the heater's grasp-fail run); with the band it is continuous.
HUMAN_SPEED_BAND = 0.05
#: Robot reaction time T_r [s]: detection to start of braking (REFERENCE.md example value).
REACTION_TIME = 0.1
#: Robot stopping time T_s [s]: UR10, stop category 0, full extension, 10 kg payload, with a
#: 1.0 m/s tool-speed limit (UR data; REFERENCE.md).  Used for every tool speed up to 1 m/s,
#: which is conservative below it (UR's time falls by about 50 ms per 0.5 m/s).
STOPPING_TIME = 0.45
#: Detection resolution d [m] of the human sensing (ISO 13855: C = 8 (d - 14 mm) for d <= 40 mm).
DETECTION_RESOLUTION = 0.040
#: Intrusion distance [m] for resolutions above 40 mm (ISO 13855: 850 mm, an arm's reach).
INTRUSION_DISTANCE_COARSE = 0.850
#: Position uncertainty Z_d [m] of the human sensing (REFERENCE.md example value).
HUMAN_POSITION_UNCERTAINTY = 0.05
#: Position uncertainty Z_r [m] of the robot: the UR10 tool-position safety tolerance (20 mm).
ROBOT_POSITION_UNCERTAINTY = 0.02
#: UR10 tool speed limit [m/s] outside the collaborative zone (DESIGN.md, UR data sheet).
TOOL_SPEED_LIMIT = 1.0
#: Reduced tool speed [m/s] while a person is in the collaborative zone (ISO 10218-2).
REDUCED_TOOL_SPEED = 0.25
#: The monitor commands this fraction of a speed limit, like a controller that plans below
#: "limit - tolerance" and stops on the limit itself (UR practice, REFERENCE.md).
SPEED_PLANNING_FRACTION = 0.96
#: Tool speed [m/s] below which the robot counts as standing still.
STANDSTILL_SPEED = 1e-3
#: Extra separation [m] required to resume after a protective stop (hysteresis).
RESUME_HYSTERESIS = 0.10
#: Extra distance [m] by which a person must leave the zone before full speed returns.
ZONE_HYSTERESIS = 0.05
#: Control period [s] of the executor that calls the monitor (UR CB3, 125 Hz).
CONTROL_PERIOD = 0.008


def intrusion_distance(resolution: float) -> float:
    """Intrusion distance C [m] for a detection resolution ``resolution`` [m] (ISO 13855):
    ``8 (d - 14 mm)`` for d <= 40 mm (0 below 14 mm), 850 mm beyond."""
    if not math.isfinite(resolution) or resolution <= 0.0:
        raise ValueError(f"detection resolution: expected a positive length [m], got {resolution!r}")
    if resolution > 0.040:
        return INTRUSION_DISTANCE_COARSE
    return max(0.0, 8.0 * (resolution - 0.014))


@dataclass(frozen=True)
class SsmParameters:
    """The constants of the protective separation distance (defaults: the module constants)."""

    human_speed_far: float = HUMAN_SPEED_FAR
    human_speed_near: float = HUMAN_SPEED_NEAR
    human_speed_switch: float = HUMAN_SPEED_SWITCH_DISTANCE
    human_speed_band: float = HUMAN_SPEED_BAND
    reaction_time: float = REACTION_TIME
    stopping_time: float = STOPPING_TIME
    detection_resolution: float = DETECTION_RESOLUTION
    human_uncertainty: float = HUMAN_POSITION_UNCERTAINTY
    robot_uncertainty: float = ROBOT_POSITION_UNCERTAINTY
    tool_speed_limit: float = TOOL_SPEED_LIMIT
    reduced_tool_speed: float = REDUCED_TOOL_SPEED

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ValueError(f"SsmParameters.{f.name}: expected a finite value >= 0, got {value!r}")
        if self.reduced_tool_speed > self.tool_speed_limit:
            raise ValueError(
                f"SsmParameters.reduced_tool_speed: {self.reduced_tool_speed} m/s exceeds the "
                f"tool speed limit {self.tool_speed_limit} m/s"
            )

    @property
    def intrusion(self) -> float:
        """C [m]."""
        return intrusion_distance(self.detection_resolution)


@dataclass(frozen=True)
class ProtectiveDistance:
    """The terms of S_p [m] at one robot speed, and the approach speed K [m/s] used."""

    human: float
    robot_reaction: float
    robot_stopping: float
    intrusion: float
    human_uncertainty: float
    robot_uncertainty: float
    human_speed: float

    @property
    def total(self) -> float:
        """S_p [m]."""
        return (
            self.human
            + self.robot_reaction
            + self.robot_stopping
            + self.intrusion
            + self.human_uncertainty
            + self.robot_uncertainty
        )


def protective_separation_distance(
    robot_speed: float, params: SsmParameters | None = None
) -> ProtectiveDistance:
    """S_p and its terms for a robot moving at ``robot_speed`` [m/s] towards the person.

    ISO 13855's rule for K: compute with 2.0 m/s; if that exceeds 0.5 m, use 1.6 m/s (but not
    less than 0.5 m in total).
    """
    p = params or SsmParameters()
    if not math.isfinite(robot_speed) or robot_speed < 0:
        raise ValueError(f"robot_speed: expected a finite speed >= 0 [m/s], got {robot_speed!r}")
    t_stop = p.reaction_time + p.stopping_time

    def terms(k: float) -> ProtectiveDistance:
        return ProtectiveDistance(
            human=k * t_stop,
            robot_reaction=robot_speed * p.reaction_time,
            robot_stopping=0.5 * robot_speed * p.stopping_time,
            intrusion=p.intrusion,
            human_uncertainty=p.human_uncertainty,
            robot_uncertainty=p.robot_uncertainty,
            human_speed=k,
        )

    near = terms(p.human_speed_near)
    if near.total <= p.human_speed_switch:
        return near
    far = terms(p.human_speed_far)
    if far.total < p.human_speed_switch:  # the 0.5 m floor of ISO 13855
        return replace(far, human=far.human + p.human_speed_switch - far.total)
    return far


@dataclass(frozen=True)
class BrakingModel:
    """How fast the executor brings the tool to rest once the monitor asks for it.

    A stop (or slow-down) from tool speed ``v`` [m/s] is assumed to begin after ``latency`` [s]
    and then decelerate at no less than ``deceleration`` [m/s^2]: it takes at most
    ``latency + v / deceleration`` and covers at most ``v latency + v^2 / (2 deceleration)``.
    For a jerk-limited re-timing with tool acceleration ``a`` and jerk ``j`` use
    :meth:`from_limits`.
    """

    latency: float = REACTION_TIME
    deceleration: float = 2.5

    def __post_init__(self) -> None:
        if not (math.isfinite(self.latency) and self.latency >= 0):
            raise ValueError(f"BrakingModel.latency: expected a time >= 0 [s], got {self.latency!r}")
        if not (math.isfinite(self.deceleration) and self.deceleration > 0):
            raise ValueError(
                f"BrakingModel.deceleration: expected > 0 [m/s^2], got {self.deceleration!r}"
            )

    @classmethod
    def from_limits(cls, acceleration: float, jerk: float, control_period: float = CONTROL_PERIOD) -> BrakingModel:
        """Bound for a jerk-limited re-timing: one control period, plus ``2 a / j`` [s] to turn a
        full acceleration ``a`` [m/s^2] into a full deceleration at jerk ``j`` [m/s^3]."""
        return cls(latency=control_period + 2.0 * acceleration / jerk, deceleration=acceleration)

    @classmethod
    def for_time_scaling(
        cls,
        scale_rate: float,
        scale_jerk: float,
        peak_tool_speed: float,
        control_period: float = CONTROL_PERIOD,
    ) -> BrakingModel:
        """Bound for an executor that brakes by re-timing the path: its time scale falls at
        most ``scale_rate`` [1/s] with jerk ``scale_jerk`` [1/s^2], and the tool speed is the
        scale times the trajectory's planned speed, at most ``peak_tool_speed`` [m/s]."""
        peak = max(float(peak_tool_speed), 1e-3)
        return cls.from_limits(scale_rate * peak, scale_jerk * peak, control_period)

    def stopping_distance(self, speed: float) -> float:
        """Upper bound [m] on the tool travel while stopping from ``speed`` [m/s]."""
        return speed * self.latency + speed * speed / (2.0 * self.deceleration)

    def stopping_time(self, speed: float) -> float:
        """Upper bound [s] on the time to stop from ``speed`` [m/s]."""
        return self.latency + speed / self.deceleration


@dataclass(frozen=True)
class CollaborativeZone:
    """An axis-aligned box [m] in the world frame in which humans and the robot share work."""

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    name: str = "collaborative zone"

    def __post_init__(self) -> None:
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        if lo.shape != (3,) or hi.shape != (3,) or not np.all(np.isfinite(lo) & np.isfinite(hi)):
            raise ValueError(f"{self.name}: expected lower and upper corners of 3 finite numbers [m]")
        if np.any(hi < lo):
            raise ValueError(f"{self.name}: upper corner {self.upper} below lower corner {self.lower}")

    def distance(self, point: ArrayLike) -> float:
        """Distance [m] from ``point`` to the box (0 inside)."""
        p = np.asarray(point, dtype=float)
        gap = np.maximum(np.asarray(self.lower) - p, 0.0) + np.maximum(p - np.asarray(self.upper), 0.0)
        return float(np.linalg.norm(gap))

    def contains(self, point: ArrayLike) -> bool:
        """True if ``point`` lies in the box."""
        return self.distance(point) == 0.0


def cell_braking(control_period: float = CONTROL_PERIOD) -> Callable[[float], BrakingModel]:
    """The braking bound of the cell's executor (:class:`skills.motion.online.TimeScaler`):
    a time scale that falls at most ``SCALE_RATE_LIMIT`` with jerk ``SCALE_JERK_LIMIT``, as a
    function of the running trajectory's planned peak tool speed [m/s]."""
    from skills.motion.online import SCALE_JERK_LIMIT, SCALE_RATE_LIMIT

    def braking(peak_tool_speed: float) -> BrakingModel:
        return BrakingModel.for_time_scaling(
            SCALE_RATE_LIMIT, SCALE_JERK_LIMIT, peak_tool_speed, control_period
        )

    return braking



__all__ = [
    "BrakingModel",
    "CollaborativeZone",
    "ProtectiveDistance",
    "SsmParameters",
    "cell_braking",
    "intrusion_distance",
    "protective_separation_distance",
]
