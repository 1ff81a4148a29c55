"""Independence of actions from the model's atomic steps (knowledge/independence.py)."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knowledge.generated import chain_model
from knowledge.independence import (
    action_footprint,
    commute,
    first_blocked_step,
    independent,
    independent_pairs,
    step_footprints,
    step_order,
    trailing_motions,
    why_dependent,
)
from knowledge.model import Model, load_model
from knowledge.proposals import engine_for
from knowledge.state import ProcessState

HEATER = load_model("heater")
CHAIN = chain_model(6, 3, seed=3)


def _state(model: Model, *ids: str) -> ProcessState:
    return engine_for(model).run(ids)


def _act(model: Model, state: ProcessState, action_id: str):  # type: ignore[no-untyped-def]
    return engine_for(model).action(state, action_id)


def test_heater_initial_state_pairs() -> None:
    engine = engine_for(HEATER)
    s0 = ProcessState.initial(HEATER)
    pairs = independent_pairs(engine, s0)
    # The human seats the base while the robot takes the heater: nothing shared.
    assert ("human:pick_and_place:base:fixture", "robot:pick_and_hold:heater") in pairs
    # The same part, or one agent: never.
    assert not any(a.split(":")[2] == b.split(":")[2] for a, b in pairs)
    assert not any(a.split(":")[0] == b.split(":")[0] for a, b in pairs)
    # The robot inserting the heater onto the base the human is taking: dependent.
    a = _act(HEATER, s0, "human:pick_and_place:base:fixture")
    b = _act(HEATER, s0, "robot:pick_and_insert:heater:base")
    assert not independent(engine, s0, a, b)
    assert why_dependent(engine, s0, a, b) == "the same object: base@table"
    # Both putting a part on the fixture: the same place.
    c = _act(HEATER, s0, "human:pick_and_place:ring:fixture")
    d = _act(HEATER, s0, "robot:pick_and_place:heater:fixture")
    assert why_dependent(engine, s0, c, d) == "the same place: fixture"


def test_heater_step_footprints_of_the_recipe() -> None:
    engine = engine_for(HEATER)
    s0 = ProcessState.initial(HEATER)
    place_base = _act(HEATER, s0, "human:pick_and_place:base:fixture")
    s1 = engine.apply(s0, place_base)
    insert_heater = _act(HEATER, s1, "robot:pick_and_insert:heater:base")
    steps = step_footprints(engine, s1, insert_heater)
    assert [sorted(f.objects) for f in steps] == [
        [("heater", "held:robot"), ("heater", "table")],
        [("base", "fixture"), ("heater", "held:robot"), ("heater+base", "fixture")],
    ]
    assert steps[1].puts == {"fixture"}
    # While the human still places the base, the robot may pick the heater, not insert it.
    running = [action_footprint(engine, s0, place_base)]
    assert first_blocked_step(steps, running) == 1
    assert first_blocked_step(steps, []) is None
    # A handover's footprint holds both agents, and its pose.
    s3 = engine.run(["robot:pick_and_insert:heater:base", "robot:pick_and_hold:ring"], s1)
    handover = _act(HEATER, s3, "robot+human:handover_and_insert:ring:heater+base")
    fp = action_footprint(engine, s3, handover)
    assert fp.agents == {"robot", "human"}
    assert "handover" in fp.puts


def test_generated_model_has_independent_actions_of_different_agents() -> None:
    engine = engine_for(CHAIN)
    s0 = ProcessState.initial(CHAIN)
    pairs = independent_pairs(engine, s0)
    assert pairs
    for a_id, b_id in pairs:
        a, b = _act(CHAIN, s0, a_id), _act(CHAIN, s0, b_id)
        assert not set(a.agents) & set(b.agents)
        assert commute(engine, s0, a, b)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from([HEATER, CHAIN]), st.lists(st.integers(min_value=0, max_value=10_000), max_size=12))
def test_footprints_that_do_not_conflict_commute(model: Model, choices: list[int]) -> None:
    """The footprints alone (no engine check) decide: whenever two actions of different
    agents have footprints that do not conflict, both orders are feasible and lead to the
    same state, and each step of one conflicts with no step of the other."""
    engine = engine_for(model)
    state = ProcessState.initial(model)
    for c in choices:
        actions = engine.propose(state).actions
        if not actions:
            break
        for i, a in enumerate(actions):
            fa = action_footprint(engine, state, a)
            for b in actions[i + 1:]:
                if set(a.agents) & set(b.agents):
                    continue
                fb = action_footprint(engine, state, b)
                if not fa.conflicts(fb):
                    assert commute(engine, state, a, b), (state.key, a.id, b.id)
                    assert first_blocked_step(step_footprints(engine, state, b), [fa]) is None
        state = engine.apply(state, actions[c % len(actions)])


def _order(model: Model, state: ProcessState, action_id: str) -> tuple[tuple[int, ...], ...]:
    engine = engine_for(model)
    action = engine.action(state, action_id)
    dos = [s.do for s in model.composite[action.name].steps]
    return step_order(dos, step_footprints(engine, state, action))


def test_a_trailing_return_home_need_not_finish_before_the_other_agent_goes_on() -> None:
    s = _state(HEATER, "human:pick_and_place:base:fixture", "robot:pick_and_insert:heater:base",
               "robot:pick_and_hold:ring")
    # move_to handover, receive, release, move_to home, insert: the person inserts the ring
    # once the robot has released it, while the robot returns home.
    order = _order(HEATER, s, "robot+human:handover_and_insert:ring:heater+base")
    assert order == ((), (0,), (0, 1), (0, 1, 2), (0, 1, 2))
    engine = engine_for(HEATER)
    action = engine.action(s, "robot+human:handover_and_insert:ring:heater+base")
    steps = step_footprints(engine, s, action)
    assert trailing_motions(["move_to", "receive", "release", "move_to", "insert"], steps) == {3}
    # Moving to the handover is not trailing: the robot still releases after it.
    assert 0 not in trailing_motions(["move_to", "receive", "release", "move_to", "insert"], steps)
    # A trailing motion that conflicts with the later step is still waited for.
    blocked = [*steps[:3], steps[3].union([steps[3], steps[4]]), steps[4]]
    assert step_order(["move_to", "receive", "release", "move_to", "insert"], blocked)[4] == (0, 1, 2, 3)
    # Actions without such a motion keep the model's order: the robot's hold is not one.
    for aid in ("human:pick_and_place:base:fixture", "robot:pick_and_hold:ring"):
        order = _order(HEATER, ProcessState.initial(HEATER), aid)
        assert order == tuple(tuple(range(i)) for i in range(len(order)))


def test_the_chain_of_a_path_overlaps_independent_actions_and_orders_dependent_ones() -> None:
    from knowledge.independence import chain_length, path_steps
    from knowledge.model import load_model
    from knowledge.proposals import engine_for
    from knowledge.state import ProcessState

    model = load_model("heater")
    engine = engine_for(model)
    s0 = ProcessState.initial(model)
    base = engine.action(s0, "human:pick_and_place:base:fixture")
    heater = engine.action(s0, "robot:pick_and_hold:heater")
    steps = path_steps(engine, s0, [base, heater])
    n_base = sum(1 for s in steps if s[3] == 0)
    n_heater = len(steps) - n_base
    assert [s[0] for s in steps] == ["human"] * n_base + ["robot"] * n_heater
    # the person seats the base while the robot takes the heater: the longer of the two
    assert chain_length(steps) == max(n_base, n_heater)
    # ... with durations per step, and a robot that is busy until t = 10
    durations = [2.0] * n_base + [1.0] * n_heater
    assert chain_length(steps, durations) == max(2.0 * n_base, n_heater)
    assert chain_length(steps, durations, [0.0] * n_base + [10.0] * n_heater) == 10.0 + n_heater
    # inserting the heater needs the base on the fixture: after both
    s1 = engine.apply(engine.apply(s0, base), heater)
    insert = engine.action(s1, "robot:insert_held:heater:base")
    more = path_steps(engine, s0, [base, heater, insert])
    assert chain_length(more) == max(n_base, n_heater) + (len(more) - len(steps))
