"""Concurrent dispatch: a compiled policy (or recipe) with one lane per agent.

Teaching is one choice at a time; the run is not.  :func:`compile_policy_lanes` gives every
agent a lane, and every state the policy knows a branch in the lane of its action's first
agent (the robot leads its collaborative actions)::

    [o] heater policy of anna                     ConcurrentPolicyTree (Selector, no memory)
        --> final state reached?                  FinalReached: perceived, every tick
        /_/ agents                                Parallel (success on all; a lane fails: it fails)
            -^- human lane                        Repeat (forever)
                {-} human: perceive and act       Sequence (memory)
                    --> human: next step          LaneNext: when may this agent start what?
                    {o} human: dispatch           Selector (memory)
                        {-} from S1 ...           the human's branches, sorted by state key
                        --> human: teach          LaneTeach
            -^- robot lane ...

``next step`` of an idle agent looks at the *projected* state: the perceived state when no
action runs, otherwise the state that the running actions lead to (a state the policy was
taught in: teaching ran one action at a time, and the taught sequence is what the run
follows).  When that state's taught action is led by this agent, its agents are all free and
its first step conflicts with nothing still running (:mod:`knowledge.independence`), the step
is dispatched on it; otherwise the lane waits for the others.  Inside the action each step
waits while an earlier action still takes or changes what it needs
(:mod:`trees.schedule`), so the robot picks the heater while the person still seats the base.
A state without a branch, with nothing running, goes to the lane's teaching.

Deviations: a lane whose action failed (or that finds no branch) reaches its ``teach``; it
first stops every lane from starting anything, lets the other agent's running action
**finish** (an action waiting for the failed one fails with it, without moving), and then
teaches from the settled state as the sequential tree does; the taught step is spliced into
the lane of its first agent.  An idle lane also watches the world while the other agent's
action runs: a change that no running step explains (:meth:`Schedule.unexplained`, seen on two
ticks) is noticed then, stops every lane from starting anything and goes to teaching the same
way once the running action has finished.
"""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import ParallelPolicy, Status

from knowledge.independence import first_blocked_step
from knowledge.learning import Profile
from knowledge.model import Model
from knowledge.proposals import Action, Engine, engine_for
from knowledge.state import ProcessState
from skills.behaviours import UsesWorld
from skills.execution import failure_message
from trees.compiler import (
    ACTION_LIMIT_S,
    SETTLE_S,
    FinalReached,
    PolicyTree,
    Settling,
    SimTimeLimit,
    Snapshot,
    StateIs,
    Teach,
    fill_branches,
)
from trees.lower_ranked import ChosenIs, LaneSnapshot, lengthens, lower_ranked
from trees.recipe_lanes import compile_recipe_lanes
from trees.recognise import explain
from trees.schedule import FAILED, Schedule, ScheduledAction, scheduled_skill_tree


