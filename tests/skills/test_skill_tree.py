"""Skills as guarded behaviours, tick by tick, on the symbolic world (no simulator)."""

from __future__ import annotations

import re

import py_trees
import pytest
from py_trees.common import Status

from knowledge.model import load_model, load_model_text
from knowledge.proposals import engine_for
from knowledge.state import ProcessState
from skills.behaviours import (
    ATOMIC_SKILLS,
    SkillError,
    StepSkill,
    check_skills,
    skill_tree,
    tick_until_done,
)
from skills.spec import describe_skill
from skills.world import STOPPED, SymbolicWorld

MODEL = load_model("heater")
ENGINE = engine_for(MODEL)
PATH = ["human:pick_and_hold:base", "robot:pick_and_hold:heater", "robot+human:mount:heater:base",
        "robot+human:pick_and_mount:ring:heater+base", "robot:place_held:heater+base+ring:fixture",
        "human:pick_and_insert:tray:heater+base+ring"]


def build(state: ProcessState, action_id: str, world: SymbolicWorld) -> py_trees.composites.Sequence:
    tree = skill_tree(MODEL, state, ENGINE.action(state, action_id))
    for node in tree.iterate():
        node.setup(world=world)
    return tree


def test_registry_entries_are_complete() -> None:
    for key, skill in ATOMIC_SKILLS.items():
        assert skill.name == key and skill.description and skill.agent_types
    check_skills(MODEL)


def test_an_action_class_without_a_skill_is_an_error_naming_it() -> None:
    text = open(MODEL.source).read().replace(
        '  idle:    {level: atomic, doc: "do nothing"}',
        '  idle:    {level: atomic, doc: "do nothing"}\n  scrw: {level: atomic, acts_on: part}')
    model = load_model_text(text, "m.yaml")
    with pytest.raises(SkillError) as info:
        check_skills(model)
    assert str(info.value).startswith("m.yaml: no-skill: action class 'scrw' has no skill behind it; skills: ")


def test_every_condition_is_a_question_naming_its_subject() -> None:
    state = ProcessState.initial(MODEL)
    for aid in PATH:
        spec = describe_skill(MODEL, state, ENGINE.action(state, aid))
        assert spec.prerequisite.question.endswith("?")
        for step in spec.steps:
            for cond in (*step.pre, *step.hold, *step.post):
                assert cond.question.endswith("?") and cond.subject in cond.question
        state = ENGINE.apply(state, spec.action)


def test_collaborative_path_runs_to_the_final_state_tick_by_tick() -> None:
    world = SymbolicWorld(MODEL)
    state = world.state()
    for aid in PATH:
        tree = build(state, aid, world)
        assert tick_until_done(tree, world) == Status.SUCCESS, aid
        state = world.state()
    assert state.is_final(MODEL)
    assert [s.name for s in world.started][:2] == ["human pick base", "human hold base"]


def test_handover_steps_and_their_guards() -> None:
    state = ENGINE.run(["human:pick_and_place:base:fixture", "robot:pick_and_insert:heater:base",
                        "robot:pick_and_hold:ring"])
    spec = describe_skill(MODEL, state, ENGINE.action(state, "robot+human:handover_and_insert:ring:heater+base"))
    assert [s.name for s in spec.steps] == [
        "robot move_to at handover", "human receive ring from robot", "robot release",
        "robot move_to at home", "human insert ring onto heater+base"]
    receive = spec.steps[1]
    assert [c.question for c in receive.pre] == ["ring held by robot?", "human hand empty?"]
    assert [c.question for c in receive.post] == ["ring held by human and robot?"]
    insert = spec.steps[4]
    assert [c.question for c in insert.hold] == [
        "heater+base on fixture, or heater+base+ring on fixture?",
        "ring held by human, or heater+base+ring on fixture?"]


def test_pre_condition_failure_is_a_deviation_with_a_message() -> None:
    world = SymbolicWorld(MODEL)
    tree = build(world.state(), "robot:pick_and_hold:ring", world)
    world.objects[("ring", "table")] -= 1
    world.objects[("ring", "fixture")] += 1  # someone moved the ring
    assert tick_until_done(tree, world) == Status.FAILURE
    failed = [n for n in tree.children if n.status == Status.FAILURE][0]
    assert failed.feedback_message == "pre: ring on table? no"


def test_hold_condition_failure_stops_the_step() -> None:
    world = SymbolicWorld(MODEL)
    state = ENGINE.run(["human:pick_and_place:base:fixture"])
    world = SymbolicWorld(MODEL, state)
    tree = build(state, "robot:pick_and_insert:heater:base", world)
    tree.tick_once()  # prerequisite, then `robot pick heater` starts its job
    tree.tick_once()
    world.step()
    tree.tick_once()  # pick done; `robot insert heater onto base` starts
    step = tree.children[2]
    assert isinstance(step, StepSkill) and step.job is not None and not step.job.done
    world.objects[("base", "fixture")] -= 1
    world.objects[("base", "table")] += 1  # the human takes the base away meanwhile
    tree.tick_once()
    assert tree.status == Status.FAILURE
    assert step.feedback_message == "hold: base on fixture, or heater+base on fixture? no"
    assert step.job.status == STOPPED


def test_post_condition_failure() -> None:
    world = SymbolicWorld(MODEL)
    tree = build(world.state(), "human:pick_and_hold:tray", world)
    tree.tick_once()
    tree.tick_once()
    world.step()  # the pick happens
    world.objects[("tray", "held:human")] -= 1
    world.objects[("tray", "table")] += 1  # ... and the human drops it at once
    tree.tick_once()
    step = tree.children[1]
    assert tree.status == Status.FAILURE
    assert re.match(r"(post|hold): tray held by human\? no", step.feedback_message)


def test_prerequisite_failure() -> None:
    world = SymbolicWorld(MODEL)
    world.last["robot"] = "pick_and_hold"
    tree = build(ProcessState.initial(MODEL), "robot:pick_and_hold:ring", world)
    assert tick_until_done(tree, world) == Status.FAILURE
    assert tree.children[0].feedback_message == "no: robot after pick_and_hold"


def test_halting_mid_motion_stops_it_and_never_succeeds() -> None:
    world = SymbolicWorld(MODEL)
    tree = build(world.state(), "robot:pick_and_place:ring:fixture", world)
    tree.tick_once()
    tree.tick_once()
    step = tree.children[1]
    assert isinstance(step, StepSkill) and step.job is not None
    tree.stop(Status.INVALID)
    assert step.job.status == STOPPED and tree.status == Status.INVALID
    assert world.state() == ProcessState.initial(MODEL)
