"""Lower-ranked taught actions in a concurrent policy tree: which ones a state offers, and
whether taking one lengthens the process.

When the projected state's best taught action is not the idle agent's to start, its lane may
take a lower-ranked action taught in that state (:class:`trees.concurrent.LaneNext`), but only
where that does not make the process longer than waiting (:func:`lengthens`); its branch
tests the lane's choice (:class:`ChosenIs`, on the lane's :class:`LaneSnapshot`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from py_trees.common import Status

from knowledge.independence import Footprint, chain_length, path_steps
from knowledge.learning import Profile
from knowledge.proposals import Action
from knowledge.state import ProcessState
from trees.compiler import Snapshot, StateIs


@dataclass
class LaneSnapshot(Snapshot):
    """A lane's snapshot; ``choice``: the lower-ranked taught action the lane chose in that
    state (None: the state's best one)."""

    choice: str | None = None


class ChosenIs(StateIs):
    """Condition: the lane's snapshot is this state and the lane chose this lower-ranked
    taught action in it."""

    def __init__(self, key: str, action_id: str, snapshot: LaneSnapshot):
        super().__init__(key, snapshot)
        self.name = f"state {key}, {action_id} chosen?"
        self.action_id = action_id
        self.lane_snapshot = snapshot

    def dump_attributes(self) -> dict[str, str]:
        return {**super().dump_attributes(), "action": self.action_id}

    def update(self) -> Status:
        if self.lane_snapshot.choice != self.action_id:
            self.feedback_message = "no"
            return Status.FAILURE
        return super().update()


def lower_ranked(profile: Profile) -> dict[str, tuple[str, ...]]:
    """Each non-final state's taught actions below its best one, best first (value, then id)."""
    out = {}
    for key, row in sorted(profile.q.items()):
        if key in profile.final or len(row) < 2:
            continue
        best = profile.greedy(key)
        out[key] = tuple(a for a in sorted(row, key=lambda a: (-row[a], a)) if a != best)
    return out


def taught_path(tree: Any, state: ProcessState, actions: Sequence[Action]) -> list[Action]:
    """``actions`` followed by the best taught action of ``tree`` (its ``actions`` by state key)
    in each state from ``state`` on, up to a final state, a state without a branch, or a state
    met before."""
    engine = tree.engine
    path, seen = list(actions), set()
    while state.key not in seen and not (state.key in tree.finals or state.is_final(tree.model)):
        seen.add(state.key)
        aid = tree.actions.get(state.key)
        if aid is None:
            break
        action = engine.action(state, aid, argument="policy")
        path.append(action)
        state = engine.apply(state, action)
    return path


def lengthens(tree: Any, state: ProcessState, choice: str, running: Sequence[Any]) -> str:
    """Whether starting the lower-ranked ``choice`` in the projected ``state`` makes the process
    longer than waiting ("" when not; else the two lengths in words).

    The length is the longest chain of dependent steps (:func:`knowledge.independence.chain_length`,
    the rule of the cycle's lower bound, every step one unit long: the lane does not know the
    durations of steps still to come) of what the ``running`` schedule entries still have to
    do, followed by the taught path from ``state``: waiting, the best taught action first;
    choosing, ``choice`` first and then the best taught actions from where it leads.  A path
    that does not reach a final state counts as longer.
    """
    engine = tree.engine
    left: list[tuple[str, Footprint, tuple[int, ...], int]] = []
    for e in running:
        first = len(left)
        for i, fp in enumerate(e.steps):
            if i not in e.done:
                left.append((sorted(fp.agents)[0] if fp.agents else e.action.agents[0], fp,
                             tuple(range(first, len(left))), -1 - e.n))

    def length(actions: list[Action]) -> float | None:
        end = state
        for a in actions:
            end = engine.apply(end, a)
        if not (end.key in tree.finals or end.is_final(tree.model)):
            return None
        shifted = [(g, fp, tuple(len(left) + j for j in f), n) for g, fp, f, n in path_steps(engine, state, actions)]
        return chain_length(left + shifted)

    alt = engine.action(state, choice, argument="policy")
    wait = length(taught_path(tree, state, []))
    take = length(taught_path(tree, engine.apply(state, alt), [alt]))
    if take is not None and (wait is None or take <= wait):
        return ""
    return ((f"{take:g}" if take is not None else "no final state")
            + (f" against {wait:g} steps" if wait is not None else " (waiting reaches none)"))


__all__ = ["ChosenIs", "LaneSnapshot", "lengthens", "lower_ranked", "taught_path"]
