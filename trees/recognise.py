"""What a failed round of concurrent actions did: the actions that explain the settled objects
(used by :class:`trees.concurrent.LaneTeach` before it teaches)."""

from __future__ import annotations

from knowledge.independence import action_footprint
from knowledge.proposals import Action, Engine, InfeasibleAction
from knowledge.state import ProcessState


def explain(engine: Engine, base: ProcessState, objects: tuple[tuple[str, str], ...],
            ) -> tuple[Action, ...] | None:
    """The first set (in id order) of feasible actions in ``base``, at most one per agent and
    pairwise independent, that together lead from ``base`` to ``objects``; None if there is none."""
    target = tuple(sorted(objects))
    actions = list(engine.propose(base).actions)
    prints = {a.id: action_footprint(engine, base, a) for a in actions}
    agents = sorted({x for a in actions for x in a.agents})

    def search(start: int, chosen: list[Action], state: ProcessState) -> tuple[Action, ...] | None:
        if state.objects == target:
            return tuple(chosen)
        if len(chosen) == len(agents):
            return None
        for i in range(start, len(actions)):
            a = actions[i]
            if any(prints[a.id].conflicts(prints[c.id]) for c in chosen):
                continue
            try:
                nxt = engine.apply(state, a)
            except InfeasibleAction:  # not feasible after the others: not an explanation
                continue
            found = search(i + 1, [*chosen, a], nxt)
            if found is not None:
                return found
        return None

    return search(0, [], base) or None


__all__ = ["explain"]
