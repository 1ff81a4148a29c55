"""The proposal engine on the heater example: stage counts, each rejection reason, each step's
effect and the prerequisites."""

from __future__ import annotations

import pytest

from knowledge.errors import UsageError
from knowledge.model import load_model
from knowledge.proposals import REASONS, Engine, InfeasibleAction, engine_for
from knowledge.state import ProcessState


@pytest.fixture(scope="module")
def engine() -> Engine:
    return engine_for(load_model("heater"))


def ids(engine: Engine, state: ProcessState) -> list[str]:
    return [a.id for a in engine.propose(state).actions]


def after(engine: Engine, *steps: str) -> ProcessState:
    return engine.run(list(steps))


def test_initial_stage_counts(engine: Engine) -> None:
    p = engine.propose(ProcessState.initial(engine.model))
    assert (p.stages.all, p.stages.capable) == (72, 33)
    assert p.stages.feasible == len(p.actions) == 13
    assert p.stages.feasible <= 18


def test_counts_follow_the_model_not_constants() -> None:
    text = open(load_model("heater").source).read().replace(
        "  tray:   {human: [pick, place, insert, hold, receive], robot: [pick, place, insert, hold]}",
        "  tray:   {human: [pick, place, insert, hold, receive]}")
    from knowledge.model import load_model_text
    model = load_model_text(text)
    p = engine_for(model).propose(ProcessState.initial(model))
    assert (p.stages.all, p.stages.capable) == (72, 29)


def test_initial_proposals(engine: Engine) -> None:
    assert ids(engine, ProcessState.initial(engine.model)) == [
        "human:pick_and_hold:base", "human:pick_and_hold:ring", "human:pick_and_hold:tray",
        "human:pick_and_place:base:fixture", "human:pick_and_place:ring:fixture",
        "human:pick_and_place:tray:fixture",
        "robot:pick_and_hold:heater", "robot:pick_and_hold:ring", "robot:pick_and_hold:tray",
        "robot:pick_and_insert:heater:base",
        "robot:pick_and_place:heater:fixture", "robot:pick_and_place:ring:fixture",
        "robot:pick_and_place:tray:fixture",
    ]


def test_after_the_human_holds_the_base(engine: Engine) -> None:
    s = after(engine, "human:pick_and_hold:base")
    assert s.holding("human") == "base"
    assert ids(engine, s) == [
        "human:place_held:base:fixture", "human:place_held:base:table",
        "robot:pick_and_hold:heater", "robot:pick_and_hold:ring", "robot:pick_and_hold:tray",
        "robot:pick_and_place:heater:fixture", "robot:pick_and_place:ring:fixture",
        "robot:pick_and_place:tray:fixture",
    ]


def test_after_the_robot_holds_the_heater_collaboration_opens(engine: Engine) -> None:
    s = after(engine, "human:pick_and_hold:base", "robot:pick_and_hold:heater")
    assert ids(engine, s) == [
        "human:place_held:base:fixture", "human:place_held:base:table",
        "robot+human:mount:heater:base",
        "robot:place_held:heater:fixture", "robot:place_held:heater:table",
    ]


def rejection(engine: Engine, state: ProcessState, cid: str) -> tuple[str, str, str]:
    found = {r.id: r for r in engine.propose(state, explain=True).rejected}
    r = found[cid]
    return r.stage, r.reason, r.detail


