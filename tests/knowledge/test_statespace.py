from __future__ import annotations

from knowledge.generated import chain_model
from knowledge.model import load_model
from knowledge.proposals import engine_for
from knowledge.state import ProcessState
from knowledge.statespace import explore


def test_heater_state_space() -> None:
    model = load_model("heater")
    space = explore(model)
    s = space.summary()
    assert s["states"] == len({st.key for st in space.states}) == 835
    assert s["dead_ends"] == 0 and s["cyclic"] is True
    assert s["final_states"] == 48
    assert s["configurations"] == 141
    assert s["shortest"]["length"] == 3 and s["longest"]["length"] == 7
    # the reported sequences really lead from the initial state to a final state
    engine = engine_for(model)
    for key in ("shortest", "longest"):
        assert engine.run(s[key]["actions"]).is_final(model)
    # every edge is a feasible action of its source state
    for a, aid, b in space.edges[:500]:
        state = space.states[a]
        assert engine.apply(state, engine.action(state, aid)) == space.states[b]


def test_chain_models_reach_their_final_state() -> None:
    for n in (3, 4):
        model = chain_model(n, 2, seed=n)
        space = explore(model)
        assert space.final, f"chain {n}: no final state reachable"
        assert ProcessState.initial(model) == space.states[0]


def test_remaining_steps_to_the_final_state() -> None:
    from knowledge.statespace import remaining_steps

    model = load_model("heater")
    togo = remaining_steps(model)
    assert togo is not None
    start = ProcessState.initial(model)
    assert togo[start.key] == 3  # the shortest sequence
    engine = engine_for(model)
    after = engine.run(["robot:pick_and_insert:heater:base"])
    assert togo[after.key] == 2
    finals = [k for k, d in togo.items() if d == 0]
    assert len(finals) == 48 and all(ProcessState.from_key(k).is_final(model) for k in finals)
    assert remaining_steps(chain_model(6, 2, seed=1), limit=10) is None  # too large: no figure
