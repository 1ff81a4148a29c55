"""A recipe run with one lane per agent (concurrent dispatch of a fixed sequence; see
:mod:`trees.concurrent` for a policy's lanes and :mod:`trees.schedule` for the gates)."""

from __future__ import annotations

import py_trees
from py_trees.common import ParallelPolicy

from knowledge.errors import Diagnostic
from knowledge.independence import action_footprint, step_footprints
from knowledge.proposals import engine_for
from knowledge.recipe import Recipe
from knowledge.state import ProcessState
from trees.compiler import CompileError
from trees.schedule import AwaitTurn, Schedule, scheduled_skill_tree


def compile_recipe_lanes(recipe: Recipe) -> py_trees.composites.Parallel:
    """A recipe with one lane per agent: a Parallel (success when every lane succeeds, failure
    when one fails) of Sequences, each holding the actions its agent leads, in recipe order;
    every action is an entry of one schedule, so a step waits for the earlier actions it
    depends on (see :mod:`trees.schedule`)."""
    model = recipe.model
    engine = engine_for(model)
    schedule = Schedule()
    state = ProcessState.initial(model)
    lanes: dict[str, list[py_trees.behaviour.Behaviour]] = {a: [] for a in sorted(model.agents)}
    for action in recipe.actions:
        try:
            footprint = action_footprint(engine, state, action)
        except Exception as error:  # the recipe loader has checked feasibility already
            raise CompileError([Diagnostic("recipe", 0, 0, "infeasible-action", f"{action.id}: {error}")]) from None
        entry = schedule.add(action, footprint, steps=step_footprints(engine, state, action))
        lanes[action.agents[0]].extend([AwaitTurn(schedule, entry),
                                        scheduled_skill_tree(model, state, action, schedule, entry)])
        state = engine.apply(state, action)
    children = [py_trees.composites.Sequence(f"{agent} lane", memory=True, children=nodes)
                for agent, nodes in lanes.items() if nodes]
    root = py_trees.composites.Parallel(f"recipe {recipe.name}",
                                        policy=ParallelPolicy.SuccessOnAll(synchronise=True),
                                        children=children)
    root.schedule = schedule  # type: ignore[attr-defined]
    return root




__all__ = ["compile_recipe_lanes"]
