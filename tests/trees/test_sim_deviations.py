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
