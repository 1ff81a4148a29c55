"""Motion of the UR10: kinematics (pinocchio), limits, planning (toppra, ruckig), verification.

Public API::

    kin = Kinematics(tcp_offset_m=0.2)          # the UR10 of example-robot-data
    limits = kin.limits()                        # URDF + data sheet + project choices
    sol = kin.ik(T_base_tcp, q_seed=q_now)       # IKSolution, or IKError with the residual
    traj = plan_point_to_point(q_now, sol.q, limits, kin)     # ruckig, verified
    traj = plan_path([q_now, q_mid, sol.q], limits, kin)      # toppra, verified
    scaler = TimeScaler(traj, limits, period_s=0.008)         # online slow-down/stop/resume

pinocchio is imported only inside this package.
"""

from skills.motion.errors import (
    IKError,
    InvalidInputError,
    LimitViolationError,
    MotionError,
    PlanningError,
    Violation,
)
from skills.motion.kinematics import HOME_Q, IKSolution, Kinematics
from skills.motion.online import ScaledSample, TimeScaler
from skills.motion.planning import plan_path, plan_point_to_point, time_optimal_duration
from skills.motion.robot import (
    JOINT_NAMES,
    PLAN_LIMIT_FRACTION,
    Limits,
    example_robot_data_robots_dir,
    ur10_urdf_path,
)
from skills.motion.trajectory import SAMPLE_PERIOD_S, Trajectory
from skills.motion.verify import VerificationReport, check, verify

__all__ = [
    "HOME_Q",
    "JOINT_NAMES",
    "PLAN_LIMIT_FRACTION",
    "SAMPLE_PERIOD_S",
    "IKError",
    "IKSolution",
    "InvalidInputError",
    "Kinematics",
    "LimitViolationError",
    "Limits",
    "MotionError",
    "PlanningError",
    "ScaledSample",
    "TimeScaler",
    "Trajectory",
    "VerificationReport",
    "Violation",
    "check",
    "example_robot_data_robots_dir",
    "plan_path",
    "plan_point_to_point",
    "time_optimal_duration",
    "ur10_urdf_path",
    "verify",
]
