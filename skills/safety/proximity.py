"""What the whole-body monitor reads each control period: the nearest robot point to every body
region, its speeds, and whether the region could be clamped.

These are plain data (no pybullet): :mod:`skills.simworld.proximity` fills them from the cell's
pybullet world; a test or another simulator may fill them in any other way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Vec = NDArray[np.float64]

#: A body part counts as clamped (``RegionProximity.clamped``) only within this distance [m] of
#: the robot (beyond it SSM rules; the monitor anticipates the part coming within it).
CLAMP_CHECK_RANGE_M = 0.5


@dataclass(frozen=True)
class RegionProximity:
    """The robot as seen from one body part.

    ``part``: the body part (``right_hand``); ``region``: its row in the limits file (``hand``);
    ``distance`` [m] between the part's surface and the nearest robot geometry (negative:
    penetration, a contact); ``robot_link``: the nearest robot link (``part:NAME`` for the
    carried part); ``robot_point``, ``human_point`` [m]: the nearest points; ``nominal_speed``
    [m/s]: the planned speed of the robot point at time scale 1; ``scaling_speed`` [m/s]: the
    largest such speed over the robot geometry within the look-ahead distance of the part (what
    the scale is computed from, so that a faster link that is nearly as near is covered too);
    ``speed`` [m/s]: the measured speed of the robot point; ``approach_speed`` [m/s]: the
    robot point's speed into the body along the contact normal (> 0: closing); ``clamped``: the
    part is near a fixed surface or part, where it could be pinched (quasi-static limits);
    ``clampable``: it is near one, whatever its distance to the robot (it would be ``clamped``
    once the robot came within the clamping check range: what the monitor anticipates);
    ``clamp_margin`` [m]: how far the part is beyond the clamping gap of the nearest fixed
    surface or part (0 where ``clampable``; inf where none is measured): the monitor anticipates
    the part's own motion closing it.
    """

    part: str
    region: str
    distance: float
    robot_link: str
    robot_point: Vec
    human_point: Vec
    nominal_speed: float
    scaling_speed: float
    speed: float
    approach_speed: float
    clamped: bool
    clampable: bool = False
    clamp_margin: float = math.inf


@dataclass(frozen=True)
class Proximity:
    """One control period's view: the time [s] the distances were measured at, one entry per
    body part, the robot's payload [kg] (gripper and carried part), the tool's planned speed at
    scale 1 [m/s] and its measured speed [m/s]; ``braking_rate`` [1/s]: the rate at which the
    executor's time scale is sure to fall if a stop is commanded now
    (:meth:`skills.motion.online.TimeScaler.braking_rate`; None: the monitor's own constant);
    ``braking_rate_ahead`` [1/s]: the least such rate over the rest of the move (what the
    monitor's scale steers by; None: ``braking_rate``)."""

    time_s: float
    regions: tuple[RegionProximity, ...]
    payload_kg: float
    tool_nominal_speed: float
    tool_speed: float
    braking_rate: float | None = None
    braking_rate_ahead: float | None = None


__all__ = ["CLAMP_CHECK_RANGE_M", "Proximity", "RegionProximity"]
