"""Load and tick exported XML with the real BehaviorTree.CPP parser (PyPI ``behaviortreepy``).

``behaviortreepy`` cannot declare ports from Python, so BehaviorTree.CPP rejects any attribute
on a leaf registered from Python; only a ``SubTree`` call takes any attributes (its port
remapping).  The check therefore (1) validates in Python what BehaviorTree.CPP cannot see
here: the document's shape, that every custom node is described in ``<TreeNodesModel>`` and
that every attribute on a custom node is one of its declared ports; (2) loads the file's trees
with every custom node turned into a call of a subtree of the same ID, whose ports are the
node's attributes as written, holding one stub leaf (see :func:`_with_stub_subtrees`).
The file's own subtrees (the composite skills, ``<SubTree>`` in ``<TreeNodesModel>``) stay as
they are; their calls must name a tree of the file and pass only its declared ports, and a
``{port}`` in a skill subtree's body must be one of its ports.  BehaviorTree.CPP itself then
checks the structure (known node types, child counts, the built-in nodes' ports and values)
and carries every port value to the stub, through the subtrees' remapping, and the stub
compares what it received with the file's value (references resolved from the calls), by the
path of subtree calls the node is in (BehaviorTree.CPP's ``full_path``).

A stub leaf asks a callback ``leaf(node_id, name) -> "SUCCESS" | "FAILURE" | "RUNNING"``.
Exceptions in callbacks would become FAILURE silently inside BehaviorTree.CPP: they are caught,
and :meth:`BtcppRun.tick` raises the first one after the tick.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from trees.dumps.btcpp import BTCPP_BUILTINS, FORMAT_VERSION, CustomNode

LeafCallback = Callable[[str, str], str]
_UID = re.compile(r"::\d+$")
CUSTOM_CATEGORIES: tuple[str, ...] = ("Action", "Condition", "Decorator", "SubTree")
#: Attributes of a SubTree call that are not port remappings.
SUBTREE_KEYS: frozenset[str] = frozenset({"ID", "name", "_autoremap"})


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
    for node_id, model in models.items():
        if model.category == "SubTree" and node_id not in trees:
            problems.append(f"TreeNodesModel describes SubTree {node_id!r}, but no BehaviorTree has that ID")
    subtree_models = {k: m for k, m in models.items() if m.category == "SubTree"}
    for tree_id, tree in trees.items():
        own = subtree_models.get(tree_id)
        for element in tree.iter():
            if element is tree:
                continue
            where = _describe_element(element)
            if own is not None:
                for key, value in sorted(element.attrib.items()):
                    ref = _reference(value)
                    if ref is not None and ref not in own.ports:
                        problems.append(f"{where} in subtree {tree_id}: {key}={value!r} names no port of "
                                        f"{tree_id}; ports: {list(own.ports)}")
            tag = element.tag
            if tag == "SubTree":
                called = element.get("ID", "")
                if called not in trees:
                    problems.append(f"{where}: SubTree ID {called!r} is not a BehaviorTree of the file")
                    continue
                described = subtree_models.get(called)  # without a model: any remapping
                for key in sorted(set(element.keys()) - SUBTREE_KEYS):
                    if described is not None and key not in described.ports:
                        problems.append(f"{where}: attribute {key!r} is not a port of SubTree {called}; "
                                        f"ports: {list(described.ports)}")
                continue
            if tag in BTCPP_BUILTINS:
                continue
            custom = models.get(tag)
            if custom is None or custom.category == "SubTree":
                problems.append(
                    f"{where}: node type {tag!r} is neither built in nor in TreeNodesModel"
                )
                continue
            for key in sorted(element.keys()):
                if key != "name" and key not in custom.ports:
                    problems.append(
                        f"{where}: attribute {key!r} is not a port of {tag}; ports: {list(custom.ports)}"
                    )
            expected = 1 if custom.category == "Decorator" else 0
            if len(element) != expected:
                problems.append(
                    f"{where}: {custom.category} with {len(element)} children, expected {expected}"
                )
    count = 0
    if main in trees and not problems:
        try:
            count = sum(1 for _ in _expanded(trees, trees[main], {}, (), 0))
        except RecursionError as error:
            problems.append(str(error))
    if problems:
        raise BtcppXmlError(source, problems)
    return main, models, count


STUB_SUFFIX = "__stub"
#: How deep subtree calls may nest before the check calls it a recursion.
MAX_DEPTH = 32


def _reference(value: str) -> str | None:
    """The blackboard key of a port value written ``{key}``, else None."""
    if len(value) > 2 and value[0] == "{" and value[-1] == "}":
        return value[1:-1]
    return None


def _expanded(trees: dict[str, ET.Element], parent: ET.Element, bindings: dict[str, str],
              path: tuple[str, ...], depth: int) -> Iterator[tuple[ET.Element, tuple[str, ...], dict[str, str]]]:
    """Every node of the tree as BehaviorTree.CPP instantiates it: a call of a subtree of the
    file stands for the subtree's nodes; with each node, the path of subtree calls it is in
    (instance names, as BehaviorTree.CPP's ``full_path``) and its attributes with the
    references to the enclosing subtree's ports resolved."""
    if depth > MAX_DEPTH:
        raise RecursionError(f"subtree calls nest deeper than {MAX_DEPTH}")
    for element in parent:
        resolved = {k: bindings.get(ref, v) if (ref := _reference(v)) is not None else v
                    for k, v in element.attrib.items()}
        if element.tag == "SubTree" and element.get("ID", "") in trees:
            inner = {k: v for k, v in resolved.items() if k not in SUBTREE_KEYS}
            name = element.get("name", element.get("ID", ""))
            yield from _expanded(trees, trees[element.get("ID", "")], inner, (*path, name), depth + 1)
            continue
        yield element, path, resolved
        yield from _expanded(trees, element, bindings, path, depth)


def _with_stub_subtrees(document: ET.Element, models: dict[str, CustomNode]) -> str:
    """The document as BehaviorTree.CPP loads it here: every custom node becomes a call of a
    subtree with the node's ID, its ports passed by SubTree remapping exactly as the file writes
    them, and that subtree holds one stub leaf.  A custom decorator becomes a Sequence (with
    the decorator's name) of such a call, which checks and reports its ports, then its child:
    the same statuses as the stub decorator that passes its child's status through."""
    copy = ET.fromstring(ET.tostring(document, encoding="unicode"))
    for described in copy.findall("TreeNodesModel"):
        for entry in list(described):  # BehaviorTree.CPP reads the subtrees' models only
            if entry.tag != "SubTree":
                described.remove(entry)
    for tree in copy.findall("BehaviorTree"):
        for element in list(tree.iter()):
            model = models.get(element.tag)
            if model is None or element.tag in BTCPP_BUILTINS or model.category == "SubTree":
                continue
            ports = dict(element.attrib)
            if model.category == "Decorator":
                call = ET.Element("SubTree", {"ID": element.tag, **ports})
                element.attrib.clear()
                if "name" in ports:
                    element.set("name", ports["name"])
                element.tag = "Sequence"
                element.insert(0, call)
            else:
                element.tag = "SubTree"
                element.attrib.clear()
                element.attrib.update({"ID": model.id, **ports})
    for node_id in sorted(k for k, m in models.items() if m.category != "SubTree"):
        tree = ET.SubElement(copy, "BehaviorTree", {"ID": node_id})
        ET.SubElement(tree, node_id + STUB_SUFFIX)
    return ET.tostring(copy, encoding="unicode")


def _declared_ports(document: ET.Element, models: dict[str, CustomNode], main: str) -> dict[str, list[dict[str, str]]]:
    """The ports of the custom nodes as the file writes them, references to a subtree's ports
    resolved, by path (the instance names of the subtree calls it is in and its own, joined
    with ``/``)."""
    trees = {t.get("ID", ""): t for t in document.findall("BehaviorTree")}
    out: dict[str, list[dict[str, str]]] = {}
    for element, path, resolved in _expanded(trees, trees[main], {}, (), 0):
        model = models.get(element.tag)
        if model is not None and model.category != "SubTree" and element.tag not in BTCPP_BUILTINS:
            ports = {k: v for k, v in resolved.items() if k != "name"}
            out.setdefault("/".join((*path, element.get("name", element.tag))), []).append(ports)
    return out


@dataclass
class BtcppRun:
    """A tree loaded by BehaviorTree.CPP with stub custom nodes, to be ticked from Python.

    ``ticked`` lists the paths of the leaves ticked (the instance names of the skill subtree
    calls they are in and their own, joined by ``/``), in order, across all ticks; ``ports``
    the ports each custom node received from BehaviorTree.CPP when it was last ticked (by
    path): the values of the file, parsed and remapped by BehaviorTree.CPP.
    """

    tree: Any
    factory: Any
    ticked: list[str] = field(default_factory=list)
    errors: list[BaseException] = field(default_factory=list)
    ports: dict[str, dict[str, str]] = field(default_factory=dict)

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

    declared = _declared_ports(document, models, main)

    def received(node_id: str, node: Any) -> str:
        """The path of the stub's subtree call; records and checks its ports."""
        name = "/".join(_UID.sub("", part) for part in str(node.full_path()).split("/")[:-1])
        blackboard = node.config().blackboard
        ports = {}
        for key in models[node_id].ports:
            try:  # a port remapped to the enclosing subtree's port is no key of its own
                ports[key] = str(blackboard.get_string(key))
            except RuntimeError:
                continue
        run.ports[name] = ports
        expected = declared.get(name, [])
        if ports not in expected:
            raise ValueError(f"<{node_id} name={name!r}>: BehaviorTree.CPP passed the ports {ports}, "
                             f"the file writes {expected}")
        return name

    def status_of(node_id: str, node: Any) -> Any:
        try:
            name = received(node_id, node)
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

    def probe(node_id: str, node: Any) -> Any:
        try:
            received(node_id, node)
        except Exception as error:
            run.errors.append(error)
            return bt.NodeStatus.FAILURE
        return bt.NodeStatus.SUCCESS

    for node_id, model in sorted(models.items()):
        stub = node_id + STUB_SUFFIX
        if model.category == "Action":

            def on_tick(node: Any, node_id: str = node_id) -> Any:
                return status_of(node_id, node)

            factory.register_simple_stateful_action(stub, on_tick, on_tick, None)
        elif model.category == "Condition":
            factory.register_simple_condition(
                stub, lambda node, node_id=node_id: status_of(node_id, node)
            )
        elif model.category == "Decorator":
            factory.register_simple_action(stub, lambda node, node_id=node_id: probe(node_id, node))
    try:
        factory.register_behavior_tree_from_text(_with_stub_subtrees(document, models))
        run.tree = factory.create_tree(main)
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
