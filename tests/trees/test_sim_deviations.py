"""Injected deviations in the simulated cell go to teaching and the run still reaches the
final state (the per-kind routing on the symbolic world is in test_runner.py)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def policy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from trees.cli import main

    folder = tmp_path_factory.mktemp("policies")
    status = main(["teach", "heater", "--user", "ann", "--policies", str(folder),
                   "--target", str(ROOT / "recipes" / "heater.yaml"), "--no-sim"])
    assert status == 0
    return folder / "heater.ann.policy.yaml"


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["grasp-fail", "human-other-part"])
def test_deviation_in_the_simulator_is_taught_and_recovered(cobot, policy: Path, tmp_path: Path, kind: str) -> None:
    out = cobot("run", str(policy), "--seed", "0", "--deviate", kind, "--teacher", "shortest-path",
                "--out", str(tmp_path))
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    records = [json.loads(line) for line in (tmp_path / "run.jsonl").read_text().splitlines()]
    deviations = [r for r in records if r["event"] == "deviation"]
    resolutions = [r for r in records if r["event"] == "resolution"]
    assert deviations and len(resolutions) == len(deviations)
    assert all(r["how"] == "taught" for r in resolutions)
    end = records[-1]
    assert end["event"] == "end" and end["status"] == "final" and end["exit"] == 0
    assert_safe(records)


def assert_safe(records: list[dict]) -> None:
    """Every trajectory record carries the whole-body monitor's summary, without a violation,
    a fault or a robot point faster than allowed."""
    trajectories = [r for r in records if r["event"] == "trajectory"]
    assert trajectories
    for r in trajectories:
        s = r["safety"]
        assert set(s["time_s"]) == {"free", "ssm_reduced", "pfl", "stopped"}, s
        assert s["samples"] > 0 and (s["violations"], s["faults"]) == (0, 0), (r["action"], s)
        assert s["max_speed_ratio"] <= 1.0 and s["max_contact_force_ratio"] <= 1.0, (r["action"], s)


@pytest.mark.slow
def test_the_demo_in_the_simulated_cell_is_safe_in_every_trajectory(cobot, tmp_path: Path) -> None:
    """``cobot demo`` as a user runs it: the cell (whole-body safety, its default), the demo's
    deviation taught and the final state reached."""
    out = cobot("demo", "--out", str(tmp_path))
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    records = [json.loads(line) for line in (tmp_path / "run.jsonl").read_text().splitlines()]
    assert records[0]["world"] == "simulated" and records[-1]["status"] == "final"
    resolutions = [r["how"] for r in records if r["event"] == "resolution"]
    assert "taught" in resolutions and set(resolutions) <= {"taught", "known-state"}, resolutions
    assert_safe(records)
    # the report sums every trajectory's safety object, as the records have them
    trajectories = [r for r in records if r["event"] == "trajectory"]
    totals = json.loads((tmp_path / "report.json").read_text())["safety"]
    assert totals["trajectories"] == len(trajectories) > 0
    assert totals["samples"] == sum(t["safety"]["samples"] for t in trajectories)
    assert totals["violations"] == 0 and totals["max_speed_ratio"] == max(t["safety"]["max_speed_ratio"] for t in trajectories)
    assert "safety: " in (tmp_path / "report.txt").read_text() and "NOT SAFE" not in out.stdout
