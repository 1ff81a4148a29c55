"""A plan run with the person beside the robot under the whole-body monitor (``cobot run
PLAN``, the person present by default): the real command line, headless, the chair plan.

Every trajectory record carries the monitor's ``safety`` object; the person came near enough
that the monitor acted (a separation below the SSM switch distance of ISO 13855's approach
speeds, and robot motion under PFL or reduced SSM); the audit file (``--safety-samples``) holds
one record per control period of the run's motions; the summary's totals are those of the
records; no sample is above the allowed speed (a violation would fail the run: exit 1, said).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from knowledge.plans import reference_file
from skills.safety.separation import SsmParameters

ROOT = Path(__file__).resolve().parents[2]
needs_data = pytest.mark.skipif(reference_file() is None,
                                reason="the 3rdHand data folder (chair_bench_constraints.yaml, meshes) is missing")


def cobot(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "trees.cli", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)


@needs_data
def test_the_chair_plan_runs_beside_the_person_under_the_whole_body_monitor(tmp_path: Path) -> None:
    samples = tmp_path / "samples.jsonl"
    done = cobot("run", "recipes/chair.yaml", "--seed", "0", "--out", str(tmp_path / "run"),
                 "--safety-samples", str(samples))
    assert done.returncode in (0, 1), done.stderr[-3000:]
    records = [json.loads(line) for line in (tmp_path / "run" / "run.jsonl").read_text().splitlines()]
    trajectories = [r for r in records if r["record"] == "trajectory"]
    assert trajectories
    for t in trajectories:
        s = t["safety"]
        assert s["samples"] > 0 and s["faults"] == 0, t
        assert s["violations"] == 0 or s["max_speed_ratio"] >= 1.0 or s["contacts"], t
        assert t["start_s"] < t["end_s"]
    switch = SsmParameters().human_speed_switch
    assert min(t["safety"]["min_separation_m"] for t in trajectories) < switch
    governed = sum(t["safety"]["time_s"]["pfl"] + t["safety"]["time_s"]["ssm_reduced"] for t in trajectories)
    assert governed > 1.0  # seconds of robot motion slowed for the person
    parts = [r for r in records if r["record"] == "part"]
    assert len(parts) == 5 and all(p["joined"] and not p["fallen"] for p in parts)
    summary = records[-1]
    totals = summary["safety"]
    assert totals["samples"] == sum(t["safety"]["samples"] for t in trajectories)
    assert totals["violations"] == sum(t["safety"]["violations"] for t in trajectories)
    assert totals["trajectories"] == len(trajectories)
    assert f"safety: {totals['samples']} control periods" in done.stderr
    audit = [json.loads(line) for line in samples.read_text().splitlines()]
    assert audit[0]["record"] == "header"
    assert sum(1 for r in audit if r["record"] == "sample") == totals["samples"]
    # no sample above the allowed speed, so the run succeeds (a violation would fail it, said)
    assert totals["violations"] == 0, (totals["violations"], totals["max_speed_ratio"])
    assert totals["max_speed_ratio"] <= 1.0
    assert all(t["safety"]["max_speed_ratio"] <= 1.0 for t in trajectories)
    assert done.returncode == 0 and "NOT SAFE" not in done.stderr, done.stderr[-2000:]


def test_person_away_is_refused_where_it_would_do_nothing(tmp_path: Path) -> None:
    """A recipe's person does its human steps (--person away is refused for it), and with the
    person away a plan run has no audit records to write; both before anything runs."""
    recipe = cobot("run", "recipes/heater.yaml", "--person", "away", "--out", str(tmp_path / "r"))
    assert recipe.returncode == 2 and recipe.stderr.startswith("--person: unused-option: "), recipe.stderr
    plan = cobot("run", "recipes/chair.yaml", "--person", "away", "--safety-samples", str(tmp_path / "s.jsonl"),
                 "--out", str(tmp_path / "p"))
    assert plan.returncode == 2 and plan.stderr.startswith("--safety-samples: unused-option: "), plan.stderr
    assert not (tmp_path / "s.jsonl").exists() and not (tmp_path / "r").exists() and not (tmp_path / "p").exists()
    shown = cobot("run", "--help")
    assert "--person {present,away}" in shown.stdout and "a plan (kind: plan) only" in shown.stdout
