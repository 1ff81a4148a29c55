"""What a person needs to read a compiled policy tree: its branches in words, in process order.

:func:`policy_view` reads a compiled policy tree (:class:`trees.compiler.PolicyTree`, recognised
by its ``branches``, ``actions``, ``model``, ``dispatch`` and ``teach`` attributes, so any tree
that keeps them can be read) and returns a :class:`PolicyView`: one :class:`Branch` per state
branch with

- ``order``: its number in **process order**: the states of the taught path first (the greedy
  actions followed from the model's initial state), then the other known states, chain by
  chain (a chain starts at a state that no remaining branch leads to, most objects first);
- ``when``: the state in words, only the facts that tell it apart from its siblings (facts that
  every branch shares are said once, in :attr:`PolicyView.common`); ``state_words``: all of
  them; ``key``: the full state key;
- ``does``: the action in words; ``action``: its id.

With a run's log records (``run=``), each branch also gets the runs of its action in the
order they happened (:class:`BranchRun`: number, start, end, outcome), whether teaching spliced
it in during the run, and the view lists the deviations and what was taught.  Labels are
computed here from the tree and the model: node names (and so the run logs) stay as they are.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from knowledge.state import HELD, ProcessState

Record = Mapping[str, Any]


@dataclass(frozen=True)
class BranchRun:
    """One run of a branch's action: its number among the tree's action runs (1 = first),
    start and end [s of sim time], ``ok`` (None while still running at the end), message."""

    n: int
    start_s: float
    end_s: float | None
    ok: bool | None
    message: str = ""
    action: str = ""
    state: str = ""  #: the perceived state key when it started


@dataclass(frozen=True)
class Branch:
    order: int
    key: str
    action: str
    when: str
    state_words: str
    does: str
    on_path: bool  #: on the taught path (the greedy actions from the initial state)
    index: int  #: position under the dispatch selector (the tree tries branches by key)
    runs: tuple[BranchRun, ...] = ()
    spliced: str = ""  #: "inserted" / "replaced" when teaching spliced it in during the run
    node: Any = None  #: the branch's py_trees Sequence (not part of the view's value)

    @property
    def ran(self) -> bool:
        return bool(self.runs)


@dataclass(frozen=True)
class Deviation:
    """A deviation of the run and how it was resolved (from the log)."""

    n: int
    t: float
    kind: str
    state: str
    state_words: str
    message: str
    from_state: str | None
    failed_action: str | None
    how: str = ""
    taught: str | None = None  #: the action id that was taught
    taught_words: str = ""
    branch: str = ""  #: inserted / replaced / unchanged
    resolution: str = ""


@dataclass(frozen=True)
class PolicyView:
    name: str
    branches: tuple[Branch, ...]  #: in process order
    common: str  #: the facts that every branch's state shares, in words ("" if none)
    finals: tuple[str, ...]
    deviations: tuple[Deviation, ...] = ()
    teaching_runs: tuple[BranchRun, ...] = ()
    run_end: str = ""  #: how the run ended (from the log's end record), "" without a run
    with_run: bool = False

    def branch(self, key: str) -> Branch | None:
        for b in self.branches:
            if b.key == key:
                return b
        return None


def _words(name: str) -> str:
    return name.replace("_", " ")


def _place_words(place: str) -> str:
    if place.startswith(HELD):
        return "held by " + " and ".join(sorted(place[len(HELD):].split("+")))
    return f"on {place}"


def _facts(state: ProcessState) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    return list(state.objects), list(state.last)


def _place_order(place: str) -> tuple[int, str]:
    return (1 if place.startswith(HELD) else 0, place)


def describe_facts(objects: Iterable[tuple[str, str]], last: Iterable[tuple[str, str]]) -> str:
    """``heater+base on fixture; ring held by robot; last: human pick and place, robot idle``."""
    where: dict[str, list[str]] = {}
    for obj, place in objects:
        where.setdefault(place, []).append(obj)
    bits = [f"{_and(sorted(where[p]))} {_place_words(p)}" for p in sorted(where, key=_place_order)]
    agents = [f"{a} {_words(x)}" for a, x in sorted(last)]
    if agents:
        bits.append("last: " + ", ".join(agents))
    return "; ".join(bits)


def _and(items: Sequence[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def state_words(key: str) -> str:
    """A state key in words (every fact)."""
    try:
        state = ProcessState.from_key(key)
    except ValueError:
        return key
    return describe_facts(*_facts(state))


def action_words(tree: Any, key: str, action_id: str) -> str:
    """An action in words: ``robot + human: handover and insert ring → heater+base``."""
    engine = getattr(tree, "engine", None)
    try:
        action = engine.action(ProcessState.from_key(key), action_id, argument="dump")  # type: ignore[union-attr]
        return str(action.describe()).replace(" -> ", " → ")
    except Exception:  # an engine that does not know it: the id says it too
        parts = action_id.split(":")
        if len(parts) >= 3:
            text = f"{parts[0].replace('+', ' + ')}: {_words(parts[1])} {parts[2]}"
            return text + (f" → {parts[3]}" if len(parts) > 3 else "")
        return action_id


def is_policy_tree(root: Any) -> bool:
    return all(hasattr(root, name) for name in ("branches", "actions", "model", "dispatch", "teach")) \
        and isinstance(root.branches, Mapping)


def process_order(tree: Any) -> tuple[list[str], set[str]]:
    """The branch keys in process order and the set of keys on the taught path."""
    actions: Mapping[str, str] = tree.actions
    engine = getattr(tree, "engine", None)

    def successor(key: str) -> str | None:
        if engine is None:
            return None
        try:
            state = ProcessState.from_key(key)
            return str(engine.apply(state, engine.action(state, actions[key], argument="dump")).key)
        except Exception:
            return None

    nexts = {k: successor(k) for k in sorted(actions)}
    order: list[str] = []
    seen: set[str] = set()

    def follow(key: str | None) -> None:
        while key is not None and key in actions and key not in seen:
            seen.add(key)
            order.append(key)
            key = nexts[key]

    try:
        initial = ProcessState.initial(tree.model).key
    except Exception:
        initial = None
    follow(initial)
    path = set(order)
    while len(seen) < len(actions):
        rest = [k for k in actions if k not in seen]
        targets = {nexts[k] for k in rest}
        heads = [k for k in rest if k not in targets] or rest

        def size(k: str) -> tuple[int, str]:
            return (-k.split("|")[0].count(","), k)

        follow(min(heads, key=size))
    return order, path


def _runs(records: Sequence[Record]) -> tuple[dict[str, list[BranchRun]], list[BranchRun]]:
    by_state: dict[str, list[BranchRun]] = {}
    teaching: list[BranchRun] = []
    open_runs: dict[tuple[str, str], tuple[int, float, str]] = {}
    n = 0
    for r in records:
        event = r.get("event")
        if event == "action-started":
            n += 1
            open_runs[(str(r.get("source")), str(r.get("action")))] = (n, float(r["t"]), str(r.get("state")))
        elif event == "action-finished":
            k = (str(r.get("source")), str(r.get("action")))
            if k not in open_runs:
                continue
            number, start, state = open_runs.pop(k)
            run = BranchRun(number, start, float(r["t"]), bool(r.get("ok")), str(r.get("message") or ""), k[1], state)
            (teaching if k[0] == "teaching" else by_state.setdefault(state, [])).append(run)
    for (source, action), (number, start, state) in open_runs.items():
        run = BranchRun(number, start, None, None, "still running when the run ended", action, state)
        (teaching if source == "teaching" else by_state.setdefault(state, [])).append(run)
    return by_state, teaching


def _by_branch(by_state: dict[str, list[BranchRun]], actions: dict[str, str],
               order: Sequence[str]) -> dict[str, list[BranchRun]]:
    """The runs by the branch that ran them: the branch of the state the run started in if its
    step is the run's action, else the first branch in process order whose step it is (an
    agent's lane dispatches on the state its partner's running step leads to, so a run can
    start in another branch's state), else the state's."""
    out: dict[str, list[BranchRun]] = {}
    for state, runs in by_state.items():
        for run in runs:
            key = state
            if actions.get(state) != run.action:
                key = next((k for k in order if actions.get(k) == run.action), state)
            out.setdefault(key, []).append(run)
    for runs in out.values():
        runs.sort(key=lambda r: r.n)
    return out


def _deviations(tree: Any, records: Sequence[Record]) -> list[Deviation]:
    resolutions = {r.get("n"): r for r in records if r.get("event") == "resolution"}
    out = []
    for r in records:
        if r.get("event") != "deviation":
            continue
        res = resolutions.get(r.get("n"), {})
        taught = res.get("action") if res.get("how") == "taught" else None
        state = str(r.get("state") or "")
        out.append(Deviation(
            n=int(r.get("n") or 0), t=float(r["t"]), kind=str(r.get("kind")), state=state,
            state_words=state_words(state), message=str(r.get("message") or ""),
            from_state=r.get("from_state"), failed_action=r.get("action"),
            how=str(res.get("how") or ""), taught=taught,
            taught_words=action_words(tree, str(res.get("state") or state), taught) if taught else "",
            branch=str(res.get("branch") or ""), resolution=str(res.get("message") or ""),
        ))
    return out


def policy_view(root: Any, run: Sequence[Record] | None = None) -> PolicyView | None:
    """The view of a compiled policy tree (see the module docstring), or None for any other
    tree.  ``run``: the records of a run of this tree (its log), for the run marks."""
    if not is_policy_tree(root):
        return None
    order, path = process_order(root)
    states = {k: ProcessState.from_key(k) for k in order}
    facts = {k: set(s.objects) | {("@last", f"{a}={x}") for a, x in s.last} for k, s in states.items()}
    common = set.intersection(*facts.values()) if len(facts) > 1 else set()
    common_objects = sorted(f for f in common if f[0] != "@last")
    common_last = sorted(tuple(f[1].split("=", 1)) for f in common if f[0] == "@last")
    by_state, teaching = _runs(run or ())
    by_state = _by_branch(by_state, root.actions, order)
    spliced = {str(r.get("state")): str(r.get("branch")) for r in (run or ())
               if r.get("event") == "resolution" and r.get("how") == "taught"
               and r.get("branch") in ("inserted", "replaced")}
    dispatch_children = list(root.dispatch.children)
    branches = []
    for number, key in enumerate(order, start=1):
        state = states[key]
        objects = [o for o in state.objects if o not in common]
        last = [a for a in state.last if ("@last", f"{a[0]}={a[1]}") not in common]
        when = describe_facts(objects, last) if (objects or last) else describe_facts(*_facts(state))
        node = root.branches[key]
        branches.append(Branch(
            order=number, key=key, action=root.actions[key], when=when,
            state_words=describe_facts(*_facts(state)), does=action_words(root, key, root.actions[key]),
            on_path=key in path,
            index=dispatch_children.index(node) if node in dispatch_children else -1,
            runs=tuple(by_state.get(key, ())), spliced=spliced.get(key, ""), node=node,
        ))
    end = next((r for r in reversed(run or ()) if r.get("event") == "end"), None)
    return PolicyView(
        name=root.name, branches=tuple(branches),
        common=describe_facts(common_objects, [(a, x) for a, x in common_last]),  # type: ignore[misc]
        finals=tuple(sorted(getattr(root, "finals", ()))),
        deviations=tuple(_deviations(root, run or ())), teaching_runs=tuple(teaching),
        run_end=f"{end.get('status')}: {end.get('message')}" if end else "", with_run=run is not None,
    )


def policy_json(view: PolicyView) -> dict[str, Any]:
    """The view as plain data for the JSON dump (full keys, labels, process order, runs)."""
    def run(r: BranchRun) -> dict[str, Any]:
        return {"n": r.n, "start_s": r.start_s, "end_s": r.end_s, "ok": r.ok, "message": r.message,
                "action": r.action}

    return {
        "name": view.name,
        "common": view.common,
        "finals": list(view.finals),
        "branches": [{
            "order": b.order, "key": b.key, "action": b.action, "when": b.when,
            "state": b.state_words, "does": b.does, "on_path": b.on_path,
            "dispatch_index": b.index, "spliced": b.spliced or None,
            "runs": [run(r) for r in b.runs],
        } for b in view.branches],
        "deviations": [{
            "n": d.n, "t": d.t, "kind": d.kind, "state": d.state, "state_words": d.state_words,
            "message": d.message, "from_state": d.from_state, "failed_action": d.failed_action,
            "how": d.how, "taught": d.taught, "taught_words": d.taught_words or None,
            "branch": d.branch or None,
        } for d in view.deviations],
        "teaching_runs": [run(r) for r in view.teaching_runs],
        "run_end": view.run_end or None,
    }
