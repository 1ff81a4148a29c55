"""Whole-body proximity in the simulated cell, each control period, by exact capsule distances.

The robot is a set of capsules that enclose its collision geometry (one per link with geometry:
the UR10's links, the gripper's palm and fingers; and one per carried part, around its collision
geometry; :mod:`skills.simworld.robot_capsules`), posed each period from the link frames of the
measured joint positions; the person is the capsules of :func:`skills.human.body.body_parts`.
For every body part: the nearest robot capsule and the nearest points
(:func:`skills.safety.capsules.capsule_distances`, conservative: never farther than the robot
itself); the speed of that robot point, measured (from the measured joint velocities, by the
serial chain ``sum_j dq_j a_j x (p - o_j)``) and at time scale 1: the largest of
``|sum_j dq_j a_j x (p - o_j)|`` with the running trajectory's planned ``dq/dtau`` at 9 instants
over the next 0.3 s of it (the planned velocity itself, signs included); whether the part is within :data:`CLAMP_GAP_M` of the table top or of a part
the person does not hold (where it could be pinched; the parts by their enclosing capsules, so
it errs towards clamped; and whether it would be, were it in range: ``clampable``); the robot
point's speed into the body along the normal; and the executor's braking rate carried with the
robot state (``RobotState.braking_rate``).

Cost: one ``getLinkStates`` call and a few numpy operations a period (``tools/bench_safety.py
--distances`` measures it against pybullet's ``getClosestPoints`` from every link).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from skills.cell import Cell
from skills.cell.cell import TABLE_CENTER, TABLE_SIZE
from skills.cell.gripper import GRIPPER
from skills.human.body import BodyPart
from skills.safety.capsules import capsule_distances
from skills.safety.proximity import CLAMP_CHECK_RANGE_M, Proximity, RegionProximity
from skills.simworld.robot_capsules import LinkCapsule, fit_link_capsules, part_capsule

#: Farthest distance [m] reported; a part farther from the robot counts as this far.
QUERY_DISTANCE_M = 1.5
#: A part within this gap [m] of the table or a part it does not hold could be clamped.
CLAMP_GAP_M = 0.03
#: Robot geometry within this much [m] beyond the nearest point also sets the scale.
LOOKAHEAD_M = 0.10
#: The measured speed of a robot point runs up to this fraction above its commanded speed while
#: the time scale changes (the position controller's lag; ``tools/bench_safety.py`` reports the
#: worst speed ratio); the speeds at scale 1 are taken this much higher.
TRACKING_MARGIN = 0.08
_TABLE_TOP = TABLE_CENTER[2] + TABLE_SIZE[2] / 2.0
_TABLE_LO = np.array([TABLE_CENTER[0] - TABLE_SIZE[0] / 2.0, TABLE_CENTER[1] - TABLE_SIZE[1] / 2.0])
_TABLE_HI = np.array([TABLE_CENTER[0] + TABLE_SIZE[0] / 2.0, TABLE_CENTER[1] + TABLE_SIZE[1] / 2.0])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross products of (..., 3) arrays (cheaper than ``np.cross`` for small ones)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def _rotate(quats: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors ``v`` (n, 3) turned by quaternions (n, 4) (x, y, z, w): ``v + w t + q x t``,
    ``t = 2 q x v``."""
    q, w = quats[:, :3], quats[:, 3:]
    t = 2.0 * _cross(q, v)
    return np.asarray(v + w * t + _cross(q, t))


