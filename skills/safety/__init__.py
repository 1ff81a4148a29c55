"""Collaborative safety (ISO 10218-1/-2:2025, which absorbed ISO/TS 15066), one concept per module:

- :mod:`skills.safety.separation`: the protective separation distance S_p and its constants,
  the executor's braking bound;
- :mod:`skills.safety.pfl`: power and force limiting, the body-region limits file and the
  permissible speeds per body region;
- :mod:`skills.safety.ssm_braking`: the whole-body protective distance with the executor's own
  braking, the speed that stops within a room (the clamping bound) and the speed that slows to
  another before a gap closes (the quasi-static anticipation);
- :mod:`skills.safety.monitor`: the whole-body monitor of the cell (SSM, PFL and the clamping
  bound combined, with the executor's braking rate of each sample, fail-safe, contacts);
- :mod:`skills.safety.verdicts`: its modes, per-part verdicts, per-trajectory summary and the
  speed ratio;
- :mod:`skills.safety.braking`: the executor's protective stops measured against its model;
- :mod:`skills.safety.tool_monitor`: the older tool-point SSM monitor;
- :mod:`skills.safety.summary`: its samples and reports.
"""

from skills.safety.separation import (
    CONTROL_PERIOD,
    DETECTION_RESOLUTION,
    HUMAN_POSITION_UNCERTAINTY,
    HUMAN_SPEED_FAR,
    HUMAN_SPEED_NEAR,
    HUMAN_SPEED_SWITCH_DISTANCE,
    INTRUSION_DISTANCE_COARSE,
    REACTION_TIME,
    REDUCED_TOOL_SPEED,
    RESUME_HYSTERESIS,
    ROBOT_POSITION_UNCERTAINTY,
    SPEED_PLANNING_FRACTION,
    STANDSTILL_SPEED,
    STOPPING_TIME,
    TOOL_SPEED_LIMIT,
    ZONE_HYSTERESIS,
    BrakingModel,
    CollaborativeZone,
    ProtectiveDistance,
    SsmParameters,
    cell_braking,
    intrusion_distance,
    protective_separation_distance,
)
from skills.safety.summary import SafetyReport, SafetySample
from skills.safety.tool_monitor import HumanSource, RobotView, SpeedSeparationMonitor, robot_view

__all__ = [
    "CONTROL_PERIOD",
    "DETECTION_RESOLUTION",
    "HUMAN_POSITION_UNCERTAINTY",
    "HUMAN_SPEED_FAR",
    "HUMAN_SPEED_NEAR",
    "HUMAN_SPEED_SWITCH_DISTANCE",
    "INTRUSION_DISTANCE_COARSE",
    "REACTION_TIME",
    "REDUCED_TOOL_SPEED",
    "RESUME_HYSTERESIS",
    "ROBOT_POSITION_UNCERTAINTY",
    "SPEED_PLANNING_FRACTION",
    "STANDSTILL_SPEED",
    "STOPPING_TIME",
    "TOOL_SPEED_LIMIT",
    "ZONE_HYSTERESIS",
    "BrakingModel",
    "CollaborativeZone",
    "HumanSource",
    "ProtectiveDistance",
    "RobotView",
    "SafetyReport",
    "SafetySample",
    "SpeedSeparationMonitor",
    "SsmParameters",
    "cell_braking",
    "intrusion_distance",
    "protective_separation_distance",
    "robot_view",
]
