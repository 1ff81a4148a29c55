"""Where the simulated human stands and how long its moves take.

:class:`HumanLayout`: its station (position, facing, shoulders, reach, rest poses, head and
chest); :class:`HumanTiming`: the seeded durations of its reaches and dwells (Fitts' law and
log-normal dwells).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skills.human.frames import Vec, vec3


@dataclass(frozen=True)
class HumanTiming:
    """Seeded duration model of the human's motions.

    Reach time follows Fitts' law in Shannon form, ``T = a + b log2(D / W + 1)`` with ``D`` the
    distance [m] and ``W`` the target tolerance [m], multiplied by log-normal variability; the
    constants give 0.6-0.9 s for a 0.3-0.6 m reach, the range of MTM-1 reach times for such
    distances.  Grasp, release and fine-alignment dwell times are log-normal around the given
    medians [s].  Every duration is stretched if needed so that the hand never exceeds
    :data:`MAX_HAND_SPEED`.
    """

    fitts_a: float = 0.25
    fitts_b: float = 0.10
    target_width: float = 0.02
    fine_width: float = 0.004
    spread: float = 0.15
    grasp_median: float = 0.35
    release_median: float = 0.25
    align_median: float = 0.8
    dwell_spread: float = 0.2

    def reach(self, rng: np.random.Generator, distance: float, width: float | None = None) -> float:
        """Duration [s] of a reach over ``distance`` [m] to a target of tolerance ``width``."""
        w = self.target_width if width is None else width
        base = self.fitts_a + self.fitts_b * math.log2(distance / w + 1.0)
        return float(base * rng.lognormal(0.0, self.spread))

    def dwell(self, rng: np.random.Generator, median: float) -> float:
        """A log-normal dwell time [s] around ``median`` [s]."""
        return float(median * rng.lognormal(0.0, self.dwell_spread))


@dataclass(frozen=True)
class HumanLayout:
    """Where the human stands and how far it reaches.

    ``position`` is the point [m] on the work-surface plane in front of the chest; the human
    faces along ``facing`` (a unit vector in the xy-plane).  Shoulders sit ``shoulder_height``
    [m] above it and ``shoulder_half_width`` [m] to each side; a hand reaches at most ``reach``
    [m] from its shoulder (an arm of about 0.7 m and a lean of the torso); at rest each hand is ``rest_forward`` [m] in front of the body and
    ``rest_height`` [m] above the surface.
    """

    position: tuple[float, float, float] = (1.10, -0.15, 0.0)
    facing: tuple[float, float] = (-1.0, 0.0)
    shoulder_height: float = 0.45
    shoulder_half_width: float = 0.19
    reach: float = 0.90
    rest_forward: float = 0.22
    rest_height: float = 0.12
    head_height: float = 0.70

    def _axes(self) -> tuple[Vec, Vec]:
        fwd = np.array([self.facing[0], self.facing[1], 0.0])
        fwd = fwd / np.linalg.norm(fwd)
        right = np.array([fwd[1], -fwd[0], 0.0])  # facing x right-hand side, z up
        return fwd, right

    def shoulder(self, hand: str) -> Vec:
        """Shoulder position [m] of ``hand``."""
        fwd, right = self._axes()
        side = 1.0 if hand == "right" else -1.0
        return (
            vec3(self.position)
            + side * self.shoulder_half_width * right
            + np.array([0.0, 0.0, self.shoulder_height])
        )

    def rest(self, hand: str) -> Vec:
        """Rest position [m] of ``hand``."""
        fwd, right = self._axes()
        side = 1.0 if hand == "right" else -1.0
        return (
            vec3(self.position)
            + self.rest_forward * fwd
            + side * 0.15 * right
            + np.array([0.0, 0.0, self.rest_height])
        )

    def head(self) -> Vec:
        """Head centre [m]."""
        return vec3(self.position) + np.array([0.0, 0.0, self.head_height]) - 0.05 * self._axes()[0]

    def chest(self) -> Vec:
        """Chest centre [m]."""
        return vec3(self.position) + np.array([0.0, 0.0, self.shoulder_height - 0.12])


__all__ = ["HumanLayout", "HumanTiming"]