def test_every_rejection_reason(engine: Engine) -> None:
    s0 = ProcessState.initial(engine.model)
    assert rejection(engine, s0, "robot:receive:ring") == ("capable", "capability", "a robot (robot) cannot receive")
    assert rejection(engine, s0, "human:pick:heater") == (
        "capable", "affordance", "heater does not support pick by a human")
    assert rejection(engine, s0, "human:pick:base") == (
        "feasible", "hierarchy",
        "atomic actions are only steps of basic and collaborative ones; it is a step of "
        "human:pick_and_hold:base, human:pick_and_place:base:fixture")
    assert rejection(engine, s0, "human:pick_and_insert:base:ring") == (
        "feasible", "combine", "base onto ring makes no compound")
    assert rejection(engine, s0, "robot+human:mount:heater:base") == (
        "feasible", "prerequisite",
        "robot's previous action is idle; it needs one of pick_and_hold")
    assert rejection(engine, s0, "human:pick_and_insert:ring:heater+base") == (
        "feasible", "part", "there is no heater+base")
    assert rejection(engine, s0, "human:pick_and_place:base:table") == (
        "feasible", "no-effect", "every object would end where it is")
    held = after(engine, "human:pick_and_hold:base", "robot:pick_and_hold:heater", "robot+human:mount:heater:base")
    # The robot holds heater+base; its prerequisite (after mount) allows a pick, its hand does not.
    assert rejection(engine, held, "robot:pick_and_hold:ring") == ("feasible", "hand", "robot already holds heater+base")
    assert rejection(engine, held, "robot:place_held:heater+base:fixture") == (
        "feasible", "affordance", "heater+base does not support place by a robot (robot)")
    reasons = {r.reason for r in engine.propose(held, explain=True).rejected}
    reasons |= {r.reason for r in engine.propose(s0, explain=True).rejected}
    assert reasons == set(REASONS)


def test_every_candidate_is_either_proposed_or_rejected_once(engine: Engine) -> None:
    s = after(engine, "human:pick_and_hold:base")
    p = engine.propose(s, explain=True)
    rejected = [r.id for r in p.rejected]
    assert len(rejected) == len(set(rejected))
    assert not set(rejected) & {a.id for a in p.actions}
    atomic = [r for r in p.rejected if r.stage == "capable" or r.reason == "hierarchy"]
    assert len(atomic) == p.stages.all


def test_step_effects(engine: Engine) -> None:
    m = engine.model
    s = ProcessState.initial(m)
    # pick + place: the part moves
    s1 = engine.run(["human:pick_and_place:base:fixture"], s)
    assert ("base", "fixture") in s1.objects and ("base", "table") not in s1.objects
    # pick + hold: the agent holds it
    s2 = engine.run(["robot:pick_and_hold:ring"], s1)
    assert s2.holding("robot") == "ring"
    # insert onto a part on a surface: the compound lies there, the hand is free
    s3 = engine.run(["robot:place_held:ring:table", "robot:pick_and_insert:heater:base"], s2)
    assert ("heater+base", "fixture") in s3.objects and s3.holding("robot") is None
    # receive + release: the part changes hands inside a handover, then is inserted
    s4 = engine.run(["robot:pick_and_hold:ring", "robot+human:handover_and_insert:ring:heater+base"], s3)
    assert ("heater+base+ring", "fixture") in s4.objects
    assert s4.holding("robot") is None and s4.holding("human") is None
    assert s4.last_of == {"human": "handover_and_insert", "robot": "handover_and_insert"}
    # insert onto a held part, then release: the holder keeps the compound
    s5 = engine.run(["human:pick_and_hold:base", "robot:pick_and_hold:heater", "robot+human:mount:heater:base"])
    assert s5.holding("robot") == "heater+base" and s5.holding("human") is None
    s6 = engine.run(["robot+human:pick_and_mount:ring:heater+base"], s5)
    assert s6.holding("robot") == "heater+base+ring"
    s7 = engine.run(["robot:place_held:heater+base+ring:fixture", "human:pick_and_insert:tray:heater+base+ring"], s6)
    assert s7.is_final(m)


