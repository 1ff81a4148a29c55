"""The tool-point safety of the simulated cell: speed and separation monitoring between the
person's tracked points and the tool, with a speed fallback where it would stop the robot.

The cell's default (``SimWorld(safety=True)``); ``SimWorld(safety="whole-body")`` runs the
whole-body monitor instead (:mod:`skills.safety.monitor`, ``docs/safety.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from skills.cell import CONTROL_PERIOD_S
from skills.safety import CollaborativeZone, SpeedSeparationMonitor
from skills.safety.separation import STANDSTILL_SPEED
from skills.safety.tool_monitor import robot_view

#: The collaborative zone [m]: the table in front of the human (reduced robot speed inside).
DEFAULT_ZONE = CollaborativeZone((0.55, -0.9, -0.05), (1.4, 0.9, 1.2))


#: Tool speed [m/s] kept instead of a protective stop while a person is nearer than the
#: protective separation distance: the cell then runs under power and force limiting
#: (ISO 10218-2:2025, which absorbed ISO/TS 15066, allows the two methods together).  A design
#: value of this project, well below the 0.25 m/s reduced speed; a real cell needs a contact
#: assessment against the body-region limits before it may rely on it.
PFL_TOOL_SPEED = 0.10
#: Separation [m] under which the robot stops even under power and force limiting: contact is
#: only planned at a handover, where the robot stands still while the hand comes in.
PFL_CLEARANCE_M = 0.05


#: The modes of this monitor, in the order of its trajectory summary.
MODES = ("free", "reduced", "slowing", "pfl", "stopped")


@dataclass
class TrajectoryModes:
    """Every control period of one motion as :class:`CollaborativeMonitor` decided it."""

    samples: int = 0
    time_s: dict[str, float] = field(default_factory=lambda: dict.fromkeys(MODES, 0.0))
    max_speed_ratio: float = 0.0
    min_separation_m: float | None = None
    violations: int = 0

    def add(self, mode: str, separation: float, tool_speed: float, allowed: float) -> None:
        self.samples += 1
        self.time_s[mode] += CONTROL_PERIOD_S
        if math.isfinite(separation) and (self.min_separation_m is None or separation < self.min_separation_m):
            self.min_separation_m = separation
        if tool_speed > STANDSTILL_SPEED:
            ratio = tool_speed / allowed if allowed > 0.0 else math.inf
            self.max_speed_ratio = max(self.max_speed_ratio, min(ratio, 1e9))
            self.violations += int(ratio > 1.0)

    def as_dict(self) -> dict[str, Any]:
        return {
            "monitor": "tool-point",
            "samples": self.samples,
            "time_s": {m: round(self.time_s[m], 6) for m in MODES},
            "max_speed_ratio": round(self.max_speed_ratio, 6),
            "min_separation_m": None if self.min_separation_m is None else round(self.min_separation_m, 6),
            "violations": self.violations,
        }


class CollaborativeMonitor:
    """Speed and separation monitoring with a power-and-force-limiting fallback.

    Far from people the inner :class:`SpeedSeparationMonitor` sets the speed (reduced speed in
    the collaborative zone, slowing as a person approaches).  Where it would stop the robot
    (separation below the protective distance) the robot instead continues at
    :data:`PFL_TOOL_SPEED`, unless the separation is below :data:`PFL_CLEARANCE_M`.  Without
    the fallback a person working at the shared fixture would hold the robot still for good.
    ``pfl_time_s`` counts the time spent under the fallback.
    """

    def __init__(self, ssm: SpeedSeparationMonitor, pfl_speed: float = PFL_TOOL_SPEED,
                 clearance_m: float = PFL_CLEARANCE_M):
        self.ssm = ssm
        self.pfl_speed = pfl_speed
        self.clearance_m = clearance_m
        self.pfl_time_s = 0.0
        self.mode = "free"
        #: Set while the robot's step brings a part into a person's hand (a mount onto a part
        #: the human holds): contact is the purpose, so only the speed limit applies.
        self.contact_planned = False
        self._traj = TrajectoryModes()

    def __call__(self, sim_time_s: float, state: Any) -> float:
        scale = self.ssm(sim_time_s, state)
        sep = self.ssm.separation
        tool_speed = robot_view(state).tool_speed
        if scale > 0.0 or (sep < self.clearance_m and not self.contact_planned):
            self.mode = self.ssm.mode
            self._traj.add(self.mode, sep, tool_speed, self.ssm.allowed_speed if scale > 0.0 else 0.0)
            return scale
        self.mode = "pfl"
        self.pfl_time_s += CONTROL_PERIOD_S
        self._traj.add(self.mode, sep, tool_speed, self.pfl_speed)
        nominal = getattr(state, "planned_peak_tool_speed", 0.0) or self.pfl_speed
        return float(min(1.0, self.pfl_speed / nominal))

    def start_trajectory(self) -> None:
        """Begin the summary of a new motion (the executor calls it at each trajectory's start)."""
        self._traj = TrajectoryModes()

    def trajectory_summary(self) -> dict[str, Any]:
        """The ``safety`` object of a trajectory record: the time in each mode, the samples,
        the largest ratio of the measured tool speed to the speed allowed at that sample, the
        least separation and the samples above the allowed speed (``docs/safety.md``)."""
        return self._traj.as_dict()

    @property
    def separation_m(self) -> float | None:
        return self.ssm.separation_m

    @property
    def human_in_zone(self) -> bool:
        return bool(self.ssm.human_in_zone)


__all__ = ["DEFAULT_ZONE", "MODES", "PFL_CLEARANCE_M", "PFL_TOOL_SPEED", "CollaborativeMonitor", "TrajectoryModes"]
