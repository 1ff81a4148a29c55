"""The simulated UR10 cell in pybullet: robot, gripper, table, parts, execution loop.

Its hook and result types are in :mod:`skills.cell.types`, pick and place in
:mod:`skills.cell.manipulation`."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pybullet
from numpy.typing import NDArray
from pybullet_utils.bullet_client import BulletClient

from skills.cell.gripper import FINGER_JOINTS, GRIPPER, TCP_LINK, write_robot_urdf
from skills.cell.manipulation import PickAndPlace
from skills.cell.meshes import find_mesh, mesh_shapes, stl_bounds_m
from skills.cell.types import (
    Actor,
    ExecutionReport,
    ModelLike,
    Monitor,
    PartTypeLike,
    PickPlaceResult,
    RobotState,
    Steps,
    T,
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
from skills.motion.online import BRAKING_SCALE_JERK_LIMIT, SCALE_JERK_LIMIT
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
#: Gap between parts laid out side by side on a surface [m].
LAYOUT_GAP_M = 0.06
#: Joint position gains and velocity gains of pybullet's motor PD.
POSITION_GAIN = 0.6
VELOCITY_GAIN = 1.0


# ----------------------------------------------------------------------------- the cell
def _R_world_tool_down() -> NDArray[np.float64]:
    """Tool z pointing down, finger axis (tool y) along world x."""
    return np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])



class Cell(PickAndPlace):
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

    # ------------------------------------------------------------------ bodies
    def add_box(
        self,
        name: str,
        size: tuple[float, float, float],
        mass: float,
        center: tuple[float, float, float] | NDArray[np.float64],
        color: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0),
    ) -> int:
        """Add a box body of ``size`` [m] and ``mass`` [kg] (0 = static) centred at ``center``."""
        half = [s / 2.0 for s in size]
        col = self.p.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
        vis = self.p.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=list(color))
        body = int(self.p.createMultiBody(mass, col, vis, basePosition=list(center)))
        self.add_body(name, body)
        return body

    def add_body(self, name: str, body_id: int) -> None:
        """Register a body created on ``self.client`` (e.g. by the human model) under ``name``."""
        if name in self.bodies:
            raise ValueError(f"body name '{name}' already used; names: {sorted(self.bodies)}")
        self.bodies[name] = body_id

    def _add_part(self, name: str, part: PartTypeLike, bottom_center: NDArray[np.float64]) -> int:
        """A part's body with its bottom centre at ``bottom_center`` [m]: the part type's mesh when
        it names one and the mesh folder has it, else the box of its ``size``.  Either way the
        body's base sits at its bounding box's centre, so the frame convention is the same."""
        mesh = getattr(part, "mesh", None)
        path = find_mesh(mesh) if mesh else None
        if path is not None:
            lo, hi = stl_bounds_m(path)
            half_height = float(hi[2] - lo[2]) / 2.0
            col, vis = mesh_shapes(self.p, path, part.color, position=(-(lo + hi) / 2.0).tolist())
            center = bottom_center + np.array([0.0, 0.0, half_height])
            body = int(self.p.createMultiBody(part.mass, col, vis, basePosition=center.tolist()))
            self.add_body(name, body)
        else:
            half_height = part.size[2] / 2.0
            center = bottom_center + np.array([0.0, 0.0, half_height])
            body = self.add_box(name, part.size, part.mass, center, part.color)
        self._part_half_heights[name] = half_height
        self.p.changeDynamics(body, -1, lateralFriction=0.8)
        self.part_ids[name] = body
        self.part_types[name] = part
        return body

    def _place_initial_parts(self, noise_m: float) -> None:
        by_surface: dict[str, list[str]] = {}
        for obj, surface in self.model.initial_objects:
            if obj in self.model.parts:
                by_surface.setdefault(surface, []).append(obj)
        for surface, objs in by_surface.items():
            origin = np.array(self.location_position(surface))
            widths = [self.model.parts[o].size[0] for o in objs]
            total = sum(widths) + LAYOUT_GAP_M * (len(objs) - 1)
            x = origin[0] - total / 2.0
            for obj, w in zip(objs, widths, strict=True):
                pos = np.array([x + w / 2.0, origin[1], origin[2]])
                if noise_m > 0.0:
                    pos[:2] += self.rng.uniform(-noise_m, noise_m, 2)
                self._add_part(obj, self.model.parts[obj], pos)
                x += w + LAYOUT_GAP_M

    def location_position(self, name: str) -> tuple[float, float, float]:
        """Position [m] of a model location in the cell frame (``home``: the TCP at HOME_Q)."""
        loc = self.model.locations.get(name)
        if loc is None:
            raise KeyError(f"unknown location '{name}'; locations: {sorted(self.model.locations)}")
        if loc.position is None:
            p = (self.T_world_base @ self.kin.fk(HOME_Q))[:3, 3]
            return (float(p[0]), float(p[1]), float(p[2]))
        return tuple(float(x) for x in loc.position)  # type: ignore[return-value]

    def part_position(self, name: str) -> NDArray[np.float64]:
        """Bottom-centre position of a part [m] in the cell frame."""
        pos, _ = self.p.getBasePositionAndOrientation(self.part_ids[name])
        return np.array(pos) - np.array([0.0, 0.0, self._part_half_heights[name]])

    def set_part_position(self, name: str, bottom_center: NDArray[np.float64] | tuple[float, ...]) -> None:
        """Teleport a part (bottom centre [m], axis-aligned) and zero its velocity."""
        pos = as_vector("bottom_center", bottom_center, 3) + np.array([0.0, 0.0, self._part_half_heights[name]])
        self.p.resetBasePositionAndOrientation(self.part_ids[name], pos.tolist(), [0, 0, 0, 1])
        self.p.resetBaseVelocity(self.part_ids[name], [0, 0, 0], [0, 0, 0])

    def robot_may_grasp(self, part: str) -> bool:
        """The model affords ``pick`` of this part type to the robot."""
        return "pick" in self.model.affordances.get(part, {}).get("robot", frozenset())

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
                    planned_dq: NDArray[np.float64] | None = None) -> RobotState:
        q, dq = self.joint_state()
        T = self.T_world_base @ self.kin.fk(q)
        v = self.T_world_base[:3, :3] @ self.kin.tool_velocity(q, dq)
        return RobotState(self.sim_time_s, q, dq, T[:3, 3], v, float(np.linalg.norm(v)),
                          planned_peak_tool_speed, speed_scale,
                          np.zeros((1, 6)) if planned_dq is None else planned_dq)

    # ------------------------------------------------------------------ stepping
    def _send(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> None:
        self.p.setJointMotorControlArray(
            self.robot_id, self.arm_joints, pybullet.POSITION_CONTROL,
            targetPositions=q.tolist(), targetVelocities=dq.tolist(), forces=self.efforts,
            positionGains=[POSITION_GAIN] * 6, velocityGains=[VELOCITY_GAIN] * 6,
        )
        half = self._gap_cmd / 2.0
        for j in self.finger_joints:
            # maxVelocity per motor: pybullet's maxJointVelocity would cap the whole body.
            self.p.setJointMotorControl2(
                self.robot_id, j, pybullet.POSITION_CONTROL, targetPosition=half,
                force=GRIPPER.grip_force, positionGain=0.3, maxVelocity=GRIPPER.finger_speed,
            )

    def _control_period(self) -> None:
        for actor in self.actors:
            actor.step(self.sim_time_s, CONTROL_PERIOD_S)
        for _ in range(SUBSTEPS):
            self.p.stepSimulation()
        self.sim_time_s += CONTROL_PERIOD_S

    def hold_steps(self, duration_s: float) -> Steps[None]:
        """Keep the arm at its last command for ``duration_s`` of sim time [s]."""
        for _ in range(int(round(duration_s / CONTROL_PERIOD_S))):
            self._send(self._q_cmd, np.zeros(6))
            yield

    # ------------------------------------------------------------------ execution
    def execute_steps(self, traj: Trajectory) -> Steps[ExecutionReport]:
        """Run a verified trajectory with the joint trajectory controller at 125 Hz.

        Each control period: the monitors give the speed scale (their minimum), the actors
        step, the command is re-timed online (:class:`skills.motion.TimeScaler`), sent as
        position + velocity targets, and the physics steps 4 x 2 ms.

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
                            scale_jerk=BRAKING_SCALE_JERK_LIMIT if fast else SCALE_JERK_LIMIT)
        t0 = self.sim_time_s
        peak_v = peak_a = peak_tool = peak_meas = track = track_tool = 0.0
        min_scale = 1.0
        min_sep: float | None = None
        in_zone: bool | None = None
        scale = 1.0
        first = fast
        for mon in self.monitors:
            if hasattr(mon, "trajectory_summary"):
                mon.start_trajectory()  # type: ignore[attr-defined]
        done = traj.duration_s <= 0.0
        while not done:
            # (the look-ahead joint speeds are read only by whole-body monitors, the fast-braking ones)
            state = self.robot_state(planned_peak, scale, scaler.planned_velocities() if fast else None)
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
            cmd = scaler.step(scale)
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
            peak_meas = max(peak_meas, float(np.linalg.norm(self.kin.tool_velocity(q, dq))))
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

    def move_joints_steps(self, q_goal: NDArray[np.float64] | tuple[float, ...]) -> Steps[ExecutionReport]:
        """Point-to-point move (ruckig, verified) from the measured joints to ``q_goal`` [rad]."""
        q_now, _ = self.joint_state()
        return (yield from self.execute_steps(plan_point_to_point(q_now, q_goal, self.limits, self.kin)))

    def move_through_steps(self, positions: list[NDArray[np.float64]]) -> Steps[ExecutionReport]:
        """A toppra path through TCP positions [m] (tool down), each solved by IK from the last."""
        q_now, _ = self.joint_state()
        wps = [q_now]
        for p in positions:
            wps.append(self.ik_world(self.tcp_target(p), wps[-1]))
        return (yield from self.execute_steps(plan_path(np.array(wps), self.limits, self.kin)))

    # ------------------------------------------------------------------ blocking forms
    # Every motion exists as a generator (``*_steps``) that sets the commands of one control
    # period and yields; whoever drives it runs ``step()`` after each yield.  The methods below
    # drive one to its end on their own; a runner that ticks a behaviour tree drives several
    # (the robot's and the human's) side by side, one control period per tick.

    def step(self) -> None:
        """Advance the cell by one control period: actors, then 4 physics steps."""
        self._control_period()

    def step_idle(self) -> None:
        """One control period with the arm holding its last command."""
        self._send(self._q_cmd, np.zeros(6))
        self._control_period()

    def drive(self, steps: Steps[T]) -> T:
        """Run a ``*_steps`` generator to its end, stepping the cell after each yield."""
        while True:
            try:
                next(steps)
            except StopIteration as stop:
                return stop.value  # type: ignore[no-any-return]
            self._control_period()

    def hold(self, duration_s: float) -> None:
        """Keep the arm at its last command for ``duration_s`` of sim time [s]."""
        self.drive(self.hold_steps(duration_s))

    def execute(self, traj: Trajectory) -> ExecutionReport:
        """Run a verified trajectory (see :meth:`execute_steps`)."""
        return self.drive(self.execute_steps(traj))

    def move_joints(self, q_goal: NDArray[np.float64] | tuple[float, ...]) -> ExecutionReport:
        """Point-to-point move (ruckig, verified) from the measured joints to ``q_goal`` [rad]."""
        return self.drive(self.move_joints_steps(q_goal))

    def move_through(self, positions: list[NDArray[np.float64]]) -> ExecutionReport:
        """A toppra path through TCP positions [m] (tool down)."""
        return self.drive(self.move_through_steps(positions))

    def set_gripper(self, gap_m: float) -> float:
        """Command the finger gap [m] and wait until the fingers stop; return the gap [m]."""
        return self.drive(self.set_gripper_steps(gap_m))

    def pick(self, part: str, at: NDArray[np.float64] | tuple[float, ...] | None = None) -> PickPlaceResult:
        """Pick ``part`` (see :meth:`pick_steps`)."""
        return self.drive(self.pick_steps(part, at))

    def place(self, bottom_center: NDArray[np.float64] | tuple[float, ...]) -> PickPlaceResult:
        """Place the held part (see :meth:`place_steps`)."""
        return self.drive(self.place_steps(bottom_center))

    def pick_and_place(self, part: str, bottom_center: NDArray[np.float64] | tuple[float, ...]) -> PickPlaceResult:
        """Pick ``part`` where it lies and place it at ``bottom_center`` [m]."""
        return self.drive(self.pick_and_place_steps(part, bottom_center))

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
