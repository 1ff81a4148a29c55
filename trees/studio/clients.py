"""Which browser teaches: the first one connected; every other one watches.

A teaching session belongs to one person.  The studio shows the same screen to every browser
that opens its link, but only the *controller* (the earliest connected that is still there)
may give commands; another browser's clicks are refused with :data:`WATCHING_TEXT`.  When the
controller's browser goes away, the next one in order takes over.  :class:`Banners` tells each
browser which of the two it is, at the top of its page; :meth:`Control.refused` turns a
watcher's click away with a notification.
"""

from __future__ import annotations

import threading
from typing import Any

WATCHING_TEXT = (
    "This policy file is being taught in another browser: you are watching. "
    "Commands are taken from that browser only, until it is closed."
)
TEACHING_TEXT = "You are teaching: commands on this page are carried out."


class Control:
    """The browsers connected, in order of connection (viser's client ids)."""

    def __init__(self) -> None:
        self._order: list[int] = []
        self._lock = threading.Lock()

    def connect(self, client: int) -> bool:
        """Add a browser; True when it is the controller."""
        with self._lock:
            if client not in self._order:
                self._order.append(client)
            return self._order[0] == client

    def disconnect(self, client: int) -> int | None:
        """Remove a browser; the new controller's id when control passed to another one."""
        with self._lock:
            was = self._order[0] if self._order else None
            if client in self._order:
                self._order.remove(client)
            now = self._order[0] if self._order else None
            return now if now is not None and now != was else None

    @property
    def controller(self) -> int | None:
        with self._lock:
            return self._order[0] if self._order else None

    def may_act(self, client: int) -> bool:
        return self.controller == client

    def refused(self, event: Any, words: str = WATCHING_TEXT) -> bool:
        """True when the browser behind a viser GUI ``event`` may not act: it is then told
        ``words`` (the event of no browser, e.g. from the server itself, is let through)."""
        client = event.client
        if client is None or self.may_act(client.client_id):
            return False
        client.add_notification("Watching", words, auto_close_seconds=8.0)
        return True


class Banners:
    """The line atop every browser's page that says whether it controls (``controlling``) or
    watches (``watching``), kept true as browsers come and go (``control`` says who is who)."""

    def __init__(self, control: Control, controlling: str, watching: str):
        self.control = control
        self.words = {True: f"**{controlling}**", False: f"**{watching}**"}
        self._shown: dict[int, Any] = {}

    def attach(self, server: Any) -> None:
        """Follow the browsers of a viser ``server``."""
        server.on_client_connect(self.connected)
        server.on_client_disconnect(self.disconnected)

    def connected(self, client: Any) -> None:
        controls = self.control.connect(client.client_id)
        self._shown[client.client_id] = client.gui.add_markdown(self.words[controls], order=-1.0)

    def disconnected(self, client: Any) -> None:
        self._shown.pop(client.client_id, None)
        now = self.control.disconnect(client.client_id)
        if now is not None and now in self._shown:
            self._shown[now].content = self.words[True]
