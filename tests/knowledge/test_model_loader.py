"""Every loader error code, with its exact message, on small variations of a valid model."""

from __future__ import annotations

import pytest

from knowledge.errors import ModelError, UsageError
from knowledge.model import embedded_models, load_model, load_model_text

VALID = """\
kind: model
version: 1
name: tiny
agents:
  human: {type: human}
  robot: {type: robot}
locations:
  table: {kind: surface}
  home: {kind: pose}
parts:
  base: {size: [0.2, 0.2, 0.03], mass: 0.8}
  peg: {size: [0.05, 0.05, 0.1], mass: 0.1}
compounds:
  peg+base: {insert: peg, onto: base}
capabilities:
  human: [pick, insert, idle]
  robot: [pick, insert, idle]
affordances:
  base: {human: [pick, insert]}
  peg: {robot: [pick, insert], human: [pick, insert]}
actions:
  pick: {level: atomic, acts_on: part}
  insert: {level: atomic, acts_on: part, target: part}
  idle: {level: atomic}
  pick_and_insert:
    level: basic
    target: object
    after: [idle, pick_and_insert]
    steps:
      - {do: pick, part: part}
      - {do: insert, part: part, onto: target}
initial:
  objects: {table: [base, peg]}
final:
  objects: {any: [peg+base]}
"""


def errors(text: str) -> list[str]:
    with pytest.raises(ModelError) as info:
        load_model_text(text, "m.yaml")
    return [str(d) for d in info.value.diagnostics]


def variant(old: str, new: str) -> str:
    assert old in VALID, old
    return VALID.replace(old, new, 1)


def test_valid_text_loads() -> None:
    model = load_model_text(VALID, "m.yaml")
    assert model.objects == ("base", "peg", "peg+base")
    assert model.combine == {("peg", "base"): "peg+base"}
    assert model.initial_last == {"human": "idle", "robot": "idle"}


CASES = [
    ("yaml-syntax", "version: 1\n", "version: 1\n  oops: [\n",
     "m.yaml:3:7: yaml-syntax: mapping values are not allowed here"),
    ("duplicate-key", "name: tiny\n", "name: tiny\nname: other\n",
     "m.yaml:4:1: duplicate-key: key 'name' appears twice in this mapping (first at line 3); "
     "YAML would silently keep only the last one"),
    ("unknown-key", "mass: 0.8}", "mass: 0.8, colour: [1, 0, 0, 1]}",
     "m.yaml:11:45: unknown-key: parts.base.colour: unknown key 'colour' in a part type; expected one of "
     "color, doc, mass, mesh, size; did you mean 'color'?"),
    ("wrong-type", "mass: 0.8}", "mass: heavy}",
     "m.yaml:11:40: wrong-type: parts.base.mass: expected a number, found the text 'heavy'"),
    ("missing-key", "name: tiny\n", "",
     "m.yaml:1:1: missing-key: name: the model needs a key 'name' (model name)"),
    ("bad-value", "mass: 0.8}", "mass: -2}",
     "m.yaml:11:40: bad-value: parts.base.mass: expected a number > 0, found -2"),
    ("bad-name", "  peg: {size", "  peg 1: {size",
     "m.yaml:12:3: bad-name: parts.peg 1: 'peg 1' is not a valid object name: use letters, digits, '_' and '-', "
     "starting with a letter ('+' joins part names in a compound)"),
    ("yaml11-ambiguity", "  human: {type: human}", "  human: {type: no}",
     "m.yaml:5:17: yaml11-ambiguity: agents.human.type: 'no' is read by YAML 1.1 as the boolean false; "
     "expected an agent type: quote it (\"no\") if the text is meant"),
    ("yaml11-number", "version: 1\n", "version: 1:30\n",
     "m.yaml:2:10: yaml11-ambiguity: version: '1:30' is read by YAML 1.1 as the number 90; expected an integer"),
    ("dangling-reference", "{insert: peg, onto: base}", "{insert: peg, onto: bse}",
     "m.yaml:14:33: dangling-reference: compounds.peg+base.onto: no object named 'bse'; expected one of base, "
     "peg, peg+base; did you mean 'base'?"),
    ("compound-cycle", "  peg+base: {insert: peg, onto: base}\n",
     "  peg+base: {insert: peg, onto: base}\n  x: {insert: peg, onto: y}\n  y: {insert: peg, onto: x}\n",
     "m.yaml:15:3: compound-cycle: compounds.x: compounds are made from each other in a cycle: x -> y -> x"),
    ("self-cycle", "  peg+base: {insert: peg, onto: base}\n",
     "  peg+base: {insert: peg, onto: base}\n  loop: {insert: loop, onto: base}\n",
     "m.yaml:15:3: compound-cycle: compounds.loop: 'loop' is made from itself"),
    ("duplicate-name", "  home: {kind: pose}\n", "  home: {kind: pose}\n  peg: {kind: surface}\n",
     "m.yaml:10:3: duplicate-name: locations.peg: 'peg' is already an object name"),
    ("duplicate-in-list", "human: [pick, insert, idle]", "human: [pick, insert, pick, idle]",
     "m.yaml:16:25: duplicate-name: capabilities.human[2]: 'pick' is listed twice (first as item 0)"),
    ("inconsistent", "human: [pick, insert, idle]", "human: [pick, insert, idle, pick_and_insert]",
     "m.yaml:16:31: inconsistent: capabilities.human[3]: 'pick_and_insert' is a basic action; capabilities list "
     "atomic action classes (basic and collaborative ones follow from their steps)"),
    ("wrong-kind", "kind: model", "kind: recipe",
     "m.yaml:1:7: wrong-kind: kind: this is a 'recipe' file, not a model; `cobot validate` checks any kind"),
    ("bad-version", "version: 1\n", "version: 7\n",
     "m.yaml:2:10: bad-version: version: format version 7 is not supported; this program reads version 1"),
    ("unknown-step-action", "      - {do: pick, part: part}", "      - {do: grab, part: part}",
     "m.yaml:30:14: dangling-reference: actions.pick_and_insert.steps[0].do: no atomic action class named 'grab'; "
     "expected one of idle, insert, pick"),
    ("dangling-prerequisite", "after: [idle, pick_and_insert]", "after: [idle, pick_and_insrt]",
     "m.yaml:28:19: dangling-reference: actions.pick_and_insert.after[1]: no action class or group named "
     "'pick_and_insrt'; expected one of idle, insert, pick, pick_and_insert; did you mean 'pick_and_insert'?"),
]


