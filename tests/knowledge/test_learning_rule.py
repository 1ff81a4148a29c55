"""The learning rule: hand-computed updates, greedy rollouts, variants, ranking, undo, and the
promise "the most recent choice wins" over random teaching histories."""

from __future__ import annotations

import numpy as np
import pytest

from knowledge.learning import LearningParams, Profile, rank

# A small deterministic process: state -> {action: next state}.
PROCESS = {
    "s0": {"human:pick_and_hold:base": "s1", "robot:pick_and_hold:ring": "t1"},
    "s1": {"robot:pick_and_place:ring": "s2", "human:place:base": "u2"},
    "s2": {"robot+human:handover_and_insert:heater:ring+base": "F"},
    "t1": {"human:pick_and_hold:base": "s2"},
    "u2": {"robot:pick_and_place:ring": "s2"},
}
FINAL = {"F"}


def teach(profile: Profile, actions: list[str], start: str = "s0") -> list[str]:
    """Teach ``actions`` from ``start`` through PROCESS; returns the visited states."""
    state, visited, episode = start, [start], None
    for action in actions:
        nxt = PROCESS[state][action]
        change = profile.update(state, action, nxt, final=nxt in FINAL, episode=episode)
        episode = change.episode
        state = nxt
        visited.append(state)
    return visited


def rollout(profile: Profile, start: str = "s0", limit: int = 50) -> list[str]:
    """Follow the greedy policy through PROCESS until a final state (or nothing is known)."""
    state, actions = start, list[str]()
    while state not in FINAL and len(actions) < limit:
        action = profile.greedy(state)
        if action is None:
            break
        actions.append(action)
        state = PROCESS[state][action]
    return actions


A = ["human:pick_and_hold:base", "robot:pick_and_place:ring", "robot+human:handover_and_insert:heater:ring+base"]
B = ["robot:pick_and_hold:ring", "human:pick_and_hold:base", "robot+human:handover_and_insert:heater:ring+base"]
C = ["human:pick_and_hold:base", "human:place:base", "robot:pick_and_place:ring",
     "robot+human:handover_and_insert:heater:ring+base"]


# -- the maths, by hand -----------------------------------------------------------------------


def test_defaults_are_documented_values() -> None:
    p = LearningParams()
    assert (p.alpha, p.gamma, p.reward, p.decay) == (1.0, 0.5, 1.0, 0.25)
    assert p.bound == 2.0


def test_first_choice_gets_reward_plus_discounted_value_of_next_state() -> None:
    q = Profile("heater", "anna")
    q.update("s1", "b", "s2")  # s2 unknown: V = 0
    assert q.values("s1") == {"b": 1.0}
    q.update("s0", "a", "s1")  # 0 + 1 * (1 + 0.5 * 1.0 - 0)
    assert q.values("s0") == {"a": 1.5}
    q.update("s0", "a", "s1")  # again: target is the same, alpha = 1
    assert q.values("s0") == {"a": 1.5}


def test_passed_over_actions_keep_a_quarter() -> None:
    q = Profile("heater", "anna")
    q.update("s1", "b", "s2")
    q.update("s0", "a", "s1")  # a = 1.5
    q.update("s0", "c", "s3")  # c = 1 + 0.5 * 0 = 1.0; a = 0.25 * 1.5 = 0.375
    assert q.values("s0") == {"a": 0.375, "c": 1.0}
    q.update("s0", "a", "s1")  # a = 1.5 again; c = 0.25
    assert q.values("s0") == {"a": 1.5, "c": 0.25}
    assert q.values("s1") == {"b": 1.0}  # other rows untouched


def test_terminal_step_does_not_bootstrap() -> None:
    q = Profile("heater", "anna")
    q.update("s1", "b", "s2")
    q.update("s0", "a", "s1", final=True)  # s1 final: target = r, although Q(s1, b) = 1
    assert q.values("s0") == {"a": 1.0}
    assert "s1" in q.final
    assert q.state_value("s1") == 0.0


