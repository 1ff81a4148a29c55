"""Speed and separation monitoring (SSM) as in ISO 10218-1/-2:2025 (formerly ISO/TS 15066).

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

:class:`SpeedSeparationMonitor` is a *monitor* for the cell's executor: called once per control
period with the simulated time and the robot's state, it returns a speed scale in [0, 1] (1 full
speed, 0 protective stop), which the executor applies by re-timing the rest of the motion online
(ruckig), and it keeps each trajectory's minimum separation and whether a human was in the
collaborative zone.  It looks ahead by the executor's own braking (:class:`BrakingModel`), so
that the robot stands still *before* the separation falls below ``S_p``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields, is_dataclass, replace
from typing import Any, Protocol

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


class HumanSource(Protocol):
    """Anything that tells where a human's tracked points are (a :class:`SimulatedHuman`)."""

    def points(self) -> Mapping[str, Vec]: ...


@dataclass(frozen=True)
class RobotView:
    """What the monitor reads from the executor's robot state: the tool position [m], the tool
    speed [m/s], further robot points [m] to keep away from people, and the peak tool speed
    [m/s] of the running trajectory at scale 1 (None: assume the tool speed limit)."""

    tool_position: Vec
    tool_speed: float
    points: tuple[Vec, ...] = ()
    nominal_tool_speed: float | None = None


_POSITION_NAMES = ("tool_position", "p_tool", "tool_pos", "tcp_position", "position")
_SPEED_NAMES = ("tool_speed", "tcp_speed", "speed")
_VELOCITY_NAMES = ("tool_velocity", "v_tool", "tcp_velocity")
_POINTS_NAMES = ("robot_points", "link_positions", "points")
_NOMINAL_NAMES = ("planned_peak_tool_speed", "nominal_tool_speed", "peak_tool_speed")


def robot_view(state: Any) -> RobotView:
    """Read a :class:`RobotView` from the executor's robot state (an object or a mapping that
    has a tool position and a tool speed or velocity under one of the usual names)."""
    if isinstance(state, RobotView):
        return state

    def get(names: Sequence[str]) -> Any:
        for n in names:
            if isinstance(state, Mapping) and n in state:
                return state[n]
            if not isinstance(state, Mapping) and getattr(state, n, None) is not None:
                return getattr(state, n)
        return None

    pos = get(_POSITION_NAMES)
    if pos is None:
        raise TypeError(
            f"robot state {type(state).__name__}: no tool position (looked for {', '.join(_POSITION_NAMES)})"
        )
    speed = get(_SPEED_NAMES)
    if speed is None:
        vel = get(_VELOCITY_NAMES)
        if vel is None:
            raise TypeError(
                f"robot state {type(state).__name__}: no tool speed or velocity (looked for "
                f"{', '.join(_SPEED_NAMES + _VELOCITY_NAMES)})"
            )
        speed = float(np.linalg.norm(np.asarray(vel, dtype=float)[:3]))
    pts = get(_POINTS_NAMES)
    nominal = get(_NOMINAL_NAMES)
    return RobotView(
        tool_position=np.asarray(pos, dtype=float).reshape(3),
        tool_speed=float(speed),
        points=tuple(np.asarray(p, dtype=float).reshape(3) for p in (pts or ())),
        nominal_tool_speed=None if nominal is None else float(nominal),
    )


@dataclass(frozen=True)
class SafetySample:
    """One control period as the monitor saw it: time [s], separation [m], S_p at the current
    tool speed [m], tool speed [m/s], commanded scale, allowed tool speed [m/s], whether a human
    was in the zone, and the mode (``free``, ``reduced``, ``slowing``, ``stopped``)."""

    t: float
    separation: float
    protective_distance: float
    tool_speed: float
    scale: float
    allowed_speed: float
    human_in_zone: bool
    mode: str


