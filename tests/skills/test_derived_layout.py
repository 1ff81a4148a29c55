"""A model without a hand-written layout (the heater's under another name): the derived
layout (``skills.simworld.layout.derived_layout``) puts the person's head and neck out of the
robot's protective distance at rest, so the robot leaves home with the person present."""

from __future__ import annotations

import dataclasses

import numpy as np

from knowledge.model import load_model
from knowledge.proposals import engine_for
from skills.execution import WorldExecutor
from skills.simworld import SimWorld
from skills.simworld.layout import HEAD_CLEARANCE_M, STATION_MIN_X, WHOLE_BODY_LAYOUTS, cell_layout

MODEL = dataclasses.replace(load_model("heater"), name="heater-copy")


def test_the_derived_layout_moves_the_station_back_and_the_locations_within_reach() -> None:
    assert MODEL.name not in WHOLE_BODY_LAYOUTS
    layout = cell_layout(MODEL)
    assert layout.human.position[0] >= STATION_MIN_X and HEAD_CLEARANCE_M > 0.42
    shoulder = layout.human.shoulder("right")
    for name, p in layout.positions.items():  # brought within the person's reach
        assert np.linalg.norm(np.subtract(p, shoulder)) <= layout.human.reach + 0.2, name
    assert set(layout.positions) <= set(MODEL.locations)


def test_the_robot_leaves_home_with_the_person_present() -> None:
    engine = engine_for(MODEL)
    with SimWorld(MODEL, seed=0) as world:
        assert world.monitor is not None
        home = world.cell.robot_state().tool_position.copy()
        state = world.state()
        outcome = WorldExecutor(world, timeout_s=60).execute(state, engine.action(state, "robot:pick_and_hold:ring"))
        assert outcome.ok, outcome.message
        moved = float(np.linalg.norm(world.cell.robot_state().tool_position - home))
        assert moved > 0.2
        assert world.reports and all(r.safety is not None and r.safety["samples"] > 0 for r in world.reports)
