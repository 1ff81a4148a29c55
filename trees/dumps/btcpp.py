"""BehaviorTree.CPP v4 XML from a :class:`~trees.dumps.model.DumpNode` tree.

The mapping (the reasons are in ``docs/dumps.md``)::

    py_trees                               BehaviorTree.CPP v4
    Sequence(memory=True)                  Sequence
    Sequence(memory=False)                 ReactiveSequence
    Selector(memory=True)                  Fallback
    Selector(memory=False)                 ReactiveFallback
    Parallel(SuccessOnAll)                 Parallel success_count="-1" failure_count="1"
    Parallel(SuccessOnOne)                 Parallel success_count="1" failure_count="1"
    Parallel(SuccessOnSelected([..]))      Parallel success_count="len(selected)" failure_count="1"
    Inverter                               Inverter
    FailureIsSuccess                       ForceSuccess
    SuccessIsFailure                       ForceFailure
    Retry(num_failures=n)                  RetryUntilSuccessful num_attempts="n"
    Repeat(num_success=n)                  Repeat num_cycles="n"
    Timeout(duration=d [s])                Timeout msec="round(1000 d)"
    OneShot(ON_COMPLETION)                 RunOnce then_skip="false"
    any other decorator                    a custom Decorator, ID = its class name
    leaf                                   a custom Action or Condition, ID = its type,
                                           attributes as input ports
    composite skill (Sequence with a type) a SubTree call of one BehaviorTree per skill
                                           class, its parameters as the subtree's ports
                                           (see :mod:`trees.dumps.btcpp_skills`)
    empty Sequence / Parallel / Selector   AlwaysSuccess / AlwaysSuccess / AlwaysFailure

Node types (tree ID, node IDs, port names) must be identifiers: :func:`identifier` maps any
name to one deterministically.  Instance names stay as they are in the ``name`` attribute
(BehaviorTree.CPP accepts any text there).
"""

from __future__ import annotations

import re
import unicodedata
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass

from trees.dumps.btcpp_skills import SkillSubtree, skill_body, skill_nodes
from trees.dumps.model import DumpError, DumpNode

# Node IDs that BehaviorTree.CPP 4.8 registers itself, and tags with a meaning in its XML.
BTCPP_BUILTINS: frozenset[str] = frozenset(
    {
        "AlwaysFailure", "AlwaysSuccess", "Script", "ScriptCondition", "SetBlackboard",
        "Sleep", "UnsetBlackboard", "WasEntryUpdated", "SkipUnlessUpdated", "WaitValueUpdate",
        "Sequence", "SequenceWithMemory", "ReactiveSequence", "Fallback", "ReactiveFallback",
        "Parallel", "ParallelAll", "IfThenElse", "WhileDoElse", "Switch2", "Switch3",
        "Switch4", "Switch5", "Switch6", "TryCatch", "Inverter", "ForceSuccess",
        "ForceFailure", "KeepRunningUntilFailure", "Repeat", "RetryUntilSuccessful", "Delay",
        "Timeout", "RunOnce", "Precondition", "LoopInt", "LoopBool", "LoopDouble",
        "LoopString", "EntryUpdatedAction", "EntryUpdatedDecorator", "SubTree",
        "Action", "Condition", "Control", "Decorator", "BehaviorTree", "TreeNodesModel",
        "root", "include",
    }
)  # fmt: skip

# Port names that BehaviorTree.CPP reserves for itself.
RESERVED_PORTS: frozenset[str] = frozenset({"name", "ID"})

_DECORATORS: dict[str, str] = {
    "Inverter": "Inverter",
    "FailureIsSuccess": "ForceSuccess",
    "SuccessIsFailure": "ForceFailure",
    "Retry": "RetryUntilSuccessful",
    "Repeat": "Repeat",
    "Timeout": "Timeout",
}

FORMAT_VERSION = "4"
PORT_TYPE = "std::string"


def identifier(text: str, fallback: str = "Node") -> str:
    """Map a name to an XML and C++ identifier: ASCII letters, digits and ``_``, starting with
    a letter.  ``"Pick base → table"`` → ``"Pick_base_table"``; ``"3 screws"`` → ``"N3_screws"``.
    """
    ascii_text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    out = re.sub(r"[^A-Za-z0-9]+", "_", ascii_text).strip("_")
    if not out:
        return fallback
    if not out[0].isalpha():
        out = "N" + out
    return out


