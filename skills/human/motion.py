"""The recorded motion of the simulated human (hand and finger-sensor trajectories in the row
layout of the 3rdHand recordings)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class HumanMotion:
    """Recorded motion of the human.

    ``times`` (N,) [s]; ``hand_positions[hand]`` (N, 3) [m]; ``held[hand]`` (N,) the part held
    or ``""``; ``sensors[name]`` (N, 7) rows ``x y z qw qx qy qz`` (the 3rdHand ``poses.dat``
    layout) for the finger sensors ``/human/{rh,lh}/{thumb,index,middle}``.
    """

    times: np.ndarray
    hand_positions: dict[str, np.ndarray]
    held: dict[str, np.ndarray]
    sensors: dict[str, np.ndarray] = field(default_factory=dict)


_SENSOR_PREFIX = {"right": "/human/rh/", "left": "/human/lh/"}
FINGERS: tuple[str, ...] = ("thumb", "index", "middle")


__all__ = ["FINGERS", "HumanMotion"]
