"""The phases a simulated human's command script is made of, and the state of each hand.

A script (:data:`_Script`) yields phases: a minimum-jerk hand move (:class:`_Move`), a dwell
(:class:`_Dwell`) or a wait for a condition (:class:`_WaitUntil`); raising :class:`_Failed` ends
its command as failed.  Internal to :mod:`skills.human`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Generator
from dataclasses import dataclass

import numpy as np

from skills.human.commands import Command
from skills.human.frames import Vec, slerp

#: Finger aperture [m] of an open hand (thumb to index).
OPEN_APERTURE = 0.10


class _Failed(Exception):
    """Raised inside a command script to end the command as failed."""


@dataclass
class _Move:
    """Move ``hand`` to ``goal`` (position, orientation) in ``duration`` [s], arcing up by
    ``lift`` [m] half-way."""

    hand: str
    goal: tuple[Vec, Vec]
    duration: float
    lift: float = 0.0
    start: tuple[Vec, Vec] | None = None
    t0: float = 0.0


@dataclass
class _Dwell:
    duration: float
    t0: float = 0.0


@dataclass
class _WaitUntil:
    condition: Callable[[], bool]
    timeout: float
    t0: float = 0.0
    timed_out: bool = False


_Phase = _Move | _Dwell | _WaitUntil
_Script = Generator[_Phase, None, None]


@dataclass
class _Active:
    command: Command
    script: _Script
    phase: _Phase | None
    t_start: float
    resumable: bool = True


@dataclass
class _HandState:
    position: Vec
    orientation: Vec
    aperture: float = OPEN_APERTURE
    held: str | None = None
    grasp: tuple[Vec, Vec] | None = None  # part frame in the hand frame
    other_holds: bool = False  # another agent still holds the part (hand must not move it)


def _min_jerk(s: float) -> float:
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def _move_pose(move: _Move, tau: float) -> tuple[Vec, Vec]:
    assert move.start is not None
    p0, q0 = move.start
    p1, q1 = move.goal
    s = _min_jerk(min(max(tau, 0.0), 1.0))
    pos = p0 + (p1 - p0) * s + np.array([0.0, 0.0, move.lift * math.sin(math.pi * s)])
    return pos, slerp(q0, q1, s)


def _peak_speed_unit(p0: Vec, p1: Vec, lift: float) -> float:
    """Peak speed [m/s] of a 1-second move (speed scales with 1/duration)."""
    taus = np.linspace(0.0, 1.0, 201)
    pts = np.array([p0 + (p1 - p0) * _min_jerk(t) for t in taus])
    pts[:, 2] += lift * np.sin(np.pi * np.array([_min_jerk(t) for t in taus]))
    speeds = np.linalg.norm(np.diff(pts, axis=0), axis=1) / (taus[1] - taus[0])
    return float(speeds.max())


__all__ = ["OPEN_APERTURE", "_Active", "_Dwell", "_Failed", "_HandState", "_Move", "_Phase", "_Script",
           "_WaitUntil", "_min_jerk", "_move_pose", "_peak_speed_unit"]
