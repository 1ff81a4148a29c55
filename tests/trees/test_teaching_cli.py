"""``cobot teach`` end to end: piped commands, scripts, targets, bad input.

The sub-command is run through a parser built with its own ``register`` (as ``cobot`` builds
it); once ``teach`` is listed in ``trees.cli.COMMANDS`` the last test also runs the installed
program.
"""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path

import pytest

from knowledge.errors import InputError
from knowledge.model import load_model
from knowledge.policy import load_policy, policy_path
from knowledge.proposals import engine_for
from knowledge.state import ProcessState
from trees.cli import teach as teach_cli
from trees.teaching import SymbolicExecutor

ROOT = Path(__file__).resolve().parents[2]
RECIPE = [
    "human:pick_and_place:base:fixture",
    "robot:pick_and_insert:heater:base",
    "robot:pick_and_hold:ring",
    "robot+human:handover_and_insert:ring:heater+base",
    "human:pick_and_insert:tray:heater+base+ring",
]


def run_teach(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], *args: str,
              stdin: str = "") -> tuple[int, str, str]:
    parser = argparse.ArgumentParser(prog="cobot")
    teach_cli.register(parser.add_subparsers())
    ns = parser.parse_args(["teach", *args])
    monkeypatch.setattr(sys, "stdin", io.StringIO(stdin))
    status = ns.func(ns)
    out = capsys.readouterr()
    return status, out.out, out.err


def greedy_rollout(path: Path) -> list[str]:
    model = load_model("heater")
    engine = engine_for(model)
    profile = load_policy(path)
    state, out = ProcessState.initial(model), []
    while not state.is_final(model) and len(out) < 20:
        action = profile.greedy(state.key)
        if action is None:
            break
        out.append(action)
        state = engine.apply(state, engine.action(state, action))
    return out


def test_piped_numbers_undo_why_and_quit(monkeypatch, capsys, tmp_path: Path) -> None:
    commands = "99\nx\n4\n1\nu\n1\nw\n7\n1\n1\nq\n"
    status, out, err = run_teach(monkeypatch, capsys, "heater", "--user", "anna", "--policies",
                                 str(tmp_path), "--no-sim", stdin=commands)
    assert status == 0, err
    assert err == ""
    path = policy_path(tmp_path, "heater", "anna")
    assert f"teacher anna: {path} (0 states taught; prior: none)" in out
    # The numbered, ranked menu with the agents.
    assert "step 1: on table: base, heater, ring, tray (human after idle, robot after idle)" in out
    assert "stages: all 72 -> capable 33 -> feasible 13" in out
    assert "4   human  pick and place base -> fixture    -/-  3\n" in out  # Q own/others', steps left
    assert all(len(line) <= 80 for line in out.splitlines() if str(tmp_path) not in line and not line.startswith("taught ")), out
    assert "choose 1-13, u undo, f final, w why not, q quit> 99\n  there is no choice 99: choose 1-13\n" in out
    assert "  'x' is not a command: type a number 1-13, u, f, w or q\n" in out
    assert "  done: human: pick and place base -> fixture\n" in out
    assert "  undone: robot: pick and insert heater -> base\n" in out
    assert "why not:\n" in out and "prerequisite (30):" in out
    assert ("robot+human:handover_and_insert:ring:heater+base: robot's previous action is pick_and_insert"
            in " ".join(out.split()))  # (folded to 80 columns)
    assert "5  robot+human  handover and place ring -> fixture       -/-  2\n" in out
    assert "the process is complete (final state)" in out
    assert out.endswith(
        "taught 5 steps with 7 clicks (6 picks, 1 undo, 0 final marks)\nthe process is complete\n"
        f"policy saved to {path}\n")
    assert greedy_rollout(path) == RECIPE


def test_end_of_input_quits_and_final_marks_are_undone(monkeypatch, capsys, tmp_path: Path) -> None:
    status, out, _ = run_teach(monkeypatch, capsys, "heater", "--user", "anna", "--policies",
                               str(tmp_path), "--no-sim", stdin="4\nf\nu\n")
    assert status == 0
    assert "  marked final\n" in out and "  undone: the final mark\n" in out
    assert out.endswith("taught 1 step with 3 clicks (1 pick, 1 undo, 1 final mark)\nthe process is not "
                        f"complete\npolicy saved to {policy_path(tmp_path, 'heater', 'anna')}\n")
    profile = load_policy(policy_path(tmp_path, "heater", "anna"))
    assert profile.final == set() and [st.action for st in profile.episodes[0].steps] == RECIPE[:1]
    assert list(tmp_path.glob(".*.tmp")) == []


def test_nothing_taught_writes_no_file(monkeypatch, capsys, tmp_path: Path) -> None:
    status, out, _ = run_teach(monkeypatch, capsys, "heater", "--user", "anna", "--policies",
                               str(tmp_path / "p"), "--no-sim", stdin="q\n")
    assert status == 0
    assert out.endswith("taught 0 steps with 0 clicks (0 picks, 0 undos, 0 final marks)\nthe process is "
                        f"not complete\nnothing taught; no policy file written ({tmp_path / 'p' / 'heater.anna.policy.yaml'})\n")


