"""Load and tick exported XML with the real BehaviorTree.CPP parser (PyPI ``behaviortreepy``).

``behaviortreepy`` cannot declare ports from Python, so BehaviorTree.CPP rejects any attribute
on a node registered from Python.  The check therefore (1) validates in Python what
BehaviorTree.CPP cannot see here: the document's shape, that every custom node is described in
``<TreeNodesModel>`` and that every attribute on a custom node is one of its declared ports;
(2) loads a copy in which custom nodes keep only their ``name``, with a stub registered for
every custom node type, so that BehaviorTree.CPP itself checks the structure: known node
types, child counts, the built-in nodes' ports and their values.

A stub leaf asks a callback ``leaf(node_id, name) -> "SUCCESS" | "FAILURE" | "RUNNING"``.
Exceptions in callbacks would become FAILURE silently inside BehaviorTree.CPP: they are caught,
and :meth:`BtcppRun.tick` raises the first one after the tick.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from trees.dumps.btcpp import BTCPP_BUILTINS, FORMAT_VERSION, CustomNode

LeafCallback = Callable[[str, str], str]
CUSTOM_CATEGORIES: tuple[str, ...] = ("Action", "Condition", "Decorator")


class BtcppXmlError(ValueError):
    """An XML file that BehaviorTree.CPP would not load (or load wrongly).

    ``problems`` lists every problem found, each naming the node and what was expected.
    """

    def __init__(self, path: str, problems: list[str]):
        self.path = path
        self.problems = tuple(problems)
        super().__init__(f"{path}: " + "; ".join(self.problems))


@dataclass(frozen=True)
class BtcppCheck:
    """What a successful check found: the main tree's ID, its node count, the custom nodes."""

    path: str
    main_tree: str
    nodes: int
    custom: tuple[CustomNode, ...]


def _describe_element(element: ET.Element) -> str:
    name = element.get("name")
    return f"<{element.tag} name={name!r}>" if name is not None else f"<{element.tag}>"


def _models(document: ET.Element, problems: list[str]) -> dict[str, CustomNode]:
    models: dict[str, CustomNode] = {}
    for model in document.findall("TreeNodesModel"):
        for entry in model:
            node_id = entry.get("ID", "")
            if entry.tag not in CUSTOM_CATEGORIES:
                problems.append(
                    f"TreeNodesModel entry {node_id!r}: category <{entry.tag}>, "
                    f"expected one of {CUSTOM_CATEGORIES}"
                )
                continue
            ports = tuple(p.get("name", "") for p in entry if p.tag.endswith("_port"))
            models[node_id] = CustomNode(category=entry.tag, id=node_id, ports=ports)
    return models


def _validate(document: ET.Element, source: str) -> tuple[str, dict[str, CustomNode], int]:
    problems: list[str] = []
    if document.tag != "root":
        raise BtcppXmlError(source, [f"document element <{document.tag}>, expected <root>"])
    if document.get("BTCPP_format") != FORMAT_VERSION:
        problems.append(
            f"BTCPP_format={document.get('BTCPP_format')!r}, expected {FORMAT_VERSION!r}"
        )
    trees = {t.get("ID", ""): t for t in document.findall("BehaviorTree")}
    main = document.get("main_tree_to_execute", "")
    if main not in trees:
        problems.append(
            f"main_tree_to_execute={main!r} is not a BehaviorTree; available: {sorted(trees)}"
        )
    models = _models(document, problems)
    count = 0
    for tree in trees.values():
        for element in tree.iter():
            if element is tree:
                continue
            count += 1 if tree.get("ID") == main else 0
            tag = element.tag
            if tag in BTCPP_BUILTINS:
                continue
            model = models.get(tag)
            where = _describe_element(element)
            if model is None:
                problems.append(
                    f"{where}: node type {tag!r} is neither built in nor in TreeNodesModel"
                )
                continue
            for key in sorted(element.keys()):
                if key != "name" and key not in model.ports:
                    problems.append(
                        f"{where}: attribute {key!r} is not a port of {tag}; ports: {list(model.ports)}"
                    )
            expected = 1 if model.category == "Decorator" else 0
            if len(element) != expected:
                problems.append(
                    f"{where}: {model.category} with {len(element)} children, expected {expected}"
                )
    if problems:
        raise BtcppXmlError(source, problems)
    return main, models, count


