"""The viser server of a studio, started behind the token gate (:mod:`trees.studio.gate`).

:func:`open_server` is shared by the teaching studio (:mod:`trees.studio.app`) and the plan
studio (:mod:`trees.studio.plan_app`): viser starts inside :func:`~trees.studio.gate.installed`,
the gate is checked to be in front of it (else the server is stopped and the start refused),
viser's share tunnel is switched off and the panel is laid out for a 1280 x 800 touch screen.
"""

from __future__ import annotations

import contextlib
import io
from typing import Any

from trees.studio import gate as gates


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


def _no_share(*args: Any, **kwargs: Any) -> None:
    return None
