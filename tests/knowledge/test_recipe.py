"""Recipes: the shipped heater recipe, and each way a recipe can be wrong."""

from __future__ import annotations

from pathlib import Path

import pytest

from knowledge.errors import RecipeError
from knowledge.recipe import load_recipe

ROOT = Path(__file__).resolve().parents[2]
HEATER = (ROOT / "recipes" / "heater.yaml").read_text()


def test_shipped_heater_recipe_reaches_the_final_state() -> None:
    recipe = load_recipe(ROOT / "recipes" / "heater.yaml")
    assert [a.id for a in recipe.actions] == [
        "human:pick_and_place:base:fixture",
        "robot:pick_and_insert:heater:base",
        "robot:pick_and_hold:ring",
        "robot+human:handover_and_insert:ring:heater+base",
        "human:pick_and_insert:tray:heater+base+ring",
    ]
    assert recipe.final.is_final(recipe.model)
    assert {a.level for a in recipe.actions} == {"basic", "collaborative"}


def errors_of(tmp_path: Path, text: str) -> list[str]:
    path = tmp_path / "r.yaml"
    path.write_text(text)
    with pytest.raises(RecipeError) as info:
        load_recipe(path)
    return [str(d).replace(str(path), "r.yaml") for d in info.value.diagnostics]


@pytest.mark.parametrize(("old", "new", "expected"), [
    ("pick_and_insert: {agent: robot, part: heater", "pick_and_insrt: {agent: robot, part: heater",
     "r.yaml:11:5: unknown-skill: steps[1].pick_and_insrt: no skill named 'pick_and_insrt'; expected one of "
     "handover_and_insert, handover_and_place, insert_held, mount, pick_and_hold, pick_and_insert, pick_and_mount, "
     "pick_and_place, place_held; did you mean 'pick_and_insert'?"),
    ("{agent: robot, part: heater, target: base}", "{agnt: robot, part: heater, target: base}",
     "r.yaml:11:23: unknown-key: steps[1].pick_and_insert.agnt: 'pick_and_insert' takes agent, part, target; "
     "'agnt' is not one of them; did you mean 'agent'?"),
    ("{agent: robot, part: heater, target: base}", "{agent: robt, part: heater, target: base}",
     "r.yaml:11:30: dangling-reference: steps[1].pick_and_insert.agent: no agent named 'robt'; expected one of "
     "human, robot; did you mean 'robot'?"),
    ("part: ring, target: heater+base}", "part: tray, target: heater+base}",
     "r.yaml:13:5: infeasible-step: steps[3].handover_and_insert: step 4 "
     "(robot+human:handover_and_insert:tray:heater+base) cannot run after the steps before it: combine: tray onto "
     "heater+base makes no compound (state heater+base@fixture,ring@held:robot,tray@table|human=pick_and_place,"
     "robot=pick_and_hold)"),
    ("model: heater", "model: heatr",
     "r.yaml:8:8: dangling-reference: model: no embedded model named 'heatr' and no such file; embedded models: "
     "heater; did you mean 'heater'?"),
    ("  - pick_and_insert: {agent: human, part: tray, target: heater+base+ring}\n", "",
     "r.yaml:4:1: not-final: steps: the steps end in state heater+base+ring@fixture,tray@table|"
     "human=handover_and_insert,robot=handover_and_insert, which is not the model's final state"),
    ("kind: recipe", "kind: recipe\nkind: recipe",
     "r.yaml:5:1: duplicate-key: key 'kind' appears twice in this mapping (first at line 4); "
     "YAML would silently keep only the last one"),
])
def test_recipe_errors(tmp_path: Path, old: str, new: str, expected: str) -> None:
    assert old in HEATER
    assert errors_of(tmp_path, HEATER.replace(old, new, 1))[0] == expected


def test_every_naming_mistake_is_reported_at_its_column(tmp_path: Path) -> None:
    text = (HEATER.replace("part: base, target: fixture", "part: bse, target: fixtur")
            .replace("taker: human", "reciever: human")
            .replace("{agent: human, part: tray", "{agent: humn, part: tray"))
    found = errors_of(tmp_path, text)
    assert [d.split(": ")[1] for d in found] == [
        "dangling-reference", "dangling-reference", "unknown-key", "missing-key", "dangling-reference"]
    assert found[0].startswith("r.yaml:10:42: ") and found[0].endswith(
        "no part or compound named 'bse'; expected one of base, heater, heater+base, "
        "heater+base+ring, heater+base+ring+tray, ring, tray; did you mean 'base'?")
    assert found[1].startswith("r.yaml:10:55: ") and found[1].endswith("did you mean 'fixture'?")
    assert found[2].endswith("'reciever' is not one of them; did you mean 'taker'?")
    assert found[4].endswith("no agent named 'humn'; expected one of human, robot; did you mean 'human'?")


def test_schema_errors_and_naming_mistakes_in_one_run(tmp_path: Path) -> None:
    """A recipe with a schema error (a list as title, a step with a list value) still gets the
    naming mistakes of its well-formed steps, all sorted by line."""
    text = (HEATER.replace("title: Heater unit, hand-authored (basic and collaborative skills)", "title: [1, 2]")
            .replace("part: base, target: fixture", "part: bse, target: fixture")
            .replace("  - pick_and_hold: {agent: robot, part: ring}", "  - pick_and_hold: {agent: robot, part: [ring]}")
            .replace("{agent: human, part: tray", "{agent: humn, part: tray"))
    found = errors_of(tmp_path, text)
    assert [d.split(": ")[1] for d in found] == ["wrong-type", "dangling-reference", "wrong-type", "dangling-reference"]
    assert found[1].startswith("r.yaml:10:42: ") and found[1].endswith("did you mean 'base'?")
    assert found[3].endswith("no agent named 'humn'; expected one of human, robot; did you mean 'human'?")
    lines = [int(d.split(":")[1]) for d in found]
    assert lines == sorted(lines) and lines[0] == 7


def test_a_step_with_two_actions(tmp_path: Path) -> None:
    text = HEATER.replace("  - pick_and_hold: {agent: robot, part: ring}",
                          "  - {pick_and_hold: {agent: robot, part: ring}, pick_and_place: {agent: robot, part: ring}}")
    assert errors_of(tmp_path, text) == [
        "r.yaml:12:49: bad-value: steps[2]: expected at most 1 entry, found 2 (pick_and_hold, pick_and_place); "
        "a step is one action: write each as its own `- ACTION: {...}`"]


def test_swapped_roles_are_named(tmp_path: Path) -> None:
    text = HEATER.replace("giver: robot, taker: human", "giver: human, taker: robot")
    assert errors_of(tmp_path, text)[0].split("cannot run after the steps before it: ")[1].startswith(
        "the roles are the other way round: write giver: robot, taker: human (state ")
