"""The viser server of a studio, started behind the token gate (:mod:`trees.studio.gate`).

:func:`open_server` is shared by the teaching studio (:mod:`trees.studio.app`) and the plan
studio (:mod:`trees.studio.plan_app`): viser starts inside :func:`~trees.studio.gate.installed`,
the gate is checked to be in front of it (else the server is stopped and the start refused),
viser's share tunnel is switched off and the panel is laid out for a 1280 x 800 touch screen.
:class:`Served` is what both studios are besides their screens: the token and its gate, the
session thread, who controls (with the banner atop each page), the server and its end.
"""

from __future__ import annotations

import contextlib
import io
import threading
import time
from typing import Any

from trees.studio import gate as gates
from trees.studio.clients import Banners, Control
from trees.studio.worker import SessionThread

#: Where viser listens unless asked otherwise.
DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8080
#: Seconds the page stays served after the session ended, so that it shows the last words [s].
GOODBYE_S = 1.0


def open_server(gate: gates.Gate, host: str, port: int) -> Any:
    """A started viser server that answers only requests carrying ``gate``'s token."""
    import viser

    with gates.installed(gate), contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host=host, port=port, label="cobot studio", verbose=False)
    try:
        gates.check_in_place(gate)
    except RuntimeError:
        server.stop()
        raise
    server.request_share_url = _no_share  # type: ignore[method-assign]  # no tunnel out
    server.gui.configure_theme(control_layout="fixed", control_width="large",
                               show_share_button=False, show_logo=False)
    return server


def link(host: str, server: Any, token: str) -> str:
    """The link to print: the server's address with its token."""
    shown = "127.0.0.1" if host in ("0.0.0.0", "") else host
    return f"http://{shown}:{server.get_port()}/?token={token}"


def stop(server: Any) -> None:
    with contextlib.redirect_stdout(io.StringIO()):
        server.stop()


class Served:
    """A studio's serving: ``start`` its screen with :meth:`_serve`, ``wait`` with
    :meth:`_wait_ended` until :attr:`_ended` is set (or Ctrl-C), then :meth:`stop`."""

    def __init__(self, host: str, port: int):
        self.host = host
        self.port = port
        self.token = gates.new_token()
        self.gate = gates.Gate(self.token)
        self.worker = SessionThread()
        self.control = Control()
        self.server: Any = None
        self.interrupted = False  #: True when Ctrl-C ended the wait
        self._ended = threading.Event()

    def _serve(self, controlling: str, watching: str) -> Any:
        """Start the server, each browser's page headed by whether it controls or watches."""
        server = self.server = open_server(self.gate, self.host, self.port)
        Banners(self.control, controlling, watching).attach(server)
        return server

    def link(self) -> str:
        return link(self.host, self.server, self.token)

    def _wait_ended(self) -> None:
        """Block until the screen has ended (raises KeyboardInterrupt on Ctrl-C)."""
        while not self._ended.wait(0.5):
            pass

    def stop(self) -> None:
        if self.server is not None:
            self.server.flush()
            time.sleep(GOODBYE_S)  # let the browsers show the last words before the page goes
            stop(self.server)
            self.server = None
        self.worker.close()


def _no_share(*args: Any, **kwargs: Any) -> None:
    return None
