"""``cobot sweep`` end to end, headless, on the symbolic world: a 2-worker local Ray sweep of
6 short episodes with deviations, an episode of the sweep identical to ``cobot run`` with its
seed, ``--resume`` of a finished sweep; and the arguments checked before any work."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from sweep_helpers import policy_file

from trees.cli import main

KINDS = ("grasp-fail", "human-other-part", "unknown-state")


def read_log(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]


@pytest.mark.slow
def test_a_two_worker_sweep_matches_cobot_run_and_resumes(tmp_path: Path, cobot) -> None:
    policy = policy_file(tmp_path / "policies")
    out = tmp_path / "sweep"
    deviate = [a for kind in KINDS for a in ("--deviate", kind)]
    argv = ["sweep", str(policy), "--symbolic", "--episodes", "6", "--workers", "2", *deviate,
            "--deviation-rate", "0.5", "--out", str(out)]
    done = cobot(*argv)
    assert done.returncode == 0, done.stderr
    # progress while it ran: episodes done of the total, the rate, the time left (Ray itself
    # may print lines that start with "[" too: on a machine's first start, its new token)
    progress = [ln for ln in done.stderr.splitlines() if re.match(r"\[ *\d+/\d+\] ", ln)]
    assert len(progress) == 6 and progress[-1].startswith("[6/6]") and "episodes/min, ETA" in progress[0]

    episodes = sorted(int(p.name) for p in (out / "episodes").iterdir())
    assert episodes == list(range(6))
    injected = set()
    for seed in episodes:
        folder = out / "episodes" / str(seed)
        record = json.loads((folder / "episode.json").read_text())
        log = read_log(folder / "run.jsonl")
        # the episode's variation is its seed's and is in its log: the deviations drawn
        assert log[0]["seed"] == seed and log[0]["deviations"] == record["deviations"]
        assert {r["kind"] for r in log if r["event"] == "injected"} == set(record["deviations"])
        assert record["status"] == log[-1]["status"] and record["cycle_s"] == log[-1]["cycle_s"]
        assert (folder / "report.json").is_file() and (folder / "timeline.png").is_file()
        injected.update(record["deviations"])
    assert injected == set(KINDS)  # 6 episodes at rate 0.5 drew every kind (seeds 0-5)

    summary = json.loads((out / "summary.json").read_text())
    assert summary["episodes"] == 6 and sum(summary["status"].values()) == 6
    finals = summary["status"].get("final", 0)
    assert summary["success"]["final"] == finals and summary["success"]["low"] <= finals / 6 <= summary["success"]["high"]
    taught = sum(n for hows in summary["deviations"].values() for h, n in hows.items() if h == "taught")
    assert taught >= 1 and summary["needs_teaching"]
    assert {f["action"] for f in summary["failed_actions"]} >= {"robot:pick_and_insert:heater:base"}
    text = (out / "summary.txt").read_text()
    assert "Wilson score interval" in text and "time per safety mode: absent" in text
    assert (out / "summary.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    # an episode of the sweep is cobot run with its seed, byte for byte
    seed = next(s for s in episodes if json.loads((out / "episodes" / str(s) / "episode.json").read_text())["deviations"])
    kinds = json.loads((out / "episodes" / str(seed) / "episode.json").read_text())["deviations"]
    alone = tmp_path / "alone"
    ran = cobot("run", str(policy), "--symbolic", "--seed", str(seed), "--teacher", "shortest-path",
                *[a for k in kinds for a in ("--deviate", k)], "--out", str(alone))
    assert ran.returncode == 0, ran.stderr
    for name in ("run.jsonl", "report.json", "report.txt", "tree-run.txt", policy.name):
        assert (alone / name).read_bytes() == (out / "episodes" / str(seed) / name).read_bytes(), name

    # --resume keeps finished episodes (no Ray needed when nothing is left)
    before = {p: p.stat().st_mtime_ns for p in (out / "episodes").rglob("episode.json")}
    again = cobot(*argv, "--resume")
    assert again.returncode == 0, again.stderr
    assert "6 episode(s) already in" in again.stderr and "(0 run now, 6 kept)" in again.stdout
    assert {p: p.stat().st_mtime_ns for p in (out / "episodes").rglob("episode.json")} == before
    # ... but only with the same options
    other = cobot(*argv[:-2], "--deviation-rate", "1", "--out", str(out), "--resume")
    assert other.returncode == 2 and "deviation_rate differ" in other.stderr, other.stderr


def bad(capsys: pytest.CaptureFixture[str], *argv: str) -> str:
    assert main(list(argv)) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err.strip()


def test_bad_arguments_exit_2_before_any_work(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        main(["sweep", "--help"])
    assert done.value.code == 0 and "usage: cobot sweep" in capsys.readouterr().out
    policy = policy_file(tmp_path / "policies")
    out = str(tmp_path / "out")
    p = str(policy)
    assert bad(capsys, "sweep", p, "--episodes", "0", "--out", out) == \
        "--episodes: bad-value: 0: a sweep needs at least 1 episode"
    assert bad(capsys, "sweep", p, "--seeds", "5:2", "--out", out) == \
        "--seeds: bad-value: '5:2': B must be greater than A (the seeds are A to B-1)"
    assert bad(capsys, "sweep", p, "--seeds", "a:b", "--out", out) == \
        "--seeds: bad-value: 'a:b': expected A:B (seeds A to B-1) or A, with whole numbers"
    assert bad(capsys, "sweep", p, "--seeds", "0:4", "--episodes", "3", "--out", out) == \
        "--episodes: bad-value: 3 episodes, but --seeds 0:4 gives 4"
    assert bad(capsys, "sweep", p, "--out", out) == "--episodes: bad-value: give --episodes N or --seeds A:B"
    assert bad(capsys, "sweep", p, "--episodes", "2", "--deviation-rate", "1.5", "--out", out) == \
        "--deviation-rate: bad-value: 1.5: a probability, between 0 and 1"
    assert bad(capsys, "sweep", p, "--episodes", "2", "--workers", "0", "--out", out) == \
        "--workers: bad-value: 0: at least 1 worker"
    assert bad(capsys, "sweep", p, "--episodes", "2", "--out", p) == f"--out: bad-value: {p} is a file, not a folder"
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x.txt").write_text("mine")
    assert bad(capsys, "sweep", p, "--episodes", "2", "--out", str(tmp_path / "full")) == \
        f"--out: bad-value: {tmp_path / 'full'} is not empty and holds no sweep: choose another folder"
    assert bad(capsys, "sweep", p, "--episodes", "2", "--symbolic", "--human-profile", "slow", "--out", out) == \
        "--human-profile: bad-value: the symbolic world has no simulated person: slow needs the simulated cell (leave out --symbolic)"
    assert bad(capsys, "sweep", p, "--episodes", "2", "--teacher", "nobody.yaml", "--out", out) == \
        "--teacher: bad-value: 'nobody.yaml': neither shortest-path, none nor a teacher script file"
    recipe = tmp_path / "r.yaml"
    recipe.write_text("kind: recipe\nmodel: heater\nsteps: [\n")
    assert bad(capsys, "sweep", str(recipe), "--episodes", "2", "--out", out).startswith(f"{recipe}:")
    assert not Path(out).exists()  # nothing was started
