"""Property-based tests: random feasible sequences on the heater model and on generated models."""

from __future__ import annotations

import functools

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knowledge.generated import chain_model
from knowledge.model import Model, load_model
from knowledge.proposals import engine_for
from knowledge.state import ProcessState

HEATER = load_model("heater")
CHAIN = chain_model(6, 3, seed=3)


def walk(model: Model, choices: list[int]) -> list[ProcessState]:
    engine = engine_for(model)
    state = ProcessState.initial(model)
    seen = [state]
    for c in choices:
        actions = engine.propose(state).actions
        if not actions:
            break
        state = engine.apply(state, actions[c % len(actions)])
        seen.append(state)
    return seen


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from([HEATER, CHAIN]), st.lists(st.integers(min_value=0, max_value=10_000), max_size=25))
def test_random_feasible_sequences_give_valid_keyable_states(model: Model, choices: list[int]) -> None:
    engine = engine_for(model)
    for state in walk(model, choices):
        assert state.problems(model) == []
        assert ProcessState.from_key(state.key) == state
        # explain mode proposes exactly the same actions, and never also rejects one of them
        quick = engine.propose(state)
        full = engine.propose(state, explain=True)
        assert [a.id for a in quick.actions] == [a.id for a in full.actions]
        assert not {a.id for a in full.actions} & {r.id for r in full.rejected}
        # every proposed action really applies, to a different state
        for action in quick.actions:
            nxt = engine.apply(state, action)
            assert nxt.objects != state.objects


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(min_value=0, max_value=10_000), max_size=20))
def test_parts_are_conserved_and_nothing_is_held_twice(choices: list[int]) -> None:
    for state in walk(HEATER, choices):
        holders = [p for _, p in state.objects if p.startswith("held:")]
        assert len(holders) == len(set(holders))
        parts = sorted(p for t, _ in state.objects for p in HEATER.components(t))
        assert parts == ["base", "heater", "ring", "tray"]



@functools.cache
def two_bases() -> Model:
    from tests.knowledge.test_proposals import hand_up_model
    return hand_up_model("{table: [base, base, heater, ring, tray]}")


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.integers(min_value=0, max_value=10_000), max_size=12))
def test_parts_are_conserved_when_a_step_moves_an_object_the_next_one_uses(choices: list[int]) -> None:
    """The two-base model whose collaborative action picks its target up before inserting onto
    it (tests/knowledge/test_proposals.py): no part is made or lost on any walk."""
    model = two_bases()
    for state in walk(model, choices):
        holders = [p for _, p in state.objects if p.startswith("held:")]
        assert len(holders) == len(set(holders))
        parts = sorted(p for t, _ in state.objects for p in model.components(t))
        assert parts == ["base", "base", "heater", "ring", "tray"]
