"""The studio: a viser server, behind the token gate, over one teaching session.

:class:`Studio` opens the teacher's policy store on the session thread and takes its lock
for as long as the session lasts (a second studio, or a terminal session, on the same file
is told so instead of teaching beside it), starts viser behind :mod:`trees.studio.gate` and
builds the teaching screen (:class:`~trees.studio.teach.TeachPanel`).  :meth:`Studio.wait`
returns the session's summary once the teacher has quit in the browser (or the studio was
interrupted, which ends the session the same way: every step was saved when it was made).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import filelock

from knowledge.model import Model
from knowledge.policy import PolicyStore, load_others, policy_path
from trees.studio.clients import TEACHING_TEXT, WATCHING_TEXT
from trees.studio.confirm import BrowserConfirm
from trees.studio.deviation import PageTeacher
from trees.studio.live import LiveRun
from trees.studio.runs import RunPanel
from trees.studio.scene import CellView
from trees.studio.server import DEFAULT_HOST, DEFAULT_PORT, GOODBYE_S, Served
from trees.studio.teach import TeachPanel
from trees.teaching import Executor, Summary, TeachingSession

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "GOODBYE_S", "PolicyBusy", "Studio"]

#: Least wall-clock time between two pictures of a run's cell [s]: a whole run is drawn, so
#: fewer pictures than while one action is taught.
RUN_FRAME_S = 1.0


class PolicyBusy(Exception):
    """The policy file is being taught elsewhere (its lock is held)."""


class Studio(Served):
    """One teaching session of ``teacher`` on ``model``, served to browsers.

    ``make_executor()`` builds the executor on the session thread (the simulated cell lives
    there); ``confirm`` (optional) is the executor's confirmation of human steps by the
    person, put on the page.
    """

    def __init__(self, model: Model, teacher: str, policies: str | os.PathLike[str],
                 make_executor: Callable[[], Executor], *, host: str = DEFAULT_HOST,
                 port: int = DEFAULT_PORT, confirm: BrowserConfirm | None = None):
        super().__init__(host, port)
        self.model = model
        self.teacher = teacher
        self.policies = Path(policies)
        self.make_executor = make_executor
        self.confirm = confirm
        self.session: TeachingSession | None = None
        self.panel: TeachPanel | None = None
        self.summary: Summary | None = None
        self.view: CellView | None = None
        self.page_teacher: PageTeacher | None = None

    # -- start -----------------------------------------------------------------------------------

    def open_session(self) -> TeachingSession:
        """Open the store and take its lock (raises :class:`PolicyBusy`), then the session."""
        self.session = self.worker.call(self._open)
        return self.session

    def _open(self) -> TeachingSession:
        try:
            store = PolicyStore.open(self.policies, self.model.name, self.teacher, timeout=0)
            store.lock.acquire()
        except filelock.Timeout:
            raise PolicyBusy(
                f"{policy_path(self.policies, self.model.name, self.teacher)} is being taught "
                f"in another session (its lock file is held); end that session first") from None
        others = load_others(self.policies, self.model.name, self.teacher)
        return TeachingSession(self.model, store, self.make_executor(), others)

    def start(self) -> str:
        """Start serving; returns the link to open (with its token)."""
        assert self.session is not None, "open_session() first"
        server = self._serve(TEACHING_TEXT, WATCHING_TEXT)
        gui = server.gui
        gui.add_markdown(f"### {self.model.title or self.model.name}\n\nTeacher **{self.teacher}**: "
                         f"`{self.session.path}`")
        if self.confirm is not None:
            self.confirm.attach(gui, self.control)
        self.panel = TeachPanel(gui, self.session, self.worker, self.control, self._quit)
        world = getattr(self.session.executor, "world", None)
        if hasattr(world, "cell"):  # the simulated cell: draw it
            self.view = self.worker.call(self._draw_cell, server, world)
            self.panel.watchers.append(self.view.update)
        self.page_teacher = PageTeacher(gui, self.control)
        self.live = LiveRun(server, self._run_view, self._run_shown)
        # a step taught after a run: the teaching cell takes the 3D view back from the run's
        self.panel.watchers.append(self.live.drop_view)
        self.runs = RunPanel(gui, self.session, self.worker, self.control, self.page_teacher,
                             symbolic=not hasattr(world, "cell"), live=self.live,
                             hold=self.panel.hold)
        self.worker.call(self.panel.refresh)
        return self.link()

    def _draw_cell(self, server: Any, world: Any) -> CellView:
        status = server.gui.add_markdown("", order=-0.5)
        return CellView(server, world, status)

    def _run_view(self, world: Any) -> CellView | None:
        """The 3D view of a run's own simulated cell (session thread), beside the teaching one."""
        if self.view is None:
            return None
        return CellView(self.server, world, self.view.status, root="/run", frame_s=RUN_FRAME_S,
                        keep_last=True)  # its last picture stays after the run

    def _run_shown(self, shown: bool) -> None:
        """The run's cell takes the 3D scene over while it runs, then gives it back."""
        if self.view is not None:
            self.view.show(not shown)
            if not shown:
                self.view.update()

    # -- end -------------------------------------------------------------------------------------

    def _quit(self, summary: Summary) -> None:
        """The session has ended (session thread): release the lock, let :meth:`wait` return."""
        self.summary = summary
        assert self.session is not None
        self.session.store.lock.release()
        close = getattr(self.session.executor, "close", None)
        if callable(close):
            close()
        if self.view is not None:
            self.view.close()
        self.live.close()
        self._ended.set()

    def wait(self) -> Summary:
        """Block until the session has ended in the browser; Ctrl-C ends it here, as Quit
        does (``interrupted`` is then True)."""
        try:
            self._wait_ended()
        except KeyboardInterrupt:
            self.interrupted = True
            if self.page_teacher is not None:
                self.page_teacher.cancel()  # a run waiting for the page stops
            self.worker.call(self._interrupt)
        finally:
            self.stop()
        assert self.summary is not None
        return self.summary

    def _interrupt(self) -> None:
        if self.session is not None and not self.session.closed and self.panel is not None:
            self.panel.finish(self.session.quit())
