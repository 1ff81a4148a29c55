"""The simulated world: the pybullet cell with the UR10, the simulated human as a body beside it,
whole-body safety (SSM and PFL) and perception, as a :class:`skills.world.World` for skills.

- :mod:`skills.simworld.world`: :class:`SimWorld` (see its module doc for the deviations), with
  the robot's steps in :mod:`skills.simworld.robot_steps`, the person's in
  :mod:`skills.simworld.human_steps` and what both share in :mod:`skills.simworld.parts`;
- :mod:`skills.simworld.layout`: where the person, the parts, the fixture stand;
- :mod:`skills.simworld.proximity`: whole-body distances, robot point speeds and contacts in the
  cell's pybullet world, each control period;
- :mod:`skills.simworld.confirm`: real-human mode at a terminal.
"""

from skills.simworld.confirm import TerminalConfirm
from skills.simworld.world import CONTROL_PERIOD_S, DEVIATIONS, PERSON_FAILED, Confirm, SimWorld

__all__ = ["CONTROL_PERIOD_S", "DEVIATIONS", "PERSON_FAILED", "Confirm", "SimWorld", "TerminalConfirm"]
