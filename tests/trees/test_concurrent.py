"""Concurrent dispatch (trees/concurrent.py, trees/schedule.py): one lane per agent, a step
waits only for the earlier actions it depends on; deviations; the cycle's lower bound."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from knowledge.model import load_model
from knowledge.policy import PolicyStore
from knowledge.proposals import engine_for
from knowledge.recipe import load_recipe
from skills.world import SymbolicWorld
from trees.cli.demo import VARIANTS
from trees.compiler import compile_policy, compile_recipe
from trees.concurrent import ConcurrentPolicyTree
from trees.dumps import check_btcpp_xml, render_dumps, write_dumps
from trees.runner import DeviatingWorld, RunLog, ShortestPathTeacher, cycle_report, run
from trees.runner.bound import best_durations, lower_bound
from trees.runner.observer import JobRecord

ROOT = Path(__file__).resolve().parents[2]
RECIPE = load_recipe(ROOT / "recipes" / "heater.yaml")
MODEL = load_model("heater")
BY_HAND = VARIANTS[1][2]


def taught_store(directory: Path) -> PolicyStore:
    """The demo's two variants, the by-hand one last (the greedy path)."""
    store = PolicyStore.open(directory, "heater", "anna")
    engine = engine_for(MODEL)
    for _, _, ids in VARIANTS:
        for before, aid, after in engine.transitions(ids):
            store.teach(before.key, aid, after.key, final=after.is_final(MODEL))
    return store


def _jobs(result: Any) -> dict[str, JobRecord]:
    return {j.step: j for j in result.jobs if j.status == "succeeded"}


def _no_conflicting_overlap(result: Any) -> int:
    """Asserts that no two steps that ran at the same time conflict; returns how many pairs overlapped."""
    from knowledge.independence import step_footprint

    jobs = [j for j in result.jobs if j.spec is not None and j.end_s is not None]
    overlapping = 0
    for i, a in enumerate(jobs):
        for b in jobs[i + 1:]:
            if a.agent != b.agent and a.start_s < b.end_s and b.start_s < a.end_s:
                overlapping += 1
                fa = step_footprint(a.agent, a.spec.before, a.spec.after, a.spec.at)
                fb = step_footprint(b.agent, b.spec.before, b.spec.after, b.spec.at)
                assert a.action == b.action or not fa.conflicts(fb), (a.step, b.step)
    return overlapping


def test_recipe_lanes_overlap_where_the_parts_allow() -> None:
    result = run(compile_recipe(RECIPE, concurrent=True), SymbolicWorld(RECIPE.model))
    assert result.status == "final"
    jobs = _jobs(result)
    place, pick, insert = (jobs["human place base at fixture"], jobs["robot pick heater"],
                           jobs["robot insert heater onto base"])
    # The robot takes the heater while the person seats the base, and inserts it only then.
    assert pick.start_s < place.end_s  # type: ignore[operator]
    assert insert.start_s >= place.end_s  # type: ignore[operator]
    # The person inserts the ring once the robot has released it, while the robot returns
    # home (its trailing motion); the record of the handover does not wait for it either.
    release, home, ring = (jobs["robot release"], jobs["robot move_to at home"],
                           jobs["human insert ring onto heater+base"])
    assert ring.start_s == home.start_s == release.end_s
    assert ring.action == home.action == "robot+human:handover_and_insert:ring:heater+base"
    assert _no_conflicting_overlap(result) > 0
    report = cycle_report(result)
    assert report["both_s"] > 0
    sequential = cycle_report(run(compile_recipe(RECIPE), SymbolicWorld(RECIPE.model)))
    assert sequential["both_s"] == 0
    assert report["lower_bound_s"] == sequential["lower_bound_s"] <= report["cycle_s"]
    assert report["bound_chain"][:3] == ["human pick base", "human place base at fixture",
                                        "robot insert heater onto base"]
    assert "robot move_to at home" not in report["bound_chain"]
    assert "human insert ring onto heater+base" in report["bound_chain"]


