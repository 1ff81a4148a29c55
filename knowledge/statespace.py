"""The state space of a model: every state reachable from the initial state through feasible
actions, explored breadth first.

Reported figures (see ``docs/model.md``, "The state space"):

- ``states``, ``configurations`` (distinct arrangements of the objects, ignoring the agents'
  previous actions), ``transitions`` (feasible actions over all reachable states), ``final_states``,
  ``dead_ends`` (non-final states with no feasible action);
- ``shortest``: a shortest action sequence from the initial state to a final state;
- ``longest``: the longest of the shortest sequences to each final state (the final state
  farthest from the start).  The graph has cycles as soon as an agent can put a part back
  where it took it from, so the longest *path* is unbounded; ``cyclic`` says whether that is
  the case.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from knowledge.model import Model
from knowledge.proposals import engine_for
from knowledge.state import ProcessState


@dataclass(frozen=True)
class StateSpace:
    initial: ProcessState
    states: tuple[ProcessState, ...]  #: in breadth-first order
    edges: tuple[tuple[int, str, int], ...]  #: (from index, action id, to index)
    final: tuple[int, ...]
    dead_ends: tuple[int, ...]
    depth: tuple[int, ...]  #: breadth-first depth of each state
    parent: tuple[tuple[int, str] | None, ...]  #: (parent index, action id) on a shortest path

    def path_to(self, index: int) -> list[str]:
        out = []
        node = self.parent[index]
        while node is not None:
            prev, aid = node
            out.append(aid)
            node = self.parent[prev]
        return out[::-1]

    @property
    def cyclic(self) -> bool:
        """True if some action leads back to a state at the same or a smaller depth that can
        reach it again (a cycle exists in the graph)."""
        succ: dict[int, list[int]] = {}
        for a, _, b in self.edges:
            succ.setdefault(a, []).append(b)
        colour = [0] * len(self.states)
        for root in range(len(self.states)):
            if colour[root]:
                continue
            stack = [(root, iter(succ.get(root, ())))]
            colour[root] = 1
            while stack:
                node, it = stack[-1]
                nxt = next(it, None)
                if nxt is None:
                    colour[node] = 2
                    stack.pop()
                elif colour[nxt] == 1:
                    return True
                elif colour[nxt] == 0:
                    colour[nxt] = 1
                    stack.append((nxt, iter(succ.get(nxt, ()))))
        return False

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "states": len(self.states),
            "configurations": len({st.objects for st in self.states}),
            "transitions": len(self.edges),
            "final_states": len(self.final),
            "dead_ends": len(self.dead_ends),
            "cyclic": self.cyclic,
        }
        if self.final:
            near = min(self.final, key=lambda i: (self.depth[i], i))
            far = max(self.final, key=lambda i: (self.depth[i], -i))
            out["shortest"] = {"length": self.depth[near], "actions": self.path_to(near)}
            out["longest"] = {"length": self.depth[far], "actions": self.path_to(far)}
        else:
            out["shortest"] = out["longest"] = None
        out["dead_end_states"] = [self.states[i].key for i in self.dead_ends]
        return out


def explore(model: Model, limit: int = 1_000_000,
            progress: Callable[[int, int], None] | None = None) -> StateSpace:
    """Breadth-first exploration; raises RuntimeError past ``limit`` states."""
    engine = engine_for(model)
    start = ProcessState.initial(model)
    index = {start.key: 0}
    states = [start]
    depth = [0]
    parent: list[tuple[int, str] | None] = [None]
    edges: list[tuple[int, str, int]] = []
    final: list[int] = []
    dead: list[int] = []
    queue = deque([0])
    while queue:
        i = queue.popleft()
        state = states[i]
        if progress is not None and i % 500 == 0:
            progress(i, len(states))
        is_final = state.is_final(model)
        if is_final:
            final.append(i)
        actions = engine.propose(state).actions
        if not actions and not is_final:
            dead.append(i)
        for action in actions:
            nxt = engine.apply(state, action)
            j = index.get(nxt.key)
            if j is None:
                j = len(states)
                if j >= limit:
                    raise RuntimeError(f"more than {limit} reachable states")
                index[nxt.key] = j
                states.append(nxt)
                depth.append(depth[i] + 1)
                parent.append((i, action.id))
                queue.append(j)
            edges.append((i, action.id, j))
    return StateSpace(start, tuple(states), tuple(edges), tuple(sorted(final)), tuple(sorted(dead)),
                      tuple(depth), tuple(parent))


def remaining_steps(model: Model, limit: int = 20_000) -> dict[str, int] | None:
    """For every reachable state key, the fewest actions from it to a final state (states
    that cannot reach one are absent).  None when the model has more than ``limit`` reachable
    states (the figure is then not worth its cost).  Cached on the model."""
    cache_key = f"remaining_steps:{limit}"
    if cache_key in model._cache:
        return model._cache[cache_key]  # type: ignore[no-any-return]
    try:
        space = explore(model, limit=limit)
    except RuntimeError:
        model._cache[cache_key] = None
        return None
    preds: dict[int, list[int]] = {}
    for a, _, b in space.edges:
        preds.setdefault(b, []).append(a)
    dist = {i: 0 for i in space.final}
    queue = deque(space.final)
    while queue:
        i = queue.popleft()
        for j in preds.get(i, ()):
            if j not in dist:
                dist[j] = dist[i] + 1
                queue.append(j)
    out = {space.states[i].key: d for i, d in dist.items()}
    model._cache[cache_key] = out
    return out