def test_alpha_below_one_by_hand() -> None:
    q = Profile("heater", "anna", LearningParams(alpha=0.5, gamma=0.5, reward=1.0, decay=0.2))
    q.update("s0", "a", "s1")
    assert q.value("s0", "a") == 0.5  # 0 + 0.5 * (1 - 0)
    q.update("s0", "a", "s1")
    assert q.value("s0", "a") == 0.75  # 0.5 + 0.5 * (1 - 0.5)
    q.update("s0", "b", "s1")
    assert q.values("s0") == {"a": 0.75 * 0.2, "b": 0.5}


def test_self_loop_uses_the_value_before_the_update() -> None:
    q = Profile("heater", "anna")
    q.update("s0", "wait", "s0")
    assert q.value("s0", "wait") == 1.0
    q.update("s0", "wait", "s0")
    assert q.value("s0", "wait") == 1.5  # 1 + 0.5 * 1.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"decay": 0.5}, "decay must be in (0, alpha*(1-gamma)) = (0, 0.5) so that the most recent choice wins, got 0.5"),
        ({"decay": 0.0}, "decay must be in (0, alpha*(1-gamma)) = (0, 0.5) so that the most recent choice wins, got 0.0"),
        ({"alpha": 0.0}, "alpha must be in (0, 1], got 0.0"),
        ({"gamma": 1.0}, "gamma must be in [0, 1), got 1.0"),
        ({"reward": -1.0}, "reward must be > 0, got -1.0"),
        ({"gamma": float("nan")}, "gamma must be a finite number, got nan"),
    ],
)
def test_parameters_that_break_the_promise_are_refused(kwargs: dict[str, float], message: str) -> None:
    with pytest.raises(ValueError) as info:
        LearningParams(**kwargs)
    assert str(info.value) == message


def test_empty_names_are_refused() -> None:
    with pytest.raises(ValueError, match="non-empty"):
        Profile("heater", "anna").update("", "a", "s1")


# -- what the teacher sees --------------------------------------------------------------------


def test_greedy_rollout_reproduces_the_taught_sequence() -> None:
    q = Profile("heater", "anna")
    teach(q, A)
    assert rollout(q) == A
    # taught forwards: each next state was still unknown (V = 0) when its step was learned
    assert [q.values(s) for s in ("s0", "s1", "s2")] == [{A[0]: 1.0}, {A[1]: 1.0}, {A[2]: 1.0}]
    teach(q, A)  # now each step bootstraps from the step after it; s2 -> F is terminal
    assert [q.values(s) for s in ("s0", "s1", "s2")] == [{A[0]: 1.5}, {A[1]: 1.5}, {A[2]: 1.0}]
    teach(q, A)
    assert [q.values(s) for s in ("s0", "s1", "s2")] == [{A[0]: 1.75}, {A[1]: 1.5}, {A[2]: 1.0}]
    assert rollout(q) == A


def test_variants_coexist_and_the_most_recent_wins() -> None:
    q = Profile("heater", "anna")
    teach(q, A)
    teach(q, B)
    assert rollout(q) == B  # latest choice in s0
    assert rollout(q, "s1") == A[1:]  # A's own states keep A's choices
    teach(q, C)  # differs from A from s1 on
    assert rollout(q) == C
    assert q.greedy("t1") == B[1]  # B's branch is still known
    teach(q, A)
    assert rollout(q) == A
    # s0: A's first action is the latest; B's before it; s1: A, then C
    assert rank(PROCESS["s0"], "s0", q) == [A[0], B[0]]
    assert rank(PROCESS["s1"], "s1", q) == [A[1], C[1]]
    assert len(q.episodes) == 4


def test_undo_restores_exactly() -> None:
    q = Profile("heater", "anna")
    teach(q, A)
    teach(q, B)
    before = q.snapshot()
    change = q.update("s0", A[0], "s1", descriptions={"s0": "all parts on the table"})
    assert change.episode == 7 and change.new_episode  # the update number of its first step
    q.mark_final("s1", episode=change.episode)
    assert q.snapshot() != before
    assert q.undo() is not None
    assert q.undo() is not None
    assert q.snapshot() == before
    while q.undo() is not None:
        pass
    assert q.snapshot() == Profile("heater", "anna").snapshot()


def test_revert_keeps_a_later_update_in_the_same_state() -> None:
    q = Profile("heater", "anna")
    first = q.update("s0", "a", "s1")
    q.update("s0", "b", "s1")
    assert q.revert(first) is False
    assert q.values("s0") == {"a": 0.25, "b": 1.0}
    assert [st.action for ep in q.episodes for st in ep.steps] == ["b"]


