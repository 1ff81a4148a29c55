"""A run on the page as it ticks: the tree with its statuses, the timeline of both agents and,
in the simulated cell, the run's own world in 3D.

:class:`LiveRun` is the runner's tick observer (:data:`trees.runner.TickObserver`, passed to
``cobot run``'s episode): after a tick it redraws, at most every :data:`TREE_FRAME_S` (the
tree) and :data:`TIMELINE_FRAME_S` (the timeline) of wall-clock time apart, and only when the
run's log has grown, so the pictures pace themselves, never the run.  Everything it shows is
drawn by the code that draws the run's files afterwards: the overview cards, one box per state
branch (:func:`trees.dumps.cards.overview_pages`, with the run's marks: green ran and
succeeded, red failed, blue running, a dashed purple border for a branch spliced in by
teaching), every node with its status (the ``tree-run.txt`` text, :func:`trees.dumps.policy_text`)
and the timeline (:func:`trees.runner.write_timeline`, on the jobs logged so far).  They sit in
a panel of their own (a viser panel beside the 3D view, with one tab each); the cards are the
collapsed view, the nodes the expanded one.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import imageio.v3 as iio
import numpy as np
import py_trees

from trees.dumps import (
    describe,
    overview_pages,
    policy_text,
    policy_view,
    scene_svg,
    to_outline_text,
)
from trees.runner import JobRecord, RunLog, RunResult, write_timeline

#: Least wall-clock time between two redraws of the tree while a run ticks [s].
TREE_FRAME_S = 0.5
#: Least wall-clock time between two redraws of the timeline while a run ticks [s].
TIMELINE_FRAME_S = 2.0
#: The panel's tabs: the collapsed tree (one box per state branch), the expanded one, the timeline.
BRANCHES_TAB, NODES_TAB, TIMELINE_TAB = "The tree: branches", "Every node", "The timeline"
#: Where the panel floats at the start, over the lower part of the 3D view (on a 1280 x 800
#: screen the robot and the table stay in sight above it) [CSS px].
PANEL_BOX = {"x": 8.0, "y": 392.0, "width": 860.0, "height": 400.0}


def tree_texts(tree: py_trees.behaviour.Behaviour, records: Sequence[Mapping[str, Any]]) -> tuple[str, str]:
    """The cards (SVG, one box per state branch; empty for a tree that is not a compiled
    policy) and every node with its status (text), as they are now."""
    root = tree.root if isinstance(tree, py_trees.trees.BehaviourTree) else tree
    view = policy_view(root, records)
    if view is None or not view.branches:
        return "", to_outline_text(describe(root, with_status=True))
    details = {b.key: describe(b.node, with_status=True) for b in view.branches}
    svg = scene_svg(overview_pages(view)[0])
    return svg[svg.index("<svg"):], policy_text(view, details)


def jobs_so_far(records: Sequence[Mapping[str, Any]], agent_types: Mapping[str, str]) -> list[JobRecord]:
    """The atomic steps of both agents from a run's log records: finished ones with their
    outcome, the others still running (their bars reach the timeline's end)."""
    running: dict[tuple[str, str], JobRecord] = {}
    jobs: list[JobRecord] = []
    for r in records:
        if r["event"] == "job-started":
            job = JobRecord(str(r["agent"]), agent_types.get(str(r["agent"]), ""), str(r["step"]),
                            r.get("action"), float(r["t"]))
            running[(job.agent, job.step)] = job
            jobs.append(job)
        elif r["event"] == "job-finished":
            started = running.pop((str(r["agent"]), str(r["step"])), None)
            if started is not None:
                started.end_s, started.status = float(r["t"]), str(r["status"])
    return jobs


class LiveRun:
    """The live panel in viser's ``server`` (hidden until a run starts).

    ``make_view(world)`` draws a simulated ``world`` in 3D and returns its view (with
    ``update()``, ``close()`` and ``remove()``), or None; ``on_view(shown)`` is told when the
    run's view takes over the 3D scene and when it gives it back (at the next run, or when
    :meth:`drop_view` is called because teaching goes on).
    """

    def __init__(self, server: Any, make_view: Callable[[Any], Any] | None = None,
                 on_view: Callable[[bool], None] | None = None):
        gui = server.gui
        self.panel = gui.add_panel(visible=False)
        with self.panel.add_tab(BRANCHES_TAB, icon="binary-tree"):
            self.status = gui.add_markdown("")
            self.cards = gui.add_html("")
        with self.panel.add_tab(NODES_TAB, icon="list-tree"):
            self.nodes = gui.add_markdown("")
        with self.panel.add_tab(TIMELINE_TAB, icon="timeline"):
            self.timeline = gui.add_image(np.full((1, 1, 3), 255, dtype=np.uint8), label="Timeline")
        self.make_view = make_view
        self.on_view = on_view
        self._tmp = tempfile.TemporaryDirectory(prefix="cobot-studio-live-")
        self.frames = 0  #: how many times the tree was drawn in this run
        #: The last run's view, kept in the scene as the run left its cell (see :meth:`finish`).
        self.kept: Any = None
        self.reset()

    def reset(self) -> None:
        self.drop_view()
        self.tree: py_trees.behaviour.Behaviour | None = None
        self.log: RunLog | None = None
        self.world: Any = None
        self.view: Any = None
        self._drawn = -1
        self._timed = -1
        self._last_tree = self._last_timeline = 0.0
        self.frames = 0

    def start(self) -> None:
        """A run starts (session thread): show the panel, empty."""
        self.reset()
        self.status.content = "Starting the run ..."
        self.cards.content = ""
        self.nodes.content = ""
        self.timeline.image = np.full((1, 1, 3), 255, dtype=np.uint8)
        self.panel.visible = True
        self.panel.float(**PANEL_BOX)

    # -- the tick observer -----------------------------------------------------------------------

    def __call__(self, tree: py_trees.behaviour.Behaviour, world: Any, log: RunLog) -> None:
        """After a tick of the run (session thread)."""
        self.tree, self.log = tree, log
        if self.world is None:
            self.world = world
            if self.make_view is not None and hasattr(world, "cell"):
                self.view = self.make_view(world)
                if self.view is not None and self.on_view is not None:
                    self.on_view(True)
        if self.view is not None:
            self.view.observe()
        now = time.monotonic()
        if now - self._last_tree >= TREE_FRAME_S:
            self.draw_tree()
        if now - self._last_timeline >= TIMELINE_FRAME_S:
            self.draw_timeline()

    def draw_tree(self, *, running: bool = True) -> None:
        """The tree as it is now, if the log has grown since the last drawing."""
        if self.tree is None or self.log is None or len(self.log.records) == self._drawn:
            return
        self._last_tree = time.monotonic()
        self._drawn = len(self.log.records)
        records = list(self.log.records)
        svg, text = tree_texts(self.tree, records)
        t = float(records[-1]["t"]) if records else 0.0
        if self.view is None:
            where = ""
        elif running:
            where = "; the 3D view shows the run's own cell"
        else:
            where = "; the 3D view shows its cell as the run left it, until the next run or step taught"
        self.status.content = (f"**Running**, at {t:.2f} s of simulated time{where}" if running
                               else f"**The run has ended**, at {t:.2f} s{where}")
        self.cards.content = (f'<div style="overflow:auto;max-height:100%">{svg}</div>' if svg
                              else "<p>Not a compiled policy: see Every node.</p>")
        self.nodes.content = f"```text\n{text.rstrip()}\n```"
        self.frames += 1

    def draw_timeline(self, *, running: bool = True) -> None:
        """The timeline of both agents from the jobs logged so far."""
        if self.log is None or self.world is None:
            return
        jobs = [r for r in self.log.records if r["event"] in ("job-started", "job-finished")]
        if not jobs or len(jobs) == self._timed:
            return
        self._last_timeline = time.monotonic()
        self._timed = len(jobs)
        model = self.world.model
        types = {a: model.agent_type(a) for a in sorted(model.agents)}
        records = self.log.records
        start = float(records[0]["t"])
        now = float(records[-1]["t"])
        result = RunResult("running" if running else "ended", 1, "", start, now,
                           jobs_so_far(records, types), self.log, types)
        path = write_timeline(result, Path(self._tmp.name) / "timeline.png")
        self.timeline.image = iio.imread(path)[..., :3]

    def deviation(self) -> None:
        """A deviation was just logged: draw the tree now (the run waits for its teacher)."""
        self._drawn = -1
        self.draw_tree()

    def finish(self) -> None:
        """The run has ended (session thread): the last drawing.  The run's 3D view stays in
        the scene as the run left the cell (its world is closed: it is no longer redrawn)
        until the next run starts or teaching goes on (:meth:`drop_view`)."""
        self._drawn = self._timed = -1
        if self.tree is None:
            self.status.content = "The run did not start."
        self.draw_tree(running=False)
        self.draw_timeline(running=False)
        if self.view is not None:
            self.view.flush()  # the cell as the run's last tick left it (its world is closed)
            self.view.close()
            self.kept, self.view = self.view, None
        self.world = None

    def drop_view(self) -> None:
        """Take the last run's cell out of the scene; the teaching cell is shown again."""
        if self.kept is not None:
            self.kept.remove()
            self.kept = None
            if self.on_view is not None:
                self.on_view(False)

    def close(self) -> None:
        self._tmp.cleanup()