def _policy_run(tmp_path: Path, kinds: list[str], name: str = "run.jsonl") -> tuple[Any, ConcurrentPolicyTree, Any]:
    store = taught_store(tmp_path / "policies")
    profile = store.load()
    tree = compile_policy(MODEL, profile, concurrent=True)
    assert isinstance(tree, ConcurrentPolicyTree)
    world = DeviatingWorld(MODEL, kinds, known=profile.q)
    result = run(tree, world, RunLog(tmp_path / name), teacher=ShortestPathTeacher(), store=store)
    return result, tree, store


def test_policy_lanes_run_the_taught_sequence_deterministically(tmp_path: Path) -> None:
    result, tree, _ = _policy_run(tmp_path / "a", [])
    assert (result.status, result.deviations) == ("final", 0)
    assert sorted(r["action"] for r in result.log.of("action-started")) == sorted(BY_HAND)
    assert cycle_report(result)["both_s"] > 0
    assert _no_conflicting_overlap(result) > 0
    again, _, _ = _policy_run(tmp_path / "b", [])
    assert (tmp_path / "a" / "run.jsonl").read_bytes() == (tmp_path / "b" / "run.jsonl").read_bytes()
    # Every branch sits in the lane of its action's first agent.
    for agent, lane in tree.lanes.items():
        for branch in lane.children[:-1]:
            assert tree.scheduled(branch).spec.action.agents[0] == agent


@pytest.mark.parametrize("kind", ["unknown-state", "human-other-part"])
def test_a_spliced_lane_tree_is_the_tree_of_the_updated_policy(tmp_path: Path, kind: str) -> None:
    result, tree, store = _policy_run(tmp_path, [kind])
    assert result.status == "final" and result.taught >= 1
    _no_conflicting_overlap(result)
    recompiled = compile_policy(MODEL, store.load(), concurrent=True)
    assert render_dumps(tree)["txt"] == render_dumps(recompiled)["txt"]


def test_the_other_agents_action_finishes_before_teaching(tmp_path: Path) -> None:
    """The robot's grasp misses while the person seats the base: the person's action
    finishes, and only then is the deviation taught."""
    result, _, _ = _policy_run(tmp_path, ["grasp-fail"])
    assert result.status == "final"
    finished = {r["action"]: r for r in result.log.of("action-finished") if r["source"] == "tree"}
    failed = [r for r in result.log.of("action-finished") if not r["ok"]]
    assert [r["action"] for r in failed] == ["robot:pick_and_insert:heater:base"]
    human = finished["human:pick_and_place:base:fixture"]
    assert human["ok"] and human["t"] > failed[0]["t"]
    deviation = result.log.of("deviation")[0]
    assert deviation["t"] >= human["t"]
    taught = [r for r in result.log.of("action-started") if r["source"] == "teaching"]
    assert taught and taught[0]["t"] >= human["t"]


def test_an_action_waiting_for_a_failed_one_halts_and_its_steps_are_recognised(tmp_path: Path) -> None:
    """The person takes the ring instead of the base: the robot, which picked the heater and
    waits for the base, halts; the settled objects are explained from the round's start by one
    action per agent (both picked and hold), which become their previous actions."""
    result, tree, _ = _policy_run(tmp_path, ["human-other-part"])
    assert result.status == "final"
    assert tree.recognised[:2] == ["human:pick_and_hold:ring", "robot:pick_and_hold:heater"]
    robot = next(r for r in result.log.of("action-finished") if r["action"] == "robot:pick_and_insert:heater:base")
    assert not robot["ok"] and robot["message"].endswith("human:pick_and_place:base:fixture, which it waits for, failed")
    assert "robot=pick_and_hold" in result.log.of("deviation")[0]["state"]
    assert "heater@held:robot" in result.log.of("deviation")[0]["state"]


def test_the_lane_tree_loads_in_behaviortree_cpp(tmp_path: Path) -> None:
    store = taught_store(tmp_path / "policies")
    tree = compile_policy(MODEL, store.load(), concurrent=True)
    check = check_btcpp_xml(write_dumps(tree, tmp_path, "lanes")["xml"])
    assert check.nodes == sum(1 for _ in tree.iterate())
    xml = (tmp_path / "lanes.xml").read_text()
    assert '<Parallel name="agents" success_count="-1" failure_count="1">' in xml
    recipe = compile_recipe(RECIPE, concurrent=True)
    assert check_btcpp_xml(write_dumps(recipe, tmp_path, "recipe")["xml"]).nodes == sum(1 for _ in recipe.iterate())


