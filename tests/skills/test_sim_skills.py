"""Skills in the simulated cell (headless): the UR10 and the simulated human carry out whole
actions, guards catch what goes wrong, halting stops the robot smoothly."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import py_trees
import pytest
from py_trees.common import Status

from knowledge.model import load_model
from knowledge.proposals import engine_for
from knowledge.recipe import load_recipe
from skills.behaviours import StepSkill, skill_tree
from skills.cell.manipulation import GRASP_SLIP_TOLERANCE_M
from skills.execution import WorldExecutor
from skills.motion.online import BRAKING_ACCELERATION_FACTOR
from skills.simworld import SimWorld
from skills.world import STOPPED

ROOT = Path(__file__).resolve().parents[2]
MODEL = load_model("heater")
ENGINE = engine_for(MODEL)


def run_actions(world: SimWorld, ids: list[str]) -> list[str]:
    executor = WorldExecutor(world, timeout_s=200.0)
    state = world.state()
    done = []
    for aid in ids:
        outcome = executor.execute(state, ENGINE.action(state, aid))
        assert outcome.ok, f"{aid}: {outcome.message}"
        assert outcome.state == ENGINE.apply(state, ENGINE.action(state, aid)), aid
        state = outcome.state
        done.append(aid)
    return done


def test_the_heater_recipe_reaches_the_final_state() -> None:
    recipe = load_recipe(ROOT / "recipes" / "heater.yaml")
    with SimWorld(recipe.model, seed=0) as world:
        run_actions(world, [a.id for a in recipe.actions])
        assert world.state().is_final(MODEL)
        # every trajectory verified and reported, with the human's separation; the commands'
        # accelerations within the limits, and while braking under whole-body safety within
        # the braking accelerations (skills.motion.online)
        assert world.reports and all(r.peak_velocity_ratio <= 1.0 for r in world.reports)
        assert all(r.peak_acceleration_ratio <= BRAKING_ACCELERATION_FACTOR + 1e-9 for r in world.reports)
        assert all(r.min_separation is not None for r in world.reports)


def test_mount_and_pick_and_mount_with_joint_holds() -> None:
    with SimWorld(MODEL, seed=1) as world:
        run_actions(world, ["human:pick_and_hold:base", "robot:pick_and_hold:heater",
                            "robot+human:mount:heater:base", "robot+human:pick_and_mount:ring:heater+base",
                            "robot:place_held:heater+base+ring:fixture", "human:pick_and_insert:tray:heater+base+ring"])
        assert world.state().is_final(MODEL)


def test_a_failed_grasp_is_detected_and_reported() -> None:
    with SimWorld(MODEL, seed=0, deviations=["grasp-fail"]) as world:
        state = world.state()
        outcome = WorldExecutor(world, timeout_s=100).execute(state, ENGINE.action(state, "robot:pick_and_hold:ring"))
        assert not outcome.ok
        assert outcome.message.startswith("robot pick ring: failed: grasp failed: finger(s) not touching the part")
        assert ("ring", "table") in outcome.state.objects and outcome.state.holding("robot") is None


def test_halting_a_robot_skill_stops_the_arm_smoothly() -> None:
    with SimWorld(MODEL, seed=0, safety=False) as world:
        state = world.state()
        tree = skill_tree(MODEL, state, ENGINE.action(state, "robot:pick_and_place:tray:fixture"))
        for node in tree.iterate():
            node.setup(world=world)
        while world.cell.robot_state().tool_speed < 0.3:
            tree.tick_once()
            world.step()
        step = next(n for n in tree.iterate() if isinstance(n, StepSkill) and n.job is not None)
        tree.stop(Status.INVALID)
        limits = np.array(world.cell.limits.acceleration)
        _, dq_prev = world.cell.commanded
        worst = 0.0
        for _ in range(200):
            world.step()
            _, dq = world.cell.commanded
            worst = max(worst, float((np.abs(dq - dq_prev) / world.period_s / limits).max()))
            dq_prev = dq
            if step.job.done:
                break
        assert step.job.status == STOPPED
        assert tree.status != Status.SUCCESS
        assert float(np.abs(world.cell.joint_state()[1]).max()) < 1e-3
        # the commanded stop stays within the acceleration limits
        assert worst <= 1.0, worst


@pytest.mark.parametrize("kind", ["human-other-part"])
def test_a_human_deviation_fails_a_guard(kind: str) -> None:
    with SimWorld(MODEL, seed=0, deviations=[kind]) as world:
        state = world.state()
        tree = skill_tree(MODEL, state, ENGINE.action(state, "human:pick_and_hold:ring"))
        for node in tree.iterate():
            node.setup(world=world)
        for _ in range(20000):
            tree.tick_once()
            if tree.status != Status.RUNNING:
                break
            world.step()
        assert tree.status == Status.FAILURE
        failed = [n for n in tree.iterate() if n.status == Status.FAILURE and n is not tree][0]
        assert failed.feedback_message.startswith(("hold: ring on table", "post: ring held by human"))
        assert py_trees.display.unicode_tree(tree)


@pytest.mark.parametrize(("prefix", "actions"), [
    (["human:pick_and_hold:base", "robot:pick_and_hold:heater"], None),  # every proposal
    (["human:pick_and_place:base:fixture", "robot:pick_and_insert:heater:base"],
     ["robot:pick_and_hold:heater+base", "human:pick_and_insert:ring:heater+base"]),
])
def test_proposed_actions_succeed_in_the_simulator_as_predicted(prefix: list[str], actions: list[str] | None) -> None:
    """Soundness: an action the engine proposes succeeds in the cell and ends where the engine
    says (tools/check_soundness.py runs this over every proposal along random walks)."""
    state = ENGINE.run(prefix)
    ids = actions or [a.id for a in ENGINE.propose(state).actions]
    assert set(ids) <= {a.id for a in ENGINE.propose(state).actions}
    for aid in ids:
        with SimWorld(MODEL, seed=0) as world:
            run_actions(world, prefix)
            start = world.state()
            outcome = WorldExecutor(world, timeout_s=200.0).execute(start, ENGINE.action(start, aid))
            assert outcome.ok, f"{aid}: {outcome.message}"
            assert outcome.state == ENGINE.apply(start, ENGINE.action(start, aid)), aid


def test_a_mount_onto_a_part_the_person_holds_ends_joined_after_the_held_part_was_knocked() -> None:
    """The robot holds the heater; something knocks it 15 mm down in the gripper (in the old
    layout a slow person carrying the base past it did, by 35 mm).  The mount carries the heater
    by where it sits and ends joined (a sweep found this: the insert went by the grasp as
    planned, too deep, and no join was seen)."""
    with SimWorld(MODEL, seed=0) as world:
        run_actions(world, ["robot:pick_and_hold:heater", "human:pick_and_hold:base"])
        cell = world.cell
        knocked = cell.part_position("heater") - np.array([0.0, 0.0, 0.015])
        cell._detach()  # the grasp holds the part where it now sits
        cell.set_part_position("heater", knocked)
        cell._attach("heater")
        tcp = (cell.T_world_base @ cell.kin.fk(cell.joint_state()[0]))[:3, 3]
        planned = cell._grasp_height("heater")
        assert float((tcp - cell.part_position("heater"))[2]) > planned + GRASP_SLIP_TOLERANCE_M, \
            "the heater is not knocked in the gripper: knock it here another way"
        run_actions(world, ["robot+human:mount:heater:base"])
        rel = cell.part_position("heater") - cell.part_position("base")
        offset = np.asarray(MODEL.compounds["heater+base"].offset)
        assert float(np.linalg.norm(rel - offset)) < 0.004, rel  # seated (2 mm set-down height)
