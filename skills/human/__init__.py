"""The simulated human: a kinematic two-handed worker that carries out commands in simulated
time, can be told to deviate, is visible to the safety layer, and records its hand motion.

``skills.human.pybullet_world`` (imported on demand, it needs pybullet) puts it in a cell.
"""

from skills.human.commands import (
    HANDS,
    Command,
    CommandResult,
    Drop,
    Hold,
    HumanEvent,
    Insert,
    Pick,
    Place,
    Present,
    ReachInto,
    Receive,
    Retreat,
    Wait,
)
from skills.human.human import (
    MAX_HAND_SPEED,
    HumanLayout,
    HumanMotion,
    HumanTiming,
    SimulatedHuman,
)
from skills.human.world import PartWorld

__all__ = [
    "HANDS",
    "MAX_HAND_SPEED",
    "Command",
    "CommandResult",
    "Drop",
    "Hold",
    "HumanEvent",
    "HumanLayout",
    "HumanMotion",
    "HumanTiming",
    "Insert",
    "PartWorld",
    "Pick",
    "Place",
    "Present",
    "ReachInto",
    "Receive",
    "Retreat",
    "SimulatedHuman",
    "Wait",
]
