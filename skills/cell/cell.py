"""The simulated UR10 cell in pybullet: robot, gripper, table, parts, execution loop.

Its hook and result types are in :mod:`skills.cell.types`, its bodies (parts, boxes,
locations) in :mod:`skills.cell.bodies`, pick and place in :mod:`skills.cell.manipulation`
and the blocking forms of its motions in :mod:`skills.cell.driving`."""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pybullet
from numpy.typing import NDArray
from pybullet_utils.bullet_client import BulletClient

from skills.cell.bodies import LAYOUT_GAP_M, CellBodies  # noqa: F401 (LAYOUT_GAP_M: also imported from here)
from skills.cell.driving import Driving
from skills.cell.gripper import FINGER_JOINTS, GRIPPER, TCP_LINK, write_robot_urdf
from skills.cell.manipulation import PickAndPlace
from skills.cell.types import (
    Actor,
    ExecutionReport,
    ModelLike,
    Monitor,
    PartTypeLike,
    RobotState,
    Steps,
    allowed_period,
)
from skills.motion import (
    HOME_Q,
    JOINT_NAMES,
    SAMPLE_PERIOD_S,
    InvalidInputError,
    Kinematics,
    Limits,
    TimeScaler,
    Trajectory,
    plan_path,
    plan_point_to_point,
)
from skills.motion.online import (
    BRAKING_ACCELERATION_FACTOR,
    BRAKING_SCALE_JERK_LIMIT,
    SCALE_JERK_LIMIT,
)
from skills.motion.validation import as_vector

#: Control rate of the joint trajectory controller [Hz] (UR CB3: 8 ms period).
CONTROL_RATE_HZ = 125
CONTROL_PERIOD_S = 1.0 / CONTROL_RATE_HZ
#: Physics rate [Hz]; one control period = 4 physics steps.
SIM_RATE_HZ = 500
SIM_PERIOD_S = SAMPLE_PERIOD_S
SUBSTEPS = round(SIM_RATE_HZ / CONTROL_RATE_HZ)
#: pybullet's constraint-solver iterations per physics step. 50 (pybullet's default) gave the
#: same grasps, joins, placements and tracking at 0.7 x the physics' CPU, but the arm then settles
#: at the end of a move faster than the standstill speed where whole-body safety allows none (a
#: violation in the heater's audit run): docs/performance.md, ``tools/bench_physics.py --runs``.
SOLVER_ITERATIONS = 100
#: A trajectory must start within this distance of the measured joint positions [rad].
START_TOLERANCE_RAD = 0.01
#: Table top at z = 0 (the cell frame: origin at the robot base, z up), from x = -0.35 m behind
#: the robot to x = 1.40 m, the edge in front of the person's station (1.55 m; its body is not
#: over the table, so it cannot be pinched against the table top).
TABLE_SIZE = (1.75, 2.0, 0.05)
TABLE_CENTER = (0.525, 0.0, -0.025)
#: The whole-body monitor bounds a robot point's speed by its planned speeds from this many
#: control periods back to its look-ahead: the measured joint velocity, that of the period's last
#: physics step, lags the command by up to about half a step (2 ms steps); braking to a stop,
#: a period's command falls to a third of the last one's and the measured velocity ran up to
#: 1.3 x the command (docs/safety.md).
LOOKBACK_PERIODS = 1
#: Joint position gains and velocity gains of pybullet's motor PD.
POSITION_GAIN = 0.6
VELOCITY_GAIN = 1.0


# ----------------------------------------------------------------------------- the cell
def _R_world_tool_down() -> NDArray[np.float64]:
    """Tool z pointing down, finger axis (tool y) along world x."""
    return np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])