@dataclass(frozen=True)
class CustomNode:
    """A node type that BehaviorTree.CPP does not know, described in ``<TreeNodesModel>``."""

    category: str  # "Action", "Condition", "Decorator" or "SubTree" (a skill subtree)
    id: str
    ports: tuple[str, ...]


@dataclass(frozen=True)
class _Names:
    """The deterministic map from (category, raw type) to node ID, and of port names."""

    ids: dict[tuple[str, str], str]

    @staticmethod
    def build(keys: Iterable[tuple[str, str]]) -> _Names:
        ids: dict[tuple[str, str], str] = {}
        taken: set[str] = set(BTCPP_BUILTINS)
        ordered = sorted(set(keys))
        raw_types = [raw for _, raw in ordered]
        for category, raw in ordered:
            base = identifier(raw)
            if raw_types.count(raw) > 1:  # the same type as an action and as a condition
                base = f"{base}{category}"
            if base in BTCPP_BUILTINS:
                base = f"{base}{category}"
            candidate, n = base, 2
            while candidate in taken:
                candidate, n = f"{base}_{n}", n + 1
            taken.add(candidate)
            ids[(category, raw)] = candidate
        return _Names(ids)


def port_names(keys: Iterable[str]) -> dict[str, str]:
    """Map attribute keys to allowed, distinct BehaviorTree.CPP port names, deterministically."""
    out: dict[str, str] = {}
    taken: set[str] = set()
    for key in sorted(set(keys)):
        base = identifier(key, fallback="value")
        if base in RESERVED_PORTS:
            base = f"{base}_"
        candidate, n = base, 2
        while candidate in taken:
            candidate, n = f"{base}_{n}", n + 1
        taken.add(candidate)
        out[key] = candidate
    return out


def _custom_category(node: DumpNode) -> str | None:
    if node.is_leaf:
        return node.kind
    if node.kind == "Decorator" and _builtin_decorator(node) is None:
        return "Decorator"
    return None


def _builtin_decorator(node: DumpNode) -> str | None:
    if node.py_base == "OneShot":
        return "RunOnce" if node.attribute("policy") == "ON_COMPLETION" else None
    return _DECORATORS.get(node.py_base)


def _custom_key(node: DumpNode, category: str) -> tuple[str, str]:
    """(category, raw type): a leaf's type, a decorator's nearest py_trees class, or its own
    class name when it derives from ``Decorator`` directly."""
    if node.is_leaf or node.py_base == "Decorator":
        return category, node.type
    return category, node.py_base


def custom_nodes(root: DumpNode) -> tuple[dict[tuple[str, str], str], list[CustomNode]]:
    """The IDs of the custom node types of a tree and their models, sorted by ID."""
    ports: dict[tuple[str, str], set[str]] = {}
    for node in root.walk():
        category = _custom_category(node)
        if category is not None:
            ports.setdefault(_custom_key(node, category), set()).update(
                k for k, _ in node.attributes
            )
    names = _Names.build(ports)
    models = [
        CustomNode(category=key[0], id=names.ids[key], ports=tuple(sorted(port_names(p).values())))
        for key, p in ports.items()
    ]
    models.sort(key=lambda m: m.id)
    return names.ids, models


def _parallel_thresholds(node: DumpNode) -> tuple[str, str]:
    policy = node.attribute("policy")
    if policy == "SuccessOnAll":
        return "-1", "1"
    if policy == "SuccessOnOne":
        return "1", "1"
    if policy == "SuccessOnSelected":
        selected = node.attribute("selected") or ""
        return str(len(selected.split(";")) if selected else 0), "1"
    raise DumpError(node.name, f"parallel policy {policy!r} has no BehaviorTree.CPP equivalent")


