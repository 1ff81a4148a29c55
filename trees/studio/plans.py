"""The plan screen: correct a plan from demonstrations by choosing a step and editing it.

The steps are large buttons in their order (``1. /chair/leg1 on /chair/seating``); choosing
one puts its constraint in the form below (its pose in the parent's frame, its degrees of
freedom, its place in the order) and a handle on its part in the 3D view
(:mod:`trees.studio.plan_scene`), whose drag fills in the pose.  Each of **Set the pose**,
**Set the degrees of freedom**, **Move the step**, **Delete the constraint** and **Create the
constraint** is one ``cobot plan edit`` command, run by the command line's own code
(:mod:`trees.studio.plan_commands`) on the session thread: the plan file and the edit list
are written as in the terminal, and a refused edit (``PLN2xx``) changes nothing and is shown
with its reason.  Only the values that differ from the constraint (at the file's five
decimals) go into an edit, as a person would type only those.
"""

from __future__ import annotations

import math
import shlex
from collections.abc import Callable, Sequence
from typing import Any

from knowledge.plans import Plan, read_plan
from trees.studio import plan_commands as commands
from trees.studio.clients import Control
from trees.studio.plan_commands import Files, numbers
from trees.studio.plan_scene import PlanScene
from trees.studio.worker import SessionThread

PLAN_WATCHING_TEXT = (
    "This plan is being corrected in another browser: you are watching. "
    "Edits are taken from that browser only, until it is closed."
)
PLAN_EDITING_TEXT = "You are correcting this plan: edits on this page are written to its files."
#: The decimals a plan file keeps (a value that differs below them is no change).
DECIMALS = 5
NONE = "-"


def _values(text: str, n: int, what: str) -> tuple[float, ...]:
    """``n`` finite numbers from ``text`` (spaces or commas between them); ValueError says
    what is wrong."""
    words = text.replace(",", " ").split()
    if len(words) != n:
        raise ValueError(f"{what}: give {n} numbers, not {len(words)} ('{text}')")
    out = []
    for word in words:
        try:
            value = float(word)
        except ValueError:
            raise ValueError(f"{what}: '{word}' is not a number") from None
        if not math.isfinite(value):
            raise ValueError(f"{what}: '{word}' is not a finite number")
        out.append(value)
    return tuple(out)


def _same(a: Sequence[float], b: Sequence[float]) -> bool:
    return all(round(x, DECIMALS) == round(y, DECIMALS) for x, y in zip(a, b, strict=True))


def _text(values: Sequence[float]) -> str:
    return " ".join(commands.number(round(v, DECIMALS)) for v in values)


def step_label(index: int, plan: Plan, child: str) -> str:
    c = plan.constraint(child)
    assert c is not None
    free = "".join("xyz"[a] for a in c.dof.free_rotation_axes())
    return f"{index}. {child} on {c.parent}" + (" (rigid)" if c.dof.rigid else f" (turns about {free or '-'})")


