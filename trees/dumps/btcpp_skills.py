"""Composite skills as BehaviorTree.CPP subtrees with ports.

A composite skill (a :class:`~trees.dumps.model.DumpNode` with ``skill`` set: a Sequence with
its own node type and ports, e.g. ``PickAndInsert agent= part= target=``) is written as a call
``<SubTree ID="PickAndInsert" name="robot:pick_and_insert:heater:base" agent="robot"
part="heater" target="base"/>`` of one ``<BehaviorTree ID="PickAndInsert">`` per skill class,
declared in ``<TreeNodesModel>`` as ``<SubTree ID="PickAndInsert">`` with its input ports.

The body of that subtree is the skill's sequence with its parameters replaced by references to
the subtree's ports: an attribute whose value is a port's value becomes ``{port}`` (the port
of the attribute's own name if it has that value, else of two ports with one value the shorter
name, then the first by name: ``target`` before
``part_source`` where a part is put back where it came from), and in node names a port's
value, as a whole word (between spaces, ``:``, ``;``, ``,``, ``+`` and ``?``; the longest value
first), becomes the port's name (``robot pick heater`` -> ``agent pick part``).  So the body is the same for every instance of a class, and
BehaviorTree.CPP hands each atomic skill the values of the call.  Should two instances of one
type still give different bodies (e.g. one action names the surface its part comes from and
another does not), the second body becomes a type of its own, ``PickAndInsert_2``:
deterministic, and never wrong for either instance.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

from trees.dumps.model import DumpNode

_BOUNDARY = r"\s:;,+?"


@dataclass(frozen=True)
class SkillSubtree:
    """One skill subtree of the document: its ID, its ports and its body (the template)."""

    id: str
    ports: tuple[str, ...]
    body: DumpNode


def _pattern(values: list[str]) -> re.Pattern[str] | None:
    if not values:
        return None
    alternatives = "|".join(re.escape(v) for v in sorted(values, key=lambda v: (-len(v), v)))
    return re.compile(rf"(?<![^{_BOUNDARY}])(?:{alternatives})(?![^{_BOUNDARY}])")


def _template(node: DumpNode, values: dict[str, str], by_value: dict[str, str],
              pattern: re.Pattern[str] | None) -> DumpNode:
    """``node`` with its attribute values and names written in terms of the ports."""

    def name(text: str) -> str:
        return pattern.sub(lambda m: by_value[m.group(0)], text) if pattern else text

    def port(key: str, value: str) -> str:
        if values.get(key) == value and value:  # the attribute of the same name as the port
            return "{" + key + "}"
        return "{" + by_value[value] + "}" if value in by_value else value

    attributes = tuple((k, port(k, v)) for k, v in node.attributes)
    return replace(
        node, name=name(node.name), attributes=attributes if not node.skill else (), skill=False,
        status=None, feedback="",
        children=tuple(_template(c, values, by_value, pattern) for c in node.children),
    )


def skill_body(node: DumpNode, ports: dict[str, str]) -> DumpNode:
    """The template body of a skill node whose attribute keys map to the port names ``ports``."""
    values = {ports[k]: v for k, v in node.attributes}
    by_value: dict[str, str] = {}
    for key, value in sorted(node.attributes, key=lambda kv: (len(ports[kv[0]]), ports[kv[0]])):
        if value and value not in by_value:
            by_value[value] = ports[key]
    body = replace(node, name=node.type, attributes=(), skill=False, status=None, feedback="")
    return _template(body, values, by_value, _pattern(list(by_value)))


def skill_nodes(root: DumpNode) -> list[DumpNode]:
    """The skill nodes of a tree, outermost only, in preorder."""
    out: list[DumpNode] = []

    def visit(node: DumpNode) -> None:
        if node.skill:
            out.append(node)
            return
        for child in node.children:
            visit(child)

    visit(root)
    return out
