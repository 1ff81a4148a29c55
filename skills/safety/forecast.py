"""The speed the whole-body monitor will allow along a path, forecast before the move is planned.

A robot motion that runs near the person is planned at the speed that the monitor
(:class:`skills.safety.monitor.WholeBodyMonitor`) will allow along it, so that the online
re-timing has to slow it only for what changes while it runs.  Input: the robot's points along
the path (``points[k, j]``: robot point ``j`` at path sample ``k``, each with a radius; the tool
point first), the person's body capsules that the move may meet (the current pose and the poses
that the person's current step leads to), each flagged where it could be clamped, and the
robot's payload.

For one body part ``i`` of region ``R`` at distance ``d`` from a robot point whose speed at
scale 1 the monitor takes as ``N`` (the planned speed times ``1 + TRACKING_MARGIN``), the
monitor's scale stays 1 while

    f max(v_ssm(d, N), v_pfl,R) >= N            (f = SPEED_PLANNING_FRACTION)

(:meth:`WholeBodyMonitor.allowed`).  :func:`sustainable_speed` is the largest such ``N``: at
least ``f v_pfl,R`` (the PFL term does not depend on ``N``), more where SSM alone allows it.  The
monitor takes ``N`` of the robot point nearest the part with that point's lever at the pose it
measures now and the planned joint velocities of the next 0.3 s, and that point lies on a
capsule's surface, off its axis (a capsule that turns moves it faster than its axis); so
``rho_kji``, how fast capsule ``j``'s point nearest part ``i`` moves per unit of tool speed at
path sample ``k``, is that point's speed at sample ``k`` along the direction of every sample
the look-ahead reaches, over the tool's speed there (:func:`point_ratios`), and the tool-speed
cap of the move is

    cap = min over j, i of  sustainable_i(min_k d_kji) / ((1 + TRACKING_MARGIN) max_k rho_kji)

over the PFL parts (those with a force limit) within :data:`FORECAST_RANGE_M` of the path.

Keep-out parts (head, neck) do not lower the cap: SSM alone rules them, and the executor's
braking scales with the planned speed (``a = scale_rate N``), so a move planned slower is
allowed *less* speed near them, never more (at 0.5 m from the neck: 0.136 m/s for a move
planned at 1 m/s, 0.074 m/s for one planned at 0.5 m/s).  When SSM would slow the capped move
near such a part, ``f v_ssm(d, N) < N``, the move is not capped at all: the cap would lower
the speed SSM allows there, and the online scaler slows it near that part in any case.

The forecast is a plan, not a guarantee: the monitor still checks every control period.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from skills.safety.capsules import capsule_distances
from skills.safety.monitor import CLAMP_SCALE_AHEAD_PERIODS, WholeBodyMonitor
from skills.safety.pfl import effective_robot_mass
from skills.safety.separation import SPEED_PLANNING_FRACTION

#: The monitor's margin on the planned speed of a robot point (``skills.simworld.proximity``:
#: the measured speed runs up to 8 % above the commanded one while the scale changes).
TRACKING_MARGIN = 0.08
#: The monitor's look-ahead distance (``skills.simworld.proximity``): robot geometry up to this
#: much [m] farther than the nearest from a body part is held to the nearest one's allowed speed.
LOOKAHEAD_M = 0.10
#: Body parts farther than this from every robot point of the path [m] do not enter the
#: forecast (the whole-body proximity reports nothing beyond 1.5 m).
FORECAST_RANGE_M = 1.5
#: Path steps shorter than this at the tool [m] give no speed ratio (a turn on the spot: the
#: joint speed limits bound it, not the tool speed).
MIN_TOOL_STEP_M = 1e-4
#: A tool lever below this [m per rad] gives no speed ratio (:func:`lookahead_ratios`).
MIN_TOOL_LEVER_M = 0.01
#: No cap below this [m/s]: a move planned that slowly would be slower than one planned at the
#: limit and slowed online.
MIN_CAP_M_S = 0.05


class Capsule(Protocol):
    """A body part as :class:`skills.human.body.BodyPart` gives it."""

    @property
    def name(self) -> str: ...
    @property
    def region(self) -> str: ...
    @property
    def a(self) -> tuple[float, float, float]: ...
    @property
    def b(self) -> tuple[float, float, float]: ...
    @property
    def radius(self) -> float: ...


@dataclass(frozen=True)
class BodyCapsule:
    """A body capsule for the forecast: ``part`` named as the monitor names it, its ISO
    ``region``, end points ``a``, ``b`` and ``radius`` [m], ``clamped``: where it could be
    pinched (quasi-static limits)."""

    part: str
    region: str
    a: tuple[float, float, float]
    b: tuple[float, float, float]
    radius: float
    clamped: bool

    @classmethod
    def of(cls, capsule: Capsule, clamped: bool) -> BodyCapsule:
        return cls(capsule.name, capsule.region, tuple(capsule.a), tuple(capsule.b),  # type: ignore[arg-type]
                   float(capsule.radius), bool(clamped))


@dataclass(frozen=True)
class Forecast:
    """The forecast of one move: ``cap`` [m/s] the tool speed to plan at (None: plan at the
    cell's limit), the body ``part`` (and ``region``) that sets it or that ruled out a cap, its
    least ``distance`` [m] from the path, and ``why`` in words."""

    cap: float | None
    part: str | None
    region: str | None
    distance: float | None
    why: str


def sustainable_speed(monitor: WholeBodyMonitor, region: str, distance: float, robot_mass_kg: float,
                      clamped: bool, top: float, tolerance: float = 1e-4) -> float:
    """The largest speed ``N`` <= ``top`` [m/s] at scale 1 of a robot point ``distance`` [m] from
    a body part of ``region`` at which the monitor's scale stays 1:
    ``f max(v_ssm(distance, N), v_pfl) >= N`` (module doc), and where the part could be
    clamped also ``f v_clamp(N) >= N``, the monitor's clamping bound two periods ahead for a
    part at rest with nothing driven in (the forecast knows no body motion, so not the
    monitor's bound for a part approaching fast); 0 for a keep-out region where SSM allows no
    such speed."""
    f = SPEED_PLANNING_FRACTION
    lim = monitor.limits[region]
    v_pfl = 0.0 if lim.keep_out else lim.max_speed(robot_mass_kg, clamped)
    bound = clamped and not lim.keep_out
    gap = max(distance, 0.0)
    ahead = CLAMP_SCALE_AHEAD_PERIODS * monitor.control_period

    def holds(n: float) -> bool:
        if f * max(monitor.ssm.speed(distance, n), v_pfl) < n:
            return False
        return not bound or f * monitor.ssm.stopping_speed(
            gap + lim.allowed_compression_m, n, ahead, commanded=True, gap=gap) >= n

    if holds(top):
        return top
    # holds(f v_pfl) without the clamping bound (holds(0) in any case); SSM's speed and the
    # clamping bound grow with N (faster braking), but more slowly than N beyond the
    # crossing: bisect for it.
    lo, hi = min(f * v_pfl, top), top
    if bound and not holds(lo):
        lo, hi = 0.0, lo
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if holds(mid) else (lo, mid)
    return lo


def _speed_ratios(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """``rho[k, j]``: how far robot capsule ``j`` (the farther-moving of its end points) moves
    per metre of the tool point (capsule 0's ``a``) on the path step into sample ``k`` and out
    of it (the larger of the two); 0 where the tool point hardly moves."""
    steps = np.maximum(np.linalg.norm(np.diff(a, axis=0), axis=2), np.linalg.norm(np.diff(b, axis=0), axis=2))
    tool = np.linalg.norm(np.diff(a[:, :1], axis=0), axis=2)
    ratio = np.where(tool > MIN_TOOL_STEP_M, steps / np.maximum(tool, MIN_TOOL_STEP_M), 0.0)
    rho = np.zeros(a.shape[:2])
    rho[:-1] = ratio
    rho[1:] = np.maximum(rho[1:], ratio)
    return rho


@dataclass(frozen=True)
class Levers:
    """How fast the robot's capsules move along the path per unit joint speed, for the speeds
    the monitor takes at their nearest points.

    ``v_a[k, s, j]`` (K, S, J, 3): the velocity [m/s] of capsule ``j``'s end point ``a`` at path
    sample ``k`` for a unit joint speed [rad/s] along segment ``s``'s direction, and
    ``omega[k, s, j]`` the capsule's angular velocity [rad/s] (so a point ``p`` of it moves at
    ``v_a + omega x (p - a)``); ``tool`` (K,): the tool point's speed along the sample's own
    segment; ``segments`` (K,): that segment; ``tool_path`` (K,): the tool point's path length
    [m] from the first sample; ``reach_m``: the tool path the monitor's look-ahead can cover
    (its 0.3 s times the tool limit).
    """

    v_a: NDArray[np.float64]
    omega: NDArray[np.float64]
    tool: NDArray[np.float64]
    segments: NDArray[np.int_]
    tool_path: NDArray[np.float64]
    reach_m: float


def lookahead_tool_speeds(tool: NDArray[np.float64], segments: NDArray[np.int_], tool_path: NDArray[np.float64],
                          reach_m: float, n_segments: int) -> NDArray[np.float64]:
    """``slow[k, s]``: the least tool speed per unit joint speed over the samples ``m`` along
    segment ``s`` that the monitor's look-ahead reaches from sample ``k`` (inf: none).

    The monitor takes a robot point's lever at the pose it measures now and applies it to the
    planned joint velocities of the next 0.3 s (:mod:`skills.simworld.proximity`): at sample
    ``k`` with the planned velocity ``sigma_m u_m`` of a later sample ``m`` (``u_m`` the
    direction of ``m``'s segment) a point moves at ``|lever_k u_m| sigma_m``, while the tool's
    planned speed ``tool[m] sigma_m`` is at most the cap; so the point's speed per unit of tool
    speed is at most ``|lever_k u_m| / slow[k, s_m]``.  Reached: the samples from ``k - 1``
    (the measured pose lags the commanded one) to the last within ``reach_m`` [m] of tool
    path ahead of ``k``.  A sample whose tool lever is below :data:`MIN_TOOL_LEVER_M` does not
    count (a turn on the spot: the joint speed limits bound it there, not the tool speed).
    """
    k_n = len(tool)
    slow = np.full((k_n, n_segments), np.inf)
    for k in range(k_n):
        m = max(k - 1, 0)
        while m < k_n and (m <= k or tool_path[m] - tool_path[k] <= reach_m):
            if tool[m] > MIN_TOOL_LEVER_M:
                slow[k, segments[m]] = min(slow[k, segments[m]], tool[m])
            m += 1
    return slow


def point_ratios(levers: Levers, robot_a: NDArray[np.float64], points: NDArray[np.float64]) -> NDArray[np.float64]:
    """``rho[k, j, i]``: the speed per unit of tool speed, as the monitor computes it at path
    sample ``k``, of ``points[k, j, i]`` (K, J, H, 3), the point of capsule ``j`` nearest body
    part ``i`` (:func:`lookahead_tool_speeds`); ``robot_a`` (K, J, 3): the capsules' end points
    ``a``."""
    slow = lookahead_tool_speeds(levers.tool, levers.segments, levers.tool_path, levers.reach_m,
                                 levers.v_a.shape[1])
    arm = points[:, None] - robot_a[:, None, :, None, :]  # (K, 1, J, H, 3)
    v = levers.v_a[:, :, :, None, :] + np.cross(levers.omega[:, :, :, None, :], arm)  # (K, S, J, H, 3)
    speed = np.linalg.norm(v, axis=-1)
    return np.asarray((speed / slow[:, :, None, None]).max(axis=1))


def forecast(monitor: WholeBodyMonitor, robot_a: NDArray[np.float64], robot_b: NDArray[np.float64],
             radii: Sequence[float], bodies: Iterable[BodyCapsule], payload_kg: float,
             tool_limit: float, levers: Levers | None = None, clamp_range_m: float = math.inf) -> Forecast:
    """The tool-speed cap of a move (module doc).

    Args:
        monitor: the cell's whole-body monitor (its SSM constants and body-region limits).
        robot_a, robot_b: (K >= 2, J, 3) end points [m] of the robot's capsules at the path's
            samples; capsule 0's ``a`` is the tool point.
        radii: (J,) the capsules' radii [m].
        bodies: the body capsules the move may meet.
        payload_kg: the robot's payload [kg] (gripper and carried parts).
        tool_limit: the cell's tool-speed limit [m/s] (the cap is never above it).
        levers: the capsules' velocities per unit joint speed along the path, so that each
            capsule's point nearest each body part moves per unit of tool speed as the monitor
            computes it (:func:`point_ratios`); None: each capsule at the ratio of its end
            points' steps to the tool's along the path (a capsule that turns, or a look-ahead
            into a part of the path where the tool moves more slowly, is then missed).
        clamp_range_m: the monitor judges clamping only for parts nearer than this [m] to the
            robot: a part farther from every robot point along the path counts as not clamped.
    """
    ra, rb = np.asarray(robot_a, dtype=float), np.asarray(robot_b, dtype=float)
    if ra.ndim != 3 or ra.shape[0] < 2 or ra.shape[2] != 3 or rb.shape != ra.shape:
        raise ValueError(f"robot_a, robot_b: expected two (K >= 2, J, 3) arrays, got {ra.shape} and {rb.shape}")
    k_n, j_n = ra.shape[:2]
    r = np.asarray(radii, dtype=float)
    if r.shape != (j_n,):
        raise ValueError(f"radii: expected {j_n} values, got {r.shape}")
    body = sorted(bodies, key=lambda b: (b.part, b.clamped, b.a, b.b))
    if not body:
        return Forecast(None, None, None, None, "nobody near")
    ha = np.array([b.a for b in body], dtype=float)
    hb = np.array([b.b for b in body], dtype=float)
    hr = np.array([b.radius for b in body], dtype=float)
    d, pts = capsule_distances(ra.reshape(-1, 3), rb.reshape(-1, 3), np.tile(r, k_n), ha, hb, hr)[:2]
    d = d.reshape(k_n, j_n, len(body))
    if levers is None:
        rho = np.repeat(_speed_ratios(ra, rb).max(axis=0)[:, None], len(body), axis=1)
    else:
        if levers.v_a.shape[0] != k_n or levers.v_a.shape[2] != j_n:
            raise ValueError(f"levers: expected ({k_n}, S, {j_n}, 3), got {levers.v_a.shape}")
        rho = point_ratios(levers, ra, pts.reshape(k_n, j_n, len(body), 3)).max(axis=0)  # (J, H)
    m_r = effective_robot_mass(payload_kg)
    near = sorted((float(d[:, :, i].min()), body[i].part, i) for i in range(len(body)))
    top = tool_limit * (1.0 + TRACKING_MARGIN) * max(1.0, float(rho.max()))
    cap, setter = tool_limit, None
    for dist, _, i in near:
        b = body[i]
        if dist >= FORECAST_RANGE_M or monitor.limits[b.region].keep_out:
            continue
        clamped = b.clamped and dist < clamp_range_m
        # Each robot capsule at its least distance with the largest speed ratio of its point
        # nearest the part (decoupled: conservative); the nearest capsule need not be the
        # fastest, and the monitor gives
        # every robot geometry within LOOKAHEAD_M of the nearest the nearest one's speed.
        for j in range(j_n):
            dj, rj = float(d[:, j, i].min()), float(rho[j, i])
            if dj >= FORECAST_RANGE_M or rj <= 0.0:
                continue
            if dj <= dist + LOOKAHEAD_M:
                dj = dist
            n = sustainable_speed(monitor, b.region, dj, m_r, clamped, top)
            c = n / ((1.0 + TRACKING_MARGIN) * rj)
            if c < cap:
                cap, setter = c, (b, dj, clamped)
    if setter is not None:
        # A keep-out part that SSM would slow the capped move for: leave it uncapped (planned
        # slower, the move would be allowed less speed near that part, never more).
        for dist, _, i in near:
            b = body[i]
            if dist >= FORECAST_RANGE_M or not monitor.limits[b.region].keep_out:
                continue
            for j in range(j_n):
                dj, rj = float(d[:, j, i].min()), float(rho[j, i])
                n = (1.0 + TRACKING_MARGIN) * rj * cap
                if dj < FORECAST_RANGE_M and rj > 0.0 and SPEED_PLANNING_FRACTION * monitor.ssm.speed(dj, n) < n:
                    return Forecast(None, b.part, b.region, dj,
                                    f"{b.part} {dj:.3f} m from the path: SSM would slow a move capped at "
                                    f"{cap:.3f} m/s there, and slower planning is allowed less")
    if setter is None:
        return Forecast(None, None, None, None, "the tool limit holds along the path")
    b, dist, clamped = setter
    if cap < MIN_CAP_M_S:
        return Forecast(None, b.part, b.region, dist, f"a cap of {cap:.3f} m/s is below {MIN_CAP_M_S} m/s")
    return Forecast(cap, b.part, b.region, dist,
                    f"{b.part} ({b.region}{', clamped' if clamped else ''}) {dist:.3f} m from the path")


__all__ = ["FORECAST_RANGE_M", "LOOKAHEAD_M", "MIN_CAP_M_S", "MIN_TOOL_LEVER_M", "TRACKING_MARGIN", "BodyCapsule",
           "Forecast", "Levers", "forecast", "lookahead_tool_speeds", "point_ratios", "sustainable_speed"]
