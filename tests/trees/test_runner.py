"""The runner on the symbolic world: every injected deviation routes to teaching and recovers,
the same run gives a byte-identical log, the log's record types, the cycle split, a bound on
consecutive failures, teacher scripts for deviations; and the heater policy in the simulator."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from knowledge.model import load_model
from knowledge.policy import PolicyStore, load_policy
from knowledge.proposals import engine_for
from knowledge.state import ProcessState
from trees.cli.demo import VARIANTS
from trees.compiler import compile_policy
from trees.runner import (
    DEVIATION_KINDS,
    DeviatingWorld,
    RunLog,
    ShortestPathTeacher,
    cycle_report,
    load_deviation_script,
    run,
    write_report,
)
from trees.teaching import Choice, ScriptTeacher, TeachingSession
from trees.teaching.executors import SymbolicExecutor

MODEL = load_model("heater")
ENGINE = engine_for(MODEL)
BY_HAND = VARIANTS[1][2]


def taught_store(directory: Path) -> PolicyStore:
    store = PolicyStore.open(directory, "heater", "anna")
    for before, aid, after in ENGINE.transitions(BY_HAND):
        store.teach(before.key, aid, after.key, final=after.is_final(MODEL))
    return store


def run_with(tmp_path: Path, kinds: list[str], teacher: object = None, name: str = "run.jsonl", **kw: object):
    store = taught_store(tmp_path / "policies")
    profile = store.load()
    tree = compile_policy(MODEL, profile)
    world = DeviatingWorld(MODEL, kinds, known=profile.q)
    result = run(tree, world, RunLog(tmp_path / name), teacher=teacher, store=store, **kw)  # type: ignore[arg-type]
    return result, tree, store


def test_without_deviations_the_policy_runs_to_the_final_state(tmp_path: Path) -> None:
    result, _, _ = run_with(tmp_path, [])
    assert (result.status, result.exit_code, result.deviations) == ("final", 0, 0)
    assert [r["action"] for r in result.log.of("action-started")] == list(BY_HAND)
    assert all(r["ok"] for r in result.log.of("action-finished"))


@pytest.mark.parametrize("kind", DEVIATION_KINDS)
def test_every_deviation_routes_to_teaching_and_recovers(tmp_path: Path, kind: str) -> None:
    result, tree, store = run_with(tmp_path, [kind], ShortestPathTeacher())
    assert (result.status, result.exit_code) == ("final", 0), result.message
    injected = result.log.of("injected")
    assert [r["kind"] for r in injected] == [kind]
    deviations, resolutions = result.log.of("deviation"), result.log.of("resolution")
    assert deviations and len(deviations) == len(resolutions)
    first = deviations[0]
    expected = "unknown-state" if kind == "unknown-state" else "action-failed"
    assert first["kind"] == expected and first["t"] >= injected[0]["t"]
    assert resolutions[0]["how"] == "taught"
    # Learned into the policy file (saved), and spliced into the running tree.
    learned = load_policy(store.path)
    for r in resolutions:
        assert learned.greedy(r["state"]) == r["action"]
        assert tree.actions[r["state"]] == r["action"]
    taught_runs = [r for r in result.log.of("action-started") if r["source"] == "teaching"]
    assert [r["action"] for r in taught_runs] == [r["action"] for r in resolutions]
    # The deviation comes after the failed action's record and before its teaching.
    events = [r["event"] for r in result.log.records]
    assert events.index("deviation") < events.index("resolution")
    if expected == "action-failed":
        failed = [r for r in result.log.of("action-finished") if not r["ok"]][0]
        assert result.log.records.index(failed) < result.log.records.index(first)


def test_the_same_run_gives_a_byte_identical_log(tmp_path: Path) -> None:
    texts = []
    for i in range(2):
        result, _, _ = run_with(tmp_path / str(i), ["human-other-part"], ShortestPathTeacher())
        assert result.status == "final"
        texts.append((tmp_path / str(i) / "run.jsonl").read_bytes())
    assert texts[0] == texts[1]


def test_a_tick_observer_sees_every_tick_and_changes_no_log_byte(tmp_path: Path) -> None:
    plain, _, _ = run_with(tmp_path / "plain", ["grasp-fail"], ShortestPathTeacher())
    seen: list[tuple[int, int, float]] = []

    def on_tick(tree: object, world: object, log: RunLog) -> None:
        seen.append((id(tree), len(log.records), world.sim_time_s))  # type: ignore[attr-defined]

    watched, tree, _ = run_with(tmp_path / "watched", ["grasp-fail"], ShortestPathTeacher(), on_tick=on_tick)
    assert (tmp_path / "plain" / "run.jsonl").read_bytes() == (tmp_path / "watched" / "run.jsonl").read_bytes()
    assert {t for t, _, _ in seen} == {id(tree)}
    # once per tick, after its records: the counts only grow, up to all but the closing record
    counts = [n for _, n, _ in seen]
    assert counts == sorted(counts) and counts[-1] == len(watched.log.records) - 1
    assert len(seen) == len({t for _, _, t in seen}) and len(seen) > 3


def test_log_records_have_sorted_keys_sim_time_and_every_type(tmp_path: Path) -> None:
    result, _, _ = run_with(tmp_path, ["grasp-fail"], ShortestPathTeacher())
    lines = (tmp_path / "run.jsonl").read_text(encoding="utf-8").splitlines()
    assert len(lines) == len(result.log.records)
    types = set()
    for line in lines:
        record = json.loads(line)
        assert list(record) == sorted(record)
        assert isinstance(record["t"], float) and 0.0 <= record["t"] <= result.end_s
        types.add(record["event"])
    assert types == {"run", "perceived", "status", "job-started", "job-finished", "action-started",
                     "action-finished", "injected", "deviation", "resolution", "end"}
    end = json.loads(lines[-1])
    assert (end["event"], end["status"], end["exit"]) == ("end", "final", 0)


def test_cycle_split_adds_up_and_the_report_files_are_written(tmp_path: Path) -> None:
    result, _, _ = run_with(tmp_path, [])
    report = cycle_report(result)
    parts = report["robot_only_s"] + report["human_only_s"] + report["both_s"] + report["waiting_s"]
    assert parts == pytest.approx(report["cycle_s"])
    # Symbolic: 13 atomic steps of 1 s, 7 by the robot, 6 by the human; one step never overlaps.
    assert (report["robot_s"], report["human_s"], report["both_s"]) == (7.0, 6.0, 0.0)
    paths = write_report(result, tmp_path / "out")
    assert paths["timeline.png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads(paths["report.json"].read_text())["status"] == "final"


def test_without_a_teacher_a_deviation_ends_the_run(tmp_path: Path) -> None:
    result, _, _ = run_with(tmp_path, ["grasp-fail"])
    assert (result.status, result.exit_code) == ("failed", 1)
    assert result.message.startswith("teach: action-failed needs teaching, and there is no teacher")


class Stubborn:
    """Always retries the same failing grasp."""

    def choose(self, session: TeachingSession) -> Choice:
        return Choice("pick", "robot:pick_and_hold:heater")


def test_consecutive_failures_are_bounded(tmp_path: Path) -> None:
    store = taught_store(tmp_path / "policies")
    tree = compile_policy(MODEL, store.load())
    world = DeviatingWorld(MODEL, ["grasp-fail"])

    original = world.start

    def start(step):  # type: ignore[no-untyped-def]
        job = original(step)
        if step.agent_type == "robot" and step.do == "pick":
            world._fail[id(job)] = "grasp missed again"
        return job

    world.start = start  # type: ignore[method-assign]
    result = run(tree, world, RunLog(), teacher=Stubborn(), store=store, max_failures=3)
    assert (result.status, result.exit_code) == ("failed", 1)
    assert "giving up: 4 consecutive" in result.message


def test_a_teacher_script_resolves_deviations_in_order(tmp_path: Path) -> None:
    script = tmp_path / "recover.yaml"
    script.write_text("kind: teacher-script\nversion: 1\nmodel: heater\nchoices:\n"
                      "  - human:pick_and_place:base:fixture\n", encoding="utf-8")
    teacher = ScriptTeacher(load_deviation_script(script, MODEL))
    result, _, _ = run_with(tmp_path, ["human-idle"], teacher)
    assert result.status == "final", result.message
    assert [r["action"] for r in result.log.of("resolution")] == ["human:pick_and_place:base:fixture"]


def test_a_script_of_another_kind_is_refused_with_its_location(tmp_path: Path) -> None:
    script = tmp_path / "bad.yaml"
    script.write_text("kind: recipe\nversion: 1\nchoices: [quit]\n", encoding="utf-8")
    with pytest.raises(Exception) as info:
        load_deviation_script(script, MODEL)
    assert str(info.value) == f"{script}:1:7: wrong-kind: kind: this is a 'recipe' file, not a teacher script (kind: teacher-script)"


@pytest.mark.slow
def test_heater_policy_reaches_the_final_state_in_the_simulated_cell(tmp_path: Path) -> None:
    simworld = pytest.importorskip("skills.simworld")
    store = taught_store(tmp_path / "policies")
    tree = compile_policy(MODEL, store.load())
    world = simworld.SimWorld(MODEL, seed=0)
    try:
        result = run(tree, world, RunLog(tmp_path / "run.jsonl"), store=store, time_limit_s=120.0)
    finally:
        world.close()
    assert result.status == "final", result.message
    trajectories = result.log.of("trajectory")
    assert trajectories and all(t["peak_velocity_ratio"] <= 1.0 for t in trajectories)


def test_the_shortest_path_teacher_says_why_it_quits_in_a_state_with_no_path(tmp_path: Path) -> None:
    """Both parts held by both agents, not joined (where a mount that missed its join ends):
    the model proposes nothing there; the teacher quits and says why."""
    stuck = ("base@held:human+robot,heater@held:human+robot,ring@table,tray@table"
             "|human=pick_and_hold,robot=pick_and_hold")
    session = TeachingSession(MODEL, taught_store(tmp_path), SymbolicExecutor(MODEL),
                              start=ProcessState.from_key(stuck))
    teacher = ShortestPathTeacher()
    assert teacher.choose(session) == Choice("quit")
    assert teacher.reason == f"no path from {stuck}: the model proposes no action there"
    fine = TeachingSession(MODEL, taught_store(tmp_path / "again"), SymbolicExecutor(MODEL))
    assert teacher.choose(fine).kind == "pick" and teacher.reason is None


class QuitsWithAReason:
    reason = "no path from here"

    def choose(self, session: TeachingSession) -> Choice:
        return Choice("quit")


def test_a_teachers_reason_to_quit_ends_up_in_the_runs_message(tmp_path: Path) -> None:
    result, _, _ = run_with(tmp_path, ["grasp-fail"], QuitsWithAReason())
    assert (result.status, result.exit_code) == ("failed", 1)
    assert result.message.endswith("the teacher quit: no path from here"), result.message
