"""The studio in a real browser: ``cobot studio heater`` started through the command line,
driven by clicking in headless Chromium (one studio for the whole module)."""

from __future__ import annotations

import re
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import pytest
import websockets.exceptions
import websockets.sync.client
from conftest import ROOT, WAIT_S, RunningStudio, free_port
from selenium.common.exceptions import (
    ElementNotInteractableException,
    StaleElementReferenceException,
)
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support import expected_conditions
from selenium.webdriver.support.ui import WebDriverWait

from knowledge.model import load_model
from knowledge.policy import load_policy
from knowledge.recipe import load_recipe
from trees.studio.clients import WATCHING_TEXT
from trees.teaching import SymbolicExecutor, TeachingSession

T = TypeVar("T")

RECIPE = load_recipe(ROOT / "recipes" / "heater.yaml")


@pytest.fixture(scope="module")
def policies(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("policies")


@pytest.fixture(scope="module")
def heater(studio_factory: Any, policies: Path) -> RunningStudio:
    return studio_factory("heater", "--user", "anna", "--no-sim", "--policies", str(policies),
                          "--port", str(free_port()))


#: Every button on the page: the element, its words and whether it can be clicked, read by
#: one script.  WebDriver's own ``.text`` runs its visibility atoms over the page: on the
#: teaching page the body's ``.text`` costs Chromium about 117 ms of CPU against 2 ms for
#: ``innerText``, and a look at every button's ``.text`` and ``is_enabled()`` about 480 ms
#: against 4 ms for this script (``tools/bench_studio_reads.py``); the pages' polling was most
#: of these tests' CPU.
BUTTONS = """
return [...document.querySelectorAll('button')]
  .filter(b => b.checkVisibility({opacityProperty: true, visibilityProperty: true})
               && b.getBoundingClientRect().height > 0)
  .map(b => [b, b.innerText.trim(), !b.disabled]);
"""


class Page:
    """The studio's page in one browser tab."""

    def __init__(self, driver: Any):
        self.driver = driver

    def text(self) -> str:
        """The words the page shows (the body's rendered text, as the person reads it)."""
        return str(self.driver.execute_script("return document.body.innerText;"))

    def buttons(self) -> list[tuple[Any, str, bool]]:
        """Every button shown (not in a closed folder): (element, words, enabled)."""
        return [(e, str(words), bool(on)) for e, words, on in self.driver.execute_script(BUTTONS)]

    def until(self, look: Callable[[], T], done: Callable[[T], bool], failure: Callable[[T], str],
              timeout: float = WAIT_S) -> T:
        """What ``look()`` sees once ``done`` holds for it, looking every 0.2 s; an
        AssertionError with ``failure(seen)`` when it still does not after ``timeout`` [s]."""
        deadline = time.monotonic() + timeout
        while True:
            seen = look()
            if done(seen):
                return seen
            if time.monotonic() > deadline:
                raise AssertionError(failure(seen))
            time.sleep(0.2)

    def wait_for(self, what: str | re.Pattern[str], timeout: float = WAIT_S) -> str:
        return self.until(self.text,
                          lambda body: bool(what.search(body) if isinstance(what, re.Pattern) else what in body),
                          lambda body: f"the page never showed {what!r}; it shows:\n{body}", timeout)

    def button(self, label: str | re.Pattern[str]) -> Any:
        """The enabled button with this label (exactly, or matching the pattern)."""
        def hit(words: str) -> bool:
            return bool(label.fullmatch(words) if isinstance(label, re.Pattern) else words == label)

        return self.until(lambda: next((e for e, words, on in self.buttons() if on and hit(words)), None),
                          lambda element: element is not None,
                          lambda _: f"no enabled button {label!r}; the page shows:\n{self.text()}")

    def dismiss_notices(self) -> None:
        """Close the notifications shown (e.g. viser's note on software WebGL), for pictures."""
        for element in self.driver.find_elements(By.CSS_SELECTOR, "[class*='Notification'] button"):
            try:
                element.click()
            except Exception:  # gone meanwhile
                pass

    def click(self, label: str | re.Pattern[str]) -> None:
        deadline = time.monotonic() + WAIT_S
        while time.monotonic() < deadline:
            try:
                self.button(label).click()
                return
            # replaced between finding and clicking, or still sliding in (a folder opening)
            except (StaleElementReferenceException, ElementNotInteractableException):
                time.sleep(0.2)
        raise AssertionError(f"the button {label!r} kept being replaced or could not be clicked")

    def click_until(self, label: str | re.Pattern[str], shown: str | re.Pattern[str],
                    retry_s: float = 15.0) -> str:
        """Click the button, and again if the page does not show ``shown`` within ``retry_s``:
        a button the page was replacing as it was clicked (a list rebuilt after an edit) takes
        the click without effect, and a person would click again."""
        deadline = time.monotonic() + WAIT_S
        while True:
            self.click(label)
            try:
                return self.wait_for(shown, timeout=min(retry_s, max(deadline - time.monotonic(), 0.0)))
            except AssertionError:
                if time.monotonic() > deadline:
                    raise

    def pick(self, description: str) -> None:
        """Click the proposal whose button reads ``N. description``."""
        self.click(re.compile(r"\d+\. " + re.escape(description)))


def panel_shot(browser: Any, tab: str, path: Path) -> None:
    """A screenshot with the live panel's tab ``tab`` in view."""
    browser.find_element(By.XPATH, f"//*[normalize-space(text())={tab!r}]").click()
    browser.save_screenshot(str(path))


def live_image_size(browser: Any) -> int:
    """The widest image shown in the live panel (left of the controls) [px], 0 when none."""
    return int(browser.execute_script(
        "return Math.max(0, ...[...document.querySelectorAll('img')]"
        ".filter(i => i.offsetParent !== null && i.getBoundingClientRect().right < 880)"
        ".map(i => i.naturalWidth));"))


def symbolic_session(tmp: Path) -> TeachingSession:
    model = load_model("heater")
    return TeachingSession.open(model, "reference", tmp, SymbolicExecutor(model))


def test_nothing_is_served_without_the_token(heater: RunningStudio):
    base = heater.url.split("?")[0]
    for url in (base, base + "index.html", base + "?token=wrong"):
        with pytest.raises(urllib.error.HTTPError) as refused:
            urllib.request.urlopen(url, timeout=30)
        assert refused.value.code == 403
        assert "access token" in refused.value.read().decode()

    class NoRedirect(urllib.request.HTTPRedirectHandler):
        def redirect_request(self, *args: Any, **kwargs: Any) -> None:
            return None

    opener = urllib.request.build_opener(NoRedirect)
    with pytest.raises(urllib.error.HTTPError) as redirected:
        opener.open(heater.url, timeout=30)
    assert redirected.value.code == 302
    cookie = redirected.value.headers["Set-Cookie"].split(";")[0]
    page = urllib.request.urlopen(urllib.request.Request(base, headers={"Cookie": cookie}), timeout=30)
    assert page.status == 200 and b"<html" in page.read().lower()

    ws = base.replace("http://", "ws://")
    with pytest.raises(websockets.exceptions.InvalidStatus) as closed:
        websockets.sync.client.connect(ws, open_timeout=30)
    assert closed.value.response.status_code == 403
    with websockets.sync.client.connect(ws, additional_headers={"Cookie": cookie}, open_timeout=30,
                                        subprotocols=["viser-v1"]):  # type: ignore[list-item]
        pass


def test_a_second_studio_on_the_same_policy_file_is_refused(heater: RunningStudio,
                                                            policies: Path, cobot: Any):
    second = cobot("studio", "heater", "--user", "anna", "--no-sim", "--policies", str(policies),
                   "--port", str(free_port()), timeout=120)
    assert second.returncode == 1, second.stdout + second.stderr
    assert "heater.anna.policy.yaml is being taught in another session" in second.stderr
    assert "open http" not in second.stdout


def test_teach_the_heater_by_clicking(heater: RunningStudio, browser: Any, shots: Path,
                                      policies: Path, tmp_path: Path, cobot: Any):
    reference = symbolic_session(tmp_path)  # what the session says, for comparison
    page = Page(browser)
    browser.get(heater.url)
    page.wait_for("Step 1")
    page.dismiss_notices()
    # the banner comes with the page's own client, the step with the session: either may be first
    body = page.wait_for("You are teaching")
    s = reference.stages
    assert f"all {s.all} → capable {s.capable} → feasible {s.feasible}" in body
    proposals = page.until(lambda: [words for _, words, _ in page.buttons() if re.fullmatch(r"\d+\. .+", words)],
                           lambda shown: len(shown) >= len(reference.options()),
                           lambda shown: f"{len(shown)} proposals shown: {shown}")
    assert len(proposals) == len(reference.options()), proposals

    page.click("Why not?")
    body = page.wait_for("Why not:")
    for reason, items in reference.why_not().items():
        assert f"{reason} ({len(items)})" in body
    browser.save_screenshot(str(shots / "studio-why-not.png"))

    first, *rest = RECIPE.actions
    page.pick(first.describe())
    reference.pick(first.id)
    page.wait_for(f"Step 2: {reference.state.describe()}")

    # a wrong pick, undone
    wrong = next(o.action for o in reference.options() if o.action.id != rest[0].id)
    page.pick(wrong.describe())
    page.wait_for("Step 3:")
    page.click("Undo")
    page.wait_for(f"undone: {wrong.describe()}")
    page.wait_for(f"Step 2: {reference.state.describe()}")
    browser.save_screenshot(str(shots / "studio-teach.png"))

    # a second browser watches, and its clicks are refused
    teaching = browser.current_window_handle
    browser.switch_to.new_window("tab")
    watcher = Page(browser)
    browser.get(heater.url)
    watcher.wait_for(WATCHING_TEXT)
    watcher.wait_for(f"Step 2: {reference.state.describe()}")
    watcher.click("Undo")
    watcher.wait_for("Watching")
    browser.save_screenshot(str(shots / "studio-watching.png"))
    browser.close()
    browser.switch_to.window(teaching)
    assert f"Step 2: {reference.state.describe()}" in page.text()

    for step, action in enumerate(rest, 3):
        page.pick(action.describe())
        reference.pick(action.id)
        page.wait_for(f"Step {step}: {reference.state.describe()}")
    page.wait_for("The process is complete")
    browser.save_screenshot(str(shots / "studio-final.png"))

    # run what was taught, with a seed and a deviation, and read the report on the page
    browser.find_element(By.XPATH, "//*[normalize-space(text())='Run the taught policy']").click()
    # (the folder opens and is drawn before its seed field takes keys: wait until it does)
    seed = WebDriverWait(browser, WAIT_S).until(expected_conditions.element_to_be_clickable(
        (By.XPATH, "//*[normalize-space(text())='Seed']/following::input[1]")))
    seed.send_keys(Keys.CONTROL, "a")
    seed.send_keys("3", Keys.TAB)
    page.click("grasp-fail")
    page.wait_for("Seed 3, deviation grasp-fail, teacher on this page")
    page.click("Start the run")
    # the grasp fails: the run asks for the next step here, on the page
    body = page.wait_for("The run has left the taught path.")
    # the run's lines so far are on the page while it waits for the teacher here
    body = page.wait_for(re.compile(r"Running; the latest lines:.*DEVIATION 1: ", re.S))
    assert "Run finished" not in body
    live = browser.find_element(By.XPATH, "//pre[contains(., 'DEVIATION 1: ')]")
    browser.execute_script("arguments[0].scrollIntoView({block: 'center'})", live)
    browser.save_screenshot(str(shots / "studio-run-live.png"))
    assert "Step 1: on fixture: base; on table: heater, ring, tray" in body
    asking = browser.find_element(By.XPATH, "//*[contains(text(), 'The run has left the taught path.')]")
    browser.execute_script("arguments[0].scrollIntoView({block: 'start'})", asking)
    browser.save_screenshot(str(shots / "studio-deviation.png"))
    # the teaching screen's commands wait for the run: none can be queued behind it
    held = [enabled for _, words, enabled in page.buttons() if words in ("Undo", "Quit")]
    assert held == [False, False]
    # the tree as it ticked, one card per branch, in the live panel: the human's branch ran,
    # the robot's failed, and the run is still going
    body = page.wait_for(re.compile(r"Running\*?\*?, at \d+\.\d\d s.*ran #1 ✓.*ran #2 ✕", re.S))
    assert "The tree: branches" in body and "The run has ended" not in body
    assert "spliced in by teaching (" not in body
    panel_shot(browser, "Every node", shots / "studio-run-nodes.png")
    assert "Branch details" in page.text()  # the expanded tree, every node with its status
    panel_shot(browser, "The tree: branches", shots / "studio-run-tree.png")
    page.click("Why not? (during the run)")
    page.wait_for(re.compile(r"Why not:.*capability \(", re.S))
    page.pick(first_robot := rest[0].describe())
    body = page.wait_for("Run finished:")
    assert "Run finished: the final state was reached (seed 3, deviation grasp-fail)" in body
    # the live tree has changed since: the step taught (the failed one again: its branch
    # unchanged) and every branch after it ran
    page.wait_for(re.compile(r"The run has ended.*→ taught robot: pick and insert heater →.*branch unchanged"
                             r".*ran #6 ✓", re.S))
    panel_shot(browser, "The timeline", shots / "studio-run-timeline.png")
    assert live_image_size(browser) > 1000  # the timeline drawn on the jobs logged
    assert first_robot == "robot: pick and insert heater -> base"
    folder = policies / "runs" / "heater.anna-seed3-grasp-fail"
    report = (folder / "report.txt").read_text()
    assert "deviations 1, taught 1" in report
    for line in report.splitlines()[:3]:
        assert line.strip() in body
    code = browser.find_element(By.XPATH, "//pre[contains(., 'cycle time')]")
    browser.execute_script("arguments[0].scrollIntoView({block: 'center'})", code)
    browser.save_screenshot(str(shots / "studio-run.png"))
    browser.find_element(By.XPATH, "//*[normalize-space(text())='The tree after the run (statuses)']").click()
    page.wait_for("robot:pick_and_insert:heater:base")
    assert "failed: grasp missed" in page.text()  # the deviation, in the tree's statuses
    same = cobot("run", str(policies / "heater.anna.policy.yaml"), "--symbolic", "--seed", "3",
                 "--deviate", "grasp-fail", "--teacher", "shortest-path", "--out", str(tmp_path / "cli"))
    assert same.returncode == 0, same.stderr
    assert (tmp_path / "cli" / "report.txt").read_text() == report
    assert (tmp_path / "cli" / "run.jsonl").read_bytes() == (folder / "run.jsonl").read_bytes()

    page.click("Quit")
    page.wait_for("Session ended")
    assert heater.wait() == 0
    heater.read_until(r"taught 5 steps with 7 clicks \(6 picks, 1 undo, 0 final marks\)")
    heater.read_until(r"^the process is complete\s*$")
    profile = load_policy(policies / "heater.anna.policy.yaml")
    model = load_model("heater")
    state = TeachingSession(model, reference.store, SymbolicExecutor(model)).state
    assert profile.greedy(state.key) == first.id

