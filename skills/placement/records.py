"""What a plan run records: each placed part, the run, the robot's contacts."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from skills.cell import Cell, ExecutionReport, RobotState


def trajectory_record(report: ExecutionReport, part: str, phase: str) -> dict[str, Any]:
    """The log record of one executed trajectory: its part and phase, its start and end [s],
    its peaks, and with the person present the whole-body monitor's ``safety`` summary of its
    samples (the same object as in recipe runs, ``docs/running.md``)."""
    out: dict[str, Any] = {
        "record": "trajectory", "part": part, "phase": phase, "planner": report.planner,
        "start_s": round(report.start_s, 4), "end_s": round(report.end_s, 4),
        "duration_s": round(report.duration_s, 4), "peak_velocity_ratio": round(report.peak_velocity_ratio, 4),
        "peak_acceleration_ratio": round(report.peak_acceleration_ratio, 4),
        "peak_tool_speed": round(report.peak_tool_speed, 4),
        "max_tool_tracking_error_m": round(report.max_tool_tracking_error_m, 5)}
    if report.safety is not None:
        out["safety"] = report.safety
    if report.tool_speed_cap is not None:  # planned at the forecast of the speed safety allows
        out["tool_speed_cap"] = round(report.tool_speed_cap, 4)
    return out


@dataclass
class PartResult:
    part: str
    slot: str
    joined: bool
    position_error_mm: float
    orientation_error_deg: float
    fallen: bool
    goal_rotation_deg: float = 0.0
    note: str = ""
    stopped_short_mm: float = 0.0  #: how far before the plan's pose the insert met the parent (negative: past it)
    way_in: str = ""  #: the approach direction used ("the usual way", "turned 90 deg from the usual way", ...)
    contact_mm: float = math.inf  #: at the join, how far apart child and parent were (negative: overlap)
    contact_points: int = 0  #: pybullet's closest points within JOIN_CONTACT_M at the join
    settled_contact_mm: float = math.inf  #: the same after the cell settled at the end

    def record(self) -> dict[str, Any]:
        def num(x: float) -> float | None:
            return round(x, 3) if math.isfinite(x) else None  # JSON has no infinity: null = not placed

        return {"record": "part", "part": self.part, "slot": self.slot, "joined": self.joined,
                "position_error_mm": num(self.position_error_mm),
                "orientation_error_deg": num(self.orientation_error_deg), "fallen": self.fallen,
                "goal_rotation_deg": round(self.goal_rotation_deg, 1),
                "stopped_short_mm": round(self.stopped_short_mm, 1), "way_in": self.way_in,
                "contact_mm": num(self.contact_mm), "contact_points": self.contact_points,
                "settled_contact_mm": num(self.settled_contact_mm), "note": self.note}


@dataclass
class RunResult:
    product: str
    parts: list[PartResult] = field(default_factory=list)
    trajectories: list[dict[str, Any]] = field(default_factory=list)
    robot_contacts: dict[str, int] = field(default_factory=dict)
    sim_time_s: float = 0.0
    reordered: dict[str, Any] | None = None  #: the steps' new order and why (None: the plan's order)
    watched: list[str] = field(default_factory=list)  #: every part in the cell but the root
    knocked: list[dict[str, Any]] = field(default_factory=list)  #: waiting parts a step moved (watch.Knocked)
    penetrating: list[dict[str, Any]] = field(default_factory=list)  #: parts inside each other at the end
    orders_tried: list[dict[str, Any]] = field(default_factory=list)  #: other orders tried, none assembled (trials)

    @property
    def fallen(self) -> list[str]:
        return [p.part for p in self.parts if p.fallen]


class AuditFile:
    """A ``--safety-samples`` sink for plan runs: one JSON line per record (sorted keys), the file
    started again at each header record, so that it holds the last run's records only (a plan
    run's kept run is the last one audited, :mod:`skills.placement.trials`)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fh = path.open("w", encoding="utf-8")

    def __call__(self, record: dict[str, Any]) -> None:
        if record.get("record") == "header":
            self._fh.seek(0)
            self._fh.truncate()
        self._fh.write(json.dumps(record, sort_keys=True, allow_nan=False) + "\n")

    def close(self) -> None:
        self._fh.close()


class ContactMonitor:
    """A cell monitor (speed scale 1) that counts control periods in which the robot touches
    a body other than the part it holds."""

    def __init__(self, cell: Cell, names: dict[int, str]):
        self.cell = cell
        self.names = names
        self.held: int | None = None
        self.counts: dict[str, int] = {}

    def __call__(self, sim_time_s: float, state: RobotState) -> float:
        touched = set()
        for c in self.cell.p.getContactPoints(bodyA=self.cell.robot_id):
            other = int(c[2])
            if other == self.cell.table_id and int(c[3]) <= 0:
                continue  # the robot's base stands on the table
            if other != self.held and other != self.cell.robot_id and c[8] < -0.0005:
                touched.add(self.names.get(other, str(other)))
        for name in touched:
            self.counts[name] = self.counts.get(name, 0) + 1
        return 1.0
