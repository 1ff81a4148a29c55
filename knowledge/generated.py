"""Generated models of any size, for benchmarks and property tests.

:func:`chain_model` builds a model with ``n_parts`` part types assembled in a chain (part 1
onto part 0, part 2 onto that compound, ...), one human and ``n_agents - 1`` robots, and the
action classes of the embedded heater model.  Affordances are drawn from a seeded generator:
each part type is manipulable by the human, the robots or both; each compound by the robots
with probability one half.
"""

from __future__ import annotations

import numpy as np

from knowledge.model import Model, load_model, load_model_text

_ROBOT = "[pick, place, insert, hold]"
_HUMAN = "[pick, place, insert, hold, receive]"


def chain_model_text(n_parts: int, n_agents: int = 2, seed: int = 0) -> str:
    if n_parts < 2 or n_agents < 2:
        raise ValueError("a chain model needs at least 2 parts and 2 agents")
    rng = np.random.default_rng(seed)
    heater = open(load_model("heater").source, encoding="utf-8").read()
    actions = heater[heater.index("\naction_groups:"):heater.index("\ninitial:")]
    robots = ["robot"] + [f"robot{i}" for i in range(2, n_agents)]
    parts = [f"p{i}" for i in range(n_parts)]
    compounds = []
    lines = [f"kind: model\nversion: 1\nname: chain{n_parts}x{n_agents}\n", "agents:", "  human: {type: human}"]
    lines += [f"  {r}: {{type: robot}}" for r in robots]
    lines += ["locations:", "  table: {kind: surface}", "  fixture: {kind: surface}",
              "  handover: {kind: pose}", "  home: {kind: pose}", "parts:"]
    lines += [f"  {p}: {{size: [0.06, 0.12, 0.03], mass: 0.3}}" for p in parts]
    lines.append("compounds:")
    prev = parts[0]
    for p in parts[1:]:
        name = f"{prev}+{p}" if prev == parts[0] else f"{prev}+{p}"
        name = "c" + p[1:]
        lines.append(f"  {name}: {{insert: {p}, onto: {prev}}}")
        compounds.append(name)
        prev = name
    lines += ["capabilities:", "  human: [pick, place, insert, hold, receive, release, idle]",
              "  robot: [pick, place, insert, hold, release, move_to, idle]", "affordances:"]
    for p in parts:
        who = rng.integers(0, 3)
        entries = []
        if who in (0, 2):
            entries.append(f"human: {_HUMAN}")
        if who in (1, 2):
            entries.append(f"robot: {_ROBOT}")
        lines.append(f"  {p}: {{{', '.join(entries)}}}")
    for c in compounds:
        if rng.random() < 0.5:
            lines.append(f"  {c}: {{robot: [pick, place, hold]}}")
    lines.append(actions.strip("\n"))
    lines += ["initial:", f"  objects: {{table: [{', '.join(parts)}]}}", "final:",
              f"  objects: {{any: [{compounds[-1]}]}}"]
    return "\n".join(lines) + "\n"


def chain_model(n_parts: int, n_agents: int = 2, seed: int = 0) -> Model:
    return load_model_text(chain_model_text(n_parts, n_agents, seed), f"<chain {n_parts}x{n_agents}>")
