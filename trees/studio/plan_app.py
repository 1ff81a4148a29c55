"""The plan studio: a viser server, behind the token gate, over one plan file.

:class:`PlanStudio` serves the plan screen (:class:`~trees.studio.plans.PlanPanel`) for the
plan file ``files.plan``: the first browser corrects it, later ones watch (as in the teaching
studio, :mod:`trees.studio.clients`).  :meth:`PlanStudio.wait` returns the closing words once
the person pressed Finish (or Ctrl-C was pressed: every edit was written when it was made).
"""

from __future__ import annotations

import threading
import time
from typing import Any

from trees.studio import gate as gates
from trees.studio import server as servers
from trees.studio.app import DEFAULT_HOST, DEFAULT_PORT, GOODBYE_S
from trees.studio.clients import Control
from trees.studio.plan_commands import Files
from trees.studio.plans import PLAN_EDITING_TEXT, PLAN_WATCHING_TEXT, PlanPanel
from trees.studio.worker import SessionThread


class PlanStudio:
    """The plan screen for ``files``, served to browsers."""

    def __init__(self, files: Files, *, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT):
        self.files = files
        self.host = host
        self.port = port
        self.token = gates.new_token()
        self.gate = gates.Gate(self.token)
        self.worker = SessionThread()
        self.control = Control()
        self.server: Any = None
        self.panel: PlanPanel | None = None
        self.words = ""
        self.interrupted = False
        self._ended = threading.Event()
        self._banners: dict[int, Any] = {}

    def start(self) -> str:
        """Start serving; returns the link to open (with its token)."""
        server = self.server = servers.open_server(self.gate, self.host, self.port)
        server.on_client_connect(self._connected)
        server.on_client_disconnect(self._disconnected)
        self.panel = self.worker.call(PlanPanel, server, self.files, self.worker, self.control, self._finished)
        self.worker.call(self.panel.refresh)
        return servers.link(self.host, server, self.token)

    def _connected(self, client: Any) -> None:
        editing = self.control.connect(client.client_id)
        self._banners[client.client_id] = client.gui.add_markdown(_banner(editing), order=-1.0)

    def _disconnected(self, client: Any) -> None:
        self._banners.pop(client.client_id, None)
        now = self.control.disconnect(client.client_id)
        if now is not None and now in self._banners:
            self._banners[now].content = _banner(True)

    def _finished(self, words: str) -> None:
        self.words = words
        self._ended.set()

    def wait(self) -> str:
        """Block until Finish was pressed on the page (or Ctrl-C here); the closing words."""
        try:
            while not self._ended.wait(0.5):
                pass
        except KeyboardInterrupt:
            self.interrupted = True
            if self.panel is not None:
                self.words = self.panel.summary()
        finally:
            self.stop()
        return self.words

    def stop(self) -> None:
        if self.server is not None:
            self.server.flush()
            time.sleep(GOODBYE_S)
            servers.stop(self.server)
            self.server = None
        self.worker.close()


def _banner(editing: bool) -> str:
    return f"**{PLAN_EDITING_TEXT if editing else PLAN_WATCHING_TEXT}**"
