"""One neutral description of a py_trees tree, from which every dump format is written.

:func:`describe` walks a py_trees tree once and returns a :class:`DumpNode` tree: plain, frozen
data with the attributes of every node sorted and formatted as strings, and nothing that changes
from one run to the next (no UUIDs, no object addresses, no times).  Every writer reads this
description, never the behaviours themselves, so all formats agree.

The dump protocol (all methods optional) that a leaf behaviour may implement:

``dump_kind() -> "Action" | "Condition"``
    A condition answers a question and never returns RUNNING; an action does work.  Without
    it, a string attribute ``kind`` (or ``spec.kind``) with the value ``action`` / ``condition``
    (any case; an enum's ``value`` or ``name`` is read too) decides; otherwise py_trees'
    blackboard checks are conditions and every other leaf is an action.
``dump_type() -> str``
    The node type: the same for every leaf that runs the same code with other parameters (it
    becomes the BehaviorTree.CPP node ID).  Default: ``spec.name`` if it is a string, else the
    class name.
``dump_attributes() -> Mapping[str, object]``
    The leaf's parameters (they become BehaviorTree.CPP input ports).  Default: the mapping
    ``parameters``, else the mapping ``spec.parameters``, else none.

A Sequence that implements ``dump_type()`` (and ``dump_attributes()``) is a *composite skill*:
one node type for all the sequences that run the same steps with other parameters (a
BehaviorTree.CPP SubTree with ports, see :mod:`trees.dumps.btcpp`).

Values are formatted by :func:`format_value`: strings as they are, booleans as ``true`` /
``false``, numbers by ``repr`` (shortest round trip), sequences joined with ``;`` (the
BehaviorTree.CPP convention for vectors), mappings as sorted JSON.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Literal

import py_trees

Kind = Literal["Sequence", "Selector", "Parallel", "Decorator", "Action", "Condition"]
LEAF_KINDS: tuple[str, ...] = ("Action", "Condition")
STATUSES: tuple[str, ...] = ("INVALID", "RUNNING", "SUCCESS", "FAILURE")

# py_trees leaves that only test the blackboard and never return RUNNING.
_CONDITION_CLASSES: frozenset[str] = frozenset(
    {
        "CheckBlackboardVariableExists",
        "CheckBlackboardVariableValue",
        "CheckBlackboardVariableValues",
    }
)


class DumpError(ValueError):
    """A tree cannot be dumped: says which node, what was received and what was expected."""

    def __init__(self, node: str, message: str):
        self.node = node
        self.detail = message
        super().__init__(f"node {node!r}: {message}")


@dataclass(frozen=True)
class DumpNode:
    """One node of a tree, as the dumps see it.

    ``type`` is the py_trees class name for composites and decorators (``Sequence``,
    ``Retry``) and the node type of a leaf (see :func:`describe`); ``py_class`` is the qualified
    class name and ``py_base`` the name of its nearest py_trees class (what the BehaviorTree.CPP
    mapping reads, so that a subclass of ``Inverter`` is still an inverter); ``kind`` is one of
    :data:`Kind`; ``memory`` is set for Sequence and Selector only; ``attributes`` are sorted
    ``(key, value)`` pairs; ``status`` is the py_trees status name or ``None`` when the
    dump was asked without statuses.
    """

    name: str
    type: str
    kind: str
    py_class: str
    py_base: str
    attributes: tuple[tuple[str, str], ...] = ()
    memory: bool | None = None
    status: str | None = None
    feedback: str = ""
    children: tuple[DumpNode, ...] = field(default=())
    #: A composite skill: a Sequence with its own node type (``type``, from ``dump_type()``)
    #: and ports (``attributes``, from ``dump_attributes()``); a SubTree in BehaviorTree.CPP.
    skill: bool = False

    @property
    def is_leaf(self) -> bool:
        return self.kind in LEAF_KINDS

    def attribute(self, key: str) -> str | None:
        for k, v in self.attributes:
            if k == key:
                return v
        return None

    def walk(self) -> list[DumpNode]:
        """All nodes, depth first, parents before children (the order of every dump)."""
        out: list[DumpNode] = [self]
        for child in self.children:
            out.extend(child.walk())
        return out


def format_value(value: object) -> str:
    """Format an attribute value deterministically (see the module docstring)."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, Enum):
        return str(value.name)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        return repr(value)
    if value is None:
        return ""
    if isinstance(value, Mapping):
        return json.dumps(
            {str(k): format_value(v) for k, v in value.items()}, sort_keys=True, ensure_ascii=False
        )
    if isinstance(value, Sequence | set | frozenset):
        items = [format_value(v) for v in value]
        if isinstance(value, set | frozenset):
            items.sort()
        return ";".join(items)
    return str(value)


def _sorted_attributes(node: str, raw: Mapping[Any, object]) -> tuple[tuple[str, str], ...]:
    out: dict[str, str] = {}
    for key, value in raw.items():
        if not isinstance(key, str) or not key:
            raise DumpError(node, f"attribute keys must be non-empty strings, got {key!r}")
        out[key] = format_value(value)
    return tuple(sorted(out.items()))


def _word(value: object) -> str | None:
    if isinstance(value, str):
        return value
    if isinstance(value, Enum):
        inner = value.value
        return inner if isinstance(inner, str) else value.name
    return None


def _leaf_kind(behaviour: py_trees.behaviour.Behaviour) -> str:
    method = getattr(behaviour, "dump_kind", None)
    if callable(method):
        kind = method()
        if kind not in LEAF_KINDS:
            raise DumpError(
                behaviour.name, f"dump_kind() returned {kind!r}, expected one of {LEAF_KINDS}"
            )
        return str(kind)
    for source in (behaviour, getattr(behaviour, "spec", None)):
        word = _word(getattr(source, "kind", None))
        if word is not None:
            for kind in LEAF_KINDS:
                if word.lower() == kind.lower():
                    return kind
    if type(behaviour).__name__ in _CONDITION_CLASSES:
        return "Condition"
    return "Action"


