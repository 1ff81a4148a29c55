"""Per-control-period audit records of the whole-body monitor (``cobot run --safety-samples``).

:meth:`AuditRecorder.header` is written first: the robot's URDF text and base pose, the
constants of the protective separation distance and of the executor's braking, and the body-
region limits file, so that an auditor can recompute every distance and every allowed speed from
the records alone.  Then one record per control period of robot motion (see ``docs/safety.md``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from skills.cell.cell import TCP_LINK
from skills.human.body import BodyPart
from skills.safety.monitor import CLAMP_SCALE_AHEAD_PERIODS, RegionVerdict, WholeBodyMonitor
from skills.safety.pfl import BODY_REGIONS_FILE, effective_robot_mass
from skills.safety.proximity import Proximity
from skills.safety.separation import SPEED_PLANNING_FRACTION


def _r(x: float) -> float:
    return float(round(float(x), 6))


def _opt(x: float | None) -> float | None:
    return None if x is None else _r(x)


def _v(xs: Any) -> list[float]:
    return [_r(x) for x in np.asarray(xs, dtype=float).ravel()]


def capsule_record(part: BodyPart) -> dict[str, Any]:
    """The capsule of a body part, as the distances were measured to it: end points and radius [m]."""
    return {"part": part.name, "region": part.region, "a": _v(part.a), "b": _v(part.b), "radius": _r(part.radius)}


class AuditRecorder:
    """``on_sample`` hook of the :class:`WholeBodyMonitor`: builds one record per sample and
    passes it to ``sink`` (the header first)."""

    def __init__(self, world: Any, sink: Any) -> None:
        self.world = world
        self.sink = sink
        self._header_done = False

    def header(self) -> dict[str, Any]:
        cell = self.world.cell
        mon: WholeBodyMonitor = self.world.monitor
        ssm = mon.ssm
        p = ssm.params
        urdf = (cell._tmp.name + "/ur10_gripper.urdf")
        with open(urdf, encoding="utf-8") as fh:
            urdf_text = fh.read()
        return {
            "record": "header",
            "urdf": urdf_text,
            "base_pose": [_v(row) for row in cell.T_world_base],
            "tcp_link": TCP_LINK,
            "constants": {
                "reaction_time_s": p.reaction_time, "braking_latency_s": _r(ssm.latency),
                "scale_rate_per_s": ssm.scale_rate, "control_period_s": ssm.control_period,
                "human_speed_near_m_s": p.human_speed_near, "human_speed_far_m_s": p.human_speed_far,
                "human_speed_switch_m": p.human_speed_switch,
                "human_speed_band_m": p.human_speed_band, "intrusion_m": _r(p.intrusion),
                "human_uncertainty_m": p.human_uncertainty, "robot_uncertainty_m": p.robot_uncertainty,
                "tool_speed_limit_m_s": p.tool_speed_limit, "planning_fraction": SPEED_PLANNING_FRACTION,
                "moving_mass_kg": _r(effective_robot_mass(0.0) * 2.0),
                "clamp_scale_ahead_s": _r(CLAMP_SCALE_AHEAD_PERIODS * ssm.control_period),
            },
            "limits_file": BODY_REGIONS_FILE.read_text(encoding="utf-8"),
            "robot_capsules": [{"link": c.name, "a": _v(c.a), "b": _v(c.b), "radius": _r(c.radius)}
                               for c in self.world.proximity.link_capsules],
        }

    def __call__(self, t: float, prox: Proximity | None, scale: float, mode: str,
                 verdicts: list[RegionVerdict], fault: str | None) -> None:
        if not self._header_done:
            self._header_done = True
            self.sink(self.header())
        cell = self.world.cell
        q, dq = cell.joint_state()
        q_cmd, dq_cmd = cell.commanded
        carried = self.world._carried_bodies()
        parts = []
        for name in carried:
            pos, orn = cell.p.getBasePositionAndOrientation(cell.part_ids[name])
            a, b, r = self.world.proximity.part_capsule(name)
            parts.append({"part": name, "position": _v(pos), "orientation": _v(orn),
                          "size": _v(cell.part_types[name].size),
                          "capsule": {"a": _v(a), "b": _v(b), "radius": _r(r)}})
        body = self.world.proximity.last_parts
        record: dict[str, Any] = {
            "record": "sample", "t": _r(t), "q": _v(q), "dq": _v(dq), "q_cmd": _v(q_cmd), "dq_cmd": _v(dq_cmd),
            "finger_q": _v([s[0] for s in cell.p.getJointStates(cell.robot_id, cell.finger_joints)]),
            "carried": parts, "body": [capsule_record(q) for q in sorted(body, key=lambda q: q.name)],
            "scale": _r(scale), "mode": mode, "fault": fault,
        }
        if prox is not None:
            by_part = {v.part: v for v in verdicts}
            record["payload_kg"] = _r(prox.payload_kg)
            # the braking rate the monitor took at this sample (the executor's, at most the
            # header's scale_rate_per_s)
            record["braking_rate_per_s"] = _r(self.world.monitor.braking.scale_rate)
            record["nearest"] = [{
                "part": r.part, "region": r.region, "robot_link": r.robot_link, "distance": _r(r.distance),
                "robot_point": _v(r.robot_point), "human_point": _v(r.human_point),
                "nominal_speed": _r(r.scaling_speed), "speed": _r(r.speed), "clamped": r.clamped,
                "clampable": r.clampable,
                "clamp_margin_m": _r(r.clamp_margin) if math.isfinite(r.clamp_margin) else None,
                "allowed_speed": _r(by_part[r.part].allowed_speed),
                "ssm_speed": _r(by_part[r.part].ssm_speed), "pfl_speed": _r(by_part[r.part].pfl_speed),
                "approach_speed": _r(r.approach_speed), "compression_m": _r(by_part[r.part].compression_m),
                "clamp_speed": _opt(by_part[r.part].clamp_speed),
                "human_approach_speed": _r(by_part[r.part].human_approach_speed),
            } for r in prox.regions]
        self.sink(record)


class JsonlSink:
    """Writes each record as one line of JSON (sorted keys) to ``path``."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fh = path.open("w", encoding="utf-8")

    def __call__(self, record: dict[str, Any]) -> None:
        self._fh.write(json.dumps(record, sort_keys=True, allow_nan=False) + "\n")

    def close(self) -> None:
        self._fh.close()


__all__ = ["AuditRecorder", "JsonlSink", "capsule_record"]
