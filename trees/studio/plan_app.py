"""The plan studio: a viser server, behind the token gate, over one plan file.

:class:`PlanStudio` serves the plan screen (:class:`~trees.studio.plans.PlanPanel`) for the
plan file ``files.plan``: the first browser corrects it, later ones watch (as in the teaching
studio, :mod:`trees.studio.clients`).  :meth:`PlanStudio.wait` returns the closing words once
the person pressed Finish (or Ctrl-C was pressed: every edit was written when it was made).
"""

from __future__ import annotations

from trees.studio.plan_commands import Files
from trees.studio.plans import PLAN_EDITING_TEXT, PLAN_WATCHING_TEXT, PlanPanel
from trees.studio.server import DEFAULT_HOST, DEFAULT_PORT, Served


class PlanStudio(Served):
    """The plan screen for ``files``, served to browsers."""

    def __init__(self, files: Files, *, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT):
        super().__init__(host, port)
        self.files = files
        self.panel: PlanPanel | None = None
        self.words = ""

    def start(self) -> str:
        """Start serving; returns the link to open (with its token)."""
        server = self._serve(PLAN_EDITING_TEXT, PLAN_WATCHING_TEXT)
        self.panel = self.worker.call(PlanPanel, server, self.files, self.worker, self.control, self._finished)
        self.worker.call(self.panel.refresh)
        return self.link()

    def _finished(self, words: str) -> None:
        self.words = words
        self._ended.set()

    def wait(self) -> str:
        """Block until Finish was pressed on the page (or Ctrl-C here); the closing words."""
        try:
            self._wait_ended()
        except KeyboardInterrupt:
            self.interrupted = True
            if self.panel is not None:
                self.words = self.panel.summary()
        finally:
            self.stop()
        return self.words