def skill_subtrees(root: DumpNode, taken: set[str]) -> tuple[dict[int, str], list[SkillSubtree]]:
    """The skill subtrees of a tree: by ``id()`` of each skill node its subtree's ID, and the
    subtrees (one per skill class, or per variant body of one; see
    :mod:`trees.dumps.btcpp_skills`), sorted by ID.  ``taken`` is updated with the IDs used."""
    calls: dict[int, str] = {}
    variants: dict[str, list[SkillSubtree]] = {}
    for node in skill_nodes(root):
        ports = port_names(k for k, _ in node.attributes)
        body = skill_body(node, ports)
        known = variants.setdefault(node.type, [])
        found = next((v for v in known if v.body == body and v.ports == tuple(sorted(ports.values()))), None)
        if found is None:
            base = identifier(node.type, fallback="Skill")
            if base in BTCPP_BUILTINS:
                base = f"{base}Skill"
            candidate, n = base, 2
            while candidate in taken:
                candidate, n = f"{base}_{n}", n + 1
            taken.add(candidate)
            found = SkillSubtree(candidate, tuple(sorted(ports.values())), body)
            known.append(found)
        calls[id(node)] = found.id
    subtrees = sorted((v for vs in variants.values() for v in vs), key=lambda v: v.id)
    return calls, subtrees


def _element(node: DumpNode, ids: dict[tuple[str, str], str], skills: dict[int, str] | None = None) -> ET.Element:
    attrs: dict[str, str] = {"name": node.name}
    children = node.children
    if skills is not None and id(node) in skills:
        names = port_names(k for k, _ in node.attributes)
        attrs.update({names[k]: v for k, v in node.attributes})
        return ET.Element("SubTree", {"ID": skills[id(node)], **attrs})
    if node.kind in ("Sequence", "Selector", "Parallel") and not children:
        tag = "AlwaysFailure" if node.kind == "Selector" else "AlwaysSuccess"
    elif node.kind == "Sequence":
        tag = "Sequence" if node.memory else "ReactiveSequence"
    elif node.kind == "Selector":
        tag = "Fallback" if node.memory else "ReactiveFallback"
    elif node.kind == "Parallel":
        tag = "Parallel"
        attrs["success_count"], attrs["failure_count"] = _parallel_thresholds(node)
    elif (category := _custom_category(node)) is not None:
        tag = ids[_custom_key(node, category)]
        names = port_names(k for k, _ in node.attributes)
        attrs.update({names[k]: v for k, v in node.attributes})
    else:
        tag = _builtin_decorator(node) or ""
        if tag == "RetryUntilSuccessful":
            attrs["num_attempts"] = node.attribute("num_failures") or "1"
        elif tag == "Repeat":
            attrs["num_cycles"] = node.attribute("num_success") or "1"
        elif tag == "Timeout":
            attrs["msec"] = str(round(1000 * float(node.attribute("duration") or "0")))
        elif tag == "RunOnce":
            attrs["then_skip"] = "false"
    element = ET.Element(tag, attrs)
    if tag not in ("AlwaysSuccess", "AlwaysFailure"):
        for child in children:
            element.append(_element(child, ids, skills))
    return element


def to_btcpp_xml(root: DumpNode, tree_id: str | None = None) -> str:
    """The BehaviorTree.CPP v4 XML document of a tree, with its ``<TreeNodesModel>``.

    ``tree_id`` defaults to :func:`identifier` of the root's name, with ``Tree`` appended if
    that is also the name of a node type.
    """
    ids, models = custom_nodes(root)
    # BehaviorTree.CPP refuses a tree ID that is also the name of a node type.
    taken = set(BTCPP_BUILTINS | set(ids.values()))
    skills, subtrees = skill_subtrees(root, taken)
    models = sorted([*models, *(CustomNode("SubTree", s.id, s.ports) for s in subtrees)], key=lambda m: m.id)
    base = identifier(tree_id or root.name, fallback="MainTree")
    if base in taken:
        base = f"{base}Tree"
    main, n = base, 2
    while main in taken:
        main, n = f"{base}_{n}", n + 1
    document = ET.Element("root", {"BTCPP_format": FORMAT_VERSION, "main_tree_to_execute": main})
    tree = ET.SubElement(document, "BehaviorTree", {"ID": main})
    tree.append(_element(root, ids, skills))
    for subtree in subtrees:
        ET.SubElement(document, "BehaviorTree", {"ID": subtree.id}).append(_element(subtree.body, ids, skills))
    model = ET.SubElement(document, "TreeNodesModel")
    for custom in models:
        entry = ET.SubElement(model, custom.category, {"ID": custom.id})
        for port in custom.ports:
            ET.SubElement(entry, "input_port", {"name": port, "type": PORT_TYPE})
    ET.indent(document, space="  ")
    body = ET.tostring(document, encoding="unicode", short_empty_elements=True)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + body + "\n"
