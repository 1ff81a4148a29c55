"""What the whole-body monitor (:mod:`skills.safety.monitor`) decides and records: the modes of a
sample, a body part's verdict at one sample, the per-trajectory summary (the ``safety`` object
of a trajectory record) and the speed ratio of a robot point."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

MODES = ("free", "ssm_reduced", "pfl", "stopped")
#: A robot point slower than this [m/s] counts as standing still for the speed ratio: the
#: position controller's settling at the end of a move (measured: up to about 2 mm/s), a
#: tenth of UR's 50 mm/s tool-speed safety tolerance (REFERENCE.md).
STANDSTILL_POINT_SPEED = 0.005

@dataclass
class TrajectorySafety:
    """The summary of every sample of one motion (the ``safety`` object of a trajectory record)."""

    samples: int = 0
    time_s: dict[str, float] = field(default_factory=lambda: dict.fromkeys(MODES, 0.0))
    max_speed_ratio: float = 0.0
    min_separation_m: float | None = None
    nearest: dict[str, str] | None = None
    contacts: int = 0
    max_contact_force_n: float = 0.0
    max_contact_force_region: str | None = None
    max_contact_force_ratio: float = 0.0
    violations: int = 0
    faults: int = 0

    def as_dict(self) -> dict[str, Any]:
        return {
            "samples": self.samples,
            "time_s": {m: round(self.time_s[m], 6) for m in MODES},
            "max_speed_ratio": round(self.max_speed_ratio, 6),
            "min_separation_m": None if self.min_separation_m is None else round(self.min_separation_m, 6),
            "nearest": self.nearest,
            "contacts": self.contacts,
            "max_contact_force_n": round(self.max_contact_force_n, 6),
            "max_contact_force_region": self.max_contact_force_region,
            "max_contact_force_ratio": round(self.max_contact_force_ratio, 6),
            "violations": self.violations,
            "faults": self.faults,
        }


@dataclass(frozen=True)
class RegionVerdict:
    """What the monitor decided for one body part at one sample."""

    part: str
    allowed_speed: float
    ssm_speed: float
    pfl_speed: float
    #: ``v_clamp`` [m/s] where the part could be clamped (None elsewhere): the bound on the
    #: robot point's approach component into the part, from the compression ``compression_m``
    #: [m] the robot has driven into it (0 out of contact), the point's speed and the part's
    #: approach speed ``human_approach_speed`` [m/s] (measured, or ISO 13855's K).
    clamp_speed: float | None
    compression_m: float
    human_approach_speed: float
    speed_ratio: float
    contact_force_n: float | None
    contact_force_ratio: float | None


def speed_ratio(speed: float, allowed: float, approach: float = 0.0, clamp: float | None = None) -> float:
    """A robot point's speed ratio: its speed over its part's allowed speed, and where the part
    could be clamped (``clamp``: the bound on the approach component) also its approach speed
    over that bound, the larger; a speed (or an approach) of at most
    :data:`STANDSTILL_POINT_SPEED` counts as 0 (inf where the bound is 0 and it is faster)."""
    if speed <= STANDSTILL_POINT_SPEED:
        return 0.0
    ratio = math.inf if allowed <= 0 else speed / allowed
    if clamp is not None and approach > STANDSTILL_POINT_SPEED:
        ratio = max(ratio, math.inf if clamp <= 0 else approach / clamp)
    return ratio


__all__ = ["MODES", "STANDSTILL_POINT_SPEED", "RegionVerdict", "TrajectorySafety", "speed_ratio"]
