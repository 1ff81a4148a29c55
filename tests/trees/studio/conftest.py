"""Fixtures for the studio's tests: a studio started through the real command line, and
headless Chromium driven by selenium (Debian's ``chromium`` and ``chromium-driver``, which
``tools/setup-browser`` installs; the tests fail without them, they do not skip)."""

from __future__ import annotations

import os
import queue
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
#: Where the tests save their screenshots: $COBOT_STUDIO_SHOTS (docs/studio to refresh the
#: documentation's pictures), else a temporary folder.
SHOTS_ENV = "COBOT_STUDIO_SHOTS"
WAIT_S = 180.0  # a generous bound for a page to change on a busy machine (not a timing test)

CHROME_ARGS = (
    "--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader", "--disable-background-networking", "--disable-component-update",
    "--disable-sync", "--no-first-run", "--window-size=1280,800", "--hide-scrollbars",
)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Every test in this folder is marked ``browser`` (tools/test runs them alone, after the
    others: beside CPU-heavy tests in other workers their pages raced)."""
    here = Path(__file__).resolve().parent
    for item in items:
        if here in item.path.resolve().parents:
            item.add_marker(pytest.mark.browser)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _cobot() -> list[str]:
    script = Path(sys.executable).parent / "cobot"
    return [str(script)] if script.exists() else [sys.executable, "-m", "trees.cli"]


@dataclass
class RunningStudio:
    """A ``cobot studio`` process; ``url`` is the link it printed, ``lines`` its output."""

    process: subprocess.Popen[str]
    url: str = ""
    lines: list[str] = field(default_factory=list)
    _queue: queue.Queue[str | None] = field(default_factory=queue.Queue)

    def read_until(self, pattern: str, timeout: float = WAIT_S) -> re.Match[str]:
        """The first line of output (from now on, or already read) matching ``pattern``."""
        regex = re.compile(pattern)
        for line in self.lines:
            if (m := regex.search(line)) is not None:
                return m
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self._queue.get(timeout=0.5)
            except queue.Empty:
                continue
            if line is None:
                break
            self.lines.append(line)
            if (m := regex.search(line)) is not None:
                return m
        raise AssertionError(f"no line matching {pattern!r}; output so far:\n" + "".join(self.lines))

    def wait(self, timeout: float = WAIT_S) -> int:
        code = self.process.wait(timeout)
        while (line := self._queue.get()) is not None:
            self.lines.append(line)
        return code


def start_studio(*args: str) -> RunningStudio:
    """Start ``cobot studio ARGS`` and wait for its link."""
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONUNBUFFERED": "1"}
    process = subprocess.Popen([*_cobot(), "studio", *args], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, cwd=ROOT, env=env)
    studio = RunningStudio(process)

    def pump() -> None:
        assert process.stdout is not None
        for line in process.stdout:
            studio._queue.put(line)
        studio._queue.put(None)

    threading.Thread(target=pump, daemon=True).start()
    studio.url = studio.read_until(r"open (http://\S+)").group(1)
    return studio


@pytest.fixture(scope="module")
def studio_factory() -> Iterator[Callable[..., RunningStudio]]:
    started: list[RunningStudio] = []

    def make(*args: str) -> RunningStudio:
        studio = start_studio(*args)
        started.append(studio)
        return studio

    yield make
    for studio in started:
        if studio.process.poll() is None:
            studio.process.terminate()
            try:
                studio.process.wait(20)
            except subprocess.TimeoutExpired:
                studio.process.kill()


@pytest.fixture(scope="module")
def browser() -> Iterator[object]:
    """Headless Chromium; the test fails (it does not skip) when it is not installed."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver")
    if chromium is None or driver_path is None:
        pytest.fail("the browser tests need chromium and chromedriver: run tools/setup-browser "
                    "(tools/test does), or apt-get install chromium chromium-driver")
    from selenium import webdriver

    options = webdriver.ChromeOptions()
    for arg in CHROME_ARGS:
        options.add_argument(arg)
    profile = tempfile.mkdtemp(prefix="cobot-studio-chromium-")
    options.add_argument(f"--user-data-dir={profile}")
    options.binary_location = chromium
    driver = webdriver.Chrome(options=options,
                              service=webdriver.ChromeService(executable_path=driver_path))
    # the page exactly as on a 1280 x 800 screen (a tablet beside the cell)
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": 1280, "height": 800, "deviceScaleFactor": 1, "mobile": False})
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture(scope="module")
def shots(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder for screenshots (see :data:`SHOTS_ENV`)."""
    where = os.environ.get(SHOTS_ENV)
    if where:
        path = Path(where)
        path.mkdir(parents=True, exist_ok=True)
        return path
    return tmp_path_factory.mktemp("studio-shots")
