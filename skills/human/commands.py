"""The commands a simulated human carries out, one after the other.

A human's plan is a sequence of these frozen values.  ``hand`` is ``"right"`` or ``"left"``
(:data:`HANDS`).  Positions [m] in the world frame, durations [s] of simulated time.
"""

from __future__ import annotations

from dataclasses import dataclass

HANDS: tuple[str, ...] = ("right", "left")


@dataclass(frozen=True)
class Pick:
    """Reach to a part, grasp it and lift it (the whole compound if ``part`` is inside one)."""

    part: str
    hand: str = "right"


@dataclass(frozen=True)
class Place:
    """Carry the part held in ``hand`` to ``position`` (its bottom centre) and let go."""

    position: tuple[float, float, float]
    hand: str = "right"
    location: str = ""


@dataclass(frozen=True)
class Insert:
    """Carry the part held in ``hand`` onto part ``onto``, its bottom centre at ``offset``
    [m] in the frame of ``onto``'s compound root, align, let go.  The part ends aligned with
    the root's orientation.  With ``hold_on`` the hand keeps its grip after the join (onto a
    part another agent holds: both hold the compound until a :class:`Drop`)."""

    onto: str
    offset: tuple[float, float, float]
    hand: str = "right"
    hold_on: bool = False


@dataclass(frozen=True)
class Receive:
    """Put ``hand`` at ``position`` and wait until another agent presents a part there, grasp
    it, wait until that agent lets go, and take it.  Fails after ``timeout`` [s]."""

    position: tuple[float, float, float]
    hand: str = "right"
    timeout: float = 20.0
    part: str = ""


@dataclass(frozen=True)
class Hold:
    """Keep ``hand`` (and what it holds) still for ``duration`` [s]."""

    duration: float
    hand: str = "right"


@dataclass(frozen=True)
class Wait:
    """Do nothing for ``duration`` [s]."""

    duration: float


@dataclass(frozen=True)
class Retreat:
    """Bring ``hand`` back to its rest pose beside the body."""

    hand: str = "right"


@dataclass(frozen=True)
class Present:
    """Carry the part held in ``hand`` until its bottom centre is at ``position`` [m] and keep
    it there, for the other agent to work on (a mount onto it); the next command moves on."""

    position: tuple[float, float, float]
    hand: str = "right"


@dataclass(frozen=True)
class Drop:
    """Open ``hand`` where it is: the held part falls."""

    hand: str = "right"


@dataclass(frozen=True)
class ReachInto:
    """Reach ``hand`` to ``target`` (e.g. inside the robot's workspace), stay ``dwell`` [s],
    and come back to rest."""

    target: tuple[float, float, float]
    dwell: float = 1.0
    hand: str = "right"


Command = Pick | Place | Insert | Receive | Hold | Wait | Retreat | Present | Drop | ReachInto


@dataclass(frozen=True)
class CommandResult:
    """How one command ended: ``status`` is ``"succeeded"`` or ``"failed"`` (``reason`` why)."""

    command: Command
    status: str
    t_start: float
    t_end: float
    reason: str = ""


@dataclass(frozen=True)
class HumanEvent:
    """Ground truth of what the human did: ``kind`` is one of ``picked``, ``placed``,
    ``inserted``, ``received``, ``presented``, ``dropped``, ``reached_into``; ``target`` the location, the
    part inserted onto, or empty."""

    t: float
    kind: str
    part: str
    hand: str
    target: str = ""