class LaneNext(UsesWorld, py_trees.behaviour.Behaviour):
    """Decides when this lane's agent may start which branch (see the module docstring):
    SUCCESS with the lane's snapshot set to the projected state, or RUNNING while it waits;
    FAILURE when perception does not settle within :data:`SETTLE_S`."""

    def __init__(self, tree: ConcurrentPolicyTree, agent: str, snapshot: LaneSnapshot):
        super().__init__(f"{agent}: next step")
        self.tree = tree
        self.agent = agent
        self.snapshot = snapshot
        self.settling = Settling()
        #: the verdicts of :func:`trees.lower_ranked.lengthens`, by tree version, state,
        #: choice and running steps
        self._lengthened: dict[tuple[Any, ...], str] = {}

    def _lengthens(self, state: ProcessState, choice: str, running: list[Any]) -> str:
        memo = (self.tree.version, state.key, choice, tuple((e.n, tuple(sorted(e.done))) for e in running))
        if memo not in self._lengthened:
            self._lengthened[memo] = lengthens(self.tree, state, choice, running)
        return self._lengthened[memo]

    def dump_kind(self) -> str:
        return "Action"

    def dump_attributes(self) -> dict[str, str]:
        return {"agent": self.agent, "settle_s": repr(SETTLE_S)}

    def initialise(self) -> None:
        self.settling.reset()
        self.snapshot.state = None
        self.snapshot.choice = None
        self._unasked: tuple[tuple[tuple[str, str], ...], float] | None = None

    def _wait(self, why: str) -> Status:
        self.feedback_message = why
        return Status.RUNNING

    def update(self) -> Status:
        tree, world, schedule = self.tree, self.world, self.tree.schedule
        if schedule.teacher is not None:
            return self._wait(f"waiting: {schedule.teacher}'s deviation is being taught")
        busy = schedule.busy(self.agent)
        if busy is not None:
            return self._wait(f"busy in {busy.action.id}")
        running = schedule.running()
        if running:
            assert schedule.projected is not None
            state = schedule.projected
            seen = world.perceive()
            unasked = schedule.unexplained(tuple(seen.objects)) if seen.known else ()
            first = self._unasked if self._unasked is not None and self._unasked[0] == unasked else None
            self._unasked = first or ((unasked, world.sim_time_s) if unasked else None)
            if unasked and first is not None and first[1] < world.sim_time_s:
                # Nobody was asked for this change, and it stays (a failing step's change is
                # its lane's to deal with once the failure is seen): from now on no lane
                # starts anything; this lane's teaching waits for the running actions to
                # finish, then teaches.
                tree.noticed = first[1]
                schedule.teacher = self.agent
                self.snapshot.state = None
                self.snapshot.taken_s = world.sim_time_s
                self.feedback_message = "unasked change: " + ", ".join(f"{t}@{p}" for t, p in unasked)
                return Status.SUCCESS
        else:
            seen = world.perceive()
            if not seen.known:
                status, self.feedback_message = self.settling.wait(seen, world.sim_time_s)
                return status
            state = world.state()
            schedule.projected = schedule.base = state
        if state.key in tree.finals or state.is_final(tree.model):
            return self._wait("the final state is near")
        branch = tree.branches.get(state.key)
        if branch is None:
            if running:
                return self._wait(f"waiting for {running[0].action.id} (no branch after it)")
        else:
            why = self._cannot_start(branch, running)
            if why:
                # The best taught action is not this agent's to start now: the best
                # lower-ranked taught one that is, is independent of what runs and does not
                # lengthen the process (:func:`trees.lower_ranked.lengthens`), if any.
                startable = [a for a, alt in tree.alternatives.get(state.key, ())
                             if not self._cannot_start(alt, running, whole=True)]
                longer = {a: self._lengthens(state, a, running) for a in startable}
                choice = next((a for a in startable if not longer[a]), None)
                if choice is None:
                    return self._wait(why if not startable else
                                      f"{why} ({startable[0]} would lengthen the chain: {longer[startable[0]]})")
                self.snapshot.choice = choice
        self.snapshot.state = state
        self.snapshot.taken_s = world.sim_time_s
        self.feedback_message = state.key
        return Status.SUCCESS


    def _cannot_start(self, branch: py_trees.composites.Sequence, running: list[Any],
                      whole: bool = False) -> str:
        """Why this lane cannot start ``branch`` now ("" when it can): another agent leads
        it, one of its agents is busy, or its first step (``whole``: any of its steps) needs
        what a running action still takes or changes."""
        tree, schedule = self.tree, self.tree.schedule
        scheduled = tree.scheduled(branch)
        action = scheduled.spec.action
        if action.agents[0] != self.agent:
            return f"waiting: {action.agents[0]} leads {action.id}"
        partner = next((e for a in action.agents if (e := schedule.busy(a)) is not None), None)
        if partner is not None:
            return f"waiting for {partner.action.id} to free its agents"
        steps = scheduled.steps if whole else scheduled.steps[:1]
        if first_blocked_step(steps, (e.left() for e in running)) is not None:
            return f"waiting: {action.id} needs what {running[0].action.id} uses"
        return ""


class LaneTeach(Teach):
    """A lane's teaching leaf: stops the other lanes from starting anything, waits until no
    action runs any more (the other agent's action finishes), then teaches as :class:`Teach`."""

    def __init__(self, tree: ConcurrentPolicyTree, agent: str, snapshot: Snapshot):
        super().__init__(tree, f"{agent}: teach")
        self.agent = agent
        self.snapshot = snapshot

    def initialise(self) -> None:
        tree = self.tree
        assert isinstance(tree, ConcurrentPolicyTree)
        self._failed = tree.failed_branch(self.agent)
        self.settling.reset()

    def update(self) -> Status:
        tree = self.tree
        assert isinstance(tree, ConcurrentPolicyTree)
        schedule = tree.schedule
        if schedule.teacher not in (None, self.agent):
            self.feedback_message = f"waiting: {schedule.teacher}'s deviation is being taught"
            return Status.RUNNING
        schedule.teacher = self.agent
        running = schedule.running()
        if running:
            self.feedback_message = f"waiting for {running[0].action.id} to finish before teaching"
            return Status.RUNNING
        if any(e.status == FAILED for e in schedule.entries):
            self._recognise()
        status = super().update()
        store = getattr(self.recovery, "store", None)
        if status == Status.SUCCESS and store is not None:
            tree.refresh_alternatives(store.load())  # the taught step may re-rank a state's actions
        if status != Status.RUNNING:
            self._release()
        return status

    def _recognise(self) -> None:
        """Bring the agents' previous actions in line with what the failed round did.

        Actions that ran side by side may each have done part of their work (the robot picked
        the heater while the person took the ring instead of the base).  The world recognises
        one unexplained action at a time; here the settled objects are explained from the
        state the round started in by at most one feasible action per agent, pairwise
        independent (the first such set in id order), and each is recorded as its agents'
        previous action, so that teaching starts from a state the model can go on from."""
        tree = self.tree
        assert isinstance(tree, ConcurrentPolicyTree)
        base, world = tree.schedule.base, self.world
        seen = world.perceive()
        if base is None or not seen.known or tuple(seen.objects) == base.objects:
            return
        found = explain(tree.engine, base, tuple(seen.objects))
        for action in found or ():
            world.record(action)
            tree.recognised.append(action.id)

    def noticed_s(self) -> float | None:
        tree = self.tree
        assert isinstance(tree, ConcurrentPolicyTree)
        return tree.noticed

    def _release(self) -> None:
        tree = self.tree
        assert isinstance(tree, ConcurrentPolicyTree)
        if tree.schedule.teacher == self.agent:
            tree.noticed = None
            tree.schedule.teacher = None
            tree.schedule.projected = None
            tree.schedule.retire()

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            self._release()