def test_prerequisites_are_unions_of_alternatives(engine: Engine) -> None:
    # place_held needs the previous action in the `holding` group: after pick_and_hold it is offered ...
    s = after(engine, "robot:pick_and_hold:tray")
    assert "robot:place_held:tray:fixture" in ids(engine, s)
    # ... and mount's alternative needs both agents after pick_and_hold.
    s = after(engine, "robot:pick_and_hold:heater", "human:pick_and_hold:base")
    assert "robot+human:mount:heater:base" in ids(engine, s)
    s = after(engine, "robot:pick_and_hold:heater", "human:pick_and_place:base:fixture")
    assert rejection(engine, s, "robot+human:mount:heater:base")[1] == "prerequisite"


def test_apply_refuses_infeasible_actions(engine: Engine) -> None:
    s0 = ProcessState.initial(engine.model)
    action = engine.action(s0, "robot:pick_and_hold:heater")
    s1 = engine.apply(s0, action)
    with pytest.raises(InfeasibleAction, match="prerequisite: robot's previous action is pick_and_hold"):
        engine.apply(s1, engine.action(s0, "robot:pick_and_hold:ring"))


def test_unknown_and_infeasible_ids_are_usage_errors(engine: Engine) -> None:
    s0 = ProcessState.initial(engine.model)
    with pytest.raises(UsageError, match="did you mean 'robot:pick_and_hold:heater'"):
        engine.action(s0, "robot:pick_and_hold:heatr")
    with pytest.raises(UsageError, match="not feasible in this state: prerequisite"):
        engine.action(s0, "robot+human:mount:heater:base")


def test_state_keys_round_trip(engine: Engine) -> None:
    s = after(engine, "human:pick_and_hold:base", "robot:pick_and_hold:heater")
    assert s.key == "base@held:human,heater@held:robot,ring@table,tray@table|human=pick_and_hold,robot=pick_and_hold"
    assert ProcessState.from_key(s.key) == s
    with pytest.raises(ValueError):
        ProcessState.from_key("b@table,a@table|x=idle")


def test_ambiguous_sources_get_distinct_ids() -> None:
    from knowledge.model import load_model_text
    text = open(load_model("heater").source).read().replace(
        "objects: {table: [base, heater, ring, tray]}", "objects: {table: [base, heater, ring], fixture: [ring, tray]}")
    model = load_model_text(text)
    e = engine_for(model)
    got = [a.id for a in e.propose(ProcessState.initial(model)).actions if ":pick_and_hold:ring" in a.id]
    assert got == ["human:pick_and_hold:ring@fixture", "human:pick_and_hold:ring@table",
                   "robot:pick_and_hold:ring@fixture", "robot:pick_and_hold:ring@table"]
    s = e.run(["human:pick_and_hold:ring@fixture"])
    assert ("ring", "table") in s.objects and ("ring", "held:human") in s.objects
    s0 = ProcessState.initial(model)
    with pytest.raises(UsageError, match="'human:pick_and_hold:ring' is ambiguous: the object lies in more than "
                                         "one place; name the place with @: human:pick_and_hold:ring@fixture, "
                                         "human:pick_and_hold:ring@table"):
        e.action(s0, "human:pick_and_hold:ring")
    with pytest.raises(UsageError, match="'tabel' is not a location of this model; did you mean 'table'"):
        e.action(s0, "human:pick_and_hold:ring@tabel")
    with pytest.raises(UsageError, match="names where the object lies, but it lies in one place only: write "
                                         "human:pick_and_hold:base"):
        e.action(s0, "human:pick_and_hold:base@table")
    with pytest.raises(UsageError, match=r"nothing of that lies on fixture \(it lies on table\): write "
                                         "human:pick_and_hold:base"):
        e.action(s0, "human:pick_and_hold:base@fixture")


def test_several_robots() -> None:
    from knowledge.model import load_model_text
    text = open(load_model("heater").source).read().replace(
        "  robot: {type: robot}\n", "  robot: {type: robot}\n  robot2: {type: robot}\n")
    model = load_model_text(text)
    e = engine_for(model)
    p = e.propose(ProcessState.initial(model))
    assert p.stages.all == 3 * 36
    assert "robot2:pick_and_hold:heater" in {a.id for a in p.actions}
    s = e.run(["human:pick_and_hold:base", "robot2:pick_and_hold:heater"])
    assert "robot2+human:mount:heater:base" in ids(e, s)