def test_the_second_teacher_sees_the_first_as_prior(monkeypatch, capsys, tmp_path: Path) -> None:
    target = str(ROOT / "recipes" / "heater.yaml")
    status, out, _ = run_teach(monkeypatch, capsys, "heater", "--user", "anna", "--policies",
                               str(tmp_path), "--no-sim", "--target", target)
    assert status == 0
    assert "step 1: human:pick_and_place:base:fixture (rank 4 of 13)\n" in out
    status, out, _ = run_teach(monkeypatch, capsys, "heater", "--user", "bob", "--policies",
                               str(tmp_path), "--no-sim", stdin="1\nq\n")
    assert status == 0
    assert "(0 states taught; prior: anna)" in out
    assert "1   human  pick and place base -> fixture    -/1.00  3     anna\n" in out
    assert load_policy(policy_path(tmp_path, "heater", "bob")).episodes[0].steps[0].action == RECIPE[0]


def test_script(monkeypatch, capsys, tmp_path: Path) -> None:
    script = tmp_path / "anna.yaml"
    script.write_text("kind: teacher-script\nversion: 1\nchoices:\n"
                      + "".join(f"  - {a}\n" for a in RECIPE[:2]) + "  - undo\n" + f"  - {RECIPE[1]}\n")
    status, out, _ = run_teach(monkeypatch, capsys, "heater", "--user", "anna", "--policies",
                               str(tmp_path), "--no-sim", "--script", str(script))
    assert status == 0
    assert "step 2: robot:pick_and_insert:heater:base (rank 1 of 13)\n  done:" in out
    assert "undo\n  undone: robot: pick and insert heater -> base\n" in out
    assert "taught 2 steps with 4 clicks (3 picks, 1 undo, 0 final marks)" in out


def test_bad_inputs(monkeypatch, capsys, tmp_path: Path) -> None:
    with pytest.raises(InputError) as error:
        run_teach(monkeypatch, capsys, "heatr", "--user", "anna", "--no-sim")
    assert str(error.value) == ("heatr: unknown-model: no embedded model named 'heatr' and no such file; "
                                "embedded models: heater; did you mean 'heater'?")
    script = tmp_path / "bad.yaml"
    script.write_text("kind: teacher-script\nversion: 1\nchoices:\n  - human:pick_and_hold:bse\n")
    with pytest.raises(InputError) as error:
        run_teach(monkeypatch, capsys, "heater", "--user", "anna", "--policies", str(tmp_path),
                  "--no-sim", "--script", str(script))
    assert str(error.value) == (
        f"{script}:4:5: infeasible-action: choices[0]: choice 1: 'human:pick_and_hold:bse' is not an "
        "action of this model; did you mean 'human:pick_and_hold:base'? "
        "(state base@table,heater@table,ring@table,tray@table|human=idle,robot=idle)")
    with pytest.raises(InputError) as error:
        run_teach(monkeypatch, capsys, "heater", "--user", "an na", "--policies", str(tmp_path), "--no-sim")
    assert str(error.value) == ("--user: bad-name: teacher name 'an na' is not valid: use letters, digits, "
                                "'_' and '-', starting with a letter")
    bad_policy = policy_path(tmp_path, "heater", "anna")
    bad_policy.write_text("kind: policy\nversion: 7\n")
    with pytest.raises(InputError) as error:
        run_teach(monkeypatch, capsys, "heater", "--user", "anna", "--policies", str(tmp_path), "--no-sim")
    assert error.value.codes == ["bad-version"]
    assert bad_policy.read_text() == "kind: policy\nversion: 7\n"
    with pytest.raises(SystemExit):
        run_teach(monkeypatch, capsys, "heater", "--user", "x", "--script", "a", "--target", "b")


def test_default_executor() -> None:
    from skills.execution import SimExecutor

    model = load_model("heater")
    ns = argparse.Namespace(no_sim=False, seed=3, gui=False)
    made = teach_cli.make_executor(model, ns)
    assert isinstance(made, SimExecutor)
    made.close()
    ns.no_sim = True
    assert isinstance(teach_cli.make_executor(model, ns), SymbolicExecutor)


def test_the_installed_command(cobot, tmp_path: Path) -> None:
    out = cobot("teach", "heater", "--user", "anna", "--policies", str(tmp_path), "--no-sim",
                stdin="4\n10\nu\nq\n")
    assert out.returncode == 0, out.stderr
    assert "taught 1 step with 3 clicks (2 picks, 1 undo, 0 final marks)" in out.stdout
    bad = cobot("teach", "heater", "--user", "anna", "--no-sim", "--script", str(tmp_path / "none.yaml"))
    assert bad.returncode == 2 and "file-not-found" in bad.stderr and "Traceback" not in bad.stderr


def test_undo_in_the_simulated_cell_puts_the_cell_back(cobot, tmp_path: Path) -> None:
    """Pick, undo, pick another: the second pick is learned from the initial state (the cell
    was rebuilt and the first action repeated up to before it), and the policy knows nothing
    of the undone transition."""
    script = tmp_path / "s.yaml"
    script.write_text("kind: teacher-script\nversion: 1\nchoices:\n  - human:pick_and_place:tray:fixture\n"
                      "  - undo\n  - robot:pick_and_hold:ring\n  - quit\n")
    out = cobot("teach", "heater", "--user", "anna", "--policies", str(tmp_path / "p"), "--script", str(script))
    assert out.returncode == 0, out.stderr
    assert "undone: human: pick and place tray -> fixture\n" in out.stdout and "note:" not in out.stdout
    profile = load_policy(policy_path(tmp_path / "p", "heater", "anna"))
    start = ProcessState.initial(load_model("heater"))
    step = profile.episodes[0].steps[0]
    assert (step.state, step.action) == (start.key, "robot:pick_and_hold:ring")
    assert step.next == engine_for(load_model("heater")).run(["robot:pick_and_hold:ring"]).key
    assert [s for s, row in profile.q.items() if row] == [start.key]
