"""Anticipating that a body part comes to be clamped while the robot stops: the constants by which
the whole-body monitor's scale (:mod:`skills.safety.monitor`) keeps a robot point within the
clamping bound of a part that is not clamped yet, and the test for a part that comes within the
clamping gap of a fixed surface or part by its own motion (``RegionProximity.clamp_margin``).

These bear on the scale only: whether a sample is a violation counts a part as clamped only once
it is within the gap (``RegionProximity.clamped``).
"""

from __future__ import annotations

import math

from skills.safety.proximity import CLAMP_CHECK_RANGE_M, RegionProximity
from skills.safety.ssm_braking import Ssm, human_speed

#: The scale keeps a robot point within the clamping bound this many control periods ahead:
#: from one sample to the next the bound's room falls by the period's travel, and at the first
#: contact by up to one period's more (the whole period counts as compression).  With the
#: bound of the sample itself the point ran up to 10 % above it while it tightened (by up to
#: P / t = 11 % a period near a clamped part, more than the 4 % of the planning fraction).
CLAMP_SCALE_AHEAD_PERIODS = 2
#: The scale also keeps a robot point within the clamping bound of a body part that is not
#: clamped now but within this distance [m] of it and approaching it at
#: :data:`CLAMP_ANTICIPATION_SPEED` or faster: such a part may come within the clamping gap
#: while the robot stops (a hand reaching at 1.6 m/s covers 0.18 m in the 0.11 s of a stop
#: from 0.2 m/s), and the bound then applies at once.
CLAMP_ANTICIPATION_M = 0.5
#: [m/s]: a part this fast covers the cell's 3 cm clamping gap within the longest stop
#: (``T_r + L + P + 1 / rate`` = 0.32 s); a slower one that is not clamped stays so meanwhile.
CLAMP_ANTICIPATION_SPEED = 0.1


def surface_speed(r: RegionProximity, t: float, last: tuple[float, float] | None, ssm: Ssm) -> float:
    """The part's own approach speed [m/s], ``>= 0``, to the clamping gap of its nearest fixed
    surface or part: the rate at which ``clamp_margin`` closes since ``last`` (its time [s] and
    margin [m] one control period before; the surfaces are fixed, so all of it is the person's);
    ISO 13855's K (:func:`human_speed`) where there is no such sample or no finite margin then;
    0 where no surface is near (an infinite margin)."""
    if not math.isfinite(r.clamp_margin):
        return 0.0
    if last is None or abs(t - last[0] - ssm.control_period) > 1e-6 or not math.isfinite(last[1]):
        return human_speed(ssm.params, r.clamp_margin)
    return max(0.0, (last[1] - r.clamp_margin) / ssm.control_period)


def clamp_ahead(r: RegionProximity, speed: float, steering: Ssm, keep_out: bool) -> bool:
    """Whether a part that is not clamped now, within the clamping check range of the robot,
    could come within the clamping gap of a fixed surface or part by its own motion (at
    ``speed``, :func:`surface_speed`) before the robot has stopped: its ``clamp_margin`` within
    ``speed`` times the longest stop from now, ``T_r + L + P + 2 P + 1 / rate`` (the braking
    ``steering`` the scale steers by; 0.34 s at 4 /s).  Keep-out parts are never clamped (SSM
    alone)."""
    if r.clamped or keep_out or r.distance >= CLAMP_CHECK_RANGE_M:
        return False
    stop = steering.params.reaction_time + steering.latency \
        + (1 + CLAMP_SCALE_AHEAD_PERIODS) * steering.control_period + 1.0 / steering.scale_rate
    return r.clamp_margin <= speed * stop


__all__ = ["CLAMP_ANTICIPATION_M", "CLAMP_ANTICIPATION_SPEED", "CLAMP_SCALE_AHEAD_PERIODS", "clamp_ahead",
           "surface_speed"]
