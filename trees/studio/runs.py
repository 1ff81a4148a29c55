"""The run screen: run the policy taught so far, with a seed and a deviation, and read its
report on the page.

A run is ``cobot run POLICY`` itself (:func:`trees.cli.run.run`; at a deviation the person
teaches on the page, :class:`~trees.studio.deviation.PageTeacher`, or the built-in
shortest-path teacher does), on the session thread, writing its folder under the
policy directory's ``runs/``: the browser chooses the seed and the deviation, never a path.
The policy file is not changed by a run (the runner learns into its copy in the run folder).
While the run goes, the lines ``cobot run`` prints as it goes (each action of either agent
started, done or failed, each deviation and how it was resolved) appear on the page as they
come (:class:`LiveLines`, also still printed on the studio's terminal), and the tree, the
timeline and the run's cell are drawn as it ticks (:class:`~trees.studio.live.LiveRun`, the
runner's tick observer).  After it, the page
shows the report, the timeline of both agents and the tree with the statuses it ended in (the
run's own dumps).
"""

from __future__ import annotations

import contextlib
import io
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TextIO

import imageio.v3 as iio
import numpy as np

from knowledge.errors import InputError
from trees import runner
from trees.cli import run as run_command
from trees.studio.clients import Control
from trees.studio.deviation import PageTeacher
from trees.studio.live import LiveRun
from trees.studio.worker import SessionThread
from trees.teaching import TeachingSession

NO_DEVIATION = "none"
#: Who teaches at a deviation: the person on the page, or the built-in shortest-path teacher.
ON_THE_PAGE = "on this page"
TEACHERS = (ON_THE_PAGE, runner.SHORTEST_PATH)


#: A line of a run's progress (trees.runner.log.progress_line): it starts with the sim time.
PROGRESS = re.compile(r"^ *\d+\.\d\d s  ")
#: How many of a run's latest lines the page shows while it runs.
LIVE_LINES = 40


class LiveLines(io.TextIOBase):
    """A text stream that hands every complete line to ``on_line`` and copies what is written
    to ``echo`` (the terminal)."""

    def __init__(self, on_line: Callable[[str], None], echo: TextIO | None):
        super().__init__()
        self.on_line = on_line
        self.echo = echo
        self._partial = ""

    def write(self, text: str) -> int:
        if self.echo is not None:
            self.echo.write(text)
        lines = (self._partial + text).split("\n")
        self._partial = lines.pop()
        for line in lines:
            self.on_line(line)
        return len(text)

    def flush(self) -> None:
        if self.echo is not None:
            self.echo.flush()


def run_folder(policy: Path, seed: int, deviation: str) -> Path:
    """Where a run of ``policy`` goes: ``<policy dir>/runs/<process>.<teacher>-seed<N>-<deviation>``."""
    stem = policy.name.split(".policy.")[0]
    return policy.parent / "runs" / f"{stem}-seed{seed}-{deviation}"