def test_a_model_whose_prerequisites_matter() -> None:
    """In the heater model every prerequisite is implied by the hand and part checks; here one
    is not: `pick_and_insert` may follow only `idle` or `inspect`, so after placing a part the
    robot may not insert, although its hand is empty and both parts lie free.  An engine that
    ignored prerequisites would propose it."""
    from knowledge.model import load_model_text
    from tests.knowledge.test_model_loader import VALID

    text = VALID.replace("  robot: [pick, insert, idle]", "  robot: [pick, insert, place, idle]").replace(
        "  human: [pick, insert, idle]", "  human: [pick, hold, insert, place, idle]").replace(
        "  base: {human: [pick, insert]}", "  base: {human: [pick, insert, hold, place], robot: [pick, place]}").replace(
        "  peg: {robot: [pick, insert], human: [pick, insert]}",
        "  peg: {robot: [pick, insert, place], human: [pick, insert, hold, place]}").replace(
        "  table: {kind: surface}", "  table: {kind: surface}\n  tray: {kind: surface}").replace(
        "    after: [idle, pick_and_insert]",
        "    after: {self: [idle, inspect]}\n").replace(
        "  idle: {level: atomic}",
        "  idle: {level: atomic}\n  hold: {level: atomic, acts_on: part}\n"
        "  place: {level: atomic, acts_on: part, target: location}\n"
        "  pick_and_place:\n    level: basic\n    target: location\n    after: [idle, pick_and_place, inspect]\n"
        "    steps:\n      - {do: pick, part: part}\n      - {do: place, part: part, at: target}\n"
        "  inspect:\n    level: basic\n    target: location\n    steps:\n      - {do: pick, part: part}\n"
        "      - {do: hold, part: part}\n      - {do: place, part: part, at: target}\n")
    text = text.replace("    after: {self: [idle, inspect]}\n\n", "    after: [idle, inspect]\n")
    model = load_model_text(text, "m.yaml")
    engine = engine_for(model)
    placed = engine.run(["robot:pick_and_place:base:tray"])
    found = {r.id: r for r in engine.propose(placed, explain=True).rejected}
    assert found["robot:pick_and_insert:peg:base"].reason == "prerequisite"
    now = {a.id for a in engine.propose(placed).actions}
    # The same insert by the human (last action: idle) is proposed, and the robot may go on placing.
    assert {"human:pick_and_insert:peg:base", "robot:pick_and_place:peg:tray"} <= now
    # A prerequisite is per agent: the human's inspection does not lift the robot's.
    inspected = engine.run(["human:inspect:base:table"], placed)
    assert "robot:pick_and_insert:peg:base" not in {a.id for a in engine.propose(inspected).actions}
    assert "robot:pick_and_insert:peg:base" in {a.id for a in engine.propose(engine.run([])).actions}


HAND_UP = """\
  hand_up_and_mount:
    level: collaborative
    doc: the human picks a part and holds it up; the robot puts its part onto it; the human lets go
    roles: {robot: robot, human: human}
    part: {held_by: robot}
    target: object
    after: {robot: [pick_and_hold], human: [done]}
    steps:
      - {by: human, do: pick, part: target}
      - {by: robot, do: insert, part: part, onto: target}
      - {by: human, do: release}

initial:
"""


def hand_up_model(bases: str):
    from knowledge.model import load_model_text
    text = open(load_model("heater").source).read().replace("\ninitial:\n", "\n" + HAND_UP, 1).replace(
        "objects: {table: [base, heater, ring, tray]}", f"objects: {bases}")
    return load_model_text(text, "hand_up.yaml")


