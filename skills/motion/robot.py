"""The UR10 description (found through the installed ``example-robot-data`` package) and its limits.

Position and velocity limits come from the URDF; the velocity limits are tightened to the UR10
data sheet where it is stricter (120 deg/s base and shoulder, 180 deg/s elbow and wrists).
UR publishes no acceleration or jerk limits: the values below are this project's choices
(see ``docs/motion.md``).
"""

from __future__ import annotations

import importlib.metadata
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

#: Fraction of every limit that the planners aim at; the verifier checks at 1.0.
PLAN_LIMIT_FRACTION = 0.99
#: UR10 tool (TCP) speed limit [m/s].
UR10_TOOL_SPEED_LIMIT = 1.0
#: Data-sheet joint speed limits [rad/s]: 120 deg/s for base and shoulder, 180 deg/s otherwise.
UR10_DATASHEET_VELOCITY = (2.0943951, 2.0943951, 3.1415926, 3.1415926, 3.1415926, 3.1415926)
#: Project choice of joint acceleration limits [rad/s^2] (UR publishes none; its ROS
#: configuration uses 5 rad/s^2 as a placeholder). Heavier proximal joints get less.
UR10_ACCELERATION = (4.0, 4.0, 6.0, 8.0, 8.0, 8.0)
#: Project choice of joint jerk limits [rad/s^3]: 10x the acceleration, i.e. 0.1 s to full
#: acceleration.
UR10_JERK = (40.0, 40.0, 60.0, 80.0, 80.0, 80.0)

JOINT_NAMES = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
_URDF_IN_PACKAGE = "share/example-robot-data/robots/ur_description/urdf/ur10_robot.urdf"


def ur10_urdf_path() -> Path:
    """Path of ``ur10_robot.urdf`` inside the installed ``example-robot-data`` distribution.

    Raises:
        FileNotFoundError: the distribution is not installed or holds no UR10 URDF.
    """
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise FileNotFoundError(
            "the Python distribution 'example-robot-data' is not installed (pip install example-robot-data)"
        ) from exc
    for f in dist.files or ():
        if str(f).endswith(_URDF_IN_PACKAGE):
            path = Path(str(dist.locate_file(f)))
            if path.is_file():
                return path
    raise FileNotFoundError(f"example-robot-data {dist.version} holds no {_URDF_IN_PACKAGE}")


def example_robot_data_robots_dir() -> Path:
    """The ``robots`` folder of ``example-robot-data`` (what ``package://example-robot-data/robots`` means)."""
    return ur10_urdf_path().parents[2]


@dataclass(frozen=True)
class Limits:
    """Joint and tool limits of the arm.

    Attributes:
        position_min: lower joint positions [rad].
        position_max: upper joint positions [rad].
        velocity: joint speed limits [rad/s].
        acceleration: joint acceleration limits [rad/s^2].
        jerk: joint jerk limits [rad/s^3].
        tool_speed: TCP linear speed limit [m/s].
    """

    position_min: tuple[float, ...]
    position_max: tuple[float, ...]
    velocity: tuple[float, ...]
    acceleration: tuple[float, ...]
    jerk: tuple[float, ...]
    tool_speed: float

    @property
    def dof(self) -> int:
        return len(self.velocity)

    def scaled(self, fraction: float) -> Limits:
        """Limits with velocity, acceleration, jerk and tool speed scaled by ``fraction``.

        Position limits are kept: they are geometric, not a rate.
        """
        return replace(
            self,
            velocity=tuple(v * fraction for v in self.velocity),
            acceleration=tuple(a * fraction for a in self.acceleration),
            jerk=tuple(j * fraction for j in self.jerk),
            tool_speed=self.tool_speed * fraction,
        )

    def with_tool_speed(self, tool_speed: float) -> Limits:
        """The same limits with another TCP speed limit [m/s] (e.g. 0.25 m/s near a human)."""
        return replace(self, tool_speed=float(tool_speed))

    def arrays(self) -> dict[str, NDArray[np.float64]]:
        """The limits as float arrays keyed by field name."""
        return {
            "position_min": np.array(self.position_min),
            "position_max": np.array(self.position_max),
            "velocity": np.array(self.velocity),
            "acceleration": np.array(self.acceleration),
            "jerk": np.array(self.jerk),
        }
