"""Kinematics of the UR10 with pinocchio: forward kinematics, Jacobians and inverse kinematics.

Frames: ``base`` is the URDF root (the robot's mounting frame), ``tool0`` the flange and ``tcp``
the tool centre point, ``tcp_offset_m`` along the flange's z axis (the gripper's length).
All transforms are 4x4 homogeneous arrays named ``T_<to>_<from>`` (e.g. ``T_base_tcp``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from skills.motion.errors import IKError
from skills.motion.robot import (
    JOINT_NAMES,
    UR10_ACCELERATION,
    UR10_DATASHEET_VELOCITY,
    UR10_JERK,
    UR10_TOOL_SPEED_LIMIT,
    Limits,
    ur10_urdf_path,
)
from skills.motion.validation import as_transform, as_vector

#: An IK solution is accepted only below this position residual [m].
IK_MAX_POSITION_RESIDUAL_M = 1e-3
#: An IK solution is accepted only below this rotation residual [rad] (0.5 deg).
IK_MAX_ROTATION_RESIDUAL_RAD = np.deg2rad(0.5)
#: The solver iterates until the residual is below these (well inside the acceptance).
IK_CONVERGED_POSITION_M = 1e-5
IK_CONVERGED_ROTATION_RAD = 1e-4
IK_MAX_ITERATIONS = 100
IK_DAMPING = 1e-6
#: Largest joint step per iteration [rad] (keeps Newton steps inside their valid region).
IK_MAX_STEP_RAD = 0.3
#: Number of random seeds tried after the caller's seed and the home configuration.
IK_RANDOM_SEEDS = 12

#: A comfortable configuration above the table, tool pointing down [rad].
HOME_Q = (0.0, -1.5707963, 1.5707963, -1.5707963, -1.5707963, 0.0)


@dataclass(frozen=True)
class IKSolution:
    """An accepted inverse-kinematics solution.

    Attributes:
        q: joint positions [rad], within the position limits.
        position_residual_m: |p_fk(q) - p_target| [m].
        rotation_residual_rad: angle of R_fk(q)^T R_target [rad].
        iterations: solver iterations used from the winning seed.
        seed_index: 0 = caller's seed, 1 = home, >= 2 random seeds.
    """

    q: tuple[float, ...]
    position_residual_m: float
    rotation_residual_rad: float
    iterations: int
    seed_index: int


def _axis_of(joint: pin.JointModel) -> NDArray[np.float64]:
    name = joint.shortname()
    if name == "JointModelRX":
        return np.array([1.0, 0.0, 0.0])
    if name == "JointModelRY":
        return np.array([0.0, 1.0, 0.0])
    if name == "JointModelRZ":
        return np.array([0.0, 0.0, 1.0])
    if name == "JointModelRevoluteUnaligned":
        return np.asarray(joint.extract().axis, dtype=float)
    raise ValueError(f"unsupported joint type {name} (only revolute joints)")


_EYE3 = np.eye(3)
#: Cyclic successors of the components 0, 1, 2 (cross products of stacked vectors).
_NEXT = np.array([1, 2, 0], dtype=np.intp)
_AFTER = np.array([2, 0, 1], dtype=np.intp)


def _unit_axis_index(axis: NDArray[np.float64]) -> int | None:
    """The index k when ``axis`` is the base axis e_k (exactly), else None."""
    for k in range(3):
        if np.array_equal(axis, np.eye(3)[k]):
            return k
    return None


class Kinematics:
    """Pinocchio model of the UR10 (or another serial revolute arm) with a TCP frame.

    Args:
        tcp_offset_m: distance from the flange (``tool0``) to the TCP along the flange z [m].
        urdf_path: the URDF; by default the UR10 of ``example-robot-data``.
    """

    def __init__(self, tcp_offset_m: float = 0.0, urdf_path: Path | None = None) -> None:
        path = urdf_path if urdf_path is not None else ur10_urdf_path()
        self.urdf_path = path
        self.model = pin.buildModelFromUrdf(str(path))
        self.data = self.model.createData()
        self.dof = int(self.model.nq)
        self.joint_names = tuple(self.model.names[1:])
        if path == ur10_urdf_path() and self.joint_names != JOINT_NAMES:
            raise ValueError(f"unexpected UR10 joints {self.joint_names}")
        self.tcp_offset_m = float(tcp_offset_m)
        flange = self.model.getFrameId("tool0")
        parent = self.model.frames[flange].parentJoint
        placement = self.model.frames[flange].placement * pin.SE3(
            np.eye(3), np.array([0.0, 0.0, self.tcp_offset_m])
        )
        self.tcp_frame = self.model.addFrame(pin.Frame("tcp", parent, placement, pin.FrameType.OP_FRAME))
        self.data = self.model.createData()
        # Chain for the vectorised FK: joint placements, axes, TCP placement in the last joint.
        self._M_parent_joint = [self.model.jointPlacements[i].homogeneous for i in range(1, self.dof + 1)]
        self._axes = [_axis_of(self.model.joints[i]) for i in range(1, self.dof + 1)]
        self._skew = [np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]]) for k in self._axes]
        self._outer = [np.outer(k, k) for k in self._axes]
        # Shortcuts that the chain may take bit for bit: a joint axis along a base axis (then
        # R k, R [k]x and R k k^T select columns of R, all products exact) and an identity
        # placement rotation. None where the general product is needed.
        self._unit_axis = [_unit_axis_index(k) for k in self._axes]
        self._identity_rotation = [bool(np.array_equal(M[:3, :3], np.eye(3))) for M in self._M_parent_joint]
        #: per unit-axis joint, per column of R [k]x: (column, row j of its non-zero entry or -1
        #: for the axis column, whether that entry is -1).
        self._unit_columns: list[tuple[tuple[int, int, bool], ...]] = [
            () if unit is None else tuple(
                (col, -1, False) if col == unit
                else (col, int(np.flatnonzero(K[:, col])[0]), bool(K[int(np.flatnonzero(K[:, col])[0]), col] < 0.0))
                for col in range(3)
            )
            for unit, K in zip(self._unit_axis, self._skew, strict=True)
        ]
        # Per unit-axis joint and column col of the rotated R: the column j of R added to c R[:, col]
        # (col itself on the axis column) and its coefficient, 0 = 1 - c, 1 = s, 2 = -s (so that
        # c R[:, col] - s R[:, j] is c R[:, col] + (-s) R[:, j], exactly); None / () otherwise.
        self._gather = [None if unit is None else [col if j < 0 else j for col, j, _ in cols]
                        for unit, cols in zip(self._unit_axis, self._unit_columns, strict=True)]
        self._coef_kind = [[0 if j < 0 else (2 if negative else 1) for _, j, negative in cols]
                           for cols in self._unit_columns]
        # The placements' translation and rotation views, taken once (the same views as M[:3, 3]).
        self._t_parent_joint = [M[:3, 3] for M in self._M_parent_joint]
        self._R_parent_joint = [M[:3, :3] for M in self._M_parent_joint]
        if parent != self.dof:
            raise ValueError("the TCP must hang on the last joint of a serial chain")
        self._M_last_tcp = placement.homogeneous
        self._levers: NDArray[np.float64] | None = None
        self._reaches: NDArray[np.float64] | None = None
        self._unit_axes = all(abs(float(np.linalg.norm(k)) - 1.0) <= 1e-12 for k in self._axes)
        self.q_min = np.array(self.model.lowerPositionLimit, dtype=float)
        self.q_max = np.array(self.model.upperPositionLimit, dtype=float)
        self.urdf_velocity = np.array(self.model.velocityLimit, dtype=float)

    # ------------------------------------------------------------------ limits
    def limits(self) -> Limits:
        """The UR10 limits: URDF positions, URDF velocities tightened to the data sheet,
        the project's acceleration and jerk choices, and the 1 m/s tool speed."""
        vel = np.minimum(self.urdf_velocity, np.array(UR10_DATASHEET_VELOCITY))
        return Limits(
            position_min=tuple(float(x) for x in self.q_min),
            position_max=tuple(float(x) for x in self.q_max),
            velocity=tuple(float(x) for x in vel),
            acceleration=UR10_ACCELERATION,
            jerk=UR10_JERK,
            tool_speed=UR10_TOOL_SPEED_LIMIT,
        )

    # ------------------------------------------------------------------ FK
    def fk(self, q: NDArray[np.float64] | tuple[float, ...]) -> NDArray[np.float64]:
        """``T_base_tcp`` (4x4) at joint positions ``q`` [rad]."""
        qv = as_vector("q", q, self.dof)
        pin.framesForwardKinematics(self.model, self.data, qv)
        return np.array(self.data.oMf[self.tcp_frame].homogeneous)

    def frame_pose(self, q: NDArray[np.float64] | tuple[float, ...], frame: str) -> NDArray[np.float64]:
        """``T_base_<frame>`` (4x4) of a URDF frame (link name) at ``q`` [rad]."""
        qv = as_vector("q", q, self.dof)
        pin.framesForwardKinematics(self.model, self.data, qv)
        return np.array(self.data.oMf[self.model.getFrameId(frame)].homogeneous)

    def jacobian(self, q: NDArray[np.float64] | tuple[float, ...]) -> NDArray[np.float64]:
        """TCP Jacobian (6 x dof), rows [v_x, v_y, v_z, w_x, w_y, w_z] in base-aligned axes
        at the TCP: [m/s] and [rad/s] per [rad/s]."""
        qv = as_vector("q", q, self.dof)
        J = pin.computeFrameJacobian(
            self.model, self.data, qv, self.tcp_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        return np.array(J)

    def tool_velocity(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """TCP linear velocity [m/s] in base axes at ``q`` [rad], ``dq`` [rad/s]."""
        return self.jacobian(q)[:3] @ as_vector("dq", dq, self.dof)

    def tcp_position(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """TCP position (3,) [m] in the base frame at ``q`` (dof,) [rad] (pinocchio, about 2 us).

        Equal to ``tcp_positions(q[None])[0]`` within 1e-15 m but not bit for bit: measurements
        use it; planning keeps the vectorised chain, whose last bits its decisions rest on.
        """
        pin.forwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return np.array(pin.updateFramePlacement(self.model, self.data, self.tcp_frame).translation)

    def tcp_velocity(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """TCP linear velocity (3,) [m/s] in base axes at ``q`` [rad], ``dq`` [rad/s] (pinocchio).

        Equal to ``tcp_velocities(q[None], dq[None])[0]`` within 1e-15 m/s (see
        :meth:`tcp_position`).
        """
        pin.forwardKinematics(self.model, self.data, np.asarray(q, dtype=float), np.asarray(dq, dtype=float))
        frame = pin.getFrameVelocity(self.model, self.data, self.tcp_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return np.array(frame.linear)

    def _chain(
        self, qs: NDArray[np.float64]
    ) -> tuple[list[tuple[NDArray[np.float64], NDArray[np.float64]]], NDArray[np.float64]]:
        """Vectorised chain for ``qs`` (N, dof): per joint (axis in base (N,3), origin (N,3)),
        then the TCP position (N,3) (its rotation is not needed, so not computed)."""
        n = qs.shape[0]
        R = _EYE3[None].repeat(n, axis=0).reshape(n * 3, 3)  # stacked rows: one gemm per product
        p = np.zeros((n, 3))
        # cos and sin of every joint at once, joint by joint (dof, N).
        cos_q = np.cos(qs).T.copy()
        sin_q = np.sin(qs).T.copy()
        # Per kind (1 - c, s, -s; see __init__) and joint, the coefficient on every row of R (3N).
        coefs = np.repeat(np.array([1.0 - cos_q, sin_q, -sin_q]), 3, axis=2)
        joints = []
        for i in range(self.dof):
            p = p + (R @ self._t_parent_joint[i]).reshape(n, 3)
            if not self._identity_rotation[i]:
                R = R @ self._R_parent_joint[i]
            unit = self._unit_axis[i]
            gather = self._gather[i]
            if unit is None or gather is None:
                c = cos_q[i].repeat(3)[:, None]
                s = sin_q[i].repeat(3)[:, None]
                axis = (R @ self._axes[i]).reshape(n, 3)
                # Rodrigues: R Rot(k, q) = c R + s R [k]x + (1 - c) R k k^T.
                R = c * R + s * (R @ self._skew[i]) + (1.0 - c) * (R @ self._outer[i])
            else:
                # The same sums without their exactly-zero terms: column k of R is R k, column
                # col of R [k]x is K[j, col] R[:, j] (one non-zero K[j, col] = +-1 per column,
                # so the product is R[:, j] or its negation, exactly): c R[:, col] + (1 - c)
                # R[:, col] on the axis column, c R[:, col] +- s R[:, j] on the others.
                axis = R[:, unit].reshape(n, 3)
                out = (R.reshape(n, 9) * cos_q[i][:, None]).reshape(3 * n, 3)
                for col, (j, kind) in enumerate(zip(gather, self._coef_kind[i], strict=True)):
                    out[:, col] += coefs[kind, i] * R[:, j]
                R = out
            joints.append((axis, p))
        M = self._M_last_tcp
        return joints, p + (R @ M[:3, 3]).reshape(n, 3)

    def tcp_positions(self, qs: NDArray[np.float64]) -> NDArray[np.float64]:
        """TCP positions (N, 3) [m] in the base frame for joint samples ``qs`` (N, dof) [rad]."""
        _, p = self._chain(np.atleast_2d(qs))
        return p

    def tcp_velocities(self, qs: NDArray[np.float64], dqs: NDArray[np.float64]) -> NDArray[np.float64]:
        """TCP linear velocities (N, 3) [m/s] for samples ``qs`` [rad], ``dqs`` [rad/s] (N, dof).

        Vectorised: v = sum_i dq_i * (a_i x (p_tcp - p_i)) with a_i the joint axis in the base,
        the cross products of all joints at once, summed joint after joint from zero.
        """
        qs = np.atleast_2d(qs)
        dqs = np.atleast_2d(dqs)
        joints, p_tcp = self._chain(qs)
        a = np.array([axis for axis, _ in joints])  # (dof, N, 3)
        r = p_tcp - np.array([origin for _, origin in joints])
        # (a x r)_k = a_(k+1) r_(k+2) - a_(k+2) r_(k+1), k cyclic.
        terms = dqs.T.repeat(3, axis=1).reshape(a.shape) * (
            a[:, :, _NEXT] * r[:, :, _AFTER] - a[:, :, _AFTER] * r[:, :, _NEXT])
        v = np.zeros_like(p_tcp)
        for term in terms:
            v += term
        return v

    def tool_levers(self) -> NDArray[np.float64]:
        """Per joint i, a bound over all configurations of |a_i x (p_tcp - o_i)|, the TCP speed
        per unit of the joint's speed [m/s per rad/s] (a_i the joint's axis, o_i its origin in
        the base frame), so that |v_tcp| <= sum_i lever_i |dq_i| everywhere.

        p_tcp - o_i = R_i (t_(i+1) + y), with t_(i+1) the next placement in joint i's frame and
        |y| at most the sum of the later placements' lengths (rotations keep lengths): so
        lever_i = |k_i x t_(i+1)| + |y| (triangle inequality), k_i the axis in joint i's frame.
        """
        if self._levers is None:
            nexts = [self._M_parent_joint[i][:3, 3] for i in range(1, self.dof)] + [self._M_last_tcp[:3, 3]]
            lengths = [float(np.linalg.norm(t)) for t in nexts]
            levers = np.array([float(np.linalg.norm(np.cross(self._axes[i], nexts[i]))) + sum(lengths[i + 1:])
                               for i in range(self.dof)])
            levers.setflags(write=False)
            self._levers = levers
        return self._levers

    def tool_reaches(self) -> NDArray[np.float64]:
        """Per joint i, a bound over all configurations of |p_tcp - o_i| [m] (o_i the joint's
        origin): the sum of the lengths of the placements after it (triangle inequality).

        Every partial derivative of the TCP position of order m >= 1 is a nested cross product
        a_i1 x (a_i2 x ... (a_im x (p_tcp - o_im))) (unit axes, i1 <= ... <= im), so its norm is
        at most ``tool_reaches()[im]``: the bound the verifier's straight-line check rests on
        (:mod:`skills.motion.line_speed`).
        """
        if self._reaches is None:
            nexts = [self._M_parent_joint[i][:3, 3] for i in range(1, self.dof)] + [self._M_last_tcp[:3, 3]]
            lengths = [float(np.linalg.norm(t)) for t in nexts]
            reaches = np.array([sum(lengths[i:]) for i in range(self.dof)])
            reaches.setflags(write=False)
            self._reaches = reaches
        return self._reaches

    def unit_axes(self) -> bool:
        """Whether every joint axis is a unit vector (to 1e-12)."""
        return self._unit_axes

    # ------------------------------------------------------------------ IK
    def residual(self, q: NDArray[np.float64], T_base_target: NDArray[np.float64]) -> tuple[float, float]:
        """(position [m], rotation [rad]) residual of the TCP at ``q`` against a target."""
        T = self.fk(q)
        dp = float(np.linalg.norm(T[:3, 3] - T_base_target[:3, 3]))
        dR = T[:3, :3].T @ T_base_target[:3, :3]
        angle = float(np.arccos(np.clip((np.trace(dR) - 1.0) / 2.0, -1.0, 1.0)))
        return dp, angle

    def _solve_from(self, q0: NDArray[np.float64], M_target: pin.SE3) -> tuple[NDArray[np.float64], int]:
        q = q0.copy()
        it = 0
        for it in range(1, IK_MAX_ITERATIONS + 1):  # noqa: B007
            pin.framesForwardKinematics(self.model, self.data, q)
            M = self.data.oMf[self.tcp_frame]
            iMd = M.actInv(M_target)
            err = pin.log6(iMd).vector
            if np.linalg.norm(err[:3]) < IK_CONVERGED_POSITION_M and np.linalg.norm(err[3:]) < IK_CONVERGED_ROTATION_RAD:
                break
            J = pin.computeFrameJacobian(self.model, self.data, q, self.tcp_frame, pin.ReferenceFrame.LOCAL)
            J = -pin.Jlog6(iMd.inverse()) @ J
            dq = -J.T @ np.linalg.solve(J @ J.T + IK_DAMPING * np.eye(6), err)
            step = np.abs(dq).max()
            if step > IK_MAX_STEP_RAD:
                dq *= IK_MAX_STEP_RAD / step
            q = np.clip(pin.integrate(self.model, q, dq), self.q_min, self.q_max)
        return q, it

    def _wrap_toward(self, q: NDArray[np.float64], ref: NDArray[np.float64]) -> NDArray[np.float64]:
        """Add multiples of 2 pi per joint to bring ``q`` nearest ``ref`` within the limits."""
        out = q.copy()
        for i in range(self.dof):
            best = out[i]
            for k in (-2, -1, 0, 1, 2):
                cand = q[i] + 2.0 * np.pi * k
                if self.q_min[i] <= cand <= self.q_max[i] and abs(cand - ref[i]) < abs(best - ref[i]):
                    best = cand
            out[i] = best
        return out

    def ik(
        self,
        T_base_target: NDArray[np.float64],
        q_seed: NDArray[np.float64] | tuple[float, ...] | None = None,
        rng: np.random.Generator | None = None,
        random_seeds: int = IK_RANDOM_SEEDS,
    ) -> IKSolution:
        """Joint positions that put the TCP at ``T_base_target``, nearest to ``q_seed``.

        Seeds: ``q_seed`` (if given), the home configuration, then ``random_seeds`` uniform
        samples from ``rng`` (a seeded generator; default ``default_rng(0)``). Every converged
        solution is wrapped by 2 pi towards the seed and the one nearest to it is returned.

        Raises:
            InvalidInputError: malformed target or seed.
            IKError: no seed reached <= 1 mm and <= 0.5 deg (the residual of the best try is given).
        """
        T = as_transform("T_base_target", T_base_target)
        ref = np.array(HOME_Q) if q_seed is None else as_vector("q_seed", q_seed, self.dof)
        generator = rng if rng is not None else np.random.default_rng(0)
        seeds = [ref, np.array(HOME_Q)]
        lo = np.maximum(self.q_min, -np.pi)
        hi = np.minimum(self.q_max, np.pi)
        seeds += [generator.uniform(lo, hi) for _ in range(random_seeds)]
        M_target = pin.SE3(T[:3, :3], T[:3, 3])
        best: IKSolution | None = None
        best_fail = (np.inf, np.inf)
        for idx, seed in enumerate(seeds):
            q, it = self._solve_from(np.clip(seed, self.q_min, self.q_max), M_target)
            q = self._wrap_toward(q, ref)
            dp, dr = self.residual(q, T)
            if dp <= IK_MAX_POSITION_RESIDUAL_M and dr <= IK_MAX_ROTATION_RESIDUAL_RAD:
                sol = IKSolution(tuple(float(x) for x in q), dp, dr, it, idx)
                if best is None or np.linalg.norm(q - ref) < np.linalg.norm(np.array(best.q) - ref) - 1e-9:
                    best = sol
                if idx == 0 and np.linalg.norm(q - ref) < 1.0:
                    break  # the caller's seed converged nearby: no need to look further
            elif dp + dr < best_fail[0] + best_fail[1]:
                best_fail = (dp, dr)
        if best is None:
            raise IKError(best_fail[0], best_fail[1], len(seeds))
        return best