@pytest.mark.parametrize("bases", ["{table: [base, heater, ring, tray]}", "{table: [base, base, heater, ring, tray]}"])
def test_an_insert_goes_onto_the_object_where_an_earlier_step_put_it(bases: str) -> None:
    """The target is declared as an object lying on a surface, but the human's first step picks
    it up: the robot's insert goes onto the base in the human's hand, not onto one on the table
    (with two bases there, the old rule put the heater on the other one and left the human
    holding a base)."""
    model = hand_up_model(bases)
    e = engine_for(model)
    s = e.run(["robot:pick_and_hold:heater"])
    assert "robot+human:hand_up_and_mount:heater:base" in ids(e, s)
    after_mount = e.run(["robot+human:hand_up_and_mount:heater:base"], s)
    on_table = ["base"] * (bases.count("base") - 1)
    assert sorted(after_mount.objects) == sorted(
        [("heater+base", "held:robot")] + [(t, "table") for t in [*on_table, "ring", "tray"]])
    steps = e.step_states(s, e.action(s, "robot+human:hand_up_and_mount:heater:base"))
    assert [("base", "held:human") in st.objects for st in steps] == [True, False, False]
    assert ("heater+base", "held:human+robot") in steps[1].objects


def test_with_two_bases_the_heater_lands_on_the_one_the_action_names() -> None:
    model = hand_up_model("{table: [base, heater, ring, tray], fixture: [base]}")
    e = engine_for(model)
    s = e.run(["robot:pick_and_hold:heater"])
    got = [a for a in ids(e, s) if "hand_up" in a]
    assert got == ["robot+human:hand_up_and_mount:heater:base@fixture", "robot+human:hand_up_and_mount:heater:base@table"]
    for named, other in (("fixture", "table"), ("table", "fixture")):
        after_mount = e.run([f"robot+human:hand_up_and_mount:heater:base@{named}"], s)
        assert ("base", other) in after_mount.objects and ("base", named) not in after_mount.objects
        assert ("heater+base", "held:robot") in after_mount.objects


def test_the_engine_refuses_an_insert_onto_the_inserters_own_hand() -> None:
    """Whatever the model declares (here an action the validator refuses, built in code): the
    taker receives the peg the giver holds and inserts it onto "what the giver holds", which is
    the same peg, now in its own hand.  The old rule made a stack of two pegs from one."""
    import dataclasses

    from knowledge.effects import Candidate, Reject, World, check_static, simulate
    from knowledge.model import CompositeAction, Compound, Param, Step, load_model_text
    from tests.knowledge.test_model_loader import VALID

    model = load_model_text(VALID, "m.yaml")
    model = dataclasses.replace(model, compounds={**model.compounds, "peg+peg": Compound("peg+peg", "peg", "peg")})
    roles = (("giver", "human"), ("taker", "robot"))
    cls = CompositeAction(
        "share_and_stack", "collaborative", roles, Param("held", "giver"), Param("held", "giver"), (),
        (Step("taker", "receive", part="part", source="giver"), Step("taker", "insert", part="part", onto="target"),
         Step("giver", "release")))
    cand = Candidate(cls, roles, "peg", "peg")
    with pytest.raises(Reject, match="robot cannot insert peg onto the peg in its own hand") as info:
        simulate(model, cand, World.of(ProcessState((("peg", "held:human"),), ())), None, None)
    assert info.value.reason == "hand"
    # The symbolic run refuses an insert onto what the inserting role itself picked up.
    own = CompositeAction("pick_and_stack", "basic", (("self", None),), Param("object"), Param("held", "self"), (),
                          (Step("self", "insert", part="part", onto="target"),))
    with pytest.raises(Reject, match="robot would insert peg onto the peg in its own hand"):
        check_static(dataclasses.replace(model, capabilities={"robot": frozenset({"insert"})}),
                     Candidate(own, (("self", "robot"),), "peg", "peg"))
