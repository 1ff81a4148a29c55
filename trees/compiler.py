"""Compiling a taught policy (or a recipe) into a reactive py_trees behaviour tree.

:func:`compile_policy` gives every state that the policy knows a guarded branch to its best
(greedy) action, not only the states of the greedy path, so a human who takes another taught
path does not cause teaching; a state without a branch leads to the teaching subtree::

    [o] heater policy of anna                     PolicyTree (Selector, no memory)
        --> final state reached?                  FinalReached: perceived, every tick
        -^- next step                             Repeat (forever)
            {-} perceive and act                  Sequence (memory)
                --> perceive state                Perceive: the settled state -> snapshot
                {o} dispatch                      Selector (memory)
                    {-} from S1                   one branch per known state, sorted by key
                        --> state S1?             StateIs: on the snapshot
                        -^- within 60 s           SimTimeLimit: sim-time patience
                            {-} ACTION            skills.behaviours.skill_tree(model, S1, ACTION)
                    {-} from S2 ...
                    --> teach                     Teach: deviation or unknown state

Why this shape:

- **Reactive where it matters.**  The root has no memory, so "final state reached?" is asked
  on every tick, on the live perception; the skills' hold guards are re-checked on every tick
  by the skills themselves.  The *choice of branch* is made once per step, on a snapshot of
  the settled perceived state: a running action passes through transitional states (the
  human holds the ring half-way through a handover) that must not pre-empt it.  That is why
  the dispatch selector has memory and the state tests read the snapshot, not the world.
- **Every known state, not only the greedy path.**  The policy's Q-table knows every state a
  teacher ever taught; each gets its branch.  When the human takes another taught path, the
  next step simply dispatches on the new state.
- **Failures fall through to teaching.**  When an action fails (a guard fails, a grasp
  misses) its branch fails, the memory selector tries the remaining branches, whose state
  tests fail on the snapshot, and reaches ``teach``.  So does a snapshot without a branch.
  ``teach`` hands the deviation to a :class:`Recovery` (the runner's: a teaching session),
  and a newly taught step is spliced in as a branch at its sorted place
  (:meth:`PolicyTree.splice`), between ticks, so the spliced tree is the tree that the
  updated policy compiles to.
- **Patience in sim time.**  Each action runs under :class:`SimTimeLimit`: a partner who does
  nothing for longer than ``action_limit_s`` [s] of simulated time fails the action, which
  goes to teaching (py_trees' own ``Timeout`` uses the wall clock).
- **Deterministic.**  Branches are sorted by state key and every name derives from state
  keys and action ids: the same policy gives the same tree, so its dumps are golden files.

Snapshot.  The tree's snapshot is its own blackboard entry (a :class:`Snapshot` object shared
by ``perceive state`` and the state tests, one per tree), so that two trees in one process
never read each other's state, as py_trees' global blackboard would let them.

Behaviours get the world through ``setup(world=...)`` and the recovery through
``setup(recovery=...)``; without a recovery ``teach`` fails, and the run with it.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import py_trees
from py_trees.common import Status

from knowledge.errors import Diagnostic, InputError, PolicyError
from knowledge.learning import Profile
from knowledge.model import Model
from knowledge.proposals import Action, Engine, engine_for
from knowledge.recipe import Recipe
from knowledge.state import ProcessState
from skills.behaviours import UsesWorld, skill_tree
from skills.execution import failure_message
from skills.world import Perceived
from trees.deviation import Deviation, Recovery, Resolution

__all__ = ["ACTION_LIMIT_S", "SETTLE_S", "CompileError", "Deviation", "FinalReached", "Perceive", "PolicyTree",
           "Recovery", "Resolution", "SimTimeLimit", "Snapshot", "StateIs", "Teach", "compile_actions",
           "compile_policy", "compile_recipe"]

#: Default patience of an action [s of simulated time]: longer, and it fails (then: teaching).
ACTION_LIMIT_S = 60.0
#: Longest wait for perception to report a known state before a step gives up [s].
SETTLE_S = 5.0


@dataclass
class Snapshot:
    """The settled perceived state, taken once per step by ``perceive state``."""

    state: ProcessState | None = None
    taken_s: float = 0.0


class CompileError(PolicyError):
    """A policy that cannot be compiled against its model (a greedy action that is not
    feasible in its state)."""


class FinalReached(UsesWorld, py_trees.behaviour.Behaviour):
    """Condition: the live perceived state is final (the model's final state, or a state the
    policy marks final)."""

    def __init__(self, model: Model, finals: set[str], name: str = "final state reached?"):
        super().__init__(name)
        self.model = model
        self.finals = finals
        #: ``is_final`` by the state's objects (a function of them alone), asked every tick.
        self._final: dict[tuple[tuple[str, str], ...], bool] = {}

    def dump_kind(self) -> str:
        return "Condition"

    def update(self) -> Status:
        world = self.world
        seen = world.perceive()
        if not seen.known:
            self.feedback_message = "no: perception has not settled"
            return Status.FAILURE
        state = world.state()
        final = self._final.get(state.objects)
        if final is None:
            final = self._final[state.objects] = state.is_final(self.model)
        if final or state.key in self.finals:
            self.feedback_message = "yes"
            return Status.SUCCESS
        self.feedback_message = "no"
        return Status.FAILURE


class Settling:
    """How long perception has reported an unknown state, for behaviours that wait for it to
    settle: RUNNING within :data:`SETTLE_S` of the first unknown report, FAILURE after."""

    def __init__(self) -> None:
        self.since: float | None = None

    def reset(self) -> None:
        self.since = None

    def wait(self, seen: Perceived, now_s: float) -> tuple[Status, str]:
        """The status and feedback message for an unknown ``seen`` at ``now_s`` [s]."""
        if self.since is None:
            self.since = now_s
        why = "; ".join(seen.reasons) or "unknown state"
        if now_s - self.since > SETTLE_S:
            return Status.FAILURE, f"perception has not settled within {SETTLE_S:g} s: {why}"
        return Status.RUNNING, f"waiting for perception to settle: {why}"


class Perceive(UsesWorld, py_trees.behaviour.Behaviour):
    """Snapshots the settled perceived state (objects and the agents' previous actions);
    RUNNING while perception reports an unknown state, FAILURE after :data:`SETTLE_S`."""

    def __init__(self, snapshot: Snapshot, name: str = "perceive state"):
        super().__init__(name)
        self.snapshot = snapshot
        self.settling = Settling()

    def dump_kind(self) -> str:
        return "Action"

    def dump_attributes(self) -> dict[str, str]:
        return {"settle_s": repr(SETTLE_S)}

    def initialise(self) -> None:
        self.settling.reset()
        self.snapshot.state = None

    def update(self) -> Status:
        world = self.world
        seen = world.perceive()
        if seen.known:
            self.snapshot.state = world.state()
            self.snapshot.taken_s = world.sim_time_s
            self.feedback_message = self.snapshot.state.key
            return Status.SUCCESS
        status, self.feedback_message = self.settling.wait(seen, world.sim_time_s)
        return status


class StateIs(UsesWorld, py_trees.behaviour.Behaviour):
    """Condition: the step's snapshot is this state."""

    def __init__(self, key: str, snapshot: Snapshot):
        super().__init__(f"state {key}?")
        self.key = key
        self.snapshot = snapshot

    def dump_kind(self) -> str:
        return "Condition"

    def dump_attributes(self) -> dict[str, str]:
        return {"state": self.key}

    def update(self) -> Status:
        if self.snapshot.state is not None and self.snapshot.state.key == self.key:
            self.feedback_message = "yes"
            return Status.SUCCESS
        self.feedback_message = "no"
        return Status.FAILURE


class SimTimeLimit(UsesWorld, py_trees.decorators.Decorator):
    """Fails (halting its child) when the child has been running for more than ``limit_s``
    [s] of simulated time; otherwise passes the child's status through."""

    def __init__(self, child: py_trees.behaviour.Behaviour, limit_s: float, name: str | None = None):
        super().__init__(name or f"within {limit_s:g} s", child)
        self.limit_s = limit_s
        self._started: float | None = None

    def dump_attributes(self) -> dict[str, str]:
        return {"limit_s": repr(self.limit_s)}

    def initialise(self) -> None:
        self._started = None

    def update(self) -> Status:
        now = self.world.sim_time_s
        if self._started is None:
            self._started = now
        status = self.decorated.status
        if status == Status.RUNNING and now - self._started > self.limit_s:
            self.feedback_message = f"still running after {self.limit_s:g} s"
            return Status.FAILURE  # Decorator.stop halts the running child
        self.feedback_message = self.decorated.feedback_message
        return status


class Teach(UsesWorld, py_trees.behaviour.Behaviour):
    """The teaching subtree's leaf: describes the deviation (which branch failed, or that the
    snapshot has no branch), waits for a settled perceived state, and hands both to the
    :class:`Recovery`.  A taught step is spliced into the tree; the step then succeeds and the
    tree carries on.  Without a recovery, or when the recovery gives up: FAILURE."""

    def __init__(self, tree: PolicyTree, name: str = "teach"):
        super().__init__(name)
        self.tree = tree
        self.snapshot = tree.snapshot
        self.recovery: Recovery | None = None
        self._failed: tuple[str, str, str] | None = None
        self.settling = Settling()

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        self.recovery = kwargs.get("recovery")

    def dump_kind(self) -> str:
        return "Action"

    def initialise(self) -> None:
        # Read on entry: the failed branch's status is reset on the next tick.
        self._failed = self.tree.failed_branch()
        self.settling.reset()

    def noticed_s(self) -> float | None:
        """When the deviation was noticed, if before teaching starts (see :class:`Deviation`)."""
        return None

    def update(self) -> Status:
        world = self.world
        seen = world.perceive()
        if not seen.known:
            status, _ = self.settling.wait(seen, world.sim_time_s)
            self.feedback_message = ("cannot teach: perception has not settled" if status == Status.FAILURE
                                     else "waiting for perception to settle")
            return status
        state = world.state()
        known = state.key in self.tree.branches
        if self._failed is not None:
            from_state, action, message = self._failed
            deviation = Deviation("action-failed", state, known, world.sim_time_s, from_state, action, message,
                                  self.noticed_s())
        else:
            snap = self.snapshot.state
            deviation = Deviation("unknown-state", state, known, world.sim_time_s,
                                  snap.key if snap else None, None,
                                  "the policy has no step for this state", self.noticed_s())
        if self.recovery is None:
            self.feedback_message = f"{deviation.kind}: {deviation.message}; no teacher to ask"
            return Status.FAILURE
        resolution = self.recovery.handle(deviation)
        if not resolution.ok:
            self.feedback_message = resolution.message
            return Status.FAILURE
        for key, action_id in resolution.taught:
            self.tree.splice(key, action_id)
        self.tree.finals.update(resolution.finals)
        self.feedback_message = f"{resolution.how}: {resolution.message}".rstrip(": ")
        return Status.SUCCESS


class PolicyTree(py_trees.composites.Selector):
    """The root of a compiled policy (a Selector without memory; see the module docstring).

    ``branches`` maps each state key to its branch under :attr:`dispatch`; ``finals`` holds
    the states the policy marks final; :meth:`splice` adds or replaces a branch while the tree
    runs (applied at the start of the next tick); :attr:`version` counts the splices applied.
    """

    def __init__(self, model: Model, profile: Profile, *, action_limit_s: float = ACTION_LIMIT_S,
                 engine: Engine | None = None):
        super().__init__(f"{model.name} policy of {profile.teacher}", memory=False)
        self.model = model
        self.engine = engine or engine_for(model)
        self.action_limit_s = action_limit_s
        self.snapshot = Snapshot()
        self.finals: set[str] = set(profile.final)
        self.branches: dict[str, py_trees.composites.Sequence] = {}
        self.actions: dict[str, str] = {}  #: state key -> action id of its branch
        self.version = 0
        self._pending: list[tuple[str, str]] = []
        self._setup: dict[str, Any] = {}
        self.teach = Teach(self)
        self.dispatch = py_trees.composites.Selector("dispatch", memory=True, children=[self.teach])
        self.perceive = Perceive(self.snapshot)
        step = py_trees.composites.Sequence("perceive and act", memory=True,
                                            children=[self.perceive, self.dispatch])
        self.add_children([FinalReached(model, self.finals),
                           py_trees.decorators.Repeat("next step", step, num_success=-1)])

    # -- building ----------------------------------------------------------------------------

    def branch(self, key: str, action_id: str) -> py_trees.composites.Sequence:
        """The branch of state ``key``: its state test, then ``action_id``'s skill subtree
        under the time limit.  Raises :class:`CompileError` if the action is not feasible."""
        state = ProcessState.from_key(key)
        try:
            action = self.engine.action(state, action_id, argument="policy")
        except InputError as error:
            raise CompileError([Diagnostic(
                "policy", 0, 0, "infeasible-action",
                f"state {key}: the policy's best action cannot be compiled: {error.diagnostics[0].message}",
            )]) from None
        return self.branch_of(key, state, action)

    def branch_of(self, key: str, state: ProcessState, action: Action) -> py_trees.composites.Sequence:
        limited = SimTimeLimit(skill_tree(self.model, state, action), self.action_limit_s)
        return py_trees.composites.Sequence(f"from {key}", memory=True,
                                            children=[StateIs(key, self.snapshot), limited])

    def _place(self, key: str, branch: py_trees.composites.Sequence) -> str:
        old = self.branches.get(key)
        self.branches[key] = branch
        if old is not None:
            self.dispatch.replace_child(old, branch)
            return "replaced"
        index = sorted(self.branches).index(key)
        self.dispatch.insert_child(branch, index)
        return "inserted"

    # -- running -----------------------------------------------------------------------------

    def setup(self, **kwargs: Any) -> None:
        """Keeps the set-up arguments for the branches spliced in later."""
        self._setup = dict(kwargs)

    def splice(self, key: str, action_id: str) -> str:
        """Schedule a branch from state ``key`` to ``action_id`` (replacing the state's branch,
        if any) for the next tick; returns ``"inserted"``, ``"replaced"`` or ``"unchanged"``.
        The branch is built now, so a step that cannot be compiled raises here."""
        if self.actions.get(key) == action_id and not any(k == key for k, _ in self._pending):
            return "unchanged"
        self.branch(key, action_id)  # checks that it compiles
        how = "replaced" if key in self.branches or any(k == key for k, _ in self._pending) else "inserted"
        self._pending.append((key, action_id))
        return how

    def apply_splices(self) -> None:
        """Apply the scheduled splices now (the tree does it at the start of each tick)."""
        pending, self._pending = self._pending, []
        for key, action_id in pending:
            branch = self.branch(key, action_id)
            if self._setup:
                for node in branch.iterate():
                    node.setup(**self._setup)
            self._place(key, branch)
            self.actions[key] = action_id
            self.version += 1

    def tick(self) -> Iterator[py_trees.behaviour.Behaviour]:
        if self._pending:
            self.apply_splices()
        yield from super().tick()

    def failed_branch(self) -> tuple[str, str, str] | None:
        """(state key, action id, why) of the branch whose action failed in this round."""
        for key, branch in self.branches.items():
            limited = branch.children[1]
            if limited.status == Status.FAILURE:
                return key, self.actions[key], failure_message(limited)
        return None


def compile_policy(model: Model, profile: Profile, *, action_limit_s: float = ACTION_LIMIT_S,
                   concurrent: bool = False) -> PolicyTree:
    """The reactive tree of ``profile`` on ``model`` (see the module docstring): one branch per
    state with a greedy action, sorted by state key.  Raises :class:`CompileError` when a
    greedy action is not feasible in its state (a policy from another model version).  With
    ``concurrent`` the same branches go into one lane per agent
    (:func:`trees.concurrent.compile_policy_lanes`)."""
    if concurrent:
        from trees.concurrent import compile_policy_lanes

        return compile_policy_lanes(model, profile, action_limit_s=action_limit_s)
    return fill_branches(PolicyTree(model, profile, action_limit_s=action_limit_s), profile)


PolicyTreeT = TypeVar("PolicyTreeT", bound="PolicyTree")


def fill_branches(tree: PolicyTreeT, profile: Profile) -> PolicyTreeT:
    """Give ``tree`` one branch per state of ``profile`` with a greedy action (final states
    have none), in the order of the state keys; returns ``tree``."""
    for key in sorted(profile.q):
        action_id = profile.greedy(key)
        if action_id is None or key in tree.finals:
            continue
        tree._place(key, tree.branch(key, action_id))
        tree.actions[key] = action_id
    return tree


def compile_recipe(recipe: Recipe, *, concurrent: bool = False) -> py_trees.composites.Composite:
    """A Sequence (memory) of the recipe's skill subtrees, each built from the state that the
    previous steps lead to.  A recipe is fixed: a failed step fails the tree (no teaching).
    With ``concurrent``, one lane per agent (:func:`trees.concurrent.compile_recipe_lanes`)."""
    if concurrent:
        from trees.concurrent import compile_recipe_lanes

        return compile_recipe_lanes(recipe)
    return compile_actions(recipe.model, recipe.actions, f"recipe {recipe.name}")


def compile_actions(model: Model, actions: Sequence[Action], name: str,
                    start: ProcessState | None = None) -> py_trees.composites.Sequence:
    engine = engine_for(model)
    state = start or ProcessState.initial(model)
    children: list[py_trees.behaviour.Behaviour] = []
    for action in actions:
        children.append(skill_tree(model, state, action))
        state = engine.apply(state, action)
    return py_trees.composites.Sequence(name, memory=True, children=children)
