"""Real-human mode of the simulated cell: a person confirms each human step (polled, never
blocking), then the simulated human carries it out so that the cell stays in step."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

from knowledge.model import load_model
from knowledge.proposals import engine_for
from skills.execution import WorldExecutor
from skills.simworld import PERSON_FAILED, SimWorld, TerminalConfirm

ROOT = Path(__file__).resolve().parents[2]
MODEL = load_model("heater")
ENGINE = engine_for(MODEL)
PLACE_BASE = "human:pick_and_place:base:fixture"


class ScriptedConfirm:
    """A person who answers each step after ``delay`` polls: ``answers`` as (delay, answer)."""

    def __init__(self, answers: list[tuple[int, bool]]):
        self.answers = list(answers)
        self.calls: list[str] = []
        self.announced: list[str] = []
        self._waited = 0

    def __call__(self, step: str) -> bool | None:
        if not self.calls or self._waited == 0:
            self.announced.append(step)
        self.calls.append(step)
        delay, answer = self.answers[0]
        if self._waited < delay:
            self._waited += 1
            return None
        self.answers.pop(0)
        self._waited = 0
        return answer


def test_a_human_step_waits_for_the_person_then_the_simulated_human_does_it() -> None:
    confirm = ScriptedConfirm([(300, True), (200, True)])
    with SimWorld(MODEL, seed=0, confirm=confirm) as world:
        state = world.state()
        action = ENGINE.action(state, PLACE_BASE)
        outcome = WorldExecutor(world, timeout_s=120.0).execute(state, action)
        assert outcome.ok, outcome.message
        assert outcome.state == ENGINE.apply(state, action)
        assert confirm.announced == ["human: pick base", "human: place base at fixture"]
        assert confirm.answers == []
        # both waits passed in simulated time (one poll per control period) before the moves
        assert outcome.duration_s >= 500 * world.period_s


def test_the_person_reporting_a_failure_fails_the_step() -> None:
    confirm = ScriptedConfirm([(50, False)])
    with SimWorld(MODEL, seed=0, confirm=confirm) as world:
        state = world.state()
        outcome = WorldExecutor(world, timeout_s=60.0).execute(state, ENGINE.action(state, PLACE_BASE))
        assert not outcome.ok
        assert PERSON_FAILED in outcome.message
        assert outcome.state == state  # the simulated human did nothing
        assert not world.human.held


def test_terminal_confirm_on_a_pipe_polls_without_blocking() -> None:
    read_fd, write_fd = os.pipe()
    with os.fdopen(read_fd, "r") as stdin, os.fdopen(write_fd, "w") as writer:
        out = io.StringIO()
        confirm = TerminalConfirm(stdin, out)
        assert confirm("human: pick base") is None  # nothing typed yet: no waiting
        assert confirm("human: pick base") is None
        writer.write("\n")
        writer.flush()
        assert confirm("human: pick base") is True
        assert confirm("human: place base at fixture") is None
        writer.write("maybe\n")
        writer.flush()
        assert confirm("human: place base at fixture") is None
        writer.write("f\n")
        writer.flush()
        assert confirm("human: place base at fixture") is False
        writer.close()
        assert confirm("human: pick tray") is False  # the end of the input: nobody confirms
    text = out.getvalue()
    assert text.count("human: pick base — press Enter when done (or type f if it failed)") == 1
    assert text.count("human: place base at fixture — press Enter") == 1
    assert "'maybe': press Enter when done, or type f if it failed" in text
    assert "end of input" in text


def test_terminal_confirm_without_a_file_descriptor_reads_lines_as_they_come() -> None:
    out = io.StringIO()
    confirm = TerminalConfirm(io.StringIO("\nf\n"), out)
    assert confirm("human: pick base") is True
    assert confirm("human: pick tray") is False
    assert confirm("human: insert tray onto heater+base+ring") is False  # end of input


def test_cobot_run_real_human_with_piped_confirmations(tmp_path: Path) -> None:
    cobot = Path(sys.executable).with_name("cobot")
    # six human steps: pick and place the base, receive and insert the ring, pick and insert the tray
    done = subprocess.run([str(cobot), "run", "recipes/heater.yaml", "--real-human", "--seed", "0",
                           "--out", str(tmp_path)], input="\n" * 6, text=True, capture_output=True,
                          cwd=ROOT, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.count("press Enter when done") == 6
    assert "final: the final state is reached" in done.stdout


def test_cobot_run_real_human_reported_failure(tmp_path: Path) -> None:
    cobot = Path(sys.executable).with_name("cobot")
    done = subprocess.run([str(cobot), "run", "recipes/heater.yaml", "--real-human", "--seed", "0",
                           "--out", str(tmp_path), "--limit", "30"], input="f\n", text=True,
                          capture_output=True, cwd=ROOT, timeout=600)
    assert done.returncode == 1, done.stdout + done.stderr
    assert PERSON_FAILED in done.stdout
