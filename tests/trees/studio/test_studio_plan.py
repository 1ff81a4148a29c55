"""The plan studio in a real browser: ``cobot studio PLAN`` started through the command line,
a plan corrected by clicking and typing in headless Chromium, and its edit list compared with
the one the same edits give on the command line (``cobot plan edit ... --log``)."""

from __future__ import annotations

import re
import shlex
import shutil
import time
from pathlib import Path
from typing import Any

from conftest import ROOT, WAIT_S, free_port
from selenium.common.exceptions import WebDriverException
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from test_studio_browser import Page

from knowledge.plans import read_plan
from trees.studio import plan_commands as commands
from trees.studio.plan_scene import in_parent_frame, world_poses
from trees.studio.plans import DECIMALS

CHAIR = ROOT / "recipes" / "chair.yaml"
#: How long to wait for the studio's echo of a typed value before typing it again [s] (a
#: bound on a busy machine, not a timing test).
ECHO_S = 20.0

#: leg1's y and z as the shipped plan has them (the edit below changes only x).
LEG1_YZ = [commands.number(round(v, DECIMALS)) for v in read_plan(CHAIR).constraint("/chair/leg1").position_m[1:]]
LEG1_ADJUST = "adjust /chair/leg1 --position 0.12 " + " ".join(LEG1_YZ)

#: The edits, as a person types them on the command line.
COMMANDS = [
    ["adjust", "/chair/leg1", "--position", "0.12", *LEG1_YZ],
    ["dof", "/chair/leg2", "--rotation", "0", "0", "0", "0", "-1.5", "1.5"],
    ["reorder", "/chair/back", "0"],
    ["delete", "/chair/leg4"],
    ["create", "/chair/leg4", "--parent", "/chair/seating", "--index", "4", "--position", "0.115", "0",
     "-0.115", "--quaternion", "0", "1", "0", "0"],
]


def _type(browser: Any, label: str, text: str, shows: str) -> None:
    """Type ``text`` into the input after the label until the page ``shows`` that the studio
    holds it (viser echoes a field's first keystrokes back; on a busy machine the echo can
    overwrite what was typed after them, and a person would then type it again)."""
    deadline = time.monotonic() + WAIT_S
    while True:
        try:
            field = browser.find_element(By.XPATH, f"//*[contains(text(), '{label}')]/following::input[1]")
            browser.execute_script("arguments[0].scrollIntoView({block: 'center'})", field)
            field.send_keys(Keys.CONTROL, "a")
            field.send_keys(text, Keys.TAB)
            Page(browser).wait_for(shows, timeout=ECHO_S)
            return
        except (WebDriverException, AssertionError):  # not there yet, still unfolding, or overwritten
            if time.monotonic() > deadline:
                raise
            time.sleep(0.3)