class Cell(CellBodies, Driving, PickAndPlace):
    """A pybullet cell with the UR10, its gripper, a table and the parts of a model.

    Args:
        model: a knowledge model (``load_model("heater")``) or any object with its fields.
        rng: seeded generator (IK seeds, optional placement noise); never the global seed.
        gui: open the pybullet window (default DIRECT, headless).
        placement_noise_m: uniform noise on the initial part positions [m].
    """

    def __init__(
        self,
        model: ModelLike,
        rng: np.random.Generator,
        gui: bool = False,
        placement_noise_m: float = 0.0,
    ) -> None:
        self.model = model
        self.rng = rng
        self.gui = gui
        self.p = BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)
        self.client: int = self.p._client
        self._tmp = tempfile.TemporaryDirectory(prefix="cobot_cell_")
        self.p.resetSimulation()
        self.p.setGravity(0.0, 0.0, -9.81)
        self.p.setTimeStep(SIM_PERIOD_S)
        self.p.setPhysicsEngineParameter(numSolverIterations=SOLVER_ITERATIONS, deterministicOverlappingPairs=1)
        self.sim_time_s = 0.0
        self.kin = Kinematics(tcp_offset_m=GRIPPER.tcp_offset)
        self.limits: Limits = self.kin.limits()
        self.T_world_base = np.eye(4)
        self.monitors: list[Monitor] = []
        #: Whole-body safety: the tool-speed cap [m/s] to plan a move through joint waypoints
        #: (n, 6) [rad] at, or None for the cell's limit (:mod:`skills.simworld.forecasting`).
        self.speed_forecast: Callable[[NDArray[np.float64]], float | None] | None = None
        self.actors: list[Actor] = []
        self.bodies: dict[str, int] = {}
        self.part_ids: dict[str, int] = {}
        self.part_types: dict[str, PartTypeLike] = {}
        self._part_half_heights: dict[str, float] = {}  #: base above the bottom centre [m]
        self._held: tuple[str, int] | None = None

        urdf = write_robot_urdf(Path(self._tmp.name), visual=gui)
        self.robot_id: int = self.p.loadURDF(
            str(urdf), basePosition=[0, 0, 0], useFixedBase=True,
            flags=pybullet.URDF_USE_INERTIA_FROM_FILE,
        )
        names = {}
        for j in range(self.p.getNumJoints(self.robot_id)):
            info = self.p.getJointInfo(self.robot_id, j)
            names[info[1].decode()] = j
            names["link:" + info[12].decode()] = j
        self.arm_joints = [names[n] for n in JOINT_NAMES]
        self.finger_joints = [names[n] for n in FINGER_JOINTS]
        self.tcp_link = names["link:" + TCP_LINK]
        self.efforts = [float(self.p.getJointInfo(self.robot_id, j)[10]) for j in self.arm_joints]
        for link in self.finger_joints:
            self.p.changeDynamics(self.robot_id, link, lateralFriction=GRIPPER.friction)
        self.table_id = self.add_box("table", TABLE_SIZE, 0.0, TABLE_CENTER, (0.75, 0.7, 0.6, 1.0))
        self.reset_robot(np.array(HOME_Q), gap_m=GRIPPER.max_gap)
        self._place_initial_parts(placement_noise_m)

    # ------------------------------------------------------------------ robot state
    def reset_robot(self, q: NDArray[np.float64], gap_m: float) -> None:
        """Teleport the arm to ``q`` [rad] at rest and the fingers to ``gap_m`` [m]."""
        qv = as_vector("q", q, 6)
        for j, x in zip(self.arm_joints, qv, strict=True):
            self.p.resetJointState(self.robot_id, j, float(x), 0.0)
        for j in self.finger_joints:
            self.p.resetJointState(self.robot_id, j, gap_m / 2.0, 0.0)
        self._q_cmd = qv
        self._dq_cmd = np.zeros(6)
        self._gap_cmd = gap_m
        self._send(qv, np.zeros(6))
        self._arm_from = self._arm_target
        self._arm_motors(qv, np.zeros(6))

    @property
    def commanded(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The joint position [rad] and velocity [rad/s] commanded in the last period."""
        return self._q_cmd.copy(), self._dq_cmd.copy()

    def joint_state(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Measured arm joint positions [rad] and velocities [rad/s]."""
        states = self.p.getJointStates(self.robot_id, self.arm_joints)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def finger_gap(self) -> float:
        """Distance between the finger pads [m]."""
        states = self.p.getJointStates(self.robot_id, self.finger_joints)
        return float(states[0][0] + states[1][0])

    def tcp_pose_pybullet(self) -> NDArray[np.float64]:
        """``T_world_tcp`` as pybullet computes it (for cross-checks) [m]."""
        st = self.p.getLinkState(self.robot_id, self.tcp_link, computeForwardKinematics=True)
        T = np.eye(4)
        T[:3, :3] = np.array(self.p.getMatrixFromQuaternion(st[5])).reshape(3, 3)
        T[:3, 3] = st[4]
        return T

    def robot_state(self, planned_peak_tool_speed: float = 0.0, speed_scale: float = 1.0,
                    planned_dq: NDArray[np.float64] | None = None,
                    measured: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]] | None = None,
                    braking: tuple[float, float] | None = None) -> RobotState:
        """The robot now; ``measured``: the joint positions, velocities and the TCP velocity in
        the base frame (``kin.tool_velocity``) already measured since the last physics step;
        ``braking``: the executor's braking rates, now and ahead (:meth:`_braking`)."""
        if measured is None:
            q, dq = self.joint_state()
            w = self.kin.tool_velocity(q, dq)
        else:
            q, dq, w = measured
        T = self.T_world_base @ self.kin.fk(q)
        v = self.T_world_base[:3, :3] @ w
        return RobotState(self.sim_time_s, q, dq, T[:3, 3], v, float(np.linalg.norm(v)),
                          planned_peak_tool_speed, speed_scale,
                          np.zeros((1, 6)) if planned_dq is None else planned_dq,
                          *((None, None) if braking is None else braking))

    # ------------------------------------------------------------------ stepping
    def _send(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> None:
        """The command of the coming control period: the arm's joint targets where the period
        ends (played in :meth:`_control_period`) and the fingers'."""
        self._arm_target = (np.array(q, dtype=float), np.array(dq, dtype=float))
        half = self._gap_cmd / 2.0
        for j in self.finger_joints:
            # maxVelocity per motor: pybullet's maxJointVelocity would cap the whole body.
            self.p.setJointMotorControl2(
                self.robot_id, j, pybullet.POSITION_CONTROL, targetPosition=half,
                force=GRIPPER.grip_force, positionGain=0.3, maxVelocity=GRIPPER.finger_speed,
            )

    def _arm_motors(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> None:
        self.p.setJointMotorControlArray(
            self.robot_id, self.arm_joints, pybullet.POSITION_CONTROL,
            targetPositions=q.tolist(), targetVelocities=dq.tolist(), forces=self.efforts,
            positionGains=[POSITION_GAIN] * 6, velocityGains=[VELOCITY_GAIN] * 6,
        )

    def _control_period(self) -> None:
        """The actors, then 4 physics steps with the arm's targets interpolated linearly from
        the last period's command to this one's, one target per step (as the arm's joint
        controller interpolates a streamed command): the period's target, held over all 4
        steps, made the motor PD overshoot and fall back within every period, the measured
        joint velocities swinging about +-15 % around the commanded ones (docs/safety.md)."""
        for actor in self.actors:
            actor.step(self.sim_time_s, CONTROL_PERIOD_S)
        self._physics_period()
        self.sim_time_s += CONTROL_PERIOD_S

    def _physics_period(self) -> None:
        """The 4 physics steps of a control period, the arm's targets interpolated."""
        (q0, dq0), (q1, dq1) = self._arm_from, self._arm_target
        moving = not (np.array_equal(q0, q1) and np.array_equal(dq0, dq1))
        if not moving:
            self._arm_motors(q1, dq1)
        for k in range(1, SUBSTEPS + 1):
            if moving:
                f = k / SUBSTEPS
                self._arm_motors(q0 + f * (q1 - q0), dq0 + f * (dq1 - dq0))
            self.p.stepSimulation()
        self._arm_from = self._arm_target

    @staticmethod
    def _planned_speeds(scaler: TimeScaler, horizon_s: float = 0.0) -> NDArray[np.float64]:
        """The planned joint velocities dq/dtau [rad/s] of :meth:`TimeScaler.planned_velocities`
        (over ``horizon_s``, the look-ahead at least) and, first, those
        :data:`LOOKBACK_PERIODS` control periods of trajectory time back."""
        back = max(scaler.tau - LOOKBACK_PERIODS * CONTROL_PERIOD_S, 0.0)
        _, dq_back, _ = scaler.traj.evaluate(np.array([back]))
        return np.vstack([np.asarray(dq_back, dtype=float).reshape(1, 6), scaler.planned_velocities(horizon_s)])

    @staticmethod
    def _braking(scaler: TimeScaler, first: bool) -> tuple[float, float, float]:
        """The executor's braking rate [1/s] for the monitors, from any scale the time scale can
        reach before the next sample (a rise of two control periods; at a move's first period,
        which starts at the monitors' scale, from scale 1), the trajectory time [s] a stop at it
        runs, and the least rate over the rest of the move from any scale the next samples'
        rates are taken at (a rise of three periods), what the monitors steer by."""
        rate, window = scaler.braking_rate(1.0 if first else 2.0 * CONTROL_PERIOD_S)
        ahead, _ = scaler.braking_rate(1.0 if first else 3.0 * CONTROL_PERIOD_S, rest=True)
        return rate, window, min(ahead, rate)

    def hold_steps(self, duration_s: float) -> Steps[None]:
        """Keep the arm at its last command for ``duration_s`` of sim time [s]."""
        for _ in range(int(round(duration_s / CONTROL_PERIOD_S))):
            self._send(self._q_cmd, np.zeros(6))
            yield

    # ------------------------------------------------------------------ execution
    def execute_steps(self, traj: Trajectory, tool_speed_cap: float | None = None) -> Steps[ExecutionReport]:
        """Run a verified trajectory with the joint trajectory controller at 125 Hz.

        Each control period: the monitors give the speed scale (their minimum), the actors
        step, the command is re-timed online (:class:`skills.motion.TimeScaler`), sent as
        position + velocity targets, and the physics steps 4 x 2 ms.

        ``tool_speed_cap`` [m/s]: the forecast cap the trajectory was planned at (reported).
        The report's ``allowed_duration_s``: the move's duration at the scales the monitors
        allowed, period by period (:func:`skills.cell.types.allowed_period`).

        Raises:
            InvalidInputError: the trajectory does not start at the measured joint positions.
        """
        q_now, _ = self.joint_state()
        err = np.abs(q_now - traj.q_start).max()
        if err > START_TOLERANCE_RAD:
            raise InvalidInputError("traj.q[0]", f"{err:.4f} rad away from the measured joints",
                                    f"within {START_TOLERANCE_RAD} rad")
        v_lim = np.array(self.limits.velocity)
        a_lim = np.array(self.limits.acceleration)
        planned_peak = float(np.linalg.norm(self.kin.tcp_velocities(traj.q, traj.dq), axis=1).max())
        # Monitors that ask for it (whole-body safety) get moves that start at the scale they
        # give in the first period and a faster-braking time scale.
        fast = any(getattr(mon, "fast_braking", False) for mon in self.monitors)
        scaler = TimeScaler(traj, self.limits, CONTROL_PERIOD_S, initial_scale=0.0 if fast else 1.0,
                            scale_jerk=BRAKING_SCALE_JERK_LIMIT if fast else SCALE_JERK_LIMIT,
                            braking_acceleration=BRAKING_ACCELERATION_FACTOR if fast else 1.0)
        t0 = self.sim_time_s
        peak_v = peak_a = peak_tool = peak_meas = track = track_tool = 0.0
        min_scale = 1.0
        allowed_s = 0.0
        min_sep: float | None = None
        in_zone: bool | None = None
        scale = 1.0
        first = fast
        for mon in self.monitors:
            if hasattr(mon, "trajectory_summary"):
                mon.start_trajectory()  # type: ignore[attr-defined]
        done = traj.duration_s <= 0.0
        measured = None  # the joints and tool velocity measured after the last period's physics
        while not done:
            # (the look-ahead joint speeds are read only by whole-body monitors, the fast-braking
            # ones), and one control period back: the measured velocity is the last physics
            # step's, which lags the last command (while braking: above it, ``LOOKBACK_PERIODS``)
            # and the executor's braking rate with the trajectory time of a stop at it (the
            # look-ahead covers it)
            if fast:
                rate, window, ahead = self._braking(scaler, first)
                state = self.robot_state(planned_peak, scale, self._planned_speeds(scaler, window), measured,
                                         (rate, ahead))
            else:
                state = self.robot_state(planned_peak, scale, None, measured)
            scale = 1.0
            for mon in self.monitors:
                s = float(mon(self.sim_time_s, state))
                scale = min(scale, float(np.clip(s, 0.0, 1.0)) if np.isfinite(s) else 0.0)
                sep = getattr(mon, "separation_m", None)
                if sep is not None:
                    min_sep = float(sep) if min_sep is None else min(min_sep, float(sep))
                hz = getattr(mon, "human_in_zone", None)
                if hz is not None:
                    in_zone = bool(hz) or bool(in_zone)
            if first:  # the move starts at the scale the monitors allow
                scaler.sigma, first = scale, False
            min_scale = min(min_scale, scale)
            tau = scaler.tau
            cmd = scaler.step(scale)
            allowed_s += allowed_period(scaler.tau - tau, scale, CONTROL_PERIOD_S)
            self._q_cmd, self._dq_cmd = cmd.q, cmd.dq
            self._send(cmd.q, cmd.dq)
            yield
            q, dq = self.joint_state()
            track = max(track, float(np.abs(q - cmd.q).max()))
            p_meas = self.kin.tcp_position(q)
            p_cmd = self.kin.tcp_position(cmd.q)
            track_tool = max(track_tool, float(np.linalg.norm(p_meas - p_cmd)))
            peak_v = max(peak_v, float((np.abs(cmd.dq) / v_lim).max()))
            peak_a = max(peak_a, float((np.abs(cmd.ddq) / a_lim).max()))
            peak_tool = max(peak_tool, float(np.linalg.norm(self.kin.tcp_velocity(cmd.q, cmd.dq))))
            w = self.kin.tool_velocity(q, dq)
            peak_meas = max(peak_meas, float(np.linalg.norm(w)))
            measured = (q, dq, w)  # nothing steps before the next period's state: the same values
            done = cmd.done
        return ExecutionReport(
            planner=traj.planner,
            planned_duration_s=traj.duration_s,
            duration_s=self.sim_time_s - t0,
            peak_velocity_ratio=peak_v,
            peak_acceleration_ratio=peak_a,
            peak_tool_speed=peak_tool,
            peak_measured_tool_speed=peak_meas,
            max_tracking_error_rad=track,
            max_tool_tracking_error_m=track_tool,
            min_speed_scale=min_scale,
            min_separation=min_sep,
            human_in_zone=in_zone,
            start_s=t0,
            end_s=self.sim_time_s,
            safety=next((mon.trajectory_summary() for mon in self.monitors  # type: ignore[attr-defined]
                         if hasattr(mon, "trajectory_summary")), None),
            tool_speed_cap=tool_speed_cap,
            allowed_duration_s=max(allowed_s, traj.duration_s),
        )

    # ------------------------------------------------------------------ motions
    def ik_world(self, T_world_tcp: NDArray[np.float64], q_seed: NDArray[np.float64]) -> NDArray[np.float64]:
        """Joint positions [rad] for a TCP pose in the cell frame (raises ``IKError``)."""
        T_base_tcp = np.linalg.inv(self.T_world_base) @ T_world_tcp
        return np.array(self.kin.ik(T_base_tcp, q_seed=q_seed, rng=self.rng).q)

    def tcp_target(self, position: NDArray[np.float64] | tuple[float, ...]) -> NDArray[np.float64]:
        """``T_world_tcp`` at ``position`` [m] with the tool pointing down."""
        T = np.eye(4)
        T[:3, :3] = _R_world_tool_down()
        T[:3, 3] = as_vector("position", position, 3)
        return T

    def _planning_limits(self, waypoints: NDArray[np.float64]) -> tuple[Limits, float | None]:
        """The limits to plan a move through joint ``waypoints`` at: the cell's, with the tool
        speed capped where :attr:`speed_forecast` gives a lower cap (and that cap)."""
        cap = None if self.speed_forecast is None else self.speed_forecast(waypoints)
        if cap is None or not cap < self.limits.tool_speed:
            return self.limits, None
        return self.limits.with_tool_speed(cap), float(cap)

    def move_joints_steps(self, q_goal: NDArray[np.float64] | tuple[float, ...]) -> Steps[ExecutionReport]:
        """Point-to-point move (ruckig, verified) from the measured joints to ``q_goal`` [rad]."""
        q_now, _ = self.joint_state()
        limits, cap = self._planning_limits(np.array([q_now, as_vector("q_goal", q_goal, 6)]))
        return (yield from self.execute_steps(plan_point_to_point(q_now, q_goal, limits, self.kin), cap))

    def move_through_steps(self, positions: list[NDArray[np.float64]]) -> Steps[ExecutionReport]:
        """A toppra path through TCP positions [m] (tool down), each solved by IK from the last."""
        q_now, _ = self.joint_state()
        wps = [q_now]
        for p in positions:
            wps.append(self.ik_world(self.tcp_target(p), wps[-1]))
        limits, cap = self._planning_limits(np.array(wps))
        return (yield from self.execute_steps(plan_path(np.array(wps), limits, self.kin), cap))

    @property
    def held_part(self) -> str | None:
        return None if self._held is None else self._held[0]

    # ------------------------------------------------------------------ lifetime
    def close(self) -> None:
        """Disconnect this cell's client and remove its temporary files."""
        if self.client >= 0:
            pybullet.disconnect(physicsClientId=self.client)
            self.p._client = -1
            self.client = -1
        self._tmp.cleanup()

    def __enter__(self) -> Cell:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