def test_best_durations_take_out_the_slowing_of_trajectories() -> None:
    jobs = [JobRecord("robot", "robot", "robot pick ring", "a", 0.0, 10.0, "succeeded"),
            JobRecord("human", "human", "human pick base", "b", 0.0, 4.0, "succeeded")]
    # Reported after the robot's step ended (at 10.008 s, the next control period): its own.
    trajectories = [{"t": 10.008, "duration_s": 3.0, "planned_duration_s": 2.0},
                    {"t": 10.008, "duration_s": 5.0, "planned_duration_s": 1.5}]
    assert best_durations(jobs, trajectories, 20.0) == [5.5, 4.0]
    # ... also when the next step started before the report.
    later = [*jobs, JobRecord("robot", "robot", "robot hold ring", "a", 10.0, 11.0, "succeeded")]
    assert best_durations(later, trajectories, 20.0) == [5.5, 4.0, 1.0]
    # Two independent steps of two agents: the longer one is the bound.
    bound = lower_bound(jobs, trajectories, 0.0, 20.0)
    assert bound.bound_s == 5.5 and bound.chain == ("robot pick ring",)
    # The step cut off by the end of a final run counts (halted by the final check, or still
    # running); a failed one never, a cut one of a failed run not.
    jobs += [JobRecord("human", "human", "human pick ring", "c", 4.0, 5.0, "failed"),
             JobRecord("human", "human", "human insert base", "b", 4.0, 7.0, "stopped")]
    assert lower_bound(jobs, trajectories, 0.0, 7.0).bound_s == 7.0
    assert lower_bound(jobs, trajectories, 0.0, 7.0, final=False).bound_s == 5.5



def test_a_move_counts_at_the_speed_scales_safety_allowed() -> None:
    from skills.cell.types import allowed_period

    p = 0.008
    # allowed 0.5, the executor ran at 0.5: the period as it ran
    assert allowed_period(0.5 * p, 0.5, p) == pytest.approx(p)
    # allowed 1, the executor still speeding up at 0.25: a quarter of the period
    assert allowed_period(0.25 * p, 1.0, p) == pytest.approx(0.25 * p)
    # allowed 0.2, the executor still braking at 0.6: never more than the period itself
    assert allowed_period(0.6 * p, 0.2, p) == pytest.approx(p)
    # a stop that applied counts in full, with or without advance; no advance at a scale above 0: 0
    assert allowed_period(0.0, 0.0, p) == p and allowed_period(0.3 * p, 0.0, p) == p
    assert allowed_period(0.0, 0.7, p) == 0.0
    # A 1 s move, allowed 1.0 for its first half and 0.5 for the rest, the executor lagging
    # at each change of scale: at the allowed scales it takes 0.5 + 0.5 / 0.5 = 1.5 s, less
    # what the braking periods ran beyond the allowed scale (5 periods at 0.9 ... 0.5 count as
    # periods, not as (0.4 + 0.3 + 0.2 + 0.1) p / 0.5 = 2 p more): a bound, never above 1.5 s.
    periods = 0.0
    tau, sigma = 0.0, 0.0
    while tau < 1.0 - 1e-12:
        allowed = 1.0 if tau < 0.5 - 1e-12 else 0.5
        sigma += max(min(allowed - sigma, 0.1), -0.1)  # the executor's lag
        adv = min(sigma * p, 1.0 - tau)
        periods += allowed_period(adv, allowed, p)
        tau += adv
    assert periods == pytest.approx(1.5 - 2 * p, abs=1e-9)