def _leaf_type(behaviour: py_trees.behaviour.Behaviour) -> str:
    method = getattr(behaviour, "dump_type", None)
    if callable(method):
        value = method()
        if not isinstance(value, str) or not value:
            raise DumpError(behaviour.name, f"dump_type() returned {value!r}, expected a name")
        return value
    spec_name = getattr(getattr(behaviour, "spec", None), "name", None)
    if isinstance(spec_name, str) and spec_name:
        return spec_name
    return type(behaviour).__name__


def _leaf_attributes(behaviour: py_trees.behaviour.Behaviour) -> tuple[tuple[str, str], ...]:
    method = getattr(behaviour, "dump_attributes", None)
    if callable(method):
        raw = method()
        if not isinstance(raw, Mapping):
            raise DumpError(
                behaviour.name, f"dump_attributes() returned {type(raw).__name__}, expected a dict"
            )
        return _sorted_attributes(behaviour.name, raw)
    for source in (behaviour, getattr(behaviour, "spec", None)):
        raw = getattr(source, "parameters", None)
        if isinstance(raw, Mapping):
            return _sorted_attributes(behaviour.name, raw)
    return ()


def _py_trees_class(behaviour: py_trees.behaviour.Behaviour) -> type:
    """The nearest class of py_trees itself in the behaviour's MRO."""
    for cls in type(behaviour).__mro__:
        if cls.__module__.split(".")[0] == "py_trees":
            return cls
    return type(behaviour)  # pragma: no cover - every behaviour derives from py_trees


def _parallel_attributes(node: py_trees.composites.Parallel) -> dict[str, object]:
    policy = node.policy
    out: dict[str, object] = {
        "policy": type(policy).__name__,
        "synchronise": bool(policy.synchronise),
    }
    if isinstance(policy, py_trees.common.ParallelPolicy.SuccessOnSelected):
        out["selected"] = [child.name for child in policy.children]
    return out


# The attributes that the py_trees decorators carry, by class name.
_DECORATOR_FIELDS: dict[str, tuple[str, ...]] = {
    "Retry": ("num_failures",),
    "Repeat": ("num_success",),
    "Timeout": ("duration",),
    "OneShot": ("policy",),
    "StatusToBlackboard": ("variable_name",),
    "Count": (),
    "Condition": ("succeed_status",),
    "ForEach": ("source_key", "target_key"),
}


def _decorator_attributes(behaviour: py_trees.decorators.Decorator) -> dict[str, object]:
    cls = _py_trees_class(behaviour).__name__
    out: dict[str, object] = {}
    for name in _DECORATOR_FIELDS.get(cls, ()):
        if hasattr(behaviour, name):
            value = getattr(behaviour, name)
            out["status" if name == "succeed_status" else name] = value
    method = getattr(behaviour, "dump_attributes", None)
    if callable(method):
        out.update(method())
    return out


def describe(root: py_trees.behaviour.Behaviour, *, with_status: bool = False) -> DumpNode:
    """Describe a py_trees tree (or a ``BehaviourTree``) as a :class:`DumpNode` tree.

    Raises :class:`DumpError` for a node that the dumps cannot represent (an unknown composite
    class, a protocol method that returns the wrong type).
    """
    if isinstance(root, py_trees.trees.BehaviourTree):
        root = root.root
    return _describe(root, with_status)


def _status(behaviour: py_trees.behaviour.Behaviour, with_status: bool) -> tuple[str | None, str]:
    if not with_status:
        return None, ""
    return behaviour.status.name, behaviour.feedback_message or ""


def _describe(behaviour: py_trees.behaviour.Behaviour, with_status: bool) -> DumpNode:
    status, feedback = _status(behaviour, with_status)
    name = behaviour.name
    common: dict[str, Any] = {
        "name": name,
        "type": type(behaviour).__name__,
        "py_class": f"{type(behaviour).__module__}.{type(behaviour).__qualname__}",
        "py_base": _py_trees_class(behaviour).__name__,
        "status": status,
        "feedback": feedback,
    }
    if isinstance(behaviour, py_trees.composites.Composite):
        children = tuple(_describe(c, with_status) for c in behaviour.children)
        if isinstance(behaviour, py_trees.composites.Sequence):
            skill = callable(getattr(behaviour, "dump_type", None))
            if skill:
                common["type"] = _leaf_type(behaviour)
                common["attributes"] = _leaf_attributes(behaviour)
            return DumpNode(
                kind="Sequence", memory=bool(behaviour.memory), children=children, skill=skill,
                **common,
            )
        if isinstance(behaviour, py_trees.composites.Selector):
            return DumpNode(
                kind="Selector", memory=bool(behaviour.memory), children=children, **common
            )
        if isinstance(behaviour, py_trees.composites.Parallel):
            attributes = _sorted_attributes(name, _parallel_attributes(behaviour))
            return DumpNode(kind="Parallel", attributes=attributes, children=children, **common)
        raise DumpError(
            name,
            f"composite class {common['py_class']} is not a Sequence, Selector or Parallel "
            "(derive from one of them to dump it)",
        )
    if isinstance(behaviour, py_trees.decorators.Decorator):
        return DumpNode(
            kind="Decorator",
            attributes=_sorted_attributes(name, _decorator_attributes(behaviour)),
            children=(_describe(behaviour.decorated, with_status),),
            **common,
        )
    common["type"] = _leaf_type(behaviour)
    return DumpNode(kind=_leaf_kind(behaviour), attributes=_leaf_attributes(behaviour), **common)
