"""The protective separation distance of the whole-body monitor with the executor's own braking
(:class:`Ssm`), the speed from which a robot point stops within a given room
(:meth:`Ssm.stopping_speed`, what the monitor's scale keeps to near a clamped part) and the
bound on its approach component at a given speed (:meth:`Ssm.approach_limit`, the monitor's
clamping bound), and the speed from which it slows to a lower one before a part closes a gap
(:meth:`Ssm.slowing_speed`, how the monitor anticipates the quasi-static speed).  See :mod:`skills.safety.monitor`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from skills.safety.separation import CONTROL_PERIOD, SsmParameters


def human_speed(p: SsmParameters, distance: float) -> float:
    """The approach speed K [m/s] the whole-body monitor's allowed speed takes at ``distance``
    [m]: ISO 13855's 2.0 m/s up to the switch (0.5 m), then down to 1.6 m/s linearly over
    ``human_speed_band`` (never below the standard's value)."""
    beyond = distance - p.human_speed_switch
    if beyond <= 0.0:
        return p.human_speed_near
    if beyond >= p.human_speed_band:
        return p.human_speed_far
    return p.human_speed_near + (p.human_speed_far - p.human_speed_near) * beyond / p.human_speed_band


@dataclass(frozen=True)
class Ssm:
    """The protective separation distance with the executor's braking (see the module doc).

    The executor brakes by lowering its time scale at ``scale_rate`` [1/s] after ``latency``
    [s]; a robot point whose planned speed at scale 1 is ``n`` [m/s] thus decelerates at
    ``a = scale_rate n`` [m/s^2].
    """

    params: SsmParameters
    latency: float
    scale_rate: float
    control_period: float = CONTROL_PERIOD

    def protective_distance(self, v: float, n: float) -> tuple[float, float]:
        """``(S_p(v) + (K + v) P, K)`` [m, m/s] for a robot point at speed ``v`` [m/s] whose
        planned speed at scale 1 is ``n`` [m/s].

        Up to ``n`` the point brakes at ``a = scale_rate n``: ``T_s = L + v/a``, ``S_s = v L +
        v^2/(2a)``.  Faster than planned (tracking) or with ``n`` = 0, the time scale's own bound
        holds: ``T_s = L + 1/scale_rate`` and ``S_s = v T_s``.
        """
        p = self.params
        t = p.reaction_time + self.latency + self.control_period
        z = p.intrusion + p.human_uncertainty + p.robot_uncertainty

        def total(k: float) -> float:
            if 0.0 < n and v <= n:
                a = self.scale_rate * n
                return k * t + v * t + k * v / a + v * v / (2.0 * a) + z
            t_full = 1.0 / self.scale_rate
            return k * (t + t_full) + v * (t + t_full) + z

        near = total(p.human_speed_near)
        if near <= p.human_speed_switch:
            return near, p.human_speed_near
        far = total(p.human_speed_far)
        return max(far, p.human_speed_switch), p.human_speed_far

    def stopping_speed(self, room: float, n: float, ahead_s: float = 0.0, commanded: bool = False,
                       person_speed: float = 0.0, gap: float | None = None) -> float:
        """The largest speed [m/s] from which a robot point whose planned speed at scale 1 is
        ``n`` [m/s] stops within ``room`` [m] (0 when ``room`` <= 0): the robot's own terms of
        the protective distance, ``v t + v^2 / (2 a) <= room`` with ``t = T_r + L + P`` and
        ``a = scale_rate n``, the root ``v*``.  The clamping bound of the module doc.

        Where ``v*`` exceeds ``n``, a point faster than ``n`` is tracking above a command that
        is at most ``n`` and so stops within ``room``; such a point is also bounded by the time
        scale's full braking time, ``v (t + 1 / scale_rate) <= room`` (SSM's bound beyond the
        planned speed, :meth:`speed`): the larger of the two holds (with ``n`` = 0 the latter).
        ``commanded``: the speed the scale may command (never more than ``n``): ``v*`` alone.
        ``ahead_s`` [s]: that much more travel at ``v`` before the braking begins.

        ``person_speed`` [m/s]: the body part's own approach speed ``v_h`` (>= 0); its travel
        during the reaction and the stop, ``v_h (t + v / a)``, uses up ``gap`` [m] (the
        separation, part of ``room``; default all of it) but no more: beyond contact the part
        pressing on is not a compression the robot drives.  So ``v t + v^2 / (2 a) <= max(gap -
        v_h (t + v / a), 0) + room - gap`` (beyond ``n`` with ``1 / scale_rate`` for ``v / a``)."""
        h = max(person_speed, 0.0)
        g = room if gap is None else min(max(gap, 0.0), room)
        rest = room - g  # what is left of the allowed compression
        t = self.params.reaction_time + self.latency + self.control_period + ahead_s
        t_full = t + 1.0 / self.scale_rate
        full = (max(g - h * t_full, 0.0) + max(rest, 0.0)) / t_full
        if not room > 0.0:
            return 0.0
        if not n > 0.0:
            return full
        a = self.scale_rate * n
        # the larger of two roots: the person closing the gap within the stop (room - v_h (t +
        # v/a)), and the gap closed at once (the compression left alone)
        v = max(self._root(room - h * t, t + h / a, a), self._root(rest, t, a))
        return v if v <= n or commanded else max(v, full)

    @staticmethod
    def _root(c: float, b: float, a: float) -> float:
        """The positive root of ``v^2 / (2a) + b v - c = 0`` (0 for ``c`` <= 0), written without
        cancellation."""
        if not c > 0.0:
            return 0.0
        return 2.0 * c / (b + math.sqrt(b * b + 2.0 * c / a))

    def approach_limit(self, room: float, speed: float, n: float, person_speed: float,
                       gap: float | None = None) -> float:
        """The largest approach speed [m/s] (the robot point's speed component into a clamped
        body part) from which the point stops within ``room`` [m], given its whole ``speed``
        [m/s] (which sets the stopping time) and the part's approach speed ``person_speed``
        (which uses up ``gap``, as in :meth:`stopping_speed`): the point brakes in ``T = v / a``
        (``a = scale_rate n``; with ``n`` = 0 or a point faster than ``n`` the full
        ``1 / scale_rate``), its approach component falling with its speed, so

            v_n (t + T / 2) <= max(gap - v_h (t + T), 0) + room - gap,   t = T_r + L + P

        (``t + T`` on the left with ``n`` = 0 or a point faster than ``n``).  0 where the right
        side is used up.  With ``v_n = v`` (all of the speed into the part) the condition is
        that of :meth:`stopping_speed`."""
        h = max(person_speed, 0.0)
        g = room if gap is None else min(max(gap, 0.0), room)
        t = self.params.reaction_time + self.latency + self.control_period
        v = max(speed, 0.0)
        if n > 0.0 and v <= n:
            stop = v / (self.scale_rate * n)
            robot = t + 0.5 * stop
        else:
            stop = 1.0 / self.scale_rate
            robot = t + stop
        return max(0.0, (max(g - h * (t + stop), 0.0) + room - g) / robot)

    def slowing_speed(self, gap: float, target: float, n: float, person_speed: float,
                      ahead_s: float = 0.0) -> float:
        """The largest speed [m/s] of a robot point whose planned speed at scale 1 is ``n``
        [m/s] from which it slows to ``target`` [m/s] before a body part ``gap`` [m] away
        (from where ``target`` applies) can have closed it, the part at ``person_speed`` and
        the point at most at its speed: ``(v_h + v) (t + (v - target) / a) <= gap`` with ``t =
        T_r + L + P + ahead_s`` and ``a = scale_rate n`` (the root ``v*``), at least
        ``target`` (from which nothing needs slowing)."""
        h = max(person_speed, 0.0)
        q = max(target, 0.0)
        if not n > 0.0 or not gap > 0.0:
            return q
        t = self.params.reaction_time + self.latency + self.control_period + ahead_s
        a = self.scale_rate * n
        # (h + v)(a t + v - q) = gap a:  v^2 + B v + C = 0
        b = a * t - q + h
        c = h * (a * t - q) - gap * a
        v = 0.5 * (-b + math.sqrt(b * b - 4.0 * c)) if b * b - 4.0 * c >= 0.0 else 0.0
        return max(q, v)

    def speed(self, distance: float, n: float) -> float:
        """The largest speed [m/s] whose protective distance fits in ``distance`` [m] (0: none)."""
        if not distance > self.protective_distance(0.0, n)[0]:
            return 0.0
        p = self.params
        # K = 2.0 up to 0.5 m, then 1.6 (ISO 13855), here falling linearly from 2.0 to 1.6 over
        # the band beyond 0.5 m, so that the allowed speed is continuous in the distance
        t = p.reaction_time + self.latency + self.control_period
        z = p.intrusion + p.human_uncertainty + p.robot_uncertainty
        # (where S_p at rest with K = 2.0 is already beyond 0.5 m, ISO's K is 1.6 throughout)
        k = human_speed(p, distance) if p.human_speed_near * t + z <= p.human_speed_switch else p.human_speed_far
        if n > 0.0:  # v <= n: c2 v^2 + b v + c = 0
            a = self.scale_rate * n
            c2, b, c = 1.0 / (2.0 * a), t + k / a, k * t + z - distance
            v = (-b + math.sqrt(b * b - 4.0 * c2 * c)) / (2.0 * c2)
            if v <= n:
                return max(0.0, v)
        t_full = t + 1.0 / self.scale_rate
        return max(n, (distance - z - k * t_full) / t_full)


__all__ = ["Ssm", "human_speed"]
