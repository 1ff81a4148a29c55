"""The validate, propose and states commands, end to end through the real command line."""

from __future__ import annotations

import json
from pathlib import Path

from knowledge.model import load_model


def test_help_of_every_command(cobot) -> None:
    out = cobot("--help")
    assert out.returncode == 0 and "propose" in out.stdout and "validate" in out.stdout
    for command in ("validate", "propose", "states"):
        sub = cobot(command, "--help")
        assert sub.returncode == 0, sub.stderr
        assert "usage: cobot " + command in sub.stdout


def test_propose_json_on_the_heater(cobot) -> None:
    out = cobot("propose", "heater", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["stages"] == {"all": 72, "capable": 33, "feasible": 13}
    assert len(data["actions"]) == 13
    first = data["actions"][0]
    assert set(first) >= {"id", "agents", "level", "part", "target"}
    reasons = {r["reason"] for r in data["rejected"]}
    assert {"capability", "affordance", "hierarchy", "prerequisite", "part", "combine"} <= reasons
    assert all(set(r) == {"id", "stage", "reason", "detail"} for r in data["rejected"])


def test_propose_after_and_menu(cobot) -> None:
    out = cobot("propose", "heater", "--after", "human:pick_and_hold:base", "--after", "robot:pick_and_hold:heater")
    assert out.returncode == 0, out.stderr
    assert "stages: all 72 -> capable 33 -> feasible 5" in out.stdout
    assert "robot+human:mount:heater:base" in out.stdout
    why = cobot("propose", "heater", "--why")
    assert "prerequisite (" in why.stdout and "robot+human:mount:heater:base: robot's previous action is idle" in why.stdout


def test_propose_bad_inputs_exit_2_without_traceback(cobot) -> None:
    out = cobot("propose", "heatr")
    assert out.returncode == 2
    assert out.stderr.strip() == ("heatr: unknown-model: no embedded model named 'heatr' and no such file; "
                                  "embedded models: heater; did you mean 'heater'?")
    out = cobot("propose", "heater", "--after", "robot+human:mount:heater:base")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert out.stderr.startswith("--after: infeasible-action: 'robot+human:mount:heater:base' is not feasible")
    out = cobot("propose", "heater", "--bogus")
    assert out.returncode == 2 and "unrecognized arguments: --bogus" in out.stderr


def test_validate(cobot, tmp_path: Path) -> None:
    good = cobot("validate", load_model("heater").source)
    assert good.returncode == 0 and good.stdout.strip().endswith(": ok")
    embedded = cobot("validate", "heater")  # an embedded model's name: its file in the package
    assert embedded.returncode == 0 and embedded.stdout.strip() == "heater: ok"
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: model\nversion: 1\nname: x\nname: y\n")
    out = cobot("validate", str(bad))
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert f"{bad}:4:1: duplicate-key: key 'name' appears twice" in out.stderr
    other = tmp_path / "other.yaml"
    other.write_text("kind: modle\n")
    out = cobot("validate", str(other))
    assert out.returncode == 2
    assert out.stderr.strip() == f"{other}:1:7: wrong-kind: kind: found 'modle'; expected a top-level `kind:` of model, plan, plan-edits, policy, product, recipe, symbols, teacher-script; did you mean 'model'?"


def test_states_json(cobot) -> None:
    out = cobot("states", "heater", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["states"] == 835 and data["dead_ends"] == 0
    assert data["shortest"]["length"] == 3