# -- ranking -----------------------------------------------------------------------------------


def test_rank_own_values_then_others_as_prior_then_id() -> None:
    anna = Profile("heater", "anna")
    bob = Profile("heater", "bob")
    carl = Profile("heater", "carl")
    anna.update("s0", "z", "s1")
    bob.update("s0", "y", "s1")
    bob.update("s0", "x", "s1")  # bob: x 1.0, y 0.25
    carl.update("s0", "y", "s1")  # carl: y 1.0  -> prior y 1.25 > x 1.0
    proposals = ["w", "x", "y", "z", "x"]
    assert rank(proposals, "s0", anna, [bob, carl]) == ["z", "y", "x", "w"]
    assert rank(proposals, "s0", anna, [bob]) == ["z", "x", "y", "w"]
    assert rank(proposals, "s0", None, []) == ["w", "x", "y", "z"]
    assert rank(reversed(proposals), "s0", anna, [carl, bob]) == ["z", "y", "x", "w"]
    assert rank(proposals, "elsewhere", anna, [bob]) == ["w", "x", "y", "z"]


# -- the promise, over random histories --------------------------------------------------------


def random_params(rng: np.random.Generator) -> LearningParams:
    alpha = float(rng.uniform(0.1, 1.0))
    gamma = float(rng.uniform(0.0, 0.95))
    decay = float(rng.uniform(0.05, 0.95)) * alpha * (1.0 - gamma)
    return LearningParams(alpha=alpha, gamma=gamma, reward=float(rng.uniform(0.1, 10.0)), decay=decay)


@pytest.mark.parametrize("seed", range(6))
def test_most_recent_choice_wins_after_any_history(seed: int) -> None:
    """After every update of a random history (random graph, parameters, finals), in every
    taught state the actions rank exactly by how recently each was last chosen there."""
    rng = np.random.default_rng(seed)
    for _ in range(40):
        params = random_params(rng) if rng.random() < 0.8 else LearningParams()
        q = Profile("p", "t", params)
        n_states = int(rng.integers(2, 8))
        states = [f"s{i}" for i in range(n_states)]
        actions = [f"a{i}" for i in range(int(rng.integers(2, 6)))]
        successor = {(s, a): states[int(rng.integers(n_states))] for s in states for a in actions}
        finals = {s for s in states if rng.random() < 0.2}
        last_chosen: dict[str, list[str]] = {}  # per state, actions by recency (latest first)
        since: dict[tuple[str, str], int] = {}  # teachings of s since a was last chosen there
        for _ in range(int(rng.integers(1, 120))):
            s = states[int(rng.integers(n_states))]
            a = actions[int(rng.integers(len(actions)))]
            nxt = successor[(s, a)]
            q.update(s, a, nxt, final=nxt in finals)
            order = last_chosen.setdefault(s, [])
            if a in order:
                order.remove(a)
            order.insert(0, a)
            for other in order[1:]:
                since[(s, other)] += 1
            since[(s, a)] = 0
            for state, expected in last_chosen.items():
                assert q.greedy(state) == expected[0]
                assert rank(actions, state, q)[: len(expected)] == expected
                row = q.values(state)
                assert all(0.0 < v <= params.bound for v in row.values())
                # the proof's bounds: decay**j * alpha * r <= Q <= decay**j * r / (1 - gamma)
                for action in expected:
                    shrink = params.decay ** since[(state, action)]
                    low, high = shrink * params.alpha * params.reward, shrink * params.bound
                    assert low * (1 - 1e-12) <= row[action] <= high * (1 + 1e-12)


def test_rank_uses_the_steps_remaining_after_the_q_values() -> None:
    from knowledge.learning import Profile, rank

    anna = Profile("p", "anna")
    remaining = {"a": 3, "b": 1, "c": 2}
    assert rank(["a", "b", "c", "d"], "s", anna, (), remaining) == ["b", "c", "a", "d"]
    anna.update("s", "a", "s2")  # a taught choice still comes first
    assert rank(["a", "b", "c", "d"], "s", anna, (), remaining)[0] == "a"
    assert rank(["c", "b"], "s", None) == ["b", "c"]  # no figures: by id