class ConcurrentPolicyTree(PolicyTree):
    """A compiled policy that dispatches per agent (see the module docstring).  It keeps the
    interface of :class:`PolicyTree`: ``branches``, ``actions``, ``finals``, :meth:`splice`,
    ``version``; ``lanes`` maps each agent to its dispatch selector."""

    def __init__(self, model: Model, profile: Profile, *, action_limit_s: float = ACTION_LIMIT_S,
                 engine: Engine | None = None):
        py_trees.composites.Selector.__init__(self, f"{model.name} policy of {profile.teacher}", memory=False)
        self.model = model
        self.engine = engine or engine_for(model)
        self.action_limit_s = action_limit_s
        self.finals: set[str] = set(profile.final)
        self.branches: dict[str, py_trees.composites.Sequence] = {}
        self.actions: dict[str, str] = {}
        self.version = 0
        self._pending: list[tuple[str, str]] = []
        self._setup: dict[str, Any] = {}
        self.schedule = Schedule()
        self.recognised: list[str] = []  #: actions recognised after failed rounds, in order
        self.noticed: float | None = None  #: when an unasked change was seen while actions ran
        self.snapshot = Snapshot()  # the first lane's, below
        self.lanes: dict[str, py_trees.composites.Selector] = {}
        self.snapshots: dict[str, LaneSnapshot] = {}
        #: state key -> its lower-ranked taught actions, best first, each with its branch
        self.alternatives: dict[str, tuple[tuple[str, py_trees.composites.Sequence], ...]] = {}
        self._ranked: dict[str, tuple[str, ...]] = {}
        self._pending_ranked: dict[str, tuple[str, ...]] | None = None
        self.teaches: list[LaneTeach] = []
        self.perceives: list[LaneNext] = []
        repeats = []
        for agent in sorted(model.agents):
            snapshot = LaneSnapshot()
            teach = LaneTeach(self, agent, snapshot)
            dispatch = py_trees.composites.Selector(f"{agent}: dispatch", memory=True, children=[teach])
            nxt = LaneNext(self, agent, snapshot)
            step = py_trees.composites.Sequence(f"{agent}: perceive and act", memory=True,
                                                children=[nxt, dispatch])
            repeats.append(py_trees.decorators.Repeat(f"{agent} lane", step, num_success=-1))
            self.lanes[agent] = dispatch
            self.snapshots[agent] = snapshot
            self.teaches.append(teach)
            self.perceives.append(nxt)
        # The sequential tree's names, for the runner: the first lane's.
        self.teach = self.teaches[0]
        self.perceive = self.perceives[0]  # type: ignore[assignment]
        self.snapshot = self.snapshots[sorted(model.agents)[0]]
        self.dispatch = self.lanes[sorted(model.agents)[0]]
        agents = py_trees.composites.Parallel("agents", policy=ParallelPolicy.SuccessOnAll(synchronise=False),
                                              children=repeats)
        self.add_children([FinalReached(model, self.finals), agents])

    @staticmethod
    def scheduled(branch: py_trees.composites.Sequence) -> ScheduledAction:
        limited = branch.children[1]
        assert isinstance(limited, SimTimeLimit)
        node = limited.decorated
        assert isinstance(node, ScheduledAction)
        return node

    def branch_of(self, key: str, state: ProcessState, action: Action) -> py_trees.composites.Sequence:
        lead = action.agents[0]
        node = scheduled_skill_tree(self.model, state, action, self.schedule)
        limited = SimTimeLimit(node, self.action_limit_s)
        return py_trees.composites.Sequence(f"from {key}", memory=True,
                                            children=[StateIs(key, self.snapshots[lead]), limited])

    def alternative_of(self, key: str, action_id: str) -> py_trees.composites.Sequence | None:
        """The branch of a lower-ranked taught action in state ``key``: the lane's choice of it
        tested, then its skill subtree under the time limit; None if it is not feasible there."""
        state = ProcessState.from_key(key)
        try:
            action = self.engine.action(state, action_id, argument="policy")
        except Exception:  # a lower-ranked entry that no longer applies is simply not offered
            return None
        node = scheduled_skill_tree(self.model, state, action, self.schedule)
        limited = SimTimeLimit(node, self.action_limit_s)
        return py_trees.composites.Sequence(
            f"from {key}, or {action_id}", memory=True,
            children=[ChosenIs(key, action_id, self.snapshots[action.agents[0]]), limited])

    def set_alternatives(self, ranked: dict[str, tuple[str, ...]]) -> None:
        """Give the tree the branches of the lower-ranked taught actions ``ranked`` (state key
        -> action ids, best first), each first in the lane of its action's first agent, in the
        order of the state keys; the states whose entry is unchanged keep their branches."""
        for key in sorted(set(self._ranked) | set(ranked)):
            if self._ranked.get(key) == ranked.get(key):
                continue
            for _, old in self.alternatives.pop(key, ()):
                self.lanes[self._lead(old)].remove_child(old)
            self._ranked.pop(key, None)
            made = tuple((a, b) for a in ranked.get(key, ()) if (b := self.alternative_of(key, a)) is not None)
            if not made:
                continue
            self._ranked[key] = ranked[key]
            self.alternatives[key] = made
            for _, branch in made:
                lead = self._lead(branch)
                ahead = [b for k in sorted(self.alternatives) for _, b in self.alternatives[k]
                         if self._lead(b) == lead]
                if self._setup:
                    for node in branch.iterate():
                        node.setup(**self._setup)
                self.lanes[lead].insert_child(branch, ahead.index(branch))

    def refresh_alternatives(self, profile: Profile) -> None:
        """After teaching: the lower-ranked actions of the updated ``profile``, applied with the
        next tick's splices."""
        self._pending_ranked = lower_ranked(profile)

    def apply_splices(self) -> None:
        super().apply_splices()
        if self._pending_ranked is not None:
            ranked, self._pending_ranked = self._pending_ranked, None
            if ranked != self._ranked:
                self.set_alternatives(ranked)
                self.version += 1

    def tick(self) -> Any:
        if self._pending_ranked is not None and not self._pending:
            self.apply_splices()
        yield from super().tick()

    def _lead(self, branch: py_trees.composites.Sequence) -> str:
        return self.scheduled(branch).spec.action.agents[0]

    def _place(self, key: str, branch: py_trees.composites.Sequence) -> str:
        old = self.branches.get(key)
        if old is not None:
            self.lanes[self._lead(old)].remove_child(old)
        self.branches[key] = branch
        lane = self._lead(branch)
        keys = sorted(k for k, b in self.branches.items() if self._lead(b) == lane)
        first = sum(1 for alts in self.alternatives.values() for _, b in alts if self._lead(b) == lane)
        self.lanes[lane].insert_child(branch, first + keys.index(key))
        return "replaced" if old is not None else "inserted"

    def failed_branch(self, agent: str | None = None) -> tuple[str, str, str] | None:
        """(state key, action id, why) of the branch (of ``agent``'s lane) that failed."""
        for key, branch in self.branches.items():
            if agent is not None and self._lead(branch) != agent:
                continue
            limited = branch.children[1]
            if limited.status == Status.FAILURE:
                return key, self.actions[key], failure_message(limited)
        for key, alts in sorted(self.alternatives.items()):
            for action_id, branch in alts:
                if agent is not None and self._lead(branch) != agent:
                    continue
                if branch.children[1].status == Status.FAILURE:
                    return key, action_id, failure_message(branch.children[1])
        return None


def compile_policy_lanes(model: Model, profile: Profile, *,
                         action_limit_s: float = ACTION_LIMIT_S) -> ConcurrentPolicyTree:
    """The per-agent tree of ``profile`` (see the module docstring); the same branches as
    :func:`trees.compiler.compile_policy`, each in the lane of its action's first agent."""
    tree = fill_branches(ConcurrentPolicyTree(model, profile, action_limit_s=action_limit_s), profile)
    tree.set_alternatives(lower_ranked(profile))
    return tree


__all__ = ["ChosenIs", "ConcurrentPolicyTree", "LaneNext", "LaneSnapshot", "LaneTeach", "compile_policy_lanes",
           "compile_recipe_lanes", "explain", "lower_ranked"]
