"""The studio over the simulated cell: the UR10, the parts, the person, the table and the
fixture drawn from the same pybullet world, and the safety layer's mode on the page; a run
started on the page drawn as it goes, its own cell in 3D and its tree live (up to the
deviation it is stopped at: the whole run costs more than this module's share of the CI budget;
the terminal's and the runner's tests carry whole runs out in the cell), and its cell still in
3D after it ended."""

from __future__ import annotations

import json
import re
import time
from pathlib import Path
from typing import Any

import pytest
from conftest import WAIT_S, RunningStudio, free_port
from selenium.webdriver.common.by import By
from test_studio_browser import Page, panel_shot

from knowledge.model import load_model
from knowledge.policy import PolicyStore
from knowledge.proposals import engine_for
from trees.cli.demo import VARIANTS

#: Records in the page the branches' marks ("ran #1 ✓", ...) each time the page changes while
#: it shows the run's own cell, each distinct list once, in ``window.cobotMarks`` (as JSON).
MARKS_RECORDER = r"""
window.cobotMarks = [];
const record = () => {
  const body = document.body.innerText;
  if (!body.includes("the 3D view shows the run's own cell")) return;
  const marks = JSON.stringify(body.match(/ran #\d [✓✕*]/g) || []);
  if (marks !== '[]' && window.cobotMarks[window.cobotMarks.length - 1] !== marks) window.cobotMarks.push(marks);
};
new MutationObserver(record).observe(document.body, {subtree: true, childList: true, characterData: true});
"""

#: The canvas's pixels, 64 x 64, as a list of numbers (to tell two pictures apart).
CANVAS_PIXELS = """
const c = [...document.querySelectorAll('canvas')].sort((a, b) => b.width - a.width)[0];
const probe = document.createElement('canvas');
probe.width = 64; probe.height = 64;
const g = probe.getContext('2d');
g.drawImage(c, 0, 0, 64, 64);
return [...g.getImageData(0, 0, 64, 64).data];
"""


@pytest.fixture(scope="module")
def cell_studio(studio_factory: Any, tmp_path_factory: pytest.TempPathFactory) -> RunningStudio:
    policies = tmp_path_factory.mktemp("policies")
    model = load_model("heater")
    store = PolicyStore.open(policies, "heater", "ben")  # taught before: the run has a policy
    for before, aid, after in engine_for(model).transitions(VARIANTS[1][2]):
        store.teach(before.key, aid, after.key, final=after.is_final(model))
    return studio_factory("heater", "--user", "ben", "--policies", str(policies),
                          "--port", str(free_port()))


def test_the_cell_is_drawn_from_the_simulated_world(cell_studio: RunningStudio, browser: Any,
                                                    shots: Path):
    page = Page(browser)
    browser.get(cell_studio.url)
    body = page.wait_for("Safety: ")
    assert "Safety: **" not in body  # Markdown rendered, not shown raw
    assert "free (no one near)" in body or "separation" in body
    page.wait_for("Step 1")
    page.dismiss_notices()
    canvases = browser.find_elements(By.TAG_NAME, "canvas")
    assert canvases and max(c.size["width"] for c in canvases) > 600
    # the WebGL scene has drawn something other than the background: sample its pixels
    drawn = browser.execute_script(
        """
        const c = [...document.querySelectorAll('canvas')].sort((a, b) => b.width - a.width)[0];
        const probe = document.createElement('canvas');
        probe.width = 64; probe.height = 64;
        const g = probe.getContext('2d');
        g.drawImage(c, 0, 0, 64, 64);
        const px = g.getImageData(0, 0, 64, 64).data;
        const colours = new Set();
        for (let i = 0; i < px.length; i += 4) colours.add(px[i] >> 4 << 8 | px[i+1] >> 4 << 4 | px[i+2] >> 4);
        return colours.size;
        """)
    assert drawn > 5, f"the 3D view shows {drawn} colours only"
    browser.save_screenshot(str(shots / "studio-cell.png"))


def test_a_run_on_the_page_shows_its_own_cell_and_its_tree_as_it_goes(cell_studio: RunningStudio,
                                                                      browser: Any, shots: Path):
    page = Page(browser)
    page.wait_for("Step 1")
    before = browser.execute_script(CANVAS_PIXELS)
    browser.find_element(By.XPATH, "//*[normalize-space(text())='Run the taught policy']").click()
    page.click("human-other-part")
    page.wait_for("Seed 0, deviation human-other-part, teacher on this page")
    # the run's own world in the 3D view while it runs, its tree in the live panel: the
    # branches' marks as the page shows them after each change of the page (recorded in the
    # page, so that a look from here between two changes misses none), until the person takes
    # another part and the run waits for the teacher here
    browser.execute_script(MARKS_RECORDER)
    page.click("Start the run")
    deadline = time.monotonic() + WAIT_S
    while True:
        body = page.text()
        assert "The run has ended" not in body and time.monotonic() < deadline, body
        marks = re.findall(r"ran #\d [✓✕*]", body)
        if ("the 3D view shows the run's own cell" in body and "The run has left the taught path." in body
                and any("✕" in m for m in marks)):
            break
        time.sleep(0.2)
    seen = [json.loads(m) for m in browser.execute_script("return window.cobotMarks;")]
    assert len(seen) >= 2, f"the live tree never changed on the page: {seen}"
    page.dismiss_notices()
    during = browser.execute_script(CANVAS_PIXELS)
    changed = sum(1 for a, b in zip(before, during, strict=True) if abs(a - b) > 24)
    assert changed > 100, f"the 3D view did not change while the run went ({changed} values)"
    panel_shot(browser, "The tree: branches", shots / "studio-run-cell.png")
    # Stop ends the run: the robot's branch, which waits for the person's failed one, is not
    # asked about again
    page.click("Stop the run")
    body = page.wait_for("Run finished:")
    assert "the final state was not reached" in body
    assert body.count("resolved: failed: the teacher quit: the run was stopped on the page") == 2
    # the run's cell stays in the 3D view as the run left it (not the teaching cell again)
    page.wait_for("the 3D view shows its cell as the run left it")
    after = browser.execute_script(CANVAS_PIXELS)
    changed = sum(1 for a, b in zip(before, after, strict=True) if abs(a - b) > 24)
    assert changed > 100, f"the 3D view went back to the teaching cell ({changed} values)"
    page.click("Quit")
    page.wait_for("Session ended")
    assert cell_studio.wait() == 0
    cell_studio.read_until(r"taught 0 steps with 0 clicks")
