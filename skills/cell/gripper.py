"""The parallel two-finger gripper on the UR10 flange, and the robot URDF built at run time.

The gripper is appended as links to the UR10 URDF of ``example-robot-data`` and written to a
temporary folder (the installed URDF is read, never copied into the project). Geometry, in the
flange frame ``tool0`` (z out of the flange; the fingers close along y):

    palm      box 0.05 x 0.14 x 0.04 m, from z = 0 to z = 0.04
    fingers   boxes 0.02 x 0.012 x 0.07 m below the palm, inner faces at y = +-gap/2
    tcp       between the finger pads, 0.01 m above the finger tips: z = 0.10 m

Stroke: gap 0 to 0.10 m (each finger joint 0 to 0.05 m).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from skills.motion import example_robot_data_robots_dir, ur10_urdf_path


@dataclass(frozen=True)
class GripperGeometry:
    """Dimensions of the gripper [m], forces [N] and speeds [m/s]."""

    palm_size: tuple[float, float, float] = (0.05, 0.14, 0.04)
    finger_size: tuple[float, float, float] = (0.02, 0.012, 0.07)
    max_gap: float = 0.10
    tip_to_tcp: float = 0.01
    palm_mass: float = 0.6
    finger_mass: float = 0.05
    grip_force: float = 60.0
    finger_speed: float = 0.15
    friction: float = 1.0

    @property
    def tcp_offset(self) -> float:
        """Distance flange -> TCP along the flange z [m]."""
        return self.palm_size[2] + self.finger_size[2] - self.tip_to_tcp


GRIPPER = GripperGeometry()

FINGER_JOINTS = ("finger_left_joint", "finger_right_joint")
TCP_LINK = "tcp"


def _box_link(name: str, size: tuple[float, float, float], xyz: tuple[float, float, float], mass: float,
              rgba: str, visual: bool) -> str:
    sx, sy, sz = size
    x, y, z = xyz
    ixx = mass * (sy * sy + sz * sz) / 12.0
    iyy = mass * (sx * sx + sz * sz) / 12.0
    izz = mass * (sx * sx + sy * sy) / 12.0
    geom = f'<origin xyz="{x} {y} {z}" rpy="0 0 0"/><geometry><box size="{sx} {sy} {sz}"/></geometry>'
    vis = f'<visual>{geom}<material name="{name}_m"><color rgba="{rgba}"/></material></visual>' if visual else ""
    return (
        f'<link name="{name}">{vis}<collision>{geom}</collision>'
        f'<inertial><origin xyz="{x} {y} {z}" rpy="0 0 0"/><mass value="{mass}"/>'
        f'<inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial></link>'
    )


def gripper_urdf_fragment(g: GripperGeometry = GRIPPER, visual: bool = True) -> str:
    """URDF links and joints of the gripper, attached to ``tool0``."""
    px, py, pz = g.palm_size
    fx, fy, fz = g.finger_size
    half = g.max_gap / 2.0
    parts = [
        _box_link("gripper_palm", g.palm_size, (0.0, 0.0, pz / 2.0), g.palm_mass, "0.2 0.2 0.2 1", visual),
        '<joint name="gripper_mount" type="fixed"><parent link="tool0"/><child link="gripper_palm"/>'
        '<origin xyz="0 0 0" rpy="0 0 0"/></joint>',
    ]
    for side, yaw in (("left", 0.0), ("right", 3.14159265359)):
        parts.append(_box_link(f"finger_{side}", g.finger_size, (0.0, fy / 2.0, fz / 2.0), g.finger_mass,
                               "0.7 0.7 0.7 1", visual))
        # The finger frame sits at the palm's underside; its z points away from the flange.
        parts.append(
            f'<joint name="finger_{side}_joint" type="prismatic"><parent link="gripper_palm"/>'
            f'<child link="finger_{side}"/><origin xyz="0 0 {pz}" rpy="0 0 {yaw}"/>'
            f'<axis xyz="0 1 0"/><limit lower="0" upper="{half}" effort="{g.grip_force}" '
            f'velocity="{g.finger_speed}"/></joint>'
        )
    parts.append('<link name="tcp"><inertial><mass value="0.001"/><inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial></link>')
    parts.append(
        f'<joint name="tcp_joint" type="fixed"><parent link="tool0"/><child link="tcp"/>'
        f'<origin xyz="0 0 {g.tcp_offset}" rpy="0 0 0"/></joint>'
    )
    del px, py, fx
    return "\n".join(parts)


def write_robot_urdf(folder: Path, visual: bool, g: GripperGeometry = GRIPPER) -> Path:
    """Write the UR10 + gripper URDF into ``folder`` and return its path.

    ``package://example-robot-data/robots/`` mesh references become absolute paths into the
    installed package; with ``visual=False`` the visual meshes are dropped (faster loading in
    DIRECT mode: collision meshes are kept).
    """
    text = ur10_urdf_path().read_text()
    text = text.replace("package://example-robot-data/robots/", str(example_robot_data_robots_dir()) + "/")
    if not visual:
        text = re.sub(r"<visual>.*?</visual>", "", text, flags=re.S)
    text = text.replace("</robot>", gripper_urdf_fragment(g, visual) + "\n</robot>")
    path = folder / "ur10_gripper.urdf"
    path.write_text(text)
    return path
