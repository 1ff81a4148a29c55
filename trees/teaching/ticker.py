"""A live progress line while the simulator carries out an action at a terminal.

The simulated cell needs several seconds of wall-clock time for one action; without a sign of
life a person at the terminal cannot tell it from a hang.  :class:`Ticker` redraws one line,
``  simulating ROBOT: PICK AND HOLD HEATER: sim time 3.2 s``, from a background thread at most
:data:`TICKS_PER_S` times a second, and clears it when the action is done.  It prints nothing
when its stream is not a terminal, so logs and piped output stay clean.  The time shown is the
simulation's own clock (how far the simulated cell has got), never wall-clock time.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from types import TracebackType
from typing import TextIO

#: at most this many redraws a wall-clock second
TICKS_PER_S = 4


def is_terminal(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class Ticker:
    """``with Ticker(out, "robot: pick and hold heater", clock):`` shows the sim time
    ``clock()`` [s] has advanced since the start, on ``out``, while the block runs."""

    def __init__(self, out: TextIO, label: str, clock: Callable[[], float], ticks_per_s: float = TICKS_PER_S):
        self.out = out
        self.label = label
        self.clock = clock
        self.period_s = 1.0 / min(ticks_per_s, TICKS_PER_S)
        self.on = is_terminal(out)
        self.drawn = 0  #: how many times the line was drawn
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._width = 0
        self._start = 0.0

    def __enter__(self) -> Ticker:
        if self.on:
            self._start = self._now()
            self._thread = threading.Thread(target=self._run, name="ticker", daemon=True)
            self._thread.start()
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._thread is None:
            return
        self._stop.set()
        self._thread.join()
        if self._width:
            self.out.write("\r" + " " * self._width + "\r")
            self.out.flush()

    def _now(self) -> float:
        try:
            return float(self.clock())
        except Exception:  # the cell is being rebuilt (undo): keep the last figure
            return self._start

    def _run(self) -> None:
        while not self._stop.wait(self.period_s):
            line = f"  simulating {self.label}: sim time {max(0.0, self._now() - self._start):.1f} s"
            self.out.write("\r" + line.ljust(self._width))
            self.out.flush()
            self._width = max(self._width, len(line))
            self.drawn += 1
