"""The person's steps in the simulated world: each atomic step of the model as commands of the
simulated human (:mod:`skills.human`), the deviations that change them, and real-human mode
(the person confirms each step, the simulated human follows)."""

from __future__ import annotations

from typing import Any

import numpy as np

from knowledge.state import HELD
from skills.human import Drop, Insert, Pick, Place, Receive, Retreat, Wait
from skills.simworld.parts import HUMAN_STEP_TIMEOUT_S, PERSON_FAILED, CellParts, _HumanJob
from skills.world import FAILED, SUCCEEDED, Job


class HumanSteps(CellParts):
    """The person's side of :class:`skills.simworld.world.SimWorld`."""

    def _start_human(self, job: Job) -> None:
        step = job.step
        h = _HumanJob(job, deadline_s=self.sim_time_s + HUMAN_STEP_TIMEOUT_S)
        human = self.human
        if "human-idle" in self.deviations:
            self.deviations.discard("human-idle")
            human.command(Wait(4.0))
            self.deviation_log.append((self.sim_time_s, "human-idle", "the human waits 4 s"))
        if step.do == "pick":
            assert step.part is not None
            body = self._body_of(step.part, step.source)
            if "human-other-part" in self.deviations:
                others = [n for n in self.cell.part_ids if n != body and self.parts.root(n) == n
                          and self._holder_of(n) is None and self._human_may("pick", n)]
                if others:
                    self.deviations.discard("human-other-part")
                    body = others[0]
                    self.deviation_log.append((self.sim_time_s, "human-other-part",
                                               f"the human takes {body} instead of {step.part}"))
            h.command = Pick(body, self._hand(near=self.cell.part_position(body)))
            if body != self._body_of(step.part, step.source):
                # the other part is not what the process needs next: held by the body, not
                # with the arm stretched over the table where the robot goes on working
                h.commands.append(Retreat(h.command.hand))
        elif step.do == "place":
            assert step.at is not None and step.part is not None
            body = self._body_of(step.part, f"held:{step.agent}")
            surface = step.at
            spot = self._slot(surface, step.part, agent_type="human")
            hand = self._hand(body)
            h.command = Place((float(spot[0]), float(spot[1]), float(spot[2])), hand, surface)
            h.commands.append(Retreat(hand))  # the empty hand withdraws from the shared fixture
            if "unknown-state" in self.deviations:
                extra = self._unasked_move(body, spot, freed=hand)
                if extra:
                    self.deviations.discard("unknown-state")
                    h.commands.extend(extra)
                    h.track = extra[-2]  # the step ends once the unasked move is done
        elif step.do == "insert":
            assert step.onto is not None and step.part is not None
            onto = self.parts.root(self._body_of(step.onto, step.onto_place))
            compound = self.model.compounds[self.model.combine[(step.part, step.onto)]]
            body = self._body_of(step.part, f"held:{step.agent}")
            hand = self._hand(body)
            ox, oy, oz = (float(v) for v in compound.offset)
            shared = bool(step.onto_place and step.onto_place.startswith(HELD))
            h.command = Insert(onto, (ox, oy, oz), hand, hold_on=shared)
            if not shared:
                h.commands.append(Retreat(hand))
        elif step.do == "receive":
            assert step.part is not None
            body = self._grasp_body(step.part) if step.giver in self.robot_agents else self._body_of(step.part, None)
            bottom, _ = self.parts.pose(body)
            pos = np.asarray(bottom) + np.array([0.0, 0.0, 0.5 * self.cell.part_types[body].size[2]])
            hand = self._hand(near=pos)
            h.command = Receive((float(pos[0]), float(pos[1]), float(pos[2])), hand, part=self.parts.root(body))
            h.done_when = lambda: any(self.parts.root(p) == self.parts.root(body) for p in self.human.held.values())
        elif step.do == "release":
            hand = next(iter(self.human.held), "right")
            h.command = Drop(hand)
            h.commands.append(Retreat(hand))
        elif step.do == "hold" and step.part is not None and self.human.held:
            # Holding a part means keeping it close to the body, out of the robot's way
            # (a part held over the table would stop the robot working beside it).
            held = [hand for hand, p in self.human.held.items()
                    if self.cell.part_types[p].name in self.model.components(step.part)]
            h.command = Retreat(held[0]) if held else None
        elif step.do in ("hold", "idle", "move_to"):
            h.command = None
        else:
            job.finish(FAILED, self.sim_time_s, f"the simulated human has no skill for {step.do}")
            return
        if h.command is None:
            job.finish(SUCCEEDED, self.sim_time_s)
            return
        if self.confirm is not None:  # the person acts first; the simulated human follows
            h.waiting = f"{step.agent}: {step.name[len(step.agent):].strip()}"
            self._humans.append(h)
            return
        human.command(h.command, *h.commands)
        self._humans.append(h)

    def _unasked_move(self, busy: str, reserved: np.ndarray, freed: str) -> list[Any]:
        """Commands for a move nobody asked for: another free part the human may handle, to
        another surface (the ``unknown-state`` deviation)."""
        for name in sorted(self.cell.part_ids):
            if name == busy or self.parts.root(name) != name or self._holder_of(name) is not None:
                continue
            if not (self._human_may("pick", name) and self._human_may("place", name)):
                continue
            here = self.perceive()
            kind = self.cell.part_types[name].name
            where = next((p for t, p in here.objects if t == kind), None)
            others = [s for s in self.model.surfaces if s != where]
            if not others:
                continue
            spot = self._slot(others[0], kind, reserved=[reserved], agent_type="human")
            # the hand nearest the part among the free ones and ``freed`` (empty by then)
            layout = self.human.layout
            hands = [h for h in ("right", "left") if h not in self.human.held or h == freed]
            hand = min(hands, key=lambda h: float(np.linalg.norm(self.cell.part_position(name) - layout.shoulder(h))))
            self.deviation_log.append((self.sim_time_s, "unknown-state",
                                       f"the human also moves {kind} to {others[0]}, unasked"))
            return [Pick(name, hand), Place((float(spot[0]), float(spot[1]), float(spot[2])), hand, others[0]),
                    Retreat(hand)]
        return []

    def _ask_person(self) -> None:
        """Real-human mode: poll the person about the first human step that waits (one at a
        time, in order).  On True the simulated human carries the step out, so that the cell
        stays in step with what the person did; on False the step fails."""
        h = next((h for h in self._humans if h.waiting is not None and not h.job.done), None)
        if h is None or self.confirm is None or h.waiting is None:
            return
        answer = self.confirm(h.waiting)
        if answer is None:
            return
        h.waiting = None
        if answer:
            h.deadline_s = self.sim_time_s + HUMAN_STEP_TIMEOUT_S
            self.human.command(h.command, *h.commands)
        else:
            h.job.finish(FAILED, self.sim_time_s, PERSON_FAILED)

    def _poll_humans(self) -> None:
        self._ask_person()
        results = {id(r.command): r for r in self.human.results}
        for h in self._humans:
            if h.job.done or h.waiting is not None:
                continue
            result = results.get(id(h.track if h.track is not None else h.command))
            if result is not None and result.status != "succeeded":
                h.job.finish(FAILED, self.sim_time_s, result.reason)
            elif h.done_when is not None and h.done_when():
                h.job.finish(SUCCEEDED, self.sim_time_s)
            elif result is not None and h.done_when is None:
                h.job.finish(SUCCEEDED, self.sim_time_s)
            elif self.sim_time_s > h.deadline_s:
                h.job.finish(FAILED, self.sim_time_s, f"the human did not finish within {HUMAN_STEP_TIMEOUT_S:.0f} s")
        self._humans = [h for h in self._humans if not h.job.done]


__all__ = ["HumanSteps"]