class PlanPanel:
    """The plan screen in ``server``'s GUI and scene, over the files ``files``.

    ``on_finish(text)`` is called on the session thread when the person presses Finish.
    """

    def __init__(self, server: Any, files: Files, worker: SessionThread, control: Control,
                 on_finish: Callable[[str], None]):
        self.server = server
        self.files = files
        self.worker = worker
        self.control = control
        self.on_finish = on_finish
        self.plan = read_plan(files.source())
        self.selected: str | None = None
        self.applied: list[str] = []  # the command lines carried out, in order
        self.scene = PlanScene(server, self._dragged)
        gui = server.gui
        self.status = gui.add_markdown("")
        self.message = gui.add_markdown("")
        self.steps = gui.add_folder("Steps: choose one to correct")
        self.step_buttons: list[Any] = []
        with gui.add_folder("The chosen step"):
            self.chosen = gui.add_markdown("Choose a step above.")
            self.position = gui.add_vector3("Position [m]", (0.0, 0.0, 0.0), step=0.00001)
            self.rotation = gui.add_text("Rotation (w x y z)", "1 0 0 0")
            self.adjust_button = gui.add_button("Set the pose", icon="arrows-move")
            self.translation = gui.add_text("Free translation [m]", "0 0 0 0 0 0")
            self.turning = gui.add_text("Free rotation [rad]", "0 0 0 0 0 0")
            self.dof_button = gui.add_button("Set the degrees of freedom", icon="rotate")
            self.move_to = gui.add_number("Move to step", 1, min=1, step=1)
            self.move_button = gui.add_button("Move the step", icon="arrows-sort")
            self.delete_button = gui.add_button("Delete the constraint", icon="trash", color="red")
            self.preview = gui.add_markdown("")
        with gui.add_folder("New constraint", expand_by_default=False):
            self.new_child = gui.add_dropdown("Part", [NONE])
            self.new_parent = gui.add_dropdown("Fixed to", [NONE])
            self.new_position = gui.add_text("Its position [m] (x y z)", "0 0 0")
            self.new_rotation = gui.add_text("Its rotation (w x y z)", "1 0 0 0")
            self.new_step = gui.add_number("At step", 1, min=1, step=1)
            self.create_button = gui.add_button("Create the constraint", icon="plus")
            self.new_preview = gui.add_markdown("")
        with gui.add_folder("The edit list", expand_by_default=False):
            self.edit_list = gui.add_markdown("")
        self.finish_button = gui.add_button("Finish", icon="door-exit", color="red")
        for button, kind in ((self.adjust_button, "adjust"), (self.dof_button, "dof"),
                             (self.move_button, "reorder"), (self.delete_button, "delete"),
                             (self.create_button, "create"), (self.finish_button, "finish")):
            button.on_click(self._command(kind))
        for field in (self.position, self.rotation, self.translation, self.turning, self.move_to,
                      self.new_child, self.new_parent, self.new_position, self.new_rotation, self.new_step):
            field.on_update(lambda event: self.worker.submit(self.show_preview))
        self.finished = False

    # -- on the session thread -----------------------------------------------------------------

    def refresh(self) -> None:
        """Show the plan as its file is now (session thread)."""
        plan = self.plan = read_plan(self.files.source())
        for button in self.step_buttons:
            button.remove()
        self.step_buttons = []
        with self.steps:
            for i, child in enumerate(plan.steps, 1):
                button = self.server.gui.add_button(step_label(i, plan, child))
                button.on_click(self._command("select", child))
                self.step_buttons.append(button)
        if self.selected is not None and plan.constraint(self.selected) is None:
            self.selected = None
        self._show_selected()
        loose = [p.name for p in plan.parts if p.name != plan.root and plan.constraint(p.name) is None]
        self.new_child.options = loose or [NONE]
        self.new_child.value = (loose or [NONE])[0]
        self.new_parent.options = list(plan.part_names)
        self.new_parent.value = plan.root
        self.new_step.value = len(plan.steps) + 1
        log = self.files.log.read_text(encoding="utf-8") if self.files.log.exists() else "(no edits yet)"
        self.edit_list.content = f"`{self.files.log}`\n\n```yaml\n{log}\n```"
        self.scene.draw(plan, self.selected)
        self.show_preview()
        self.status.content = (f"### Plan: {plan.product}\n\n{len(plan.steps)} steps, root `{plan.root}`; "
                               f"file `{self.files.out or self.files.plan}`; {len(self.applied)} edits on this page"
                               + (f"; no constraint: {', '.join(loose)}" if loose else ""))

    def _show_selected(self) -> None:
        child = self.selected
        c = self.plan.constraint(child) if child is not None else None
        for handle in (self.adjust_button, self.dof_button, self.move_button, self.delete_button):
            handle.disabled = c is None
        if c is None:
            self.chosen.content = "Choose a step above."
            return
        step = self.plan.steps.index(c.child) + 1
        self.position.value = tuple(round(v, DECIMALS) for v in c.position_m)
        self.rotation.value = _text(c.quaternion_wxyz)
        self.translation.value = _text(c.dof.translation_m)
        self.turning.value = _text(c.dof.rotation_rpy_rad)
        self.move_to.value = step
        # the heading last: a browser that shows it has the values too (messages arrive in order)
        self.chosen.content = (f"**Step {step}: `{c.child}` on `{c.parent}`**" + (f" (symbol {c.symbol})" if c.symbol else "")
                               + "; the pose is in the parent's frame (drag the handle in the 3D view, or type it); "
                               "the free ranges are -x +x -y +y -z +z")

    def show_preview(self) -> None:
        """Say what each button would run with the values the studio holds now (session
        thread): the page's echo of what was typed, before anything is written."""
        if self.finished:
            return
        lines = []
        kinds = (("adjust", "Set the pose"), ("dof", "Set the degrees of freedom"), ("reorder", "Move the step"))
        if self.selected is not None and self.plan.constraint(self.selected) is not None:
            for kind, label in kinds:
                lines.append(f"{label}: {self._preview_of(kind)}")
        self.preview.content = "\n\n".join(f"- {line}" for line in lines)
        self.new_preview.content = f"- Create the constraint: {self._preview_of('create')}"

    def _preview_of(self, kind: str) -> str:
        try:
            argv = self._argv(kind)
        except ValueError as error:
            return f"not yet: {error}"
        if argv is None:
            return "no change"
        return "`" + shlex.join(argv[argv.index(kind):]) + "`"

    def run(self, kind: str, child: str | None) -> None:
        """Carry out one command of the page (session thread)."""
        if self.finished:
            return
        if kind == "select":
            self.selected = child
            self.message.content = ""
            self._show_selected()
            self.show_preview()
            self.scene.draw(self.plan, self.selected)
            return
        if kind == "finish":
            self.finished = True
            for button in [*self.step_buttons, self.adjust_button, self.dof_button, self.move_button,
                           self.delete_button, self.create_button, self.finish_button]:
                button.disabled = True
            words = self.summary()
            self.message.content = f"**Finished.** {words}"
            self.on_finish(words)
            return
        try:
            argv = self._argv(kind)
        except ValueError as error:
            self.message.content = f"**Refused:** {error}"
            return
        if argv is None:
            self.message.content = "Nothing to change: the values are those of the plan."
            return
        line = commands.shell_line(argv)
        problem = commands.run(argv)
        if problem is not None:
            self.message.content = f"**Refused:** {problem}"
            return
        self.applied.append(line)
        print(line, flush=True)  # the studio's output: the session as commands
        if kind == "create":
            self.selected = argv[argv.index("create") + 1]
        self.message.content = f"Done: `{line}`"
        self.refresh()

    def summary(self) -> str:
        return (f"{len(self.applied)} edits written to {self.files.log}; the plan: "
                f"{self.files.out or self.files.plan}")

    def _argv(self, kind: str) -> list[str] | None:
        """The command line of ``kind`` with the page's values (None: nothing changes);
        ValueError when a value is not one."""
        files = self.files
        if kind == "create":
            new = str(self.new_child.value)
            if new == NONE:
                raise ValueError("every part has a constraint; delete one first to create it anew")
            q = _values(self.new_rotation.value, 4, "its rotation")
            rest = ["--parent", str(self.new_parent.value), "--index", str(int(self.new_step.value) - 1),
                    "--position", *numbers(_values(self.new_position.value, 3, "its position"))]
            if not _same(q, (1.0, 0.0, 0.0, 0.0)):
                rest += ["--quaternion", *numbers(q)]
            return commands.edit_argv(files, "create", new, *rest)
        child = self.selected
        c = self.plan.constraint(child) if child is not None else None
        if c is None or child is None:
            raise ValueError("choose a step first")
        if kind == "adjust":
            position = tuple(float(v) for v in self.position.value)
            q = _values(self.rotation.value, 4, "rotation")
            rest = [] if _same(position, c.position_m) else ["--position", *numbers(position)]
            if not _same(q, c.quaternion_wxyz):
                rest += ["--quaternion", *numbers(q)]
            return commands.edit_argv(files, "adjust", child, *rest) if rest else None
        if kind == "dof":
            t = _values(self.translation.value, 6, "free translation")
            r = _values(self.turning.value, 6, "free rotation")
            rest = [] if _same(t, c.dof.translation_m) else ["--translation", *numbers(t)]
            if not _same(r, c.dof.rotation_rpy_rad):
                rest += ["--rotation", *numbers(r)]
            return commands.edit_argv(files, "dof", child, *rest) if rest else None
        if kind == "reorder":
            index = int(self.move_to.value) - 1
            if index == self.plan.steps.index(child):
                return None
            return commands.edit_argv(files, "reorder", child, str(index))
        assert kind == "delete", kind
        return commands.edit_argv(files, "delete", child)

    # -- on viser's threads --------------------------------------------------------------------

    def _dragged(self, client: int | None, position: tuple[float, ...], wxyz: tuple[float, ...]) -> None:
        if client is not None and not self.control.may_act(client):
            return
        self.position.value = tuple(round(v, DECIMALS) for v in position)
        self.rotation.value = _text(wxyz)

    def _command(self, kind: str, child: str | None = None) -> Callable[[Any], None]:
        def clicked(event: Any) -> None:
            if not self.control.refused(event, PLAN_WATCHING_TEXT):
                self.worker.submit(self.run, kind, child)

        return clicked
