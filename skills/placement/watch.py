"""Watching the whole cell during a plan run: parts knocked out of place, parts penetrating.

A run counts as an assembly only when every placed part is in its slot (measured by the
assembly) **and** nothing else was disturbed: every part but the root (waiting on the table or
in its rack, including the parts a plan leaves out, or already placed) is watched before and
after each step but its own, and one that moved by more than :data:`KNOCK_POSITION_M` or
turned by more than :data:`KNOCK_ROTATION_DEG` was knocked by that step.  At the end, every pair of parts is checked
for penetration with pybullet's closest points (which ignore the collision filter that lets a
child pass through its parent while joining): a depth beyond :data:`PENETRATION_M` means two
parts are inside each other, which no real assembly can be.  A joined child and its parent
overlap by design where the product's own slot makes them (a tenon in its groove: the study's
chair back sits 5 mm into the seating at its reference pose); for such a pair the depth
allowed is the depth the two bodies have with the child exactly at its slot (with the turn
about its free axis it was placed with), plus :data:`JOINED_PENETRATION_M`: a child pushed
a few millimetres into its parent is a position error the slot's tolerance judges (the shipped
chair's first leg sits 1.3 mm too deep and 0.5 deg tilted: 2.2 mm beyond its slot's overlap).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import combinations
from typing import Any

import numpy as np

from skills.placement.geometry import F64

#: A waiting part that moved this far [m] or turned this much [deg] during a step was knocked.
KNOCK_POSITION_M = 0.01
KNOCK_ROTATION_DEG = 10.0
#: Two parts may overlap by this much [m] (contact, mesh tessellation) before they penetrate.
PENETRATION_M = 0.002
#: A joined child may lie this much deeper in its parent than at its slot [m].
JOINED_PENETRATION_M = 0.005


@dataclass(frozen=True)
class Knocked:
    part: str
    step: str  #: the step during which it moved
    moved_mm: float
    turned_deg: float

    def as_dict(self) -> dict[str, Any]:
        return {"part": self.part, "during": self.step, "moved_mm": round(self.moved_mm, 1),
                "turned_deg": round(self.turned_deg, 1)}


@dataclass(frozen=True)
class Penetration:
    a: str
    b: str
    depth_mm: float

    def as_dict(self) -> dict[str, Any]:
        return {"parts": [self.a, self.b], "depth_mm": round(self.depth_mm, 1)}


def knocked(before: dict[str, F64], after: dict[str, F64], step: str) -> list[Knocked]:
    """The parts of ``before`` that moved or turned beyond the limits by ``after`` (sorted)."""
    out = []
    for name in sorted(before):
        T0, T1 = before[name], after[name]
        moved = float(np.linalg.norm(T1[:3, 3] - T0[:3, 3]))
        c = float(np.clip((np.trace(T0[:3, :3].T @ T1[:3, :3]) - 1.0) / 2.0, -1.0, 1.0))
        turned = math.degrees(math.acos(c))
        if moved > KNOCK_POSITION_M or turned > KNOCK_ROTATION_DEG:
            out.append(Knocked(name, step, 1000.0 * moved, turned))
    return out


def depth_m(p: Any, a: int, b: int) -> float:
    """How deep two bodies overlap [m] (0 when apart)."""
    return max([-float(c[8]) for c in p.getClosestPoints(a, b, 0.0)] + [0.0])


def gap_m(p: Any, a: int, b: int, within: float) -> tuple[float, int]:
    """How far apart two bodies' collision shapes are [m] (negative: they overlap by that
    much) and at how many of pybullet's closest points they lie within ``within`` of each
    other; ``(inf, 0)`` when farther apart than ``within``.  pybullet's closest points ignore
    the collision filter that lets a child pass through its parent."""
    points = [float(c[8]) for c in p.getClosestPoints(a, b, within)]
    return (min(points), len(points)) if points else (math.inf, 0)


def penetrations(p: Any, ids: dict[str, int], allowed_m: dict[tuple[str, str], float] | None = None) -> list[Penetration]:
    """Every pair of part bodies that overlaps by more than :data:`PENETRATION_M`, or, for a
    joined pair of ``allowed_m`` (the depth at the slot, per sorted pair of names), by more than
    that plus :data:`JOINED_PENETRATION_M` (sorted)."""
    out = []
    for a, b in combinations(sorted(ids), 2):
        depth = depth_m(p, ids[a], ids[b])
        limit = PENETRATION_M if (a, b) not in (allowed_m or {}) else (allowed_m or {})[(a, b)] + JOINED_PENETRATION_M
        if depth > limit:
            out.append(Penetration(a, b, 1000.0 * depth))
    return out
