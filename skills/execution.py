"""Carrying out one action in a world: the executor that teaching sessions use.

``WorldExecutor(world).execute(state, action)`` builds the action's skill subtree
(:func:`skills.behaviours.skill_tree`), ticks it with the world stepped after every tick until
it finishes, and returns an :class:`ExecutionOutcome` with the state perceived afterwards.
:class:`SimExecutor` is the same on a fresh simulated cell (UR10 + simulated human).
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.common import Status

from knowledge.model import Model
from knowledge.proposals import Action
from knowledge.state import ProcessState
from skills.behaviours import skill_tree, tick_until_done
from skills.quiet import native_quiet
from skills.world import World


@dataclass(frozen=True)
class ExecutionOutcome:
    """How an executed action ended: ``ok``, the perceived state afterwards, why it failed
    (the feedback of the failed behaviour), the sim time it took [s], and the reports of the
    robot trajectories it ran."""

    ok: bool
    state: ProcessState
    message: str
    duration_s: float
    reports: tuple[Any, ...] = field(default=())


def failure_message(root: py_trees.behaviour.Behaviour) -> str:
    """The feedback of the deepest failed behaviour under ``root``, prefixed with its name."""
    failed = [n for n in root.iterate() if n.status == Status.FAILURE and n is not root]
    if not failed:
        return root.feedback_message or "failed"
    node = failed[0]
    return f"{node.name}: {node.feedback_message}"


class WorldExecutor:
    """Executes actions one at a time in ``world``."""

    def __init__(self, world: World, timeout_s: float = 600.0):
        self.world = world
        self.model: Model = world.model
        self.timeout_s = timeout_s
        #: a front end's view of each action while it runs (e.g. a live sim-time ticker)
        self.watch: Callable[[Action], AbstractContextManager[Any]] | None = None

    def execute(self, state: ProcessState, action: Action) -> ExecutionOutcome:
        tree = skill_tree(self.model, state, action)
        for node in tree.iterate():
            node.setup(world=self.world)
        start = self.world.sim_time_s
        reports_before = len(getattr(self.world, "reports", []))
        with self.watch(action) if self.watch is not None else nullcontext():
            status = tick_until_done(tree, self.world, self.timeout_s)
        reports = tuple(getattr(self.world, "reports", [])[reports_before:])
        message = "" if status == Status.SUCCESS else failure_message(tree)
        return ExecutionOutcome(status == Status.SUCCESS, self.world.state(), message,
                                self.world.sim_time_s - start, reports)


class SimExecutor(WorldExecutor):
    """A :class:`WorldExecutor` on a fresh simulated cell: the UR10 and the simulated human
    (:class:`skills.simworld.SimWorld`), headless unless ``gui``; with ``confirm`` in its
    real-human mode (the person confirms each human step, see :class:`SimWorld`).

    Undo puts the cell back exactly: :meth:`checkpoint` notes how many actions the cell has
    carried out, :meth:`rewind` builds the cell afresh with the same seed and carries out the
    same actions again up to that point (the simulation is deterministic, so every body, the
    simulated human, perception and the random generators end where they were; the caller
    compares the perceived state).  With a real human there is nobody to repeat the human
    steps: :attr:`can_rewind` is False.
    """

    def __init__(self, model: Model, seed: int = 0, gui: bool = False, timeout_s: float = 600.0,
                 confirm: Callable[[str], bool | None] | None = None):
        with native_quiet():
            from skills.simworld import SimWorld

        def make() -> Any:
            with native_quiet():
                return SimWorld(model, seed=seed, gui=gui, confirm=confirm)

        self._make = make
        super().__init__(self._make(), timeout_s)
        self.done: list[tuple[ProcessState, Action]] = []  #: every action carried out, in order
        self.can_rewind = confirm is None
        self.why_not_rewind = "" if self.can_rewind else (
            "a person carried out the human steps; the cell cannot repeat them")

    def execute(self, state: ProcessState, action: Action) -> ExecutionOutcome:
        outcome = super().execute(state, action)
        self.done.append((state, action))
        return outcome

    def checkpoint(self) -> int:
        """A token for the cell as it is now (the number of actions carried out)."""
        return len(self.done)

    def rewind(self, checkpoint: int, progress: Callable[[str], None] | None = None) -> ExecutionOutcome:
        """Put the cell back to ``checkpoint``: a fresh cell, the same actions again (failed
        ones too, as they were carried out).  The outcome's ``state`` is what is perceived
        afterwards; the caller compares it with the state it expects."""
        if not self.can_rewind:
            raise RuntimeError(self.why_not_rewind)
        history = self.done[:checkpoint]
        self.close()
        self.world = self._make()
        self.done = []
        start = self.world.sim_time_s
        for i, (state, action) in enumerate(history, 1):
            if progress is not None:
                progress(f"putting the cell back: {i}/{len(history)} {action.describe()}")
            self.execute(state, action)
        return ExecutionOutcome(True, self.world.state(), f"the cell repeated {len(history)} action(s)",
                                self.world.sim_time_s - start)

    def close(self) -> None:
        close = getattr(self.world, "close", None)
        if close is not None:
            close()
