"""Differential tests: BehaviorTree.CPP ticking the exported XML against py_trees.

Random trees of composites and decorators over scripted leaves are ticked by py_trees and, after
export, by BehaviorTree.CPP (``behaviortreepy``) with stub leaves that return the same scripted
outcome for the same tick.  Compared per tick: the root status and the sequence of leaves
ticked.  What holds, per node set (``docs/dumps.md`` explains the differences):

* Sequence / Selector with and without memory, Inverter, FailureIsSuccess, SuccessIsFailure:
  identical, also over several ticks with RUNNING leaves;
* Retry and Repeat: identical while children finish within the tick they start in; a child
  that was RUNNING and then fails (Retry) or succeeds (Repeat) is retried or repeated by
  BehaviorTree.CPP in the same tick, by py_trees on the next one;
* Parallel(SuccessOnAll): identical root status every tick; BehaviorTree.CPP stops ticking the
  children at the first failure, so its leaves are a subsequence of py_trees' leaves;
* Parallel(SuccessOnOne): differs (BehaviorTree.CPP succeeds at the first success, py_trees
  fails if any child fails).
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass

import py_trees
import pytest
from py_trees.common import ParallelPolicy, Status

from trees.dumps import describe, load_btcpp_tree, to_btcpp_xml

TREES = 200
MAX_DEPTH = 4
MAX_CHILDREN = 4


class Scripted(py_trees.behaviour.Behaviour):
    """A leaf whose outcome at tick ``t`` is ``outcomes[t]``; logs its name when ticked."""

    def __init__(self, name: str, kind: str, outcomes: list[str], clock: list[int], log: list[str]):
        super().__init__(name)
        self.kind = kind
        self.outcomes = outcomes
        self.clock = clock
        self.log = log

    def dump_kind(self) -> str:
        return self.kind

    def dump_type(self) -> str:
        return "Check" if self.kind == "Condition" else "Step"

    def update(self) -> Status:
        self.log.append(self.name)
        return Status[self.outcomes[self.clock[0]]]


Builder = Callable[
    [str, random.Random, list[py_trees.behaviour.Behaviour]], py_trees.behaviour.Behaviour
]

COMPOSITES: dict[str, Builder] = {
    "Sequence": lambda n, r, c: py_trees.composites.Sequence(n, memory=True, children=c),
    "ReactiveSequence": lambda n, r, c: py_trees.composites.Sequence(n, memory=False, children=c),
    "Selector": lambda n, r, c: py_trees.composites.Selector(n, memory=True, children=c),
    "ReactiveSelector": lambda n, r, c: py_trees.composites.Selector(n, memory=False, children=c),
    "ParallelAll": lambda n, r, c: py_trees.composites.Parallel(
        n, policy=ParallelPolicy.SuccessOnAll(synchronise=True), children=c
    ),
    "ParallelOne": lambda n, r, c: py_trees.composites.Parallel(
        n, policy=ParallelPolicy.SuccessOnOne(), children=c
    ),
    "Inverter": lambda n, r, c: py_trees.decorators.Inverter(n, c[0]),
    "FailureIsSuccess": lambda n, r, c: py_trees.decorators.FailureIsSuccess(n, c[0]),
    "SuccessIsFailure": lambda n, r, c: py_trees.decorators.SuccessIsFailure(n, c[0]),
    "Retry": lambda n, r, c: py_trees.decorators.Retry(n, c[0], num_failures=r.randint(1, 3)),
    "Repeat": lambda n, r, c: py_trees.decorators.Repeat(n, c[0], num_success=r.randint(1, 3)),
}
DECORATORS = {"Inverter", "FailureIsSuccess", "SuccessIsFailure", "Retry", "Repeat"}
CONTROL = ["Sequence", "ReactiveSequence", "Selector", "ReactiveSelector"]
FLIPS = ["Inverter", "FailureIsSuccess", "SuccessIsFailure"]


@dataclass
class Case:
    root: py_trees.behaviour.Behaviour
    leaves: dict[str, Scripted]
    clock: list[int]
    log: list[str]


def random_tree(seed: int, types: list[str], ticks: int, running: bool) -> Case:
    """A random tree of ``types`` over scripted leaves (actions may run if ``running``)."""
    rng = random.Random(seed)
    clock: list[int] = [0]
    log: list[str] = []
    leaves: dict[str, Scripted] = {}
    counter = iter(range(10**9))

    def node(depth: int) -> py_trees.behaviour.Behaviour:
        if depth >= MAX_DEPTH or (depth > 0 and rng.random() < 0.2 * depth):
            kind = rng.choice(["Action", "Condition"])
            choices = ["SUCCESS", "FAILURE"] + (["RUNNING"] if running and kind == "Action" else [])
            name = f"L{len(leaves) + 1}"
            leaf = Scripted(name, kind, [rng.choice(choices) for _ in range(ticks)], clock, log)
            leaves[name] = leaf
            return leaf
        kind = rng.choice(types)
        count = 1 if kind in DECORATORS else rng.randint(1, MAX_CHILDREN)
        name = f"{kind} {next(counter)}"
        return COMPOSITES[kind](name, rng, [node(depth + 1) for _ in range(count)])

    return Case(node(0), leaves, clock, log)


def tick_both(case: Case, ticks: int) -> list[tuple[tuple[str, list[str]], tuple[str, list[str]]]]:
    """Tick py_trees and BehaviorTree.CPP side by side until the root stops RUNNING."""
    run = load_btcpp_tree(
        to_btcpp_xml(describe(case.root)),
        lambda _node_id, name: case.leaves[name].outcomes[case.clock[0]],
    )
    results = []
    for tick in range(ticks):
        case.clock[0] = tick
        case.log.clear()
        run.ticked.clear()
        case.root.tick_once()
        btcpp_status = run.tick()
        results.append(((case.root.status.name, list(case.log)), (btcpp_status, list(run.ticked))))
        if case.root.status != Status.RUNNING:
            break
    return results


def _is_subsequence(short: list[str], long: list[str]) -> bool:
    remaining = iter(long)
    return all(item in remaining for item in short)


@pytest.mark.parametrize(
    ("types", "ticks", "running"),
    [
        (CONTROL + FLIPS + ["Retry", "Repeat"], 1, False),
        (CONTROL + FLIPS, 4, True),
    ],
    ids=["one-tick-with-retry-and-repeat", "four-ticks-with-running-leaves"],
)
def test_btcpp_ticks_exactly_like_py_trees(types: list[str], ticks: int, running: bool) -> None:
    compared = 0
    for seed in range(TREES):
        case = random_tree(seed, types, ticks, running)
        for tick, (py, bt) in enumerate(tick_both(case, ticks)):
            assert bt == py, (
                f"seed {seed}, tick {tick}: py_trees {py}, BehaviorTree.CPP {bt}\n"
                + py_trees.display.unicode_tree(case.root)
            )
            compared += 1
    assert compared >= TREES


def test_btcpp_parallel_success_on_all_has_the_same_statuses_and_ticks_fewer_leaves() -> None:
    differing = 0
    for seed in range(TREES):
        case = random_tree(seed, CONTROL + ["ParallelAll", "Inverter"], 4, running=True)
        for tick, (py, bt) in enumerate(tick_both(case, 4)):
            assert bt[0] == py[0], f"seed {seed}, tick {tick}: status {py[0]} vs {bt[0]}"
            assert _is_subsequence(bt[1], py[1]), f"seed {seed}, tick {tick}: {bt[1]} vs {py[1]}"
            differing += bt[1] != py[1]
    assert differing > 0  # the short-circuit is real: this test would notice if it went away


def _pair(root: py_trees.behaviour.Behaviour, outcomes: dict[str, list[str]]) -> Case:
    clock: list[int] = [0]
    log: list[str] = []
    leaves = {}
    for node in root.iterate():
        if isinstance(node, Scripted):
            node.outcomes, node.clock, node.log = outcomes[node.name], clock, log
            leaves[node.name] = node
    return Case(root, leaves, clock, log)


def _leaf(name: str, kind: str = "Action") -> Scripted:
    return Scripted(name, kind, [], [0], [])


def test_known_divergence_parallel_success_on_one() -> None:
    root = py_trees.composites.Parallel(
        "one", policy=ParallelPolicy.SuccessOnOne(), children=[_leaf("a"), _leaf("b")]
    )
    ((py, bt),) = tick_both(_pair(root, {"a": ["SUCCESS"], "b": ["FAILURE"]}), 1)
    assert py == ("FAILURE", ["a", "b"])
    assert bt == ("SUCCESS", ["a"])


def test_known_divergence_retry_after_a_running_child_fails() -> None:
    root = py_trees.decorators.Retry("retry", _leaf("a"), num_failures=2)
    results = tick_both(_pair(root, {"a": ["RUNNING", "FAILURE", "FAILURE"]}), 3)
    assert results[0][0] == results[0][1] == ("RUNNING", ["a"])
    assert results[1][0] == ("RUNNING", ["a"])  # py_trees: retry on the next tick
    assert results[1][1] == ("FAILURE", ["a", "a"])  # BT.CPP: retried at once, both failed
