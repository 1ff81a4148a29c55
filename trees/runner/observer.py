"""Watching the world: the atomic jobs of each agent, perceived states, trajectories and the
world's own deviation notes, turned into log records."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from knowledge.model import Model
from knowledge.proposals import Action
from knowledge.state import ProcessState
from skills.spec import StepSpec
from skills.world import Job, Perceived, World
from trees.runner.log import RunLog, log_time


@dataclass
class JobRecord:
    """One atomic step of one agent, from its start to its finish [s]."""

    agent: str
    agent_type: str
    step: str
    action: str | None
    start_s: float
    end_s: float | None = None
    status: str = "running"
    spec: StepSpec | None = dataclasses.field(default=None, repr=False, compare=False)  #: the step carried out


def _plain(value: Any) -> Any:
    """A world event as JSON data (dataclasses as dicts, tuples as lists, numbers as floats)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _plain(dataclasses.asdict(value))
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, bool | str) or value is None:
        return value
    if isinstance(value, int | float):
        return log_time(value) if isinstance(value, float) else value
    try:
        return log_time(float(value))
    except (TypeError, ValueError):
        return str(value)


TRAJECTORY_FIELDS = ("start_s", "end_s", "duration_s", "planned_duration_s", "peak_velocity_ratio",
                     "peak_acceleration_ratio", "peak_tool_speed", "min_separation", "human_in_zone",
                     "safety", "allowed_duration_s")


class Observer:
    """Turns what the world does into records: jobs, perceived states, trajectories, the
    world's deviation notes."""

    def __init__(self, world: World, log: RunLog):
        self.world = world
        self.log = log
        self.jobs: list[JobRecord] = []
        self._running: list[tuple[Job, JobRecord]] = []
        self._specs: dict[int, str] = {}  # id(StepSpec) -> action id (tree actions)
        self.teaching_action: str | None = None
        self._perceived: tuple[bool, str | None] | None = None
        self._reports = 0
        self._notes = 0

    def actions_of(self, specs: Mapping[int, str]) -> None:
        self._specs = dict(specs)

    def job_started(self, job: Job) -> None:
        step = job.step
        action = self._specs.get(id(step), self.teaching_action)
        record = JobRecord(step.agent, step.agent_type, step.name, action, job.started_s, spec=step)
        self.jobs.append(record)
        self._running.append((job, record))
        self.log.emit("job-started", job.started_s, agent=step.agent, step=step.name, action=action)

    def check(self) -> None:
        """Finished jobs, perceived state, new trajectory reports and world notes."""
        still = []
        for job, record in self._running:
            if job.done:
                record.end_s = job.finished_s if job.finished_s is not None else self.world.sim_time_s
                record.status = job.status
                self.log.emit("job-finished", record.end_s, agent=record.agent, step=record.step,
                              action=record.action, status=job.status, message=job.message,
                              start=log_time(record.start_s))
            else:
                still.append((job, record))
        self._running = still
        now = self.world.sim_time_s
        seen = self.world.perceive()
        key = seen.state(self.world.last).key if seen.known else None
        if self._perceived != (seen.known, key):
            self._perceived = (seen.known, key)
            self.log.emit("perceived", now, known=seen.known, state=key, reasons=list(seen.reasons))
        reports = getattr(self.world, "reports", None) or []
        for report in reports[self._reports:]:
            fields = {name: _plain(getattr(report, name, None)) for name in TRAJECTORY_FIELDS}
            cap = getattr(report, "tool_speed_cap", None)
            if cap is not None:  # planned at a forecast of the speed safety allows
                fields["tool_speed_cap"] = _plain(cap)
            self.log.emit("trajectory", now, action=self._current_robot_action(), **fields)
        self._reports = len(reports)
        notes = getattr(self.world, "deviation_log", None) or []
        for note in notes[self._notes:]:
            at, kind, detail = note
            self.log.emit("injected", at, kind=kind, detail=detail)
        self._notes = len(notes)

    def _current_robot_action(self) -> str | None:
        for record in reversed(self.jobs):
            if record.agent_type == "robot":
                return record.action
        return None

    def close_jobs(self, now: float) -> None:
        for _job, record in self._running:
            record.end_s, record.status = now, "unfinished"
        self._running = []


class ObservedWorld:
    """The world as the tree sees it: every call passes through; starting a job and stepping
    the world are reported to the :class:`Observer`."""

    def __init__(self, world: World, observer: Observer):
        self.inner = world
        self.observer = observer

    @property
    def model(self) -> Model:
        return self.inner.model

    @property
    def sim_time_s(self) -> float:
        return self.inner.sim_time_s

    @property
    def period_s(self) -> float:
        return self.inner.period_s

    @property
    def last(self) -> dict[str, str]:
        return self.inner.last

    def perceive(self) -> Perceived:
        return self.inner.perceive()

    def state(self) -> ProcessState:
        return self.inner.state()

    def start(self, step: StepSpec) -> Job:
        job = self.inner.start(step)
        self.observer.job_started(job)
        return job

    def stop(self, job: Job) -> None:
        self.inner.stop(job)

    def record(self, action: Action) -> None:
        self.inner.record(action)

    def step(self) -> None:
        self.inner.step()
        self.observer.check()

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

