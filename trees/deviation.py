"""Deviations: why a running tree went to teaching, and how that was resolved.

The tree's ``teach`` leaf describes a :class:`Deviation` and hands it to a :class:`Recovery`
(the runner's: a teaching session), which answers with a :class:`Resolution`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from knowledge.state import ProcessState


@dataclass(frozen=True)
class Deviation:
    """Why the tree went to teaching.

    ``kind`` is ``action-failed`` (the action of the branch of ``from_state`` failed with
    ``message``) or ``unknown-state`` (no branch for the snapshot); ``state`` is the settled
    state perceived when teaching starts; ``known`` says whether the tree has a branch for it;
    ``noticed_s`` [s], when it was seen before teaching could start (a concurrent tree notices
    an unasked change while the other agent's action runs, and teaches once it has finished).
    """

    kind: str
    state: ProcessState
    known: bool
    sim_time_s: float
    from_state: str | None = None
    action: str | None = None
    message: str = ""
    noticed_s: float | None = None

    @property
    def needs_teaching(self) -> bool:
        """False only when a failed action left the world in *another* known state: the
        next step dispatches there (the human took another taught path)."""
        return self.kind != "action-failed" or not self.known or self.state.key == self.from_state


@dataclass(frozen=True)
class Resolution:
    """How a deviation was resolved.

    ``how``: ``taught`` (``taught`` lists the learned (state key, action id) steps, to be
    spliced in), ``known-state`` (nothing to learn), ``final`` (the teacher marked the state
    final; ``finals`` lists such keys) or ``failed`` (unrecoverable; ``message`` says why).
    """

    how: str
    message: str = ""
    taught: tuple[tuple[str, str], ...] = ()
    finals: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return self.how != "failed"


class Recovery(Protocol):
    """Whoever resolves deviations (the runner: a teaching session with a teacher)."""

    def handle(self, deviation: Deviation) -> Resolution: ...