@dataclass(frozen=True)
class SafetyReport:
    """Safety figures of one trajectory (or of everything since :meth:`start_trajectory`).

    ``min_separation`` [m] (inf without a human); ``human_in_zone``: a human point was in the
    collaborative zone at some sample; ``min_margin`` [m]: the least ``separation - S_p`` while
    the robot moved (inf if it never moved); ``violations``: samples with the robot moving and
    the separation below S_p; ``peak_speed_in_zone`` [m/s]: the largest tool speed with a human
    in the zone; ``protective_stops``: how often the monitor commanded a stop; ``time_stopped``
    [s] in protective stop; ``samples``: control periods seen.
    """

    min_separation: float = math.inf
    human_in_zone: bool = False
    min_margin: float = math.inf
    violations: int = 0
    peak_speed_in_zone: float = 0.0
    protective_stops: int = 0
    time_stopped: float = 0.0
    samples: int = 0


class SpeedSeparationMonitor:
    """Speed and separation monitor for the executor's monitor hook.

    ``humans`` are the people to watch (objects with ``points()``, e.g. a
    :class:`skills.human.SimulatedHuman`, or callables returning such points); ``zone`` the
    collaborative zone (None: no reduced-speed zone); ``braking`` the executor's braking bound;
    ``control_period`` [s] the period at which the monitor is called.  ``sensing_noise`` [m]
    (standard deviation per axis, drawn from ``rng``) perturbs the human points the monitor
    sees; it must stay well within ``params.human_uncertainty``.

    Each call ``monitor(t, robot_state)`` returns the speed scale.  The allowed tool speed is
    the least of three:

    1. separation: the largest ``v`` for which ``S_p(v)`` plus the separation the person and the
       robot can close while the executor brakes from ``v`` stays within the measured
       separation -- so the robot is at rest before the separation falls below S_p; zero (a
       protective stop) below that, and no resume before the separation exceeds the stop
       threshold by :data:`RESUME_HYSTERESIS`;
    2. zone: 96 % of 0.25 m/s with a person in the zone; outside, the speed from which the
       robot can still brake to that before a person at approach speed K could enter;
    3. the tool speed limit (96 % of 1 m/s).

    The scale is the allowed speed over the trajectory's nominal peak tool speed (over the tool
    speed limit if the state does not say), clipped to [0, 1].
    """

    def __init__(
        self,
        humans: Sequence[HumanSource | Callable[[], Mapping[str, Vec]]] | HumanSource,
        zone: CollaborativeZone | None = None,
        *,
        params: SsmParameters | None = None,
        braking: BrakingModel | Callable[[float], BrakingModel] | None = None,
        control_period: float = CONTROL_PERIOD,
        resume_hysteresis: float = RESUME_HYSTERESIS,
        zone_hysteresis: float = ZONE_HYSTERESIS,
        sensing_noise: float = 0.0,
        rng: np.random.Generator | None = None,
        record: bool = False,
    ) -> None:
        self.humans = list(humans) if isinstance(humans, Sequence) else [humans]
        self.zone = zone
        self.params = params or SsmParameters()
        #: The executor's braking bound, or a function of the running trajectory's planned
        #: peak tool speed [m/s] that gives it (see :func:`cell_braking`).
        self.braking_source = braking or BrakingModel()
        self.braking = self._braking_for(None)
        self.control_period = float(control_period)
        self.resume_hysteresis = float(resume_hysteresis)
        self.zone_hysteresis = float(zone_hysteresis)
        if sensing_noise > 0 and rng is None:
            raise ValueError("sensing_noise needs a seeded rng")
        if sensing_noise > self.params.human_uncertainty / 3.0:
            raise ValueError(
                f"sensing_noise {sensing_noise} m: must be at most a third of the human position "
                f"uncertainty Z_d = {self.params.human_uncertainty} m"
            )
        self.sensing_noise = float(sensing_noise)
        self.rng = rng
        self.record = record
        self.samples: list[SafetySample] = []
        self._stopped = False
        self._in_zone = False
        #: Separation [m] at the last call (inf without a human).
        self.separation = math.inf
        #: Whether a human point was in the collaborative zone at the last call.
        self.human_in_zone = False
        self.scale = 1.0
        self.mode = "free"
        self._report = SafetyReport()
        self._last_t: float | None = None
        sp0 = protective_separation_distance(0.0, self.params)
        self._k = sp0.human_speed
        self._sp0 = sp0.total

    def _braking_for(self, peak_tool_speed: float | None) -> BrakingModel:
        src = self.braking_source
        if isinstance(src, BrakingModel):
            return src
        peak = peak_tool_speed if peak_tool_speed and peak_tool_speed > 0 else self.params.tool_speed_limit
        return src(peak)

    @property
    def stop_distance(self) -> float:
        """Separation [m] below which the robot must be stopping (with the current braking
        bound): S_p(0) plus what a person closes during the executor's latency and one
        control period."""
        return self._sp0 + self._k * (self.braking.latency + self.control_period)

    # ------------------------------------------------------------------ maths
    def required_separation(self, speed: float) -> float:
        """Separation [m] needed to keep moving at tool speed ``speed`` [m/s]: S_p(speed) plus
        what the person (at K) and the robot close while the executor brakes from it, plus one
        control period."""
        lam = self.braking.latency + self.control_period
        sp = protective_separation_distance(speed, self.params).total
        return sp + self._k * (lam + speed / self.braking.deceleration) + speed * lam + (
            speed * speed / (2.0 * self.braking.deceleration)
        )

    def speed_for_separation(self, separation: float) -> float:
        """The largest tool speed [m/s] whose :meth:`required_separation` fits in
        ``separation`` [m] (0 when even standing still needs more)."""
        p = self.params
        a = self.braking.deceleration
        lam = self.braking.latency + self.control_period
        if separation <= self.stop_distance:
            return 0.0
        # required(v) = stop_distance + b v + v^2 / (2a): solve for v.
        b = p.reaction_time + 0.5 * p.stopping_time + self._k / a + lam
        c2 = 1.0 / (2.0 * a)
        disc = b * b + 4.0 * c2 * (separation - self.stop_distance)
        return (-b + math.sqrt(disc)) / (2.0 * c2)

    def speed_for_zone(self, zone_distance: float) -> float:
        """Largest tool speed [m/s] when the nearest person is ``zone_distance`` [m] outside
        the collaborative zone (0: inside)."""
        p = self.params
        reduced = SPEED_PLANNING_FRACTION * p.reduced_tool_speed
        if zone_distance <= 0.0:
            return reduced
        lam = self.braking.latency + self.control_period
        spare = zone_distance / self._k - lam
        return reduced + self.braking.deceleration * max(0.0, spare)

    # ------------------------------------------------------------------ hook
    def human_points(self) -> list[Vec]:
        """The watched human points [m] as the monitor sees them (with sensing noise)."""
        pts: list[Vec] = []
        for h in self.humans:
            got = h() if callable(h) and not hasattr(h, "points") else h.points()  # type: ignore[union-attr]
            for p in got.values():
                q = np.asarray(p, dtype=float)
                if self.sensing_noise > 0 and self.rng is not None:
                    q = q + self.rng.normal(0.0, self.sensing_noise, 3)
                pts.append(q)
        return pts

    def __call__(self, t: float, robot_state: Any) -> float:
        """One control period at simulated time ``t`` [s]: the speed scale in [0, 1]."""
        robot = robot_view(robot_state)
        self.braking = self._braking_for(robot.nominal_tool_speed)
        humans = self.human_points()
        robot_pts = [robot.tool_position, *robot.points]
        sep = min(
            (float(np.linalg.norm(h - r)) for h in humans for r in robot_pts), default=math.inf
        )
        in_zone = False
        zone_dist = math.inf
        if self.zone is not None and humans:
            zone_dist = min(self.zone.distance(h) for h in humans)
            in_zone = zone_dist == 0.0
        # Zone hysteresis: once in, count as in until clearly out.
        if self._in_zone and zone_dist <= self.zone_hysteresis:
            zone_dist = 0.0
        self._in_zone = zone_dist == 0.0

        v_sep = self.speed_for_separation(sep)
        if self._stopped and sep < self.stop_distance + self.resume_hysteresis:
            v_sep = 0.0
        started_stop = v_sep == 0.0 and not self._stopped
        self._stopped = v_sep == 0.0
        v_limit = SPEED_PLANNING_FRACTION * self.params.tool_speed_limit
        v_zone = self.speed_for_zone(zone_dist) if self.zone is not None else v_limit
        allowed = min(v_sep, v_zone, v_limit)
        nominal = robot.nominal_tool_speed
        if nominal is None or nominal <= 0.0:
            nominal = self.params.tool_speed_limit
        scale = min(1.0, max(0.0, allowed / nominal))

        if self._stopped:
            mode = "stopped"
        elif v_sep < min(v_zone, v_limit):
            mode = "slowing"
        elif v_zone < v_limit:
            mode = "reduced"
        else:
            mode = "free"
        self.separation, self.scale, self.mode = sep, scale, mode
        self.human_in_zone = in_zone
        self._account(t, robot, sep, in_zone, started_stop)
        if self.record:
            sp = protective_separation_distance(robot.tool_speed, self.params).total
            self.samples.append(SafetySample(t, sep, sp, robot.tool_speed, scale, allowed, in_zone, mode))
        return scale

    update = __call__

    @property
    def separation_m(self) -> float | None:
        """The last separation [m] for the executor's report (None before any human)."""
        return None if math.isinf(self.separation) else self.separation

    def _account(self, t: float, robot: RobotView, sep: float, in_zone: bool, started_stop: bool) -> None:
        r = self._report
        dt = 0.0 if self._last_t is None else max(0.0, t - self._last_t)
        self._last_t = t
        moving = robot.tool_speed > STANDSTILL_SPEED
        margin = r.min_margin
        violations = r.violations
        if moving and math.isfinite(sep):
            m = sep - protective_separation_distance(robot.tool_speed, self.params).total
            margin = min(margin, m)
            violations += int(m < 0.0)
        self._report = SafetyReport(
            min_separation=min(r.min_separation, sep),
            human_in_zone=r.human_in_zone or in_zone,
            min_margin=margin,
            violations=violations,
            peak_speed_in_zone=max(r.peak_speed_in_zone, robot.tool_speed if in_zone else 0.0),
            protective_stops=r.protective_stops + int(started_stop),
            time_stopped=r.time_stopped + (dt if self._stopped else 0.0),
            samples=r.samples + 1,
        )

    # ------------------------------------------------------------------ reports
    def start_trajectory(self) -> None:
        """Begin the figures of a new trajectory (the stop state and hysteresis carry over)."""
        self._report = SafetyReport()
        self._last_t = None

    def report(self) -> SafetyReport:
        """Figures since construction or the last :meth:`start_trajectory`."""
        return self._report

    def annotate(self, trajectory_report: Any) -> Any:
        """``trajectory_report`` with ``min_separation`` and ``human_in_zone`` filled in (a
        dataclass with those fields is replaced; a dict is updated in a copy)."""
        r = self._report
        values = {"min_separation": r.min_separation, "human_in_zone": r.human_in_zone}
        if is_dataclass(trajectory_report) and not isinstance(trajectory_report, type):
            names = {f.name for f in fields(trajectory_report)}
            return replace(trajectory_report, **{k: v for k, v in values.items() if k in names})
        if isinstance(trajectory_report, Mapping):
            return {**trajectory_report, **values}
        raise TypeError(f"cannot annotate a {type(trajectory_report).__name__}")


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
    "cell_braking",
    "BrakingModel",
    "CollaborativeZone",
    "ProtectiveDistance",
    "RobotView",
    "SafetyReport",
    "SafetySample",
    "SpeedSeparationMonitor",
    "SsmParameters",
    "intrusion_distance",
    "protective_separation_distance",
    "robot_view",
]

