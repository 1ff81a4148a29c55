"""Recipes: hand-authored processes, a list of basic and collaborative actions with their
parameters, checked against a model when they are loaded.

::

    kind: recipe
    version: 1
    name: heater-by-hand
    model: heater                 # an embedded model's name, or a path relative to this file
    steps:
      - pick_and_place: {agent: human, part: base, target: fixture}
      - pick_and_insert: {agent: robot, part: heater, target: base}
      - handover_and_insert: {giver: robot, taker: human, part: ring, target: heater+base}

Each step names an action class of the model and binds its roles (``agent`` for a basic
action, the role names for a collaborative one), its ``part`` and its ``target``.  Loading
checks every name (with "did you mean ...?") and then that each step is feasible in the state
that the previous steps lead to, from the model's initial state: a recipe that cannot run is
rejected before anything moves, with the line of the offending step.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from knowledge.errors import RecipeError, did_you_mean, one_of
from knowledge.model import OBJECT_NAME_RE, SELF_ROLE, Model, load_model
from knowledge.proposals import Action, engine_for
from knowledge.schema import (
    INVALID,
    Ctx,
    Field,
    LDict,
    ListOf,
    LStr,
    MapOf,
    Name,
    Number,
    Record,
    Text,
    join,
)
from knowledge.state import ProcessState
from knowledge.yamlio import Mark, YNode, load_file

FORMAT_VERSION = 1

#: Every code a recipe can be refused with, and what it means (docs/recipe-fields.md).
RECIPE_CODES: dict[str, str] = {
    "file-not-found": "the file (or the model file it names) cannot be read",
    "not-a-file": "a folder, device or pipe was given instead of a file",
    "too-large": "the file is larger than 4 MiB, or has more than 200,000 nodes (aliases expanded)",
    "too-deep": "the document nests deeper than 64 levels",
    "yaml-syntax": "not YAML (or not UTF-8, or a control character); more than one document",
    "duplicate-key": "a key appears twice in one mapping",
    "wrong-kind": "the file is another kind of file (its `kind:` is not `recipe`)",
    "wrong-type": "a value of the wrong type (e.g. a list where a mapping belongs)",
    "bad-value": "a value out of range or of the wrong form (e.g. a step with two actions)",
    "unknown-key": "a key the recipe or the step does not take (with did-you-mean)",
    "missing-key": "a required key is missing",
    "bad-version": "a format version this program does not read",
    "unknown-skill": "a step names no basic or collaborative action class of the model",
    "dangling-reference": "a name the model does not know: model, agent, part or place (with did-you-mean)",
    "infeasible-step": "a step cannot run in the state the steps before it lead to (the engine's reason, "
                       "or roles the other way round)",
    "not-final": "the steps end in a state that is not the model's final state",
}

_STEP = MapOf(MapOf(Name("name", OBJECT_NAME_RE), key=Name("parameter")), key=Name("action class name"),
              min_len=1, max_len=1, too_many="a step is one action: write each as its own `- ACTION: {...}`")

RECIPE_SCHEMA = Record({
    "kind": Field(Name("file kind", choices=("recipe",)), required=True, doc="always `recipe`"),
    "version": Field(Number(integer=True, minimum=1),
                     required=True, doc=f"format version ({FORMAT_VERSION})"),
    "name": Field(Name("recipe name"), required=True, doc="the recipe's name"),
    "title": Field(Text(), doc="a one-line title"),
    "description": Field(Text(), doc="free text"),
    "model": Field(Text(), required=True, doc="embedded model name, or a model file path relative to the recipe"),
    "steps": Field(ListOf(_STEP, min_len=1), required=True,
                   doc="the actions in order: `- ACTION: {agent|ROLE: AGENT, part: OBJECT, target: OBJECT|LOCATION}`"),
}, what="recipe")


@dataclass(frozen=True)
class RecipeStep:
    action: Action
    line: int


@dataclass(frozen=True)
class Recipe:
    name: str
    title: str
    source: str
    model: Model
    steps: tuple[RecipeStep, ...]
    final: ProcessState  #: the state the steps lead to

    @property
    def actions(self) -> tuple[Action, ...]:
        return tuple(s.action for s in self.steps)


def load_recipe(path: str | os.PathLike[str]) -> Recipe:
    """Load a recipe and check it against its model; raises :class:`RecipeError`."""
    root, diagnostics, display = load_file(path)
    if root is None:
        raise RecipeError(diagnostics)
    ctx = Ctx(display, list(diagnostics))
    kind = root.get("kind") if root.kind == "map" else None
    if kind is not None and kind.kind == "scalar" and kind.raw and kind.raw != "recipe":
        ctx.error(kind.mark, "wrong-kind", "kind",
                  f"this is a '{kind.raw}' file, not a recipe (kind: recipe); `cobot validate` checks any kind")
        raise RecipeError(ctx.diagnostics)
    doc = RECIPE_SCHEMA.check(root, "", ctx)
    if doc is INVALID or ctx.diagnostics:
        _name_valid_steps(root, Path(path), ctx)
        raise RecipeError(sorted(ctx.diagnostics, key=lambda d: (d.line, d.column)))
    if doc["version"] != FORMAT_VERSION:
        node = root.get("version")
        assert node is not None
        ctx.error(node.mark, "bad-version", "version",
                  f"format version {doc['version']} is not supported; this program reads version {FORMAT_VERSION}")
        raise RecipeError(ctx.diagnostics)
    model_node = root.get("model")
    assert model_node is not None
    model = _load_model_of(str(doc["model"]), Path(path), ctx, model_node.mark)
    steps = _check_steps(model, doc["steps"], ctx)
    if ctx.diagnostics:
        raise RecipeError(ctx.diagnostics)
    state = ProcessState.initial(model)
    engine = engine_for(model)
    for step in steps:
        state = engine.apply(state, step.action)
    if not state.is_final(model):
        ctx.error(root.mark, "not-final", "steps",
                  f"the steps end in state {state.key}, which is not the model's final state")
        raise RecipeError(ctx.diagnostics)
    return Recipe(str(doc["name"]), doc.get("title", ""), display, model, tuple(steps), state)


def _name_valid_steps(root: YNode, recipe_path: Path, ctx: Ctx) -> None:
    """After schema errors: the naming mistakes of the steps that are well formed, so that one
    run reports them all (when the model can be found; its own errors are for its file)."""
    from knowledge.errors import InputError

    model_node = root.get("model") if root.kind == "map" else None
    steps_node = root.get("steps") if root.kind == "map" else None
    if model_node is None or model_node.kind != "scalar" or not isinstance(model_node.value, str):
        return
    if steps_node is None or steps_node.kind != "seq":
        return
    try:
        model = _load_model_of(model_node.value, recipe_path, Ctx(ctx.file, []), model_node.mark)
    except InputError:
        return
    for i, node in enumerate(steps_node.items):
        step = _STEP.check(node, join("steps", i), Ctx(ctx.file, []))
        if step is not INVALID:
            _name_step(model, i, step, ctx)


def _load_model_of(ref: str, recipe_path: Path, ctx: Ctx, mark: object) -> Model:
    from knowledge.errors import InputError

    candidate = recipe_path.parent / ref
    try:
        return load_model(candidate if candidate.suffix in (".yaml", ".yml") else ref)
    except InputError as error:
        # A bad model is reported as it is; an unknown name at the recipe's `model:` line.
        if error.codes == ["unknown-model"]:
            from knowledge.yamlio import Mark
            assert isinstance(mark, Mark)
            ctx.error(mark, "dangling-reference", "model", error.diagnostics[0].message)
            raise RecipeError(ctx.diagnostics) from None
        raise


def _check_steps(model: Model, steps: list[LDict], ctx: Ctx) -> list[RecipeStep]:
    """The steps as actions.  Every naming mistake of every step is reported (did you mean
    ...?); then the steps are played from the initial state, and the first that cannot run
    is reported (the ones after it depend on the state it would have left)."""
    named = [_name_step(model, i, step, ctx) for i, step in enumerate(steps)]
    if ctx.diagnostics:
        return []
    engine = engine_for(model)
    state = ProcessState.initial(model)
    out: list[RecipeStep] = []
    for i, found in enumerate(named):
        assert found is not None
        aid, name, name_mark, roles = found
        path = join(join("steps", i), name)
        proposal = engine.propose(state)
        matches = [a for a in proposal.actions if a.id.split("@")[0] == aid or _strip_sources(a.id) == aid]
        if not matches:
            ctx.error(name_mark, "infeasible-step", path,
                      f"step {i + 1} ({aid}) cannot run after the steps before it: "
                      f"{_why_not(model, engine, state, aid, name, roles)} (state {state.key})")
            return out
        action = matches[0]
        out.append(RecipeStep(action, name_mark.line))
        state = engine.apply(state, action)
    return out


def _name_step(model: Model, i: int, step: LDict, ctx: Ctx) -> tuple[str, str, Mark, dict[str, str]] | None:
    """Check the names of one step; returns (action id, class, mark of the class, roles) or
    None after reporting what is wrong."""
    path = join("steps", i)
    ((name, params),) = step.items()
    name_mark = step.key_marks[name]
    cls = model.composite.get(name)
    if cls is None:
        level = model.atomic.get(name)
        hint = (" (an atomic action; recipes list basic and collaborative ones)" if level is not None
                else did_you_mean(name, model.composite))
        ctx.error(name_mark, "unknown-skill", join(path, name),
                  f"no skill named '{name}'; expected one of {one_of(model.composite)}{hint}")
        return None
    before = len(ctx.diagnostics)
    expected = ["agent" if r == SELF_ROLE else r for r in cls.role_names] + ["part"]
    if cls.target is not None:
        expected.append("target")
    missing = [key for key in expected if key not in params]
    for key in params:
        if key not in expected:
            # A misspelt key most likely stands for one that is missing.
            hint = did_you_mean(key, missing) or (f"; did you mean '{missing[0]}'?" if len(missing) == 1 else "")
            ctx.error(params.key_marks[key], "unknown-key", join(join(path, name), key),
                      f"'{name}' takes {', '.join(expected)}; '{key}' is not one of them"
                      + (hint or did_you_mean(key, expected)))
    for key in missing:
        ctx.error(step.mark, "missing-key", join(join(path, name), key), f"'{name}' needs '{key}'")
    roles: dict[str, str] = {}
    for role in cls.role_names:
        agent: LStr | None = params.get("agent" if role == SELF_ROLE else role)
        if agent is None:
            continue
        if agent not in model.agents:
            ctx.error(agent.mark, "dangling-reference", agent.path,
                      f"no agent named '{agent}'; expected one of {one_of(model.agents)}" + did_you_mean(agent, model.agents))
        roles[role] = str(agent)
    part: LStr | None = params.get("part")
    if part is not None and part not in model.objects:
        ctx.error(part.mark, "dangling-reference", part.path,
                  f"no part or compound named '{part}'; expected one of {one_of(model.objects)}"
                  + did_you_mean(part, model.objects))
    target: LStr | None = params.get("target")
    places = tuple(model.objects) + tuple(model.locations)
    if target is not None and target not in places:
        ctx.error(target.mark, "dangling-reference", target.path,
                  f"no object or location named '{target}'; expected one of {one_of(places)}"
                  + did_you_mean(target, places))
    if len(ctx.diagnostics) > before or part is None:
        return None
    aid = "+".join(roles[r] for r in cls.role_names) + f":{name}:{part}" + (f":{target}" if target else "")
    return aid, name, name_mark, roles


def _why_not(model: Model, engine: object, state: ProcessState, aid: str, name: str, roles: dict[str, str]) -> str:
    """Why ``aid`` is not proposed in ``state``: the engine's rejection, or (for an id the
    engine does not generate at all) what is wrong with the roles."""
    from knowledge.proposals import Engine

    assert isinstance(engine, Engine)
    rejected = {r.id: r for r in engine.propose(state, explain=True).rejected}
    why = rejected.get(aid)
    if why is not None:
        return f"{why.reason}: {why.detail}"
    cls = model.composite[name]
    if len(roles) > 1:
        names = list(roles)
        swapped = "+".join(reversed([roles[r] for r in names])) + aid[aid.index(":"):]
        if swapped in rejected or any(a.id.split("@")[0] == swapped for a in engine.propose(state).actions):
            return (f"the roles are the other way round: write {names[0]}: {roles[names[1]]}, "
                    f"{names[1]}: {roles[names[0]]}")
    types = {r: t for r, t in cls.roles}
    for role, agent in roles.items():
        want = types.get(role)
        if want is not None and model.agents[agent].type != want:
            return f"{role} must be an agent of type {want}; {agent} is a {model.agents[agent].type}"
    return "the model has no such action (no agent, part and target of these kinds)"


def _strip_sources(action_id: str) -> str:
    return ":".join(part.split("@")[0] for part in action_id.split(":"))