def _stripped(document: ET.Element, models: dict[str, CustomNode]) -> str:
    copy = ET.fromstring(ET.tostring(document, encoding="unicode"))
    for element in copy.iter():
        if element.tag in models and element.tag not in BTCPP_BUILTINS:
            for key in [k for k in element.keys() if k != "name"]:
                del element.attrib[key]
    return ET.tostring(copy, encoding="unicode")


@dataclass
class BtcppRun:
    """A tree loaded by BehaviorTree.CPP with stub custom nodes, to be ticked from Python.

    ``ticked`` lists the names of the leaves ticked, in order, across all ticks.
    """

    tree: Any
    factory: Any
    ticked: list[str] = field(default_factory=list)
    errors: list[BaseException] = field(default_factory=list)

    def tick(self) -> str:
        """Tick the root exactly once (``Tree.tick_exactly_once``); the root's status name.

        Not ``tick_once``: that one ticks again at once while a node has emitted the wake-up
        signal, which BehaviorTree.CPP's Retry and Repeat emit after every completed attempt,
        and a tree that retries forever then never returns from it.  One call here is one
        py_trees ``tick_once``.
        """
        status = self.tree.tick_exactly_once()
        if self.errors:
            raise self.errors[0]
        return str(status.name)

    def halt(self) -> None:
        self.tree.halt_tree()


def _load(
    document: ET.Element, source: str, leaf: LeafCallback | None
) -> tuple[BtcppRun, str, dict[str, CustomNode], int]:
    import behaviortreepy as bt  # a compiled extension, imported only when checking

    main, models, count = _validate(document, source)
    factory = bt.BehaviorTreeFactory()
    run = BtcppRun(tree=None, factory=factory)
    answer: LeafCallback = leaf or (lambda _id, _name: "SUCCESS")

    def status_of(node_id: str, node: Any) -> Any:
        try:
            name = str(node.name())
            run.ticked.append(name)
            result = answer(node_id, name)
            status = getattr(bt.NodeStatus, result, None)
            if status is None or result not in ("SUCCESS", "FAILURE", "RUNNING"):
                raise ValueError(
                    f"leaf callback for {node_id} {name!r} returned {result!r}, "
                    "expected 'SUCCESS', 'FAILURE' or 'RUNNING'"
                )
            return status
        except Exception as error:  # BehaviorTree.CPP would turn it into FAILURE silently
            run.errors.append(error)
            return bt.NodeStatus.FAILURE

    for node_id, model in sorted(models.items()):
        if model.category == "Action":

            def on_tick(node: Any, node_id: str = node_id) -> Any:
                return status_of(node_id, node)

            factory.register_simple_stateful_action(node_id, on_tick, on_tick, None)
        elif model.category == "Condition":
            factory.register_simple_condition(
                node_id, lambda node, node_id=node_id: status_of(node_id, node)
            )
        else:
            factory.register_simple_decorator(node_id, lambda status, _node: status)
    try:
        run.tree = factory.create_tree_from_text(_stripped(document, models))
    except RuntimeError as error:
        raise BtcppXmlError(source, [f"BehaviorTree.CPP: {error}"]) from None
    return run, main, models, count


def _parse(path_or_text: str | Path) -> tuple[ET.Element, str]:
    if isinstance(path_or_text, Path) or not str(path_or_text).lstrip().startswith("<"):
        path = Path(path_or_text).resolve()
        try:
            return ET.parse(path).getroot(), str(path)
        except ET.ParseError as error:
            raise BtcppXmlError(str(path), [f"not well-formed XML: {error}"]) from None
    try:
        return ET.fromstring(str(path_or_text)), "<text>"
    except ET.ParseError as error:
        raise BtcppXmlError("<text>", [f"not well-formed XML: {error}"]) from None


def load_btcpp_tree(path_or_text: str | Path, leaf: LeafCallback | None = None) -> BtcppRun:
    """Validate and load XML (a path, or the XML text itself) with stub custom nodes.

    ``leaf(node_id, name)`` gives each custom leaf's status when ticked; by default every leaf
    succeeds.  Custom decorators pass their child's status through.
    """
    document, source = _parse(path_or_text)
    return _load(document, source, leaf)[0]


def check_btcpp_xml(path: str | Path) -> BtcppCheck:
    """Check that BehaviorTree.CPP loads an exported XML file; raise :class:`BtcppXmlError`
    with every problem found otherwise."""
    document, source = _parse(Path(path))
    _run, main, models, count = _load(document, source, None)
    custom = tuple(models[k] for k in sorted(models))
    return BtcppCheck(path=source, main_tree=main, nodes=count, custom=custom)
