"""The teaching screen: the session's state and proposals, and its commands as buttons.

Every button queues the matching call of :class:`~trees.teaching.TeachingSession` on the
session thread (:mod:`trees.studio.worker`): ``pick``, ``undo``, ``why_not``, ``mark_final``,
``quit``.  What the session answers (a step's outcome, an undo, a refusal as
:class:`~trees.teaching.SessionError`) is shown in the message box, in the terminal's words.
The page is built once; only the proposal buttons are made anew in every state.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from trees.cli.teach import event_text, summary_text
from trees.studio import text
from trees.studio.clients import Control
from trees.studio.worker import SessionThread
from trees.teaching import Event, SessionError, StepResult, Summary, TeachingSession

#: The answer to a teaching command given while a run started on the page goes.
RUN_GOING_TEXT = ("A run is going: teaching goes on when it has ended (at a deviation, "
                  "teach the step in the run's own panel).")


class TeachPanel:
    """The teaching controls in viser's GUI ``gui`` (a server's, shown to every browser).

    ``on_quit(summary)`` is called on the session thread once the session has ended.
    """

    def __init__(self, gui: Any, session: TeachingSession, worker: SessionThread,
                 control: Control, on_quit: Callable[[Summary], None]):
        self.gui = gui
        self.session = session
        self.worker = worker
        self.control = control
        self.on_quit = on_quit
        self.status = gui.add_markdown("")
        self.message = gui.add_markdown("")
        with gui.add_folder("Commands"):
            self.undo_button = gui.add_button("Undo", icon="arrow-back-up")
            self.why_button = gui.add_button("Why not?", icon="help")
            self.final_button = gui.add_button("Mark final", icon="flag")
            self.quit_button = gui.add_button("Quit", icon="door-exit", color="red")
        self.why = gui.add_markdown("", visible=False)
        self.choices = gui.add_folder("Choose the next action")
        with gui.add_folder("Ranking: Q-values, steps left, who taught it", expand_by_default=False):
            self.table = gui.add_markdown("")
        with gui.add_folder("The tree taught so far", expand_by_default=False):
            self.tree = gui.add_markdown("")
        self.option_buttons: list[Any] = []
        self.undo_button.on_click(self._command("undo"))
        self.why_button.on_click(self._command("why"))
        self.final_button.on_click(self._command("final"))
        self.quit_button.on_click(self._command("quit"))
        self.busy = False
        #: A run started on the page is going: the commands wait for it (:meth:`hold`).
        self.held = False
        #: Called after every command (on the session thread), e.g. to redraw the cell.
        self.watchers: list[Callable[[], None]] = []

    # -- on the session thread -----------------------------------------------------------------

    def refresh(self) -> None:
        """Show the session's current state and proposals (session thread)."""
        session = self.session
        remove_buttons(self.option_buttons)
        self.option_buttons = proposal_buttons(self.gui, self.choices, session,
                                               lambda action: self._command("pick", action))
        self.table.content = text.options_table(session)
        self.tree.content = text.tree(session)
        # the state last: a browser that shows the new state already has its new buttons
        # (viser's messages arrive in order)
        self.status.content = text.status(session)
        self.final_button.disabled = session.done
        self._enable(True)
        for watcher in self.watchers:
            watcher()

    def run(self, kind: str, action: str | None) -> None:
        """Carry out one command (session thread)."""
        session = self.session
        if session.closed:
            return
        self._enable(False)
        self.why.visible = False
        event: Event = None
        try:
            if kind == "pick":
                assert action is not None
                option = session.find(action)
                self.message.content = f"Carrying out: {option.action.describe()} ..."
                event = session.pick(action)
            elif kind == "undo":
                event = session.undo()
            elif kind == "final":
                event = session.mark_final()
            elif kind == "why":
                self.why.content = text.why_not(session.why_not())
                self.why.visible = True
                self._enable(True)
                return
            elif kind == "quit":
                self.finish(session.quit())
                return
        except SessionError as error:
            self.message.content = f"**Refused:** {error}"
            self.refresh()
            return
        words = event_text(event).strip()
        if isinstance(event, StepResult):
            words = f"Step {len(session.results)} (rank {event.rank} of {event.shown}): {words}"
        self.message.content = words
        self.refresh()

    def finish(self, summary: Summary) -> None:
        """The session has ended: say so and leave nothing to click (session thread)."""
        remove_buttons(self.option_buttons)
        self.option_buttons = []
        self.table.content = ""
        self._enable(False)
        self.message.content = "**Session ended.**\n\n" + summary_text(summary).strip().replace("\n", "\n\n")
        self.on_quit(summary)

    def hold(self, running: bool) -> None:
        """A run started on the page (``running``) or ended: the commands are disabled while
        it goes, so that no choice is queued behind the run (session thread)."""
        self.held = running
        if not self.session.closed:
            self._enable(not running)

    def _enable(self, enabled: bool) -> None:
        self.busy = not enabled
        for button in [*self.option_buttons, self.undo_button, self.why_button, self.quit_button]:
            button.disabled = not enabled
        self.final_button.disabled = not enabled or self.session.done

    # -- on viser's threads --------------------------------------------------------------------

    def _command(self, kind: str, action: str | None = None) -> Callable[[Any], None]:
        def clicked(event: Any) -> None:
            if self.control.refused(event):
                return
            if self.held:  # a click that reached the server before the buttons were disabled
                if event.client is not None:
                    event.client.add_notification("A run is going", RUN_GOING_TEXT, auto_close_seconds=8.0)
                return
            self.worker.submit(self.run, kind, action)

        return clicked


def proposal_buttons(gui: Any, folder: Any, session: TeachingSession,
                     on_pick: Callable[[str], Callable[[Any], None]]) -> list[Any]:
    """A button in viser's ``folder`` for each of ``session``'s proposals, in rank order;
    ``on_pick(action id)`` is the button's click handler."""
    buttons = []
    with folder:
        for option in session.options():
            button = gui.add_button(text.button_label(option))
            button.on_click(on_pick(option.action.id))
            buttons.append(button)
    return buttons


def remove_buttons(buttons: list[Any]) -> None:
    for button in buttons:
        button.remove()
