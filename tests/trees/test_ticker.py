"""The live sim-time line of the terminal teacher (trees/teaching/ticker.py)."""

from __future__ import annotations

import io
import threading

from trees.teaching.ticker import TICKS_PER_S, Ticker


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


class Clock:
    """A sim clock that advances 0.5 s each time it is read, and says when it was read twice
    after the start (so the test waits for the thread, not for wall-clock time)."""

    def __init__(self) -> None:
        self.t = 10.0
        self.reads = 0
        self.seen = threading.Event()

    def __call__(self) -> float:
        self.reads += 1
        self.t += 0.5
        if self.reads >= 3:
            self.seen.set()
        return self.t


def test_the_ticker_shows_sim_time_and_clears_its_line() -> None:
    out, clock = Terminal(), Clock()
    with Ticker(out, "robot: pick and hold heater", clock) as ticker:
        assert clock.seen.wait(60)
    text = out.getvalue()
    assert ticker.drawn >= 2
    assert "\r  simulating robot: pick and hold heater: sim time 0.5 s" in text
    assert "sim time 1.0 s" in text
    assert text.endswith("\r") and "\n" not in text  # the line is wiped, nothing scrolls
    assert text.rstrip("\r ").count("\r") >= 2


def test_no_ticker_when_the_output_is_not_a_terminal() -> None:
    out, clock = io.StringIO(), Clock()
    with Ticker(out, "robot: pick and hold heater", clock) as ticker:
        pass
    assert out.getvalue() == "" and ticker.drawn == 0 and clock.reads == 0


def test_at_most_a_few_updates_a_second() -> None:
    assert 1 <= TICKS_PER_S <= 5
    assert Ticker(Terminal(), "x", Clock(), ticks_per_s=100).period_s == 1 / TICKS_PER_S


def test_a_failing_clock_keeps_the_last_figure() -> None:
    out = Terminal()
    seen = threading.Event()
    reads = [0]

    def clock() -> float:
        reads[0] += 1
        if reads[0] > 1:
            seen.set()
            raise RuntimeError("the cell is being rebuilt")
        return 5.0

    with Ticker(out, "x", clock):
        assert seen.wait(60)
    assert "sim time 0.0 s" in out.getvalue()
