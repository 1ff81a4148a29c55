"""The simulated human as a body: capsules tagged with ISO/TS 15066 body regions.

Each :class:`BodyPart` is a capsule (segment ``a``-``b`` [m] and radius [m]; a sphere when
``a == b``) named after the part (``right_lower_arm``) and tagged with its body region in the
limits file (``lower_arm``, see :mod:`skills.safety.pfl`).  :func:`body_parts` poses them from
the kinematic human: head, neck, chest and abdomen from its stance, each arm from its shoulder to
its hand's grasp point (the elbow by two-link inverse kinematics, bending down and out).  The legs
stand below the table top (z < 0), out of the robot's reach, and are not modelled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from skills.human.commands import HANDS
from skills.human.frames import Vec

#: Segment lengths [m]: shoulder to elbow, elbow to wrist, wrist to the grasp point.
UPPER_ARM_M = 0.30
LOWER_ARM_M = 0.27
WRIST_TO_GRASP_M = 0.07
#: Capsule radii [m].
HEAD_RADIUS_M = 0.10
NECK_RADIUS_M = 0.055
TORSO_RADIUS_M = 0.11
UPPER_ARM_RADIUS_M = 0.05
LOWER_ARM_RADIUS_M = 0.04
HAND_RADIUS_M = 0.045
#: The grasp point lies this far [m] inside the hand capsule's far end (fingers beyond it).
FINGER_BEYOND_GRASP_M = 0.03


@dataclass(frozen=True)
class BodyPart:
    """A capsule of the body: ``name``, ISO ``region``, end points ``a``, ``b`` [m], ``radius`` [m]."""

    name: str
    region: str
    a: tuple[float, float, float]
    b: tuple[float, float, float]
    radius: float

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.subtract(self.b, self.a)))

    def distance(self, point: Vec) -> float:
        """Distance [m] from ``point`` to the capsule's surface (negative inside)."""
        a, b, p = np.asarray(self.a), np.asarray(self.b), np.asarray(point, dtype=float)
        ab = b - a
        n = float(ab @ ab)
        s = 0.0 if n < 1e-12 else float(np.clip((p - a) @ ab / n, 0.0, 1.0))
        return float(np.linalg.norm(p - (a + s * ab))) - self.radius


def _t(v: Vec) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def elbow_position(shoulder: Vec, wrist: Vec, side: Vec) -> Vec:
    """The elbow [m] of an arm from ``shoulder`` to ``wrist``: two-link inverse kinematics with
    the elbow bending downwards and out to ``side`` (a unit vector); on the straight line when
    the wrist is beyond the arm's length (the reach of the model includes a lean)."""
    d_vec = wrist - shoulder
    d = float(np.linalg.norm(d_vec))
    total = UPPER_ARM_M + LOWER_ARM_M
    if d < 1e-9:
        return shoulder + np.array([0.0, 0.0, -UPPER_ARM_M])
    u = d_vec / d
    if d >= total - 1e-9:
        return shoulder + u * (d * UPPER_ARM_M / total)
    d = max(d, abs(UPPER_ARM_M - LOWER_ARM_M) + 1e-6)
    along = (UPPER_ARM_M**2 - LOWER_ARM_M**2 + d * d) / (2.0 * d)
    h = math.sqrt(max(UPPER_ARM_M**2 - along * along, 0.0))
    bend = np.array([0.0, 0.0, -1.0]) + 0.5 * side
    bend = bend - (bend @ u) * u
    nb = float(np.linalg.norm(bend))
    if nb < 1e-9:
        bend = np.cross(u, np.array([0.0, 0.0, 1.0]))
        nb = float(np.linalg.norm(bend)) or 1.0
    return shoulder + along * u + h * bend / nb


#: The last few poses computed (the body is a function of the layout and the hands' positions).
_CACHE: dict[tuple[object, ...], tuple[BodyPart, ...]] = {}
_CACHE_SIZE = 64


def body_parts(human: object) -> tuple[BodyPart, ...]:
    """The capsules of a :class:`skills.human.SimulatedHuman` as it stands now (sorted by name)."""
    lay = human.layout  # type: ignore[attr-defined]
    hands = human.hands  # type: ignore[attr-defined]
    key = (lay,) + tuple(tuple(float(x) for x in hands[h].position) for h in HANDS)
    cached = _CACHE.get(key)
    if cached is None:
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.clear()
        cached = _CACHE[key] = _pose(lay, hands)
    return cached


def _pose(lay: Any, hands: Any) -> tuple[BodyPart, ...]:
    """The capsules for layout ``lay`` and hands ``hands`` (see :func:`body_parts`)."""
    fwd, right = lay._axes()
    head = lay.head()
    mid_shoulder = 0.5 * (lay.shoulder("right") + lay.shoulder("left"))
    chest = lay.chest()
    parts = [
        BodyPart("head", "head", _t(head), _t(head), HEAD_RADIUS_M),
        BodyPart("neck", "neck", _t(mid_shoulder + np.array([0.0, 0.0, 0.02])),
                 _t(head - np.array([0.0, 0.0, HEAD_RADIUS_M + 0.01])), NECK_RADIUS_M),
        BodyPart("chest", "chest", _t(chest - 0.09 * right), _t(chest + 0.09 * right), TORSO_RADIUS_M),
    ]
    belly = chest - np.array([0.0, 0.0, 0.21])
    parts.append(BodyPart("abdomen", "abdomen", _t(belly - 0.07 * right), _t(belly + 0.07 * right),
                          TORSO_RADIUS_M))
    for hand in HANDS:
        side = right if hand == "right" else -right
        shoulder = lay.shoulder(hand)
        grasp = np.asarray(hands[hand].position, dtype=float)
        to_grasp = grasp - shoulder
        dist = float(np.linalg.norm(to_grasp))
        u = to_grasp / dist if dist > 1e-9 else fwd
        wrist = grasp - WRIST_TO_GRASP_M * u
        tip = grasp + FINGER_BEYOND_GRASP_M * u
        elbow = elbow_position(shoulder, wrist, side)
        parts.append(BodyPart(f"{hand}_upper_arm", "upper_arm", _t(shoulder), _t(elbow), UPPER_ARM_RADIUS_M))
        parts.append(BodyPart(f"{hand}_lower_arm", "lower_arm", _t(elbow), _t(wrist), LOWER_ARM_RADIUS_M))
        parts.append(BodyPart(f"{hand}_hand", "hand", _t(wrist), _t(tip), HAND_RADIUS_M))
    return tuple(sorted(parts, key=lambda p: p.name))


__all__ = ["BodyPart", "body_parts", "elbow_position"]