@pytest.mark.parametrize(("label", "old", "new", "expected"), CASES, ids=[c[0] for c in CASES])
def test_error_message(label: str, old: str, new: str, expected: str) -> None:
    assert errors(variant(old, new))[0] == expected


def test_all_errors_of_a_file_are_reported_in_line_order() -> None:
    text = variant("mass: 0.8}", "mass: -1}").replace("mass: 0.1}", "mass: nothing}")
    found = errors(text)
    assert [d.split(":")[1] for d in found] == ["11", "12"]


def test_too_deep_and_alias_bomb() -> None:
    deep = "kind: model\nx: " + "[" * 300 + "]" * 300 + "\n"
    assert errors(deep)[0].startswith("m.yaml:") and "too-deep" in errors(deep)[0]
    bomb = "a: &a [" + ",".join(['"x"'] * 20) + "]\n"
    for name, prev in zip("bcdef", "abcde", strict=True):
        bomb += f"{name}: &{name} [" + ",".join([f"*{prev}"] * 20) + "]\n"
    assert "too-large" in errors(bomb)[0]


def test_empty_file() -> None:
    assert errors("") == ["m.yaml:1:1: wrong-type: the file is empty; expected a mapping"]


def test_embedded_models_load_by_name_and_path() -> None:
    assert "heater" in embedded_models()
    by_name = load_model("heater")
    assert load_model(by_name.source).name == "heater"


def test_unknown_model_name() -> None:
    with pytest.raises(UsageError) as info:
        load_model("heatr")
    assert str(info.value) == ("heatr: unknown-model: no embedded model named 'heatr' and no such file; "
                               "embedded models: heater; did you mean 'heater'?")


def test_missing_file() -> None:
    with pytest.raises(ModelError) as info:
        load_model("/nonexistent/model.yaml")
    assert str(info.value) == "/nonexistent/model.yaml:1:1: file-not-found: cannot read the file: No such file or directory"


KIND_CASES = [
    ("pick-of-held", "    target: object\n", "    part: {held_by: self}\n    target: object\n",
     "m.yaml:31:20: inconsistent: actions.pick_and_insert.steps[0].part: a 'pick' step takes an object lying on a "
     "surface; 'part' is what role 'self' holds (a step takes it over with `receive`)"),
    ("insert-onto-location", "    target: object\n", "    target: location\n",
     "m.yaml:31:34: inconsistent: actions.pick_and_insert.steps[1].onto: a 'insert' step goes onto an object; the "
     "action's target is a location"),
    ("insert-onto-own-hand", "    target: object\n", "    target: {held_by: self}\n",
     "m.yaml:31:34: inconsistent: actions.pick_and_insert.steps[1].onto: role 'self' inserts onto 'target', which it "
     "holds itself; an insert goes onto an object on a surface or in another role's hand"),
    # Where the object is after the earlier steps counts, not only how the parameter is declared.
    ("insert-onto-what-it-picked", "      - {do: pick, part: part}\n", "      - {do: pick, part: target}\n",
     "m.yaml:31:34: inconsistent: actions.pick_and_insert.steps[1].onto: role 'self' inserts onto 'target', which it "
     "holds itself; an insert goes onto an object on a surface or in another role's hand"),
    ("one-hand-two-objects", "    target: object\n", "    part: {held_by: self}\n    target: {held_by: self}\n",
     "m.yaml:28:5: inconsistent: actions.pick_and_insert.target: part and target are both what role 'self' holds, "
     "but a hand holds one object"),
]


@pytest.mark.parametrize(("label", "old", "new", "expected"), KIND_CASES, ids=[c[0] for c in KIND_CASES])
def test_parameter_kinds_fit_the_steps(label: str, old: str, new: str, expected: str) -> None:
    """Models the engine could not run (it would fail an assertion or make parts) are refused."""
    assert expected in errors(variant(old, new))