def test_the_bound_counts_robot_motions_under_the_limits_that_applied() -> None:
    jobs = [JobRecord("robot", "robot", "robot pick ring", "a", 0.0, 10.0, "succeeded")]
    # planned 2 s, executed 6 s, at the allowed scales 4.5 s: the step counts 10 - 1.5 s
    trajectories = [{"t": 10.008, "duration_s": 6.0, "planned_duration_s": 2.0, "allowed_duration_s": 4.5}]
    assert best_durations(jobs, trajectories, 20.0) == [8.5]
    # never less than the planned duration
    trajectories[0]["allowed_duration_s"] = 1.0
    assert best_durations(jobs, trajectories, 20.0) == [6.0]

def test_run_command_reports_the_bound_for_both_dispatches(tmp_path: Path) -> None:
    import json

    from trees import cli

    recipe = str(ROOT / "recipes" / "heater.yaml")
    reports = {}
    for mode in ("sequential", "concurrent"):
        out = tmp_path / mode
        assert cli.main(["run", recipe, "--symbolic", "--dispatch", mode, "--out", str(out)]) == 0
        reports[mode] = json.loads((out / "report.json").read_text())
        assert json.loads((out / "run.jsonl").read_text().splitlines()[0])["dispatch"] == mode
        assert "lower bound" in (out / "report.txt").read_text()
    assert reports["sequential"]["both_s"] == 0 < reports["concurrent"]["both_s"]
    for report in reports.values():
        assert 0 < report["lower_bound_s"] <= report["cycle_s"]
        assert report["cycle_to_bound"] == pytest.approx(report["cycle_s"] / report["lower_bound_s"], abs=1e-5)


class _RingMovedDuringInsert(SymbolicWorld):
    """The symbolic world in which the person puts the ring on the fixture, unasked, as the
    robot starts inserting the heater; that insert takes three periods longer."""

    def __init__(self) -> None:
        super().__init__(MODEL)
        self.slow: Any = None
        self.until = 0.0

    def start(self, step: Any) -> Any:
        job = super().start(step)
        if step.name == "robot insert heater onto base" and self.slow is None:
            self.objects[("ring", "table")] -= 1
            self.objects[("ring", "fixture")] += 1
            self.slow, self.until = job, self.sim_time_s + 4 * self.period_s
        return job

    def step(self) -> None:
        held = [j for j in self.jobs if j is self.slow and self.sim_time_s + self.period_s < self.until]
        self.jobs = [j for j in self.jobs if j not in held]
        super().step()
        self.jobs.extend(held)


def test_an_unasked_change_is_noticed_while_the_other_action_runs(tmp_path: Path) -> None:
    """The idle person's lane sees the ring on the fixture while the robot still inserts the
    heater: no lane starts anything from then on, the robot's insert finishes, and teaching
    starts from the settled state; the deviation record says when it was noticed."""
    store = taught_store(tmp_path / "policies")
    tree = compile_policy(MODEL, store.load(), concurrent=True)
    result = run(tree, _RingMovedDuringInsert(), RunLog(), teacher=ShortestPathTeacher(), store=store)
    assert result.status == "final"
    deviation = result.log.of("deviation")[0]
    insert = next(r for r in result.log.of("action-finished") if r["action"] == "robot:pick_and_insert:heater:base")
    assert insert["ok"]
    assert deviation["noticed"] < insert["t"] <= deviation["t"]
    assert "ring@fixture" in deviation["state"] and deviation["kind"] == "unknown-state"
    started = [r for r in result.log.of("action-started") if deviation["noticed"] <= r["t"] < deviation["t"]]
    assert started == []
    taught = [r for r in result.log.of("action-started") if r["source"] == "teaching"]
    assert taught[0]["action"] == "human:pick_and_place:ring:table" and taught[0]["t"] >= insert["t"]
    # Without the check the lanes would notice only once the insert had finished.
    jobs = _jobs(result)
    assert deviation["noticed"] < jobs["robot insert heater onto base"].end_s  # type: ignore[operator]


#: Taught first (so lower-ranked where they part): after the base, the robot takes the heater,
#: inserts it, and hands the ring over (a longer path: the handover binds both agents).
_ROBOT_FIRST = ("human:pick_and_place:base:fixture", "robot:pick_and_hold:heater", "robot:insert_held:heater:base",
                "robot:pick_and_hold:ring", "robot+human:handover_and_insert:ring:heater+base",
                "human:pick_and_insert:tray:heater+base+ring")