class RunPanel:
    """The run controls in viser's GUI ``gui``; ``symbolic`` runs without the simulator.

    ``hold(True)`` is called when a run starts and ``hold(False)`` when it has ended: the
    teaching screen's commands wait for the run (they would be carried out only after it)."""

    def __init__(self, gui: Any, session: TeachingSession, worker: SessionThread,
                 control: Control, page_teacher: PageTeacher, *, symbolic: bool,
                 live: LiveRun | None = None, hold: Callable[[bool], None] | None = None):
        self.session = session
        self.hold = hold
        self.live_run = live
        self.worker = worker
        self.control = control
        self.symbolic = symbolic
        self.deviation = NO_DEVIATION
        self.teacher = ON_THE_PAGE
        self.page_teacher = page_teacher
        with gui.add_folder("Run the taught policy", expand_by_default=False):
            self.seed = gui.add_number("Seed", initial_value=0, min=0, step=1)
            self.deviations = gui.add_button_group("Deviation", (NO_DEVIATION, *runner.DEVIATION_KINDS))
            self.teachers = gui.add_button_group("Teacher", TEACHERS)
            self.chosen = gui.add_markdown("")
            self.start = gui.add_button("Start the run", icon="player-play")
            self.report = gui.add_markdown("")
            with gui.add_folder("The run as it goes"):
                self.live = gui.add_markdown("")
            self.timeline = gui.add_image(np.zeros((1, 1, 3), dtype=np.uint8), label="Timeline",
                                          visible=False)
            with gui.add_folder("The tree after the run (statuses)", expand_by_default=False):
                self.tree = gui.add_markdown("")
        self.deviations.on_click(self._choose)
        self.teachers.on_click(self._choose_teacher)
        self.seed.on_update(lambda event: self._show())
        self.start.on_click(self._start)
        self._show()

    def _show(self) -> None:
        """Echo the choice as the server holds it (the run uses exactly this)."""
        self.chosen.content = (f"Seed **{int(self.seed.value)}**, deviation **{self.deviation}**, "
                               f"teacher **{self.teacher}**")

    def _allowed(self, event: Any) -> bool:
        return not self.control.refused(event)

    def _choose(self, event: Any) -> None:
        if self._allowed(event):
            self.deviation = str(event.target.value)
            self._show()

    def _choose_teacher(self, event: Any) -> None:
        if self._allowed(event):
            self.teacher = str(event.target.value)
            self._show()

    def _start(self, event: Any) -> None:
        if self._allowed(event):
            self.worker.submit(self.run, int(self.seed.value), self.deviation)

    def _line(self, line: str) -> None:
        """One line of the running run's output (session thread): shown at once."""
        if PROGRESS.match(line) is None:  # the report and the rest: shown when the run ends
            return
        self.lines.append(line.rstrip())
        self.live.content = self._live_text(finished=False)
        if self.live_run is not None and "DEVIATION" in line:
            self.live_run.deviation()

    def _live_text(self, *, finished: bool) -> str:
        shown = self.lines[-LIVE_LINES:]
        head = "Finished." if finished else "Running; the latest lines:"
        return f"{head}\n\n```text\n" + "\n".join(shown) + "\n```" if shown else head

    def run(self, seed: int, deviation: str) -> int | None:
        """Run the policy file as it is now (session thread); the exit status, None if not run."""
        policy = self.session.path
        if not policy.exists():
            self.report.content = "Nothing taught yet: teach a step first."
            return None
        out = run_folder(policy, seed, deviation)
        self.start.disabled = True
        self.report.content = f"Running with seed {seed}, deviation {deviation}, teacher {self.teacher} ..."
        argv = ["run", str(policy), "--model", self.session.model.name, "--seed", str(seed),
                "--teacher", runner.SHORTEST_PATH, "--out", str(out)]
        argv += ["--symbolic"] if self.symbolic else []
        argv += [] if deviation == NO_DEVIATION else ["--deviate", deviation]
        args = run_command.parse_args(argv)  # cobot run's own defaults for everything else
        self.lines: list[str] = []
        self.live.content = ""
        self.page_teacher.begin()
        if self.hold is not None:
            self.hold(True)
        if self.live_run is not None:
            self.live_run.start()
        try:
            with contextlib.redirect_stdout(LiveLines(self._line, sys.stdout)):
                status = run_command.run(args, self.page_teacher if self.teacher == ON_THE_PAGE else None,
                                         on_tick=self.live_run)
        except InputError as error:
            self.report.content = "**The run could not start:**\n\n" + "\n\n".join(
                str(d) for d in error.diagnostics)
            return None
        finally:
            self.start.disabled = False
            if self.live_run is not None:
                self.live_run.finish()
            if self.hold is not None:
                self.hold(False)
        self.live.content = self._live_text(finished=True)
        verdict = "the final state was reached" if status == 0 else "the final state was not reached"
        report = (out / "report.txt").read_text()
        self.report.content = (f"**Run finished: {verdict}** (seed {seed}, deviation {deviation}); "
                               f"log, report and dumps in `{out}`\n\n```text\n{report.rstrip()}\n```")
        self.timeline.image = iio.imread(out / "timeline.png")[..., :3]
        self.timeline.visible = True
        self.tree.content = f"```text\n{(out / 'tree-run.txt').read_text().rstrip()}\n```"
        return status
