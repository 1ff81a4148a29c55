"""The person's own steps, announced on the page and confirmed there (the studio's
``--real-human``, as ``cobot teach --real-human`` does in the terminal).

The simulated world polls ``confirm(step_description)`` every control period while a human
step waits for the person (see :class:`skills.simworld.SimWorld`): None while there is no
answer yet, True when the person pressed *Done*, False for *It failed*.  While it waits the
poll sleeps ``wait_s`` of wall-clock time, so that simulation time keeps pace with the person.
Only the teaching browser may answer.
"""

from __future__ import annotations

import threading
import time
from typing import Any

from trees.studio.clients import Control


class BrowserConfirm:
    """Announces a human step on the page and returns the person's answer (see the module)."""

    def __init__(self, wait_s: float = 0.0):
        self.wait_s = wait_s
        self._asked: str | None = None
        self._answer: bool | None = None
        self._lock = threading.Lock()
        self._text: Any = None
        self._buttons: list[Any] = []
        self.control: Control | None = None

    def attach(self, gui: Any, control: Control) -> None:
        """Put the announcement and its two buttons on the page (hidden until a step asks)."""
        self.control = control
        self._text = gui.add_markdown("", visible=False, order=-0.4)
        done = gui.add_button("Done", icon="check", color="green", visible=False, order=-0.39)
        failed = gui.add_button("It failed", icon="x", color="orange", visible=False, order=-0.38)
        done.on_click(lambda event: self._clicked(event, True))
        failed.on_click(lambda event: self._clicked(event, False))
        self._buttons = [done, failed]

    def _clicked(self, event: Any, ok: bool) -> None:
        if self.control is None or not self.control.refused(event):
            self.answer(ok)

    def answer(self, ok: bool) -> None:
        """The person's answer to the step announced now (ignored when none is)."""
        with self._lock:
            if self._asked is not None:
                self._answer = ok

    def _show(self, visible: bool, words: str = "") -> None:
        if self._text is None:
            return
        self._text.content = words
        self._text.visible = visible
        for button in self._buttons:
            button.visible = visible

    def __call__(self, step_description: str) -> bool | None:
        with self._lock:
            if step_description != self._asked:
                self._asked = step_description
                self._answer = None
                self._show(True, f"**Your step:** {step_description}. Press *Done* when it is "
                                 "done, or *It failed*.")
            answer = self._answer
            if answer is not None:
                self._asked, self._answer = None, None
                self._show(False)
        if answer is None and self.wait_s > 0:
            time.sleep(self.wait_s)
        return answer