#: Also lower-ranked: the robot takes the heater, the person the ring, each inserts its own.
_SIDE_BY_SIDE = ("human:pick_and_place:base:fixture", "robot:pick_and_hold:heater", "human:pick_and_hold:ring",
                 "robot:insert_held:heater:base", "human:insert_held:ring:heater+base",
                 "human:pick_and_insert:tray:heater+base+ring")
#: Taught last (the best path): after the base, the person takes the ring.
_PERSON_FIRST = ("human:pick_and_place:base:fixture", "human:pick_and_hold:ring", "robot:pick_and_insert:heater:base",
                 "human:insert_held:ring:heater+base", "human:pick_and_insert:tray:heater+base+ring")


def _lower_ranked_run(tmp_path: Path, lower: tuple[str, ...]) -> tuple[Any, Any, Any]:
    """A policy taught ``lower`` first and the person-first path last; its run on the symbolic
    world, and the run of the same tree without lower-ranked branches (the robot waits)."""
    store = PolicyStore.open(tmp_path, "heater", "anna")
    engine = engine_for(MODEL)
    for ids in (lower, _PERSON_FIRST):
        for before, aid, after in engine.transitions(ids):
            store.teach(before.key, aid, after.key, final=after.is_final(MODEL))
    profile = store.load()
    s1 = engine.run(_PERSON_FIRST[:1]).key
    tree = compile_policy(MODEL, profile, concurrent=True)
    assert isinstance(tree, ConcurrentPolicyTree)
    assert tree.actions[s1] == "human:pick_and_hold:ring"
    assert [a for a, _ in tree.alternatives[s1]] == ["robot:pick_and_hold:heater"]
    result = run(tree, SymbolicWorld(MODEL), RunLog())
    assert result.status == "final"
    waiting = compile_policy(MODEL, profile, concurrent=True)
    assert isinstance(waiting, ConcurrentPolicyTree)
    waiting.set_alternatives({})
    assert waiting.alternatives == {}
    waited = run(waiting, SymbolicWorld(MODEL), RunLog())
    assert waited.status == "final"
    return tree, result, waited


def test_an_idle_agent_takes_a_lower_ranked_taught_action_that_is_independent(tmp_path: Path) -> None:
    """While the person seats the base, the best taught action after it is the person's
    (take the ring): the idle robot takes the best lower-ranked one it can start, independent
    of the person's steps still to do (take the heater), instead of waiting, as that path is
    no longer (each inserts its own part)."""
    tree, result, waited = _lower_ranked_run(tmp_path, _SIDE_BY_SIDE)
    started = {r["action"]: r["t"] for r in result.log.of("action-started")}
    jobs = _jobs(result)
    assert started["robot:pick_and_hold:heater"] < jobs["human place base at fixture"].end_s  # type: ignore[operator]
    assert "robot:pick_and_insert:heater:base" not in started  # the run went on along the side-by-side path
    assert _no_conflicting_overlap(result) > 0
    assert result.cycle_s <= waited.cycle_s
    first_robot = min(j.start_s for j in waited.jobs if j.agent == "robot")
    assert first_robot >= _jobs(waited)["human place base at fixture"].end_s  # type: ignore[operator]
    # The tree with the lower-ranked branch still loads in BehaviorTree.CPP.
    assert check_btcpp_xml(write_dumps(tree, tmp_path, "alt")["xml"]).nodes == sum(1 for _ in tree.iterate())


def test_an_idle_agent_waits_where_the_lower_ranked_action_lengthens_the_chain(tmp_path: Path) -> None:
    """The robot-first path (the robot inserts the heater, then hands the ring over) is longer
    than the person-first one: with the base still to seat, its chain of dependent steps is 11
    steps against 7, so the idle robot waits for the person and the run follows the best path,
    as fast as the tree without lower-ranked branches (taking it ran 15 s, not 10)."""
    _, result, waited = _lower_ranked_run(tmp_path, _ROBOT_FIRST)
    started = [r["action"] for r in result.log.of("action-started")]
    assert started == list(_PERSON_FIRST)
    assert result.cycle_s == waited.cycle_s == 10.0
