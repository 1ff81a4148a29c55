"""Teaching at a deviation during a run, on the page: a :class:`~trees.teaching.Teacher`.

When a run started from the studio leaves the taught path, the runner opens a teaching
session in the perceived state and asks its teacher (``choose(session) -> Choice``), as it
asks a person at a terminal or a script.  :class:`PageTeacher` shows that session's state,
its ranked proposals as buttons, *Why not?* and *Stop the run*, and waits for the teaching
browser's click.  The run (and so this wait) is on the session thread; the clicks arrive on
viser's threads through a queue.  *Stop the run* ends the run: the runner fails the branch
that deviated, and any other deviation that follows from it in the same run (e.g. the robot's
branch waiting for the person's, which failed) is answered with the same quit, not asked
again.  Undo is not offered: the runner refuses it while running
(the cell cannot be put back) and the page shows that refusal if it comes.
"""

from __future__ import annotations

import queue
from typing import Any

from trees.cli.teach import event_text
from trees.studio import text
from trees.studio.clients import Control
from trees.studio.teach import proposal_buttons, remove_buttons
from trees.teaching import Choice, Event, SessionError, TeachingSession

#: Why the page's teacher quit, in the run's report.
STOPPED_TEXT = "the run was stopped on the page"


class PageTeacher:
    """The person at the page, teaching at deviations (see the module)."""

    def __init__(self, gui: Any, control: Control):
        self.gui = gui
        self.control = control
        self._choices: queue.Queue[Choice] = queue.Queue()
        self.folder = gui.add_folder("A deviation: teach the next step", visible=False, order=-0.3)
        with self.folder:
            self.status = gui.add_markdown("")
            self.message = gui.add_markdown("")
            self.why_button = gui.add_button("Why not? (during the run)", icon="help")
            self.stop_button = gui.add_button("Stop the run", icon="player-stop", color="red")
            self.box = gui.add_folder("Choose the step to take from here")
        self.why_button.on_click(self._clicked(Choice("why")))
        self.stop_button.on_click(self._clicked(Choice("quit")))
        self.buttons: list[Any] = []
        self.asked = 0  #: how many times a choice was asked
        self.stopped = False  #: Stop was pressed in this run: it ends, no step is asked again
        self.reason: str | None = None  #: why the teacher quit (the run's report says it)

    def _clicked(self, choice: Choice) -> Any:
        def clicked(event: Any) -> None:
            if not self.control.refused(event):
                self._choices.put(choice)

        return clicked

    def cancel(self) -> None:
        """End the wait (the studio is closing): the run's teacher quits."""
        self.stopped = True
        self._choices.put(Choice("quit"))

    def begin(self) -> None:
        """A run starts: nothing clicked before it counts (e.g. a Stop that came too late for
        the last run), and it has not been stopped."""
        self.stopped = False
        self.reason = None
        self._drain()

    def _drain(self) -> None:
        while True:
            try:
                self._choices.get_nowait()
            except queue.Empty:
                return

    def choose(self, session: TeachingSession) -> Choice:
        if self.stopped:  # Stop ends the run: a later deviation of it is not asked about
            return Choice("quit")
        self.asked += 1
        remove_buttons(self.buttons)
        self.buttons = proposal_buttons(self.gui, self.box, session,
                                        lambda action: self._clicked(Choice("pick", action)))
        self.status.content = "**The run has left the taught path.** " + text.status(session)
        self.folder.visible = True
        choice = self._choices.get()
        if self.stopped:
            choice = Choice("quit")
        if choice.kind == "quit":
            self.stopped = True
            self.reason = STOPPED_TEXT
        if choice.kind in ("pick", "quit"):
            self.folder.visible = False
            remove_buttons(self.buttons)
            self.buttons = []
        return choice

    def rejected(self, choice: Choice, error: SessionError) -> None:
        self.message.content = f"**Refused:** {error}"

    def report(self, choice: Choice, event: Event) -> None:
        if choice.kind == "why" and isinstance(event, dict):
            self.message.content = text.why_not(event)
        else:
            self.message.content = event_text(event).strip()
