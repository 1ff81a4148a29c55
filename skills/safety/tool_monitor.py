"""The tool-point speed and separation monitor (:class:`SpeedSeparationMonitor`): SSM between
the tracked points of people and the robot's tool (and any further points it is given).

The whole-body monitor of the cell is :mod:`skills.safety.monitor`; this one stays for
point-robot studies and its tests.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields, is_dataclass, replace
from typing import Any, Protocol

import numpy as np

from skills.safety.separation import (
    CONTROL_PERIOD,
    RESUME_HYSTERESIS,
    SPEED_PLANNING_FRACTION,
    STANDSTILL_SPEED,
    ZONE_HYSTERESIS,
    BrakingModel,
    CollaborativeZone,
    SsmParameters,
    Vec,
    protective_separation_distance,
)
from skills.safety.summary import SafetyReport, SafetySample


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
        self.allowed_speed = SPEED_PLANNING_FRACTION * self.params.tool_speed_limit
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
        #: The tool speed [m/s] allowed at the last call.
        self.allowed_speed = allowed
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


__all__ = ["HumanSource", "RobotView", "SpeedSeparationMonitor", "robot_view"]
