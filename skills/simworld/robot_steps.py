"""The robot's steps in the simulated world: each atomic step of the model as a motion of the
cell (:mod:`skills.cell`), one control period per ``yield``; a mount onto a part the person
holds waits until the person presents it."""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import numpy as np

from knowledge.state import HELD
from skills.cell import CONTROL_PERIOD_S, ExecutionReport, PickPlaceResult
from skills.human import Present
from skills.simworld.parts import HUMAN_STEP_TIMEOUT_S, CellParts, _RobotJob
from skills.spec import StepSpec
from skills.world import FAILED, SUCCEEDED


class RobotSteps(CellParts):
    """The robot's side of :class:`skills.simworld.world.SimWorld`."""

    def _at_rest(self) -> bool:
        _, dq = self.cell.joint_state()
        return float(np.abs(dq).max()) < 1e-3

    def _finish_robot(self, robot: _RobotJob, result: Any) -> None:
        self._robot = None
        if isinstance(result, PickPlaceResult):
            self.reports.extend(result.reports)
            robot.job.reports.extend(result.reports)
            if not result.ok:
                robot.job.finish(FAILED, self.sim_time_s, result.reason)
                return
        elif isinstance(result, ExecutionReport):
            self.reports.append(result)
            robot.job.reports.append(result)
        robot.job.finish(SUCCEEDED, self.sim_time_s)

    def _robot_steps(self, step: StepSpec) -> Generator[None, None, Any]:
        cell = self.cell
        if step.do == "pick":
            assert step.part is not None
            body = self._grasp_body(step.part)
            believed = cell.part_position(body)  # where perception saw it when the step began
            if "grasp-fail" in self.deviations:
                self.deviations.discard("grasp-fail")
                cell.set_part_position(body, believed + np.array([0.0, -0.25, 0.0]))
                self.deviation_log.append((self.sim_time_s, "grasp-fail", f"{step.part} slid 0.25 m"))
            return (yield from cell.pick_steps(body, at=believed))
        if step.do == "hold":
            if cell.held_part is None:
                return PickPlaceResult(False, step.part or "", "the gripper holds nothing", None)
            return (yield from cell.hold_steps(0.1))
        if step.do in ("place", "insert"):
            held = cell.held_part
            if held is None:
                return PickPlaceResult(False, step.part or "", "the gripper holds nothing", None)
            root = self.parts.root(held)
            # Where the held body's bottom goes, from where the held object's root must go.
            delta = cell.part_position(held) - cell.part_position(root)
            if step.do == "place":
                assert step.at is not None
                goal = self._slot(step.at, step.part or "") + delta
                return (yield from cell.place_steps(goal))
            assert step.onto is not None
            onto_body = self._body_of(step.onto, step.onto_place)
            onto_root = self.parts.root(onto_body)
            compound = self.model.compounds[self.model.combine[(str(step.part), step.onto)]]
            goal = cell.part_position(onto_root) + np.asarray(compound.offset) + delta
            held_by_other = step.onto_place is not None and step.onto_place.startswith(HELD)
            if held_by_other and self._holder_of(onto_root) == self.human.name and self.present_at is not None:
                presented = yield from self._presented(onto_root)
                if not presented.ok:
                    return presented
                goal = cell.part_position(onto_root) + np.asarray(compound.offset) + delta
            carried = yield from cell.carry_to_steps(goal)
            if not carried.ok:
                return carried
            if held_by_other:
                # Onto a part another agent holds: join and keep holding (both hold it now).
                self.parts.attach(root, onto_root)
                self.human.share(onto_root)
                return carried
            released = yield from cell.release_steps()
            self.parts.attach(root, onto_root)
            return PickPlaceResult(True, carried.part, "", None, carried.reports + released.reports)
        if step.do == "release":
            return (yield from cell.release_steps())
        if step.do == "move_to":
            assert step.at is not None
            loc = self.model.locations[step.at]
            if loc.position is None:
                from skills.cell.cell import HOME_Q
                return (yield from cell.move_joints_steps(np.array(HOME_Q)))
            return (yield from cell.move_through_steps([np.array(loc.position, dtype=float)]))
        if step.do == "idle":
            return (yield from cell.hold_steps(0.1))
        return PickPlaceResult(False, step.part or "", f"the robot has no skill for {step.do}", None)

    def _presented(self, part: str) -> Generator[None, None, PickPlaceResult]:
        """The person brings ``part`` (held) to the layout's presentation point, the robot
        holding still meanwhile; the result fails if the person cannot."""
        assert self.present_at is not None
        hand = self._hand(part)
        command = Present(self.present_at, hand)
        self.human.command(command)
        deadline = self.sim_time_s + HUMAN_STEP_TIMEOUT_S
        while True:
            result = next((r for r in self.human.results if r.command is command), None)
            if result is not None:
                ok = result.status == "succeeded"
                return PickPlaceResult(ok, part, "" if ok else f"the person could not present {part}: {result.reason}",
                                       None)
            if self.sim_time_s > deadline:
                return PickPlaceResult(False, part, f"the person did not present {part} within "
                                       f"{HUMAN_STEP_TIMEOUT_S:.0f} s", None)
            yield from self.cell.hold_steps(CONTROL_PERIOD_S)


__all__ = ["RobotSteps"]
