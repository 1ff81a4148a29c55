"""The parts of a sweep without Ray: an episode's draw from its seed, the ``cobot run`` command
line of an episode, the variation given to the simulated cell, the Wilson interval, the summary
of a sweep's folder and its picture."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from trees.sweep.episode import apply_variation, parse_run_args, run_argv
from trees.sweep.picture import write_picture
from trees.sweep.spec import HUMAN_PROFILES, EpisodeSpec, SweepOptions, episode_spec, episode_specs
from trees.sweep.store import SweepDir
from trees.sweep.summary import summarize, summary_text, wilson_interval


def test_an_episode_is_a_function_of_its_seed_and_the_options() -> None:
    options = SweepOptions("p.yaml", deviations=("grasp-fail", "unknown-state"), deviation_rate=0.5,
                           profiles=("fast", "slow", "varied"))
    first = episode_specs(options, range(40))
    assert first == episode_specs(options, range(40))
    assert [s.seed for s in first] == list(range(40))
    assert len({s.deviations for s in first}) == 4  # none, each alone, both
    for spec in first:
        profile = HUMAN_PROFILES[spec.profile]
        assert profile.speed[0] <= spec.human_speed <= profile.speed[1]
        assert profile.reach[0] <= spec.human_reach <= profile.reach[1]
    assert {s.profile for s in first} == {"fast", "slow", "varied"}
    always = SweepOptions("p.yaml", deviations=("grasp-fail",), deviation_rate=1.0)
    never = SweepOptions("p.yaml", deviations=("grasp-fail",), deviation_rate=0.0)
    assert all(s.deviations == ("grasp-fail",) for s in episode_specs(always, range(10)))
    assert all(s.deviations == () and not s.varied for s in episode_specs(never, range(10)))


def test_an_episode_is_cobot_run_with_its_seed() -> None:
    options = SweepOptions("p.yaml", deviations=("grasp-fail",), deviation_rate=1.0, symbolic=True,
                           limit_s=300.0, patience_s=30.0)
    spec = episode_spec(options, 7)
    argv = run_argv(spec, "in/p.yaml", "out", teacher="shortest-path")
    assert argv == ["run", "in/p.yaml", "--seed", "7", "--out", "out", "--deviate", "grasp-fail",
                    "--teacher", "shortest-path", "--symbolic", "--limit", "300.0", "--patience", "30.0"]
    args = parse_run_args(argv)  # cobot run's own parser, with its defaults for everything else
    assert (args.seed, args.deviate, args.symbolic, args.limit, args.patience, args.gui) == \
        (7, ["grasp-fail"], True, 300.0, 30.0, False)
    assert "--teacher" not in run_argv(spec, "p.yaml", "out", teacher="none")


@pytest.mark.slow
def test_the_variation_is_given_to_the_simulated_cell() -> None:
    simworld = pytest.importorskip("skills.simworld")
    from knowledge.model import load_model

    model = load_model("heater")
    spec = EpisodeSpec(3, (), "varied", human_speed=1.25, human_reach=0.96, noise_m=0.001, noise_rad=0.004)
    with simworld.SimWorld(model, seed=3) as world:
        timing, reach = world.human.timing, world.human.layout.reach
        fields = apply_variation(spec, world, "simulated")
        assert world.human.timing.grasp_median == pytest.approx(timing.grasp_median / 1.25)
        assert world.human.timing.fitts_b == pytest.approx(timing.fitts_b / 1.25)
        assert world.human.layout.reach == pytest.approx(reach * 0.96)
        assert (world.perception.noise.position, world.perception.noise.angle) == (0.001, 0.004)
        assert world.perception.rng is not None
        assert world.perception.perceive  # still a working perception
        assert world.perceive().known
    assert fields == {"variation": {"profile": "varied", "human_speed": 1.25, "human_reach": 0.96,
                                    "perception_noise_m": 0.001, "perception_noise_rad": 0.004,
                                    "applied": True, "human_reach_m": round(reach * 0.96, 6)}}
    assert apply_variation(EpisodeSpec(3), object(), "simulated") is None  # nominal: cobot run's cell


def test_wilson_interval() -> None:
    # 8 of 10: the textbook values 0.490 .. 0.943
    low, high = wilson_interval(8, 10)
    assert (round(low, 3), round(high, 3)) == (0.49, 0.943)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    low, high = wilson_interval(20, 20)
    assert high == 1.0 and math.isclose(low, 20 / (20 + 1.959963984540054 ** 2))


def _episode(sweep: SweepDir, seed: int, status: str, records: list[dict], deviations: list[str],
             cycle: float | None = None) -> None:
    log = "".join(json.dumps(r, sort_keys=True) + "\n" for r in records).encode()
    files = {"run.jsonl": log} if records else {}
    if cycle is not None:
        files["report.json"] = json.dumps({"robot_only_s": 1.0, "human_only_s": 2.0, "both_s": 0.5,
                                           "waiting_s": cycle - 3.5}).encode()
    sweep.write_episode(seed, {"seed": seed, "status": status, "cycle_s": cycle, "deviations": deviations,
                               "message": "boom" if status == "crashed" else ""}, files)


def test_the_summary_of_a_sweep_folder(tmp_path: Path) -> None:
    sweep = SweepDir(tmp_path)
    sweep.start({"input": "p.yaml"})
    state = "base@table|human=idle"

    def deviation(n: int, kind: str, how: str, action: str | None = None) -> list[dict]:
        resolution = {"event": "resolution", "n": n, "how": how, "t": 2.0, **({"action": action} if action else {})}
        return [{"event": "deviation", "n": n, "kind": kind, "state": state, "t": 1.0}, resolution]

    failed = {"event": "action-finished", "action": "robot:pick", "ok": False, "message": "grasp missed", "t": 1.0}
    fast = {"event": "trajectory", "t": 3.0, "action": "robot:pick", "peak_velocity_ratio": 1.2,
            "peak_acceleration_ratio": 0.5, "min_separation": 0.2}
    _episode(sweep, 0, "final", [failed, *deviation(1, "action-failed", "taught", "robot:pick"), fast],
             ["grasp-fail"], 20.0)
    _episode(sweep, 1, "final", deviation(1, "unknown-state", "known-state"), [], 10.0)
    _episode(sweep, 2, "failed", [failed, *deviation(1, "action-failed", "failed")], ["grasp-fail"])
    _episode(sweep, 3, "crashed", [], [])
    summary = summarize(sweep)
    assert summary["status"] == {"crashed": 1, "failed": 1, "final": 2}
    assert summary["success"] == {"final": 2, "n": 4, "rate": 0.5, "interval": "Wilson score, 95 %",
                                  "low": round(wilson_interval(2, 4)[0], 4), "high": round(wilson_interval(2, 4)[1], 4)}
    assert summary["cycle_s"]["median"] == 15.0 and summary["cycle_values_s"] == [20.0, 10.0]
    assert summary["deviations"] == {"action-failed": {"failed": 1, "taught": 1}, "unknown-state": {"known-state": 1}}
    assert summary["needs_teaching"] == [{"state": state, "count": 2, "resolutions": {"failed": 1, "taught": 1},
                                          "kinds": {"action-failed": 2}, "taught": {"robot:pick": 1}}]
    assert summary["failed_actions"] == [{"action": "robot:pick", "message": "grasp missed", "count": 2}]
    assert summary["success_by_injected"]["grasp-fail"] == {"final": 1, "n": 2, "rate": 0.5}
    assert summary["safety"]["limit_violations"] == 1 and summary["safety"]["mode_s"] is None
    assert summary["not_run"] == [{"seed": "3", "status": "crashed", "message": "boom"}]
    text = summary_text(summary)
    assert "2/4 = 50.0 %, 95 % Wilson score interval 15.0-85.0 %" in text
    assert "time per safety mode: absent" in text and "1 of 1 trajectories" in text
    # trajectory records that carry a monitor's summary: time per mode and violations are summed
    _episode(sweep, 4, "final", [
        {"event": "trajectory", "t": 5.0, "action": "robot:a", "safety": {
            "time_s": {"free": 1.0, "ssm_reduced": 2.5}, "violations": 0,
            "max_speed_ratio": 0.5}},
        {"event": "trajectory", "t": 7.0, "action": "robot:b", "safety": {
            "time_s": {"free": 0.5, "ssm_reduced": 0.0, "pfl": 1.0}, "violations": 3,
            "max_speed_ratio": 2.25}}], [], 12.0)
    safety = summarize(sweep)["safety"]
    assert (safety["mode_s"], safety["violations"]) == ({"free": 1.5, "ssm_reduced": 2.5, "pfl": 1.0, "stopped": 0.0}, 3)
    assert (safety["records"], safety["violating_trajectories"], safety["max_speed_ratio"]) == (2, 1, 2.25)
    assert safety["worst_speed_ratio"] == {"seed": "4", "t": 7.0, "action": "robot:b", "max_speed_ratio": 2.25}
    text = summary_text(summarize(sweep))
    assert "free 1.5 (30.0 %), ssm_reduced 2.5 (50.0 %), pfl 1.0 (20.0 %), stopped 0.0 (0.0 %)" in text
    assert "3 in 1 of 2 trajectories; largest speed / allowed 2.250 (seed 4, robot:b)" in text
    png = write_picture(summarize(sweep), tmp_path / "summary.png")
    assert png.read_bytes()[:4] == b"\x89PNG"
    # every episode final: the interval's upper end is 1 (and the picture still draws)
    everything = summarize(sweep, ["0", "1", "4"])
    assert everything["success_by_injected"]["none"]["rate"] == 1.0
    assert write_picture(everything, tmp_path / "all.png").is_file()


def test_soundness_tasks_follow_seeded_walks() -> None:
    from knowledge.model import load_model
    from knowledge.proposals import engine_for
    from knowledge.state import ProcessState
    from trees.sweep.soundness import soundness_tasks, soundness_text, walk_prefixes

    model = load_model("heater")
    prefixes = walk_prefixes(model, walks=2, steps=2, seed=0)
    assert prefixes == walk_prefixes(model, walks=2, steps=2, seed=0) and prefixes[0] == []
    assert len(prefixes) == len({tuple(p) for p in prefixes}) and all(len(p) <= 2 for p in prefixes)
    tasks = soundness_tasks(model, prefixes)
    engine = engine_for(model)
    initial = [a.id for a in engine.propose(ProcessState.initial(model)).actions]
    assert [t[2] for t in tasks if t[1] == []] == initial
    assert len({t[0] for t in tasks}) == len(tasks)
    first = tasks[0][0]
    results = {key: {"prefix": p, "action": a, "ok": key != first, "sim_s": 3.0,
                     "message": "" if key != first else "grasp missed"} for key, p, a in tasks}
    text = soundness_text(results)
    assert text.splitlines()[0] == "after nothing:"
    assert f"FAIL {initial[0]}" in text and "grasp missed" in text
    assert text.endswith(f"{len(tasks) - 1} of {len(tasks)} proposed actions succeeded in the simulator "
                         f"as predicted ({len(prefixes)} states)")


@pytest.mark.slow
def test_a_proposed_action_is_checked_in_a_fresh_cell() -> None:
    pytest.importorskip("skills.simworld")
    from trees.sweep.soundness import check_action

    result = check_action("heater", [], "human:pick_and_place:base:fixture", seed=0)
    assert (result["ok"], result["message"]) == (True, "") and result["sim_s"] > 0


def test_a_robot_moving_while_allowed_no_motion_is_summarised_as_unbounded(tmp_path: Path) -> None:
    sweep = SweepDir(tmp_path)
    sweep.start({"input": "p.yaml"})
    _episode(sweep, 0, "final", [{"event": "trajectory", "t": 1.0, "action": "robot:a", "safety": {
        "time_s": {"stopped": 0.5}, "violations": 1, "max_speed_ratio": 1e9}}], [], 5.0)
    text = summary_text(summarize(sweep))
    assert "largest speed / allowed unbounded (the robot moved while the monitor allowed no motion)" in text
