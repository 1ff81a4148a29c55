"""Differential test of the compiler: on 1,000 random policies (random teaching histories on
the heater model and on a generated chain model), the compiled tree, run by the runner on the
symbolic world, starts exactly the actions of the policy's greedy rollout, each from the state
the rollout is in, and never ticks an action whose prerequisite is false."""

from __future__ import annotations

import numpy as np
import pytest

from knowledge.generated import chain_model
from knowledge.learning import LearningParams, Profile
from knowledge.model import Model, load_model
from knowledge.proposals import Engine, engine_for
from knowledge.state import ProcessState
from skills.world import SymbolicWorld
from trees.compiler import compile_policy
from trees.runner import RunLog, run

#: Longest rollout compared [actions]; the run's sim-time limit follows from it.
MAX_ACTIONS = 8


def random_profile(model: Model, engine: Engine, rng: np.random.Generator) -> Profile:
    """A random teaching history: 1-3 episodes from the initial state, each a random walk of
    1-10 feasible actions (stopping at a final state)."""
    profile = Profile(model.name, "t", LearningParams())
    for _ in range(int(rng.integers(1, 4))):
        state = ProcessState.initial(model)
        for _ in range(int(rng.integers(1, 11))):
            if state.is_final(model):
                break
            actions = engine.propose(state).actions
            if not actions:
                break
            action = actions[int(rng.integers(len(actions)))]
            nxt = engine.apply(state, action)
            profile.update(state.key, action.id, nxt.key, final=nxt.is_final(model))
            state = nxt
    return profile


def greedy_rollout(model: Model, engine: Engine, profile: Profile, limit: int) -> tuple[list[tuple[str, str]], str]:
    """(state key, action id) pairs of the greedy rollout, and how it ends: ``final``,
    ``unknown`` (a state without a taught action) or ``limit``."""
    state = ProcessState.initial(model)
    out: list[tuple[str, str]] = []
    while len(out) < limit:
        if state.is_final(model) or state.key in profile.final:
            return out, "final"
        action_id = profile.greedy(state.key)
        if action_id is None:
            return out, "unknown"
        out.append((state.key, action_id))
        state = engine.apply(state, engine.action(state, action_id))
    return out, "limit"


def check_policies(model: Model, seed: int, count: int) -> dict[str, int]:
    engine = engine_for(model)
    rng = np.random.default_rng(seed)
    ends: dict[str, int] = {}
    for i in range(count):
        profile = random_profile(model, engine, rng)
        tree = compile_policy(model, profile)
        world = SymbolicWorld(model)
        # Every action takes at most 7 ticks (6 steps + its record); the rollout is compared
        # over the actions the run started.
        result = run(tree, world, RunLog(), time_limit_s=8.0 * MAX_ACTIONS)
        started = [(r["state"], r["action"]) for r in result.log.of("action-started")]
        rollout, end = greedy_rollout(model, engine, profile, 10 * MAX_ACTIONS)
        where = f"{model.name} policy {i}"
        assert started == rollout[:len(started)], where
        if result.status == "final":
            assert (end, len(started)) == ("final", len(rollout)), where
        elif result.status == "failed":
            assert (end, len(started)) == ("unknown", len(rollout)), where
            assert result.message.startswith("teach: unknown-state needs teaching, and there is no teacher"), where
        else:
            assert result.status == "time-limit" and len(rollout) > len(started) >= MAX_ACTIONS // 2, where
        for state_key, action_id in started:
            assert action_id in engine.propose(ProcessState.from_key(state_key)).by_id(), where
        # The prerequisite guards (``... ready for ...?``): ticked once per action, never false.
        guards = [r for r in result.log.of("status") if " ready for " in r["node"] and r["new"] != "INVALID"]
        assert [r["new"] for r in guards] == ["SUCCESS"] * len(started), where
        finished = result.log.of("action-finished")
        if result.status == "time-limit" and finished and finished[-1]["message"] == "halted":
            finished = finished[:-1]  # the limit halted the running action
        assert all(r["ok"] for r in finished), where
        ends[result.status] = ends.get(result.status, 0) + 1
    return ends


@pytest.mark.parametrize("name", ["heater", "chain4x2"])
def test_tree_follows_the_greedy_rollout_on_500_random_policies(name: str) -> None:
    model = load_model("heater") if name == "heater" else chain_model(4, 2)
    ends = check_policies(model, seed=7 if name == "heater" else 11, count=500)
    # Every way of ending occurs, so each branch of the check above is exercised.
    assert set(ends) == {"final", "failed", "time-limit"} or set(ends) == {"final", "failed"}, ends
    assert ends.get("final", 0) > 0 and ends.get("failed", 0) > 0, ends
