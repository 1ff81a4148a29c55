"""The whole-body collaborative monitor: speed and separation monitoring and power and force
limiting combined, per body region, fail-safe, with contacts and an honest per-trajectory
summary.

Each control period the monitor reads a :class:`skills.safety.proximity.Proximity` (the nearest
robot point to every body part, its speeds, whether the part could be clamped) and gives the
executor a speed scale in [0, 1].  For every body part ``i`` at distance ``d_i``:

- **SSM**: ``v_ssm(d_i)``, the largest robot speed ``v`` whose protective separation distance
  with the executor's own braking fits, ``S_p(v) + (K + v) P <= d_i`` with

      S_p(v) = K (T_r + T_s(v)) + v T_r + S_s(v) + C + Z_d + Z_r,
      T_s(v) = L + v / a,   S_s(v) = v L + v^2 / (2 a)   (v up to the planned speed n, a = r n)
      T_s(v) = L + 1 / r,   S_s(v) = v T_s              (beyond it)

  (``L``, ``a``: the executor's braking latency and deceleration, :class:`Ssm`; ``r`` the
  rate at which the executor's time scale is sure to fall, given with each sample
  (``Proximity.braking_rate``, at most 4 /s; :attr:`WholeBodyMonitor.braking`); ``P``
  the control period, so that the next period is covered too; ``K`` by ISO 13855's rule);
- **PFL**: ``v_pfl,i`` from the body-region limits file, ``F / sqrt(mu k)`` with the robot's
  effective mass ``M/2 + payload``, the quasi-static force where the part could be clamped and
  the transient one elsewhere (:mod:`skills.safety.pfl`); 0 for head and neck (keep out);
- **clamping**: where the part could be clamped, also ``v_clamp,i``, a bound on the robot
  point's **approach component** ``v_n`` (its speed into the part; only that can compress
  it): the point stops before it compresses the part beyond ``F_qs / k`` (quasi-static limit
  over the region's spring constant), with the same braking as SSM and the part's own approach
  speed ``v_h`` (:meth:`WholeBodyMonitor.person_speed`: measured from the last sample, ISO
  13855's K without one), whose travel uses up the gap but not the compression:

      v_n (t + T / 2) <= max(d_i - v_h (t + T), 0) + F_qs / k - x_i,   t = T_r + L + P

  (``T = v / a`` the stopping time at the point's measured speed ``v``; ``1 / rate``, and
  ``t + T`` on the left, with ``n`` = 0 or a point faster than ``n``; ``x_i``: the compression
  already driven in, below; 0 out of contact; :meth:`Ssm.approach_limit`).  The scale keeps the
  whole speed within it (``v_n = v``, the closed-form root, :meth:`Ssm.stopping_speed`) two
  periods ahead (``t + 2P``, the root alone: the scale never commands more than ``n``): from
  one sample to the next the right side falls by the period's travel, and at the first contact
  by up to one period's more (the whole period counts as compression); also for a part not
  clamped yet within :data:`CLAMP_ANTICIPATION_M` that approaches at
  :data:`CLAMP_ANTICIPATION_SPEED` or faster.  Without the bound the quasi-static PFL speed
  (lower arm 0.60 m/s) would let the robot drive on into a clamped part once touching it:
  ``k x`` passes 160 N at 4 mm, within one control period at that speed;
- the **allowed speed** of the part is ``max(v_ssm(d_i), v_pfl,i)`` (SSM alone for keep-out
  parts); it applies to the whole speed of the robot point nearest the part, and
  ``v_clamp,i`` to its approach component (:func:`speed_ratio`).  The scale is the least over
  the parts of ``f min(allowed_i, clamping bound ahead) / n_i`` (``n_i``: the planned speed at
  scale 1 of the robot geometry near the part, ``f`` = :data:`SPEED_PLANNING_FRACTION`;
  :meth:`WholeBodyMonitor.scale_speed`), and of the tool speed limit over the tool's planned
  speed; the allowed speed there with the least braking rate over the rest of the move
  (``Proximity.braking_rate_ahead``, :attr:`WholeBodyMonitor.steering`), so that a later
  sample's rate does not leave the speed above its allowed one;
- **quasi-static speed ahead**: a part that is not clamped only because it is beyond the
  clamping check range (``clampable``: by the table or a fixed part) gets the quasi-static PFL
  speed at once when it comes within it; the scale slows its robot point to that speed before
  the part and the point can have closed the gap to the range (:meth:`Ssm.slowing_speed`);
  a part within the range that could come within the clamping gap of a fixed surface or part
  by its own motion before the robot stops (its ``clamp_margin`` closing at the measured rate,
  :func:`skills.safety.anticipation.clamp_ahead`) gets the clamping bound and the quasi-static
  speed for the scale, as if it were clamped (not for the verdict).

Mode of a sample: ``stopped`` (scale 0), ``pfl`` (some part is nearer than SSM allows for the
speed its nearest robot point is given: contact is possible and PFL bounds it),
``ssm_reduced`` (SSM slows the robot below its planned speed), ``free`` otherwise.

Fail-safe: a measurement that raises, is not finite, is stale (taken at another time than the
call's) or lacks a body part gives a protective stop (scale 0, mode ``stopped``, fault counted).

Contacts: a part at distance <= 0 is in contact; its normal force is the body model's: the
transient ``v_approach sqrt(mu k)``, and where the part could be clamped the larger of that and
the spring compression ``k x``, with
``v_approach`` the robot point's speed into the body and ``x`` the compression the robot has
driven into it since the contact began (``v_approach`` integrated by trapezoids over the
contact's periods, the whole period in which it began included; signed, so that a point backing
out of the body releases it, and never below 0; only over the periods in which the part could be
clamped: a free part is pushed along, not compressed): the force the robot exerts.
The person is kinematic, so the physics engine does not measure it; a person closing a hand on a standing robot (a handover) is a contact without force.  A contact above the region's limit
(quasi-static where clamped, transient elsewhere), any contact with a keep-out region, and any
sample with a speed ratio above 1 (:func:`speed_ratio`), is a violation.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import replace
from typing import Any

from skills.safety.anticipation import (
    CLAMP_ANTICIPATION_M,
    CLAMP_ANTICIPATION_SPEED,
    CLAMP_SCALE_AHEAD_PERIODS,
    clamp_ahead,
    surface_speed,
)
from skills.safety.pfl import BodyRegionLimit, effective_robot_mass
from skills.safety.proximity import CLAMP_CHECK_RANGE_M, Proximity, RegionProximity
from skills.safety.separation import (
    CONTROL_PERIOD,
    RESUME_HYSTERESIS,
    SPEED_PLANNING_FRACTION,
    SsmParameters,
)
from skills.safety.ssm_braking import Ssm, human_speed
from skills.safety.verdicts import (
    MODES,
    STANDSTILL_POINT_SPEED,
    RegionVerdict,
    TrajectorySafety,
    speed_ratio,
)

#: A protective stop for a keep-out part (head, neck) holds until the part is
#: ``RESUME_HYSTERESIS`` beyond the protective distance, or for this long [s] and then as soon as
#: SSM allows any speed again (beyond S_p at rest): a robot that stopped just inside S_p with the
#: person still would otherwise never move again (it cannot move away while stopped).
RESUME_HOLD_S = 0.5


Measure = Callable[[float, Any], Proximity]


class WholeBodyMonitor:
    """The cell's safety monitor (see the module doc).

    ``measure(t, robot_state)`` gives the :class:`Proximity` of this control period; ``parts``
    the body parts that must be in it; ``limits`` the body-region limits; ``latency`` and
    ``scale_rate`` the executor's braking (default: that of :class:`skills.motion.online.TimeScaler`, latency one
    period + ``2 rate / jerk``).  ``on_sample(t, proximity, scale, mode, verdicts)`` (optional) is
    called after each sample (the audit file).
    """

    def __init__(self, measure: Measure, parts: Iterable[str], limits: Mapping[str, BodyRegionLimit], *,
                 params: SsmParameters | None = None, latency: float | None = None,
                 scale_rate: float | None = None, control_period: float = CONTROL_PERIOD,
                 on_sample: Callable[..., None] | None = None) -> None:
        self.measure = measure
        self.parts = frozenset(parts)
        self.limits = dict(limits)
        from skills.motion.online import BRAKING_SCALE_JERK_LIMIT, SCALE_RATE_LIMIT

        rate = SCALE_RATE_LIMIT if scale_rate is None else scale_rate
        lat = control_period + 2.0 * rate / BRAKING_SCALE_JERK_LIMIT if latency is None else latency
        self.ssm = Ssm(params or SsmParameters(), lat, rate, control_period)
        #: The braking of the current sample: ``ssm`` with the executor's braking rate of the
        #: sample (``Proximity.braking_rate``, at most ``scale_rate``; ``ssm`` itself without one).
        self.braking = self.ssm
        #: The braking the scale steers by: ``ssm`` with ``Proximity.braking_rate_ahead`` (the
        #: least rate over the rest of the move, at most the sample's; the sample's without one).
        self.steering = self.ssm
        self.control_period = control_period
        self.on_sample = on_sample
        #: The executor starts each move at this monitor's first scale and brakes with the
        #: faster time scale this monitor's braking model assumes.
        self.fast_braking = True
        self.scale = 1.0
        self.mode = "free"
        self.fault: str | None = None
        #: Keep-out parts under a protective stop, with the time it began [s].
        self._stopped: dict[str, float] = {}
        self._compression: dict[str, float] = {}
        #: Each part's time [s], distance [m] and robot approach speed [m/s] at the last sample,
        #: for its own approach speed.
        self._last: dict[str, tuple[float, float, float]] = {}
        #: Each part's approach speed [m/s] at the last sample (signed), for the compression.
        self._approach: dict[str, float] = {}
        #: Each part's time [s] and ``clamp_margin`` [m] at the last sample, for its own approach
        #: speed to the nearest fixed surface (:func:`surface_speed`).
        self._last_margin: dict[str, tuple[float, float]] = {}
        self._traj = TrajectorySafety()
        #: For the executor's report: the last whole-body separation [m] and whether a person
        #: was near enough to slow the robot.
        self.separation_m: float | None = None
        self.human_in_zone: bool | None = None

    # ------------------------------------------------------------------ per trajectory
    def start_trajectory(self) -> None:
        self._traj = TrajectorySafety()

    def trajectory_summary(self) -> dict[str, Any]:
        return self._traj.as_dict()

    # ------------------------------------------------------------------ hook
    def __call__(self, sim_time_s: float, state: Any) -> float:
        t = sim_time_s
        try:
            prox = self.measure(t, state)
            problem = self._check(t, prox)
        except Exception as exc:  # a monitor that fails stops the robot
            prox, problem = None, f"monitor error: {type(exc).__name__}: {exc}"
        if problem is not None or prox is None:
            self.fault = problem
            self.scale, self.mode = 0.0, "stopped"
            self._traj.faults += 1
            self._account(None, "stopped", [])
            if self.on_sample is not None:
                self.on_sample(t, prox, 0.0, "stopped", [], problem)
            return 0.0
        self.fault = None
        scale, mode, verdicts = self._decide(prox)
        self.scale, self.mode = scale, mode
        self._account(prox, mode, verdicts)
        if self.on_sample is not None:
            self.on_sample(t, prox, scale, mode, verdicts, None)
        return scale

    def _check(self, t: float, prox: Proximity) -> str | None:
        if not isinstance(prox, Proximity):
            return f"no proximity measurement (got {type(prox).__name__})"
        if not math.isfinite(prox.time_s) or abs(prox.time_s - t) > 1e-9:
            return f"stale measurement: taken at {prox.time_s!r} s, now {t!r} s"
        seen = {r.part for r in prox.regions}
        missing = sorted(self.parts - seen)
        if missing:
            return f"missing body part(s): {', '.join(missing)}"
        numbers = [prox.payload_kg, prox.tool_nominal_speed, prox.tool_speed]
        for rate in (prox.braking_rate, prox.braking_rate_ahead):
            if rate is not None:
                numbers.append(rate)
                if math.isfinite(rate) and not rate > 0.0:
                    return f"the executor gives no braking (rate {rate!r} /s)"
        for r in prox.regions:
            if r.region not in self.limits:
                return f"{r.part}: region {r.region!r} not in the limits file"
            numbers += [r.distance, r.nominal_speed, r.scaling_speed, r.speed, r.approach_speed,
                        *r.robot_point, *r.human_point]
            if math.isnan(r.clamp_margin) or r.clamp_margin < 0.0:
                return f"{r.part}: clamping margin {r.clamp_margin!r} m is not a distance >= 0"
        if not all(math.isfinite(float(x)) for x in numbers):
            return "a measurement is not finite (NaN or inf)"
        if prox.payload_kg < 0 or prox.tool_nominal_speed < 0 or any(
                r.nominal_speed < 0 or r.scaling_speed < 0 or r.speed < 0 for r in prox.regions):
            return "a negative mass or speed"
        return None

    def _at(self, rate: float | None) -> Ssm:
        """``ssm`` with the braking ``rate`` [1/s] (at most its own; its own for None)."""
        return self.ssm if rate is None or rate >= self.ssm.scale_rate else replace(self.ssm, scale_rate=rate)

    def allowed(self, r: RegionProximity, robot_mass: float) -> tuple[float, float, float]:
        """``(allowed, v_ssm, v_pfl)`` [m/s] for one body part: the allowed speed of its
        nearest robot point, ``max(v_ssm, v_pfl)`` (where the part could be clamped the
        point's approach component has its own bound, :meth:`approach_limit`)."""
        lim = self.limits[r.region]
        v_ssm = self.braking.speed(r.distance, r.scaling_speed)
        v_pfl = 0.0 if lim.keep_out else lim.max_speed(robot_mass, r.clamped)
        return max(v_ssm, v_pfl), v_ssm, v_pfl

    def scale_speed(self, r: RegionProximity, robot_mass: float, compression_m: float = 0.0,
                    person_speed: float = 0.0, surface_speed: float = 0.0) -> float:
        """The speed [m/s] the scale is computed from for one body part (``f`` x it over the
        planned speed ``n``; before a keep-out part's hold): the allowed speed, where the part
        could be clamped at most the clamping bound two periods ahead (module doc);
        ``surface_speed``: the part's own approach speed to its nearest fixed surface
        (:func:`skills.safety.anticipation.surface_speed`)."""
        return self._steer(r, compression_m, person_speed, robot_mass, *self.allowed(r, robot_mass),
                           surface_speed=surface_speed)

    def _steer(self, r: RegionProximity, compression_m: float, person_speed: float, robot_mass: float,
               allowed: float, v_ssm: float, v_pfl: float, surface_speed: float = 0.0) -> float:
        ahead_s = CLAMP_SCALE_AHEAD_PERIODS * self.control_period
        # (a part this fast covers the clamping gap within the longest stop at this braking)
        t = self.ssm.params.reaction_time + self.ssm.latency + self.control_period
        fast = CLAMP_ANTICIPATION_SPEED * (t + 1.0 / self.ssm.scale_rate) / (t + 1.0 / self.steering.scale_rate)
        lim = self.limits[r.region]
        by_surface = clamp_ahead(r, surface_speed, self.steering, lim.keep_out)
        ahead = self.clamp_speed(r, compression_m, ahead_s, commanded=True, person_speed=person_speed,
                                 anticipate=by_surface or person_speed >= fast, braking=self.steering)
        steer = allowed if ahead is None else min(allowed, ahead)
        if by_surface:
            # it may be clamped before the robot stops: its quasi-static speed then applies at once
            steer = min(steer, max(self.steering.speed(r.distance, r.scaling_speed), lim.max_speed(robot_mass, True)))
        if r.clampable and not r.clamped and not lim.keep_out:
            # beyond the clamping check range by a fixed surface or part: once in range the
            # quasi-static speed applies at once, so the scale slows to it before the part can
            # have closed the gap to the range
            quasi = lim.max_speed(robot_mass, True)
            if steer > quasi:
                gap = r.distance - CLAMP_CHECK_RANGE_M
                steer = min(steer, self.steering.slowing_speed(gap, quasi, r.scaling_speed, person_speed, ahead_s))
        return steer

    def _room(self, r: RegionProximity, compression_m: float, anticipate: bool = False) -> float | None:
        """``max(d, 0) + F_qs / k - x`` [m] of a part that could be clamped (None for one that
        cannot, or a keep-out part; ``anticipate``: of any part but a keep-out one, and of a
        part not clamped now with what it would have if it were)."""
        lim = self.limits[r.region]
        if lim.keep_out or not (r.clamped or anticipate):
            return None
        return max(r.distance, 0.0) + lim.allowed_compression_m - max(compression_m, 0.0)

    def clamp_speed(self, r: RegionProximity, compression_m: float = 0.0, ahead_s: float = 0.0,
                    commanded: bool = False, person_speed: float = 0.0,
                    anticipate: bool = False, braking: Ssm | None = None) -> float | None:
        """The clamping bound on the whole speed [m/s] of a point moving straight into a part
        that could be clamped (None for one that cannot, or a keep-out part): it stops within
        the separation, less the part's own travel at ``person_speed`` (down to contact), plus
        what is left of the allowed compression, ``max(d - v_h (t + v/a), 0) + F_qs / k - x``
        (module doc; ``ahead_s`` and ``commanded`` as in :meth:`Ssm.stopping_speed`).  What
        the scale keeps to; ``anticipate``: also for a part that is not clamped now (it could be
        by the time the robot stops: :data:`CLAMP_ANTICIPATION_M`); ``braking``: another than
        the sample's (:attr:`steering`)."""
        if anticipate and not r.clamped and r.distance > CLAMP_ANTICIPATION_M:
            return None
        room = self._room(r, compression_m, anticipate)
        if room is None:
            return None
        return (braking or self.braking).stopping_speed(room, r.scaling_speed, ahead_s, commanded, person_speed,
                                                        gap=max(r.distance, 0.0))

    def approach_limit(self, r: RegionProximity, compression_m: float = 0.0,
                       person_speed: float = 0.0) -> float | None:
        """``v_clamp`` [m/s]: the bound on the approach component ``r.approach_speed`` of the
        point nearest a part that could be clamped, at its measured speed ``r.speed``
        (:meth:`Ssm.approach_limit`; None where no clamping bound applies)."""
        room = self._room(r, compression_m)
        if room is None:
            return None
        return self.braking.approach_limit(room, r.speed, r.scaling_speed, person_speed, gap=max(r.distance, 0.0))

    def person_speed(self, r: RegionProximity, t: float) -> float:
        """The part's own approach speed towards its nearest robot point [m/s], ``>= 0``:
        measured from the last sample (one control period before) as the rate at which the
        distance closes less the robot point's share of it, ``-(d - d') / P - (u + u') / 2``
        (``u``: the robot point's approach speed); ISO 13855's K (:func:`human_speed`) where
        there is no such sample (the first period of a move, after a fault)."""
        last = self._last.get(r.part)
        if last is None or abs(t - last[0] - self.control_period) > 1e-6:
            return human_speed(self.ssm.params, max(r.distance, 0.0))
        return max(0.0, -(r.distance - last[1]) / self.control_period - 0.5 * (r.approach_speed + last[2]))

    def _decide(self, prox: Proximity) -> tuple[float, str, list[RegionVerdict]]:
        f = SPEED_PLANNING_FRACTION
        self.braking = self._at(prox.braking_rate)
        self.steering = self._at(prox.braking_rate if prox.braking_rate_ahead is None else
                                 min(prox.braking_rate_ahead, self.braking.scale_rate))
        m_r = effective_robot_mass(prox.payload_kg)
        tool_limit = self.ssm.params.tool_speed_limit
        scale = 1.0 if prox.tool_nominal_speed <= 0 else min(1.0, f * tool_limit / prox.tool_nominal_speed)
        slowed_by_ssm = False
        verdicts: list[RegionVerdict] = []
        per_part: list[tuple[RegionProximity, float, float, float, float | None, float, float]] = []
        # the compression driven into each part in contact: the approach speed integrated over
        # the contact's periods (trapezoids), the whole period in which the contact began included;
        # signed (a point backing out of the body releases it), never below 0; only while the part
        # could be clamped (a free part is pushed along, its force the transient one)
        person: dict[str, float] = {}
        surface: dict[str, float] = {}
        for r in prox.regions:
            person[r.part] = self.person_speed(r, prox.time_s)
            surface[r.part] = surface_speed(r, prox.time_s, self._last_margin.get(r.part), self.ssm)
            self._last_margin[r.part] = (prox.time_s, r.clamp_margin)
            self._last[r.part] = (prox.time_s, r.distance, r.approach_speed)
            v = r.approach_speed
            if r.distance > 0.0:
                self._compression.pop(r.part, None)
            elif r.clamped:
                before = self._approach.get(r.part, max(v, 0.0))
                driven = self._compression.get(r.part, 0.0) + 0.5 * (before + v) * self.control_period
                self._compression[r.part] = max(driven, 0.0)
            self._approach[r.part] = v
        for r in sorted(prox.regions, key=lambda r: r.part):
            x = self._compression.get(r.part, 0.0)
            allowed, v_ssm, v_pfl = self.allowed(r, m_r)
            v_clamp = self.approach_limit(r, x, person[r.part])
            lim = self.limits[r.region]
            # A protective stop for a keep-out part holds until it is clearly away again.
            if lim.keep_out:
                if allowed <= 0.0:
                    self._stopped.setdefault(r.part, prox.time_s)
                elif r.part in self._stopped:
                    held = prox.time_s - self._stopped[r.part]
                    if r.distance < self.braking.protective_distance(0.0, r.scaling_speed)[0] + RESUME_HYSTERESIS \
                            and held < RESUME_HOLD_S - 1e-9:
                        allowed = v_ssm = 0.0
                    else:
                        del self._stopped[r.part]
            # the scale steers by the braking ahead (at most the sample's, which the next samples'
            # then do not fall below), and keeps the point within the clamping bound of the next
            # sample too
            steer = allowed
            if self.steering is not self.braking and allowed > 0.0:
                steer = max(self.steering.speed(r.distance, r.scaling_speed), v_pfl)
            if not lim.keep_out:
                steer = self._steer(r, x, person[r.part], m_r, steer, v_ssm, v_pfl, surface[r.part])
            s = 1.0 if r.scaling_speed <= 0 else f * steer / r.scaling_speed
            if s < scale:
                scale = s
                slowed_by_ssm = v_ssm >= v_pfl
            per_part.append((r, allowed, v_ssm, v_pfl, v_clamp, x, person[r.part]))
        scale = max(0.0, min(1.0, scale))
        pfl = False
        for r, allowed, v_ssm, v_pfl, v_clamp, x, v_h in per_part:
            lim = self.limits[r.region]
            ratio = speed_ratio(r.speed, allowed, r.approach_speed, v_clamp)
            force = ratio_f = None
            if r.distance <= 0.0:
                force = lim.contact_force(r.approach_speed, m_r, x if r.clamped else 0.0)
                f_max = lim.force_limit(r.clamped)
                ratio_f = math.inf if f_max <= 0 else force / f_max
            if not lim.keep_out and v_ssm < scale * r.nominal_speed and v_pfl > v_ssm:
                pfl = True
            verdicts.append(RegionVerdict(r.part, allowed, v_ssm, v_pfl, v_clamp, x, v_h,
                                          ratio, force, ratio_f))
        if scale <= 0.0:
            mode = "stopped"
        elif pfl:
            mode = "pfl"
        elif scale < 1.0 and slowed_by_ssm:
            mode = "ssm_reduced"
        else:
            mode = "free"
        return scale, mode, verdicts

    def _account(self, prox: Proximity | None, mode: str, verdicts: list[RegionVerdict]) -> None:
        tr = self._traj
        tr.samples += 1
        tr.time_s[mode] += self.control_period
        if prox is None:
            self.separation_m = None
            return
        nearest = min(prox.regions, key=lambda r: (r.distance, r.part))
        self.separation_m = nearest.distance
        self.human_in_zone = mode != "free"
        if tr.min_separation_m is None or nearest.distance < tr.min_separation_m:
            tr.min_separation_m = nearest.distance
            tr.nearest = {"robot_link": nearest.robot_link, "body_part": nearest.part,
                          "region": nearest.region}
        violation = False
        for v in verdicts:
            tr.max_speed_ratio = max(tr.max_speed_ratio, min(v.speed_ratio, 1e9))
            violation = violation or v.speed_ratio > 1.0
            if v.contact_force_n is not None and v.contact_force_ratio is not None:
                tr.contacts += 1
                force = min(v.contact_force_n, 1e9)
                if force >= tr.max_contact_force_n:
                    tr.max_contact_force_n = force
                    tr.max_contact_force_region = next(r.region for r in prox.regions if r.part == v.part)
                tr.max_contact_force_ratio = max(tr.max_contact_force_ratio, min(v.contact_force_ratio, 1e9))
                violation = violation or v.contact_force_ratio > 1.0
        tr.violations += int(violation)


__all__ = ["CLAMP_ANTICIPATION_M", "CLAMP_ANTICIPATION_SPEED", "CLAMP_SCALE_AHEAD_PERIODS", "MODES", "RegionVerdict",
           "STANDSTILL_POINT_SPEED", "Ssm", "TrajectorySafety", "WholeBodyMonitor", "human_speed", "speed_ratio"]