class CellProximity:
    """``measure(t, robot_state) -> Proximity`` for the cell (see the module doc).

    ``parts()`` gives the person's body capsules now; ``carried()`` the bodies the robot carries
    now (the gripped part and the parts joined to it); ``held_by_human()`` those the person holds.
    """

    def __init__(self, cell: Cell, parts: Callable[[], Sequence[BodyPart]],
                 carried: Callable[[], Sequence[str]], held_by_human: Callable[[], Sequence[str]]) -> None:
        self.cell = cell
        self.parts = parts
        self.carried = carried
        self.held_by_human = held_by_human
        p = cell.p
        #: The robot's enclosing capsules (in link frames), fitted once.
        self.link_capsules: tuple[LinkCapsule, ...] = fit_link_capsules(p, cell.robot_id)
        self._links = [c.link for c in self.link_capsules]
        self._la = np.array([c.a for c in self.link_capsules])
        self._lb = np.array([c.b for c in self.link_capsules])
        self._lr = np.array([c.radius for c in self.link_capsules])
        self._lchain = np.array([self._chain(c.link) for c in self.link_capsules])
        self._part_capsules: dict[str, tuple[np.ndarray, np.ndarray, float]] = {}
        #: World capsules of parts by their last pose (a part at rest is not transformed again).
        self._posed: dict[str, tuple[Any, np.ndarray, np.ndarray]] = {}
        #: Robot capsule labels and their order (ties go to the first name), by carried parts.
        self._labels: dict[tuple[str, ...], tuple[list[str], np.ndarray]] = {}
        self._axes_local = np.array([p.getJointInfo(cell.robot_id, j)[13] for j in cell.arm_joints], dtype=float)
        #: The body capsules of the last measurement (what the distances were taken to).
        self.last_parts: tuple[BodyPart, ...] = ()

    def part_capsule(self, name: str) -> tuple[np.ndarray, np.ndarray, float]:
        """The capsule ``(a, b, r)`` enclosing part ``name`` in its body frame (fitted once)."""
        cap = self._part_capsules.get(name)
        if cap is None:
            cap = self._part_capsules[name] = part_capsule(self.cell.p, self.cell.part_ids[name])
        return cap

    def _chain(self, link: int) -> int:
        """How many arm joints move robot link ``link``."""
        return sum(1 for j in self.cell.arm_joints if j <= link)

    @staticmethod
    def _levers(points: np.ndarray, chains: np.ndarray, origins: np.ndarray,
                axes: np.ndarray) -> np.ndarray:
        """``a_j x (p_i - o_j)`` (m, 6, 3) for points (m, 3), zero for the joints that do not
        move point ``i`` (only the first ``chains[i]`` do)."""
        cr = _cross(axes[None, :, :], points[:, None, :] - origins[None, :, :])
        mask = np.arange(origins.shape[0])[None, :] < chains[:, None]
        return np.asarray(cr * mask[..., None])

    def _world_capsules(self, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World end points and radii of the enclosing capsules of parts ``names``."""
        p = self.cell.p
        if not names:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
        a, b = np.empty((len(names), 3)), np.empty((len(names), 3))
        for i, n in enumerate(names):
            pose = p.getBasePositionAndOrientation(self.cell.part_ids[n])
            known = self._posed.get(n)
            if known is None or known[0] != pose:
                ca, cb, _ = self.part_capsule(n)
                turned = _rotate(np.array([pose[1], pose[1]]), np.array([ca, cb]))
                known = self._posed[n] = (pose, pose[0] + turned[0], pose[0] + turned[1])
            a[i], b[i] = known[1], known[2]
        return a, b, np.array([self.part_capsule(n)[2] for n in names])

    # ------------------------------------------------------------------ measure
    def __call__(self, t: float, state: Any) -> Proximity:
        cell, p = self.cell, self.cell.p
        dq = np.asarray(state.dq, float)
        planned = np.asarray(getattr(state, "planned_dq", np.zeros((1, 6))), float).reshape(-1, 6)
        n_arm = len(cell.arm_joints)
        states = p.getLinkStates(cell.robot_id, self._links + list(cell.arm_joints) + [cell.tcp_link],
                                 computeForwardKinematics=True)
        frames = np.array([s[4] for s in states])
        quats = np.array([s[5] for s in states])
        k = len(self._links)
        origins = frames[k:k + n_arm]
        tcp = frames[-1]
        turned = _rotate(np.concatenate([quats[:k], quats[:k], quats[k:k + n_arm]]),
                         np.concatenate([self._la, self._lb, self._axes_local]))
        la, lb, axes = frames[:k] + turned[:k], frames[:k] + turned[k:2 * k], turned[2 * k:]
        carried = list(self.carried())
        cached = self._labels.get(tuple(carried))
        if cached is None:
            names = [c.name for c in self.link_capsules] + [f"part:{c}" for c in carried]
            cached = self._labels[tuple(carried)] = (names, np.argsort(np.array(names), kind="stable"))
        labels, rank = cached
        held = set(self.held_by_human())
        payload = GRIPPER.palm_mass + 2 * GRIPPER.finger_mass + sum(
            float(cell.part_types[c].mass) for c in carried)
        ca, cb, cr = self._world_capsules(carried)
        ra, rb, rr = np.vstack([la, ca]), np.vstack([lb, cb]), np.concatenate([self._lr, cr])
        chains = np.concatenate([self._lchain, np.full(len(carried), n_arm)])
        parts = tuple(self.parts())
        self.last_parts = parts
        ha = np.array([q.a for q in parts], dtype=float)
        hb = np.array([q.b for q in parts], dtype=float)
        hr = np.array([q.radius for q in parts], dtype=float)
        d, pr, ph, u = capsule_distances(ra, rb, rr, ha, hb, hr)  # (robot, human)
        n_r, n_h = d.shape
        best_of = rank[np.argmin(d[rank], axis=0)]
        cols = np.arange(n_h)
        dmin = d[best_of, cols]
        # Only the (robot capsule, body part) pairs within the look-ahead of the nearest set the
        # scale (the nearest among them): their nearest points' levers (P, 6, 3), and the tool
        # point's last. Each point's numbers are its own, whichever others are taken with it.
        near = d <= dmin[None, :] + LOOKAHEAD_M
        pairs = np.flatnonzero(near)  # sorted flat indices robot * n_h + part
        all_levers = self._levers(np.vstack([pr.reshape(-1, 3)[pairs], tcp[None, :]]),
                                  np.append(np.repeat(chains, n_h)[pairs], n_arm), origins, axes)
        # Speeds at scale 1: each point's planned velocity (with the joints' signs) at each
        # instant of the look-ahead, the largest of them.
        v_planned = np.einsum("mjk,tj->mtk", all_levers, planned)
        point_speeds = (1.0 + TRACKING_MARGIN) * np.sqrt(np.einsum("mtk,mtk->mt", v_planned, v_planned)).max(axis=1)
        bounds = np.zeros(n_r * n_h)
        bounds[pairs] = point_speeds[:-1]
        bounds = bounds.reshape(n_r, n_h)
        tool_nom = float(point_speeds[-1])
        scaling = np.where(near, bounds, 0.0).max(axis=0)
        # the nearest pair of every part is among them
        v_meas = np.einsum("hjk,j->hk", all_levers[np.searchsorted(pairs, best_of * n_h + cols)], dq)
        # u points from the body part towards the robot: the robot's own speed into the body
        # (a person moving into a robot is not a force the robot exerts).
        approach = -np.einsum("hk,hk->h", v_meas, u[best_of, cols])
        speed = np.sqrt(np.einsum("hk,hk->h", v_meas, v_meas))
        low = np.where((ha[:, 2] <= hb[:, 2])[:, None], ha, hb)
        on_table = np.all(low[:, :2] >= _TABLE_LO - (hr + CLAMP_GAP_M)[:, None], axis=1) \
            & np.all(low[:, :2] <= _TABLE_HI + (hr + CLAMP_GAP_M)[:, None], axis=1)
        in_range = dmin < CLAMP_CHECK_RANGE_M
        by_table = (low[:, 2] - hr <= _TABLE_TOP + CLAMP_GAP_M) & on_table
        # The gap to the parts the person does not hold, for the parts that the table does not
        # already clamp (each body part's distances are its own): in range, where the part is
        # clamped; beyond it, where it would be once in range (the monitor anticipates that).
        fixed = [n for n in sorted(cell.part_ids) if n not in held and n not in carried]
        clamp_gap = np.full(n_h, np.inf)
        check = np.flatnonzero((dmin < QUERY_DISTANCE_M) & ~by_table)
        if fixed and check.size:
            fa, fb, fr = self._world_capsules(fixed)
            clamp_gap[check] = capsule_distances(fa, fb, fr, ha[check], hb[check], hr[check])[0].min(axis=0)
        clampable = by_table | (clamp_gap <= CLAMP_GAP_M)
        # how far each part is beyond the clamping gap of the table (over it) or a fixed part
        table_gap = np.where(on_table, low[:, 2] - hr - _TABLE_TOP, np.inf)
        margin = np.where(clampable, 0.0, np.maximum(np.minimum(table_gap, clamp_gap) - CLAMP_GAP_M, 0.0))
        clamped = in_range & clampable
        regions = []
        for i in sorted(range(n_h), key=lambda j: parts[j].name):
            part, best, dist = parts[i], int(best_of[i]), float(dmin[i])
            if dist >= QUERY_DISTANCE_M:
                mid = 0.5 * (ha[i] + hb[i])
                regions.append(RegionProximity(part.name, part.region, QUERY_DISTANCE_M, "", mid, mid,
                                               0.0, 0.0, 0.0, 0.0, False))
                continue
            regions.append(RegionProximity(part.name, part.region, dist, labels[best], pr[best, i], ph[best, i],
                                           float(bounds[best, i]), float(scaling[i]),
                                           float(speed[i]), float(approach[i]), bool(clamped[i]),
                                           bool(clampable[i]), float(margin[i])))
        rate = getattr(state, "braking_rate", None)
        ahead = getattr(state, "braking_rate_ahead", None)
        return Proximity(float(t), tuple(regions), payload, tool_nom, float(state.tool_speed),
                         None if rate is None else float(rate), None if ahead is None else float(ahead))


__all__ = ["CLAMP_CHECK_RANGE_M", "CLAMP_GAP_M", "LOOKAHEAD_M", "QUERY_DISTANCE_M", "CellProximity"]
