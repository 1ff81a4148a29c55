#!/usr/bin/env python3
"""What reading the studio's page costs the browser: WebDriver's own calls against one script.

Starts ``cobot studio heater --no-sim`` (a throw-away policy folder) and headless Chromium with
the browser tests' settings (``tests/trees/studio/conftest.py``), opens the teaching page and,
for each way of reading it, repeats the read for a few seconds and prints Chromium's CPU per
read (every process under chromedriver, from ``/proc``) and the ratio to the script's way:

- the page's words: WebDriver's ``body.text`` against ``document.body.innerText``;
- every button's words and state: ``.text`` and ``is_enabled()`` per button against one script
  (``BUTTONS`` in ``tests/trees/studio/test_studio_browser.py``).

    nice .venv/bin/python tools/bench_studio_reads.py
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "trees" / "studio"))
sys.path.insert(0, str(ROOT / "tools"))

SECONDS = 8.0


def tree_cpu(root: int) -> float:
    """CPU [s] of every process below ``root`` (not ``root`` itself)."""
    from session_cpu import cpu_s, processes

    children: dict[int, list[int]] = {}
    cpu: dict[int, float] = {}
    for pid, _, fields in processes():
        children.setdefault(int(fields[1]), []).append(int(pid))
        cpu[int(pid)] = cpu_s(fields)
    total, stack = 0.0, [root]
    while stack:
        for child in children.get(stack.pop(), []):
            total += cpu[child]
            stack.append(child)
    return total


def per_read(browser_pid: int, read: Callable[[], Any]) -> tuple[float, int]:
    """Chromium's CPU per call of ``read`` [s] and how many calls were made."""
    start, before, calls = time.monotonic(), tree_cpu(browser_pid), 0
    while time.monotonic() - start < SECONDS:
        read()
        calls += 1
    return (tree_cpu(browser_pid) - before) / calls, calls


def main() -> int:
    from conftest import CHROME_ARGS, free_port, start_studio
    from selenium import webdriver
    from selenium.webdriver.common.by import By
    from test_studio_browser import BUTTONS

    policies = tempfile.mkdtemp(prefix="bench-studio-")
    studio = start_studio("heater", "--user", "bench", "--no-sim", "--policies", policies,
                          "--port", str(free_port()))
    options = webdriver.ChromeOptions()
    for arg in CHROME_ARGS:
        options.add_argument(arg)
    profile = tempfile.mkdtemp(prefix="bench-studio-chromium-")
    options.add_argument(f"--user-data-dir={profile}")
    options.binary_location = shutil.which("chromium") or "chromium"
    service = webdriver.ChromeService(executable_path=shutil.which("chromedriver"))
    driver = webdriver.Chrome(options=options, service=service)
    try:
        driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                               {"width": 1280, "height": 800, "deviceScaleFactor": 1, "mobile": False})
        driver.get(studio.url)
        deadline = time.monotonic() + 180
        while "Step 1" not in driver.execute_script("return document.body.innerText;"):
            if time.monotonic() > deadline:
                raise SystemExit("the page never showed Step 1")
            time.sleep(0.5)
        pid = service.process.pid

        def scan() -> None:
            for element in driver.find_elements(By.TAG_NAME, "button"):
                element.text.strip()
                element.is_enabled()

        pairs = [
            ("the page's words", lambda: driver.find_element(By.TAG_NAME, "body").text,
             lambda: driver.execute_script("return document.body.innerText;")),
            ("every button", scan, lambda: driver.execute_script(BUTTONS)),
        ]
        buttons = len(driver.find_elements(By.TAG_NAME, "button"))
        print(f"teaching page, {buttons} buttons; Chromium's CPU per read, {SECONDS:.0f} s of reads each")
        for what, webdriver_way, script_way in pairs:
            slow, n_slow = per_read(pid, webdriver_way)
            fast, n_fast = per_read(pid, script_way)
            print(f"{what:18s} WebDriver {1000 * slow:7.1f} ms ({n_slow} reads)   one script "
                  f"{1000 * fast:6.1f} ms ({n_fast} reads)   ratio {slow / max(fast, 1e-6):5.1f}")
    finally:
        driver.quit()
        studio.process.terminate()
        studio.process.wait(30)
        shutil.rmtree(profile, ignore_errors=True)
        shutil.rmtree(policies, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