def test_a_plan_corrected_in_the_browser_gives_the_command_lines_files(
        studio_factory: Any, browser: Any, shots: Path, tmp_path: Path, cobot: Any):
    (tmp_path / "page").mkdir()
    (tmp_path / "cli").mkdir()
    plan = shutil.copy(CHAIR, tmp_path / "page" / "chair.yaml")
    studio = studio_factory(str(plan), "--port", str(free_port()))
    studio.read_until(r"edits appended to .*chair\.edits\.yaml")
    page = Page(browser)
    browser.get(studio.url)
    page.wait_for("You are correcting this plan")
    page.wait_for("5 steps, root /chair/seating")
    page.dismiss_notices()

    page.click_until(re.compile(r"1\. /chair/leg1 on /chair/seating \(turns about y\)"),
                     "Step 1: /chair/leg1 on /chair/seating")
    _type(browser, "Position [m]", "0.12", "Set the pose: " + LEG1_ADJUST)
    page.click("Set the pose")
    page.wait_for(LEG1_ADJUST)

    page.click_until(re.compile(r"\d\. /chair/leg2 on .*"), re.compile(r"Step \d: /chair/leg2 on"))
    _type(browser, "Free rotation [rad]", "0 0 0 0 -1.5 1.5",
          "Set the degrees of freedom: dof /chair/leg2 --rotation 0 0 0 0 -1.5 1.5")
    page.click("Set the degrees of freedom")
    page.wait_for("dof /chair/leg2 --rotation 0 0 0 0 -1.5 1.5")
    browser.save_screenshot(str(shots / "studio-plan.png"))

    page.click_until(re.compile(r"5\. /chair/back on .*"), "Step 5: /chair/back on")
    _type(browser, "Move to step", "1", "Move the step: reorder /chair/back 0")
    page.click("Move the step")
    page.wait_for("reorder /chair/back 0")
    page.wait_for(re.compile(r"1\. /chair/back on /chair/seating \(rigid\)"))

    page.click_until(re.compile(r"\d\. /chair/leg4 on .*"), re.compile(r"Step \d: /chair/leg4 on"))
    page.click("Delete the constraint")
    page.wait_for("delete /chair/leg4")
    page.wait_for("no constraint: /chair/leg4")

    # a new constraint for the part left without one; first with a rotation that is none
    browser.find_element(By.XPATH, "//*[normalize-space(text())='New constraint']").click()
    create = "Create the constraint: create /chair/leg4 --parent /chair/seating --index 4 --position 0.115 0 -0.115"
    _type(browser, "Its position [m]", "0.115 0 -0.115", create)
    _type(browser, "Its rotation (w x y z)", "0 0 0 0", create + " --quaternion 0 0 0 0")
    page.click("Create the constraint")
    page.wait_for("Refused: --quaternion")  # the command line's own check, and nothing written
    assert read_plan(plan).constraint("/chair/leg4") is None
    _type(browser, "Its rotation (w x y z)", "0 1 0 0", create + " --quaternion 0 1 0 0")
    page.click("Create the constraint")
    page.wait_for("create /chair/leg4 --parent /chair/seating --index 4 --position 0.115 0 -0.115")
    page.wait_for("5 steps, root /chair/seating; file")
    browser.find_element(By.XPATH, "//*[normalize-space(text())='The edit list']").click()
    page.wait_for("kind: plan-edits")
    listing = browser.find_element(By.XPATH, "//pre[contains(., 'kind: plan-edits')]")
    browser.execute_script("arguments[0].scrollIntoView({block: 'end'})", listing)
    browser.save_screenshot(str(shots / "studio-plan-edits.png"))
    page.click("Finish")
    page.wait_for("Finished.")
    assert studio.wait() == 0
    studio.read_until(r"cobot studio: 5 edits written to .*chair\.edits\.yaml")

    cli = shutil.copy(CHAIR, tmp_path / "cli" / "chair.yaml")
    for words in COMMANDS:
        done = cobot("plan", "edit", str(cli), "--log", str(tmp_path / "cli" / "chair.edits.yaml"), *words)
        assert done.returncode == 0, done.stderr
    for name in ("chair.edits.yaml", "chair.yaml"):
        assert (tmp_path / "page" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    # the studio's output is the session as commands, which replay to the same plan
    lines = [line.strip() for line in studio.lines if line.startswith("cobot plan edit")]
    assert len(lines) == len(COMMANDS)
    for line, words in zip(lines, COMMANDS, strict=True):
        assert line.endswith(" " + shlex.join(words)), line


def test_a_dragged_pose_is_read_in_the_parents_frame():
    plan = read_plan(CHAIR)
    poses = world_poses(plan)
    for c in plan.constraints:
        world = poses[c.child]
        position, wxyz = in_parent_frame(plan, poses, c.child, world.translation(), world.rotation().wxyz)
        assert max(abs(a - b) for a, b in zip(position, c.position_m, strict=True)) < 1e-9
        sign = 1.0 if c.quaternion_wxyz[0] >= 0 else -1.0
        assert max(abs(a - sign * b) for a, b in zip(wxyz, c.quaternion_wxyz, strict=True)) < 1e-6
    moved = poses["/chair/leg1"].translation() + (0.01, 0.0, 0.0)
    position, _ = in_parent_frame(plan, poses, "/chair/leg1", moved, poses["/chair/leg1"].rotation().wxyz)
    assert abs(position[0] - plan.constraint("/chair/leg1").position_m[0] - 0.01) < 1e-9  # root frame = world


def test_the_plan_studio_names_what_is_wrong(capsys: Any, tmp_path: Path):
    from trees.cli import main

    plan = shutil.copy(CHAIR, tmp_path / "chair.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("kind: plan\nversion: 1\nproduct: chair\n")
    (tmp_path / "folder").mkdir()
    cases = [
        ([str(plan), "--user", "anna"], "--user: not-for-plans: --user is for teaching"),
        ([str(plan), "--log", str(tmp_path / "folder")], "--log: bad-value:"),
        ([str(plan), "--log", str(CHAIR)], "expected 'kind: plan-edits', got 'plan'"),
        ([str(broken)], f"{broken}:1:1: missing-key: root: the plan needs a key 'root'"),
        (["heater", "--user", "anna", "--log", str(tmp_path / "e.yaml")], "--log: not-for-teaching:"),
    ]
    for args, message in cases:
        assert main(["studio", *args, "--port", str(free_port())]) == 2, args
        err = capsys.readouterr().err
        assert message in err, (args, err)
        assert "Traceback" not in err
    assert Path(plan).read_bytes() == CHAIR.read_bytes()
    assert not (tmp_path / "chair.edits.yaml").exists()
