"""The world that skills act in: a protocol with two implementations.

A skill never steps the world: it starts *jobs* (one atomic step by one agent) and reads the
perceived world; the runner advances the world by one period after every tick of the tree
(:meth:`World.step`).  So the robot and the human act side by side, in simulated time.

- :class:`SymbolicWorld` carries out each step at once on the symbolic state, with the
  engine's semantics (one period per step): trees can be built, run and checked without a
  simulator (the differential tests of the compiler run on it).
- :class:`skills.simworld.SimWorld` carries them out in the pybullet cell with the UR10 and
  the simulated human, and perceives the result through :mod:`skills.perception`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

from knowledge.model import Model
from knowledge.proposals import Action
from knowledge.state import ProcessState
from skills.spec import StepSpec

RUNNING = "running"
SUCCEEDED = "succeeded"
FAILED = "failed"
STOPPED = "stopped"


@dataclass(frozen=True)
class Perceived:
    """What the world looks like now: objects as (type, place), or unknown (with reasons)."""

    objects: tuple[tuple[str, str], ...]
    known: bool = True
    reasons: tuple[str, ...] = ()

    def state(self, last: Mapping[str, str]) -> ProcessState:
        return ProcessState.make(self.objects, last)


@dataclass
class Job:
    """One atomic step being carried out by one agent."""

    step: StepSpec
    status: str = RUNNING
    message: str = ""
    started_s: float = 0.0
    finished_s: float | None = None
    reports: list[Any] = field(default_factory=list)  #: one per executed robot trajectory
    stop_requested: bool = False

    @property
    def done(self) -> bool:
        return self.status != RUNNING

    def finish(self, status: str, now_s: float, message: str = "") -> None:
        self.status = status
        self.message = message
        self.finished_s = now_s


class World(Protocol):
    model: Model
    period_s: float
    last: dict[str, str]  #: each agent's previous action (for prerequisites)

    @property
    def sim_time_s(self) -> float: ...

    def perceive(self) -> Perceived: ...

    def start(self, step: StepSpec) -> Job: ...

    def stop(self, job: Job) -> None: ...

    def step(self) -> None: ...

    def record(self, action: Action) -> None: ...

    def state(self) -> ProcessState: ...


class SymbolicWorld:
    """The process state itself as the world: each job ends at the next :meth:`step`,
    applying its step's effect if the step's objects are where it expects them.

    ``period_s`` is the symbolic duration of one step (default 1 s) so that logs and reports
    read in the same units as the simulator's.
    """

    def __init__(self, model: Model, state: ProcessState | None = None, period_s: float = 1.0):
        self.model = model
        start = state or ProcessState.initial(model)
        self.objects: Counter[tuple[str, str]] = Counter(start.objects)
        self.last: dict[str, str] = dict(start.last)
        self.sim_time_s = 0.0
        self.period_s = period_s
        self.jobs: list[Job] = []
        self.started: list[StepSpec] = []  #: every step started, in order

    def perceive(self) -> Perceived:
        return Perceived(tuple(sorted(self.objects.elements())))

    def state(self) -> ProcessState:
        return self.perceive().state(self.last)

    def start(self, step: StepSpec) -> Job:
        job = Job(step, started_s=self.sim_time_s)
        self.jobs.append(job)
        self.started.append(step)
        return job

    def stop(self, job: Job) -> None:
        if not job.done:
            job.finish(STOPPED, self.sim_time_s, "stopped")

    def record(self, action: Action) -> None:
        for agent in action.agents:
            self.last[agent] = action.name

    def step(self) -> None:
        self.sim_time_s += self.period_s
        for job in self.jobs:
            if job.done:
                continue
            before = Counter(job.step.before.objects)
            after = Counter(job.step.after.objects)
            removed, added = before - after, after - before
            if any(self.objects[k] < n for k, n in removed.items()):
                job.finish(FAILED, self.sim_time_s, "the objects are not where the step expects them")
                continue
            self.objects -= removed
            self.objects += added
            job.finish(SUCCEEDED, self.sim_time_s)
        self.jobs = [j for j in self.jobs if not j.done]
