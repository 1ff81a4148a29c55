"""Safe YAML with locations: every node keeps its file, line and column.

PyYAML's ``safe_load`` silently keeps the last of duplicate keys, reads ``no`` as false and
``1:30`` as 90 (YAML 1.1), and raises a bare ``RecursionError`` on deep nesting.  This module
composes the document into PyYAML's node graph (which carries marks) and converts it into
:class:`YNode` objects that keep the raw text of each scalar, so that a schema can reject
those surprises where they matter, with ``FILE:LINE:COL`` in every message.

Only the safe subset is accepted: no tags other than the standard ones, one document per file.
Aliases are expanded, within a budget of :data:`MAX_NODES` nodes (an alias bomb is rejected).
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from knowledge.errors import Diagnostic

#: Deepest nesting accepted (mappings and sequences).
MAX_DEPTH = 64
#: Most nodes accepted after alias expansion.
MAX_NODES = 200_000
#: Largest file accepted [bytes].
MAX_BYTES = 4 * 1024 * 1024

#: Longest integer read [digits] (Python refuses to convert more than 4300).
_MAX_DIGITS = 4000

_BOOL_TAG = "tag:yaml.org,2002:bool"
_INT_TAG = "tag:yaml.org,2002:int"
_FLOAT_TAG = "tag:yaml.org,2002:float"
_NULL_TAG = "tag:yaml.org,2002:null"
_STR_TAG = "tag:yaml.org,2002:str"
_MAP_TAG = "tag:yaml.org,2002:map"
_SEQ_TAG = "tag:yaml.org,2002:seq"


@dataclass(frozen=True)
class Mark:
    """A position in a file: 1-based line and column."""

    file: str
    line: int
    column: int


@dataclass
class YNode:
    """A located YAML node.

    ``kind`` is ``"map"``, ``"seq"`` or ``"scalar"``.  For a map, ``items`` holds
    ``(key, value)`` pairs in document order (keys are scalar nodes); for a sequence,
    ``items`` holds the elements; for a scalar, ``raw`` is its text, ``tag`` what YAML 1.1
    resolved it to (``bool``, ``int``, ``float``, ``null``, ``str``), ``plain`` whether it was
    written unquoted, and ``value`` the Python value (YAML 1.2 rules: only ``true``/``false``
    are booleans; a YAML-1.1-only boolean or sexagesimal number stays a string and is flagged
    by :attr:`yaml11`).
    """

    kind: str
    mark: Mark
    items: list[Any] = field(default_factory=list)
    raw: str = ""
    tag: str = ""
    plain: bool = True
    value: Any = None

    def get(self, key: str) -> YNode | None:
        """The value node of ``key`` in a map, or None."""
        for k, v in self.items:
            if k.raw == key:
                return v
        return None

    def keys(self) -> list[str]:
        return [k.raw for k, _ in self.items]

    def pairs(self) -> Iterator[tuple[YNode, YNode]]:
        yield from self.items

    @property
    def yaml11(self) -> str | None:
        """What YAML 1.1 would silently have read this plain scalar as, if that differs from
        its text: ``"boolean false"``, ``"number 90"``, ... (None when unambiguous)."""
        if self.kind != "scalar" or not self.plain:
            return None
        if self.tag == "bool" and self.raw.lower() not in ("true", "false"):
            truth = self.raw.lower() in ("yes", "y", "on")
            return f"boolean {str(truth).lower()}"
        if self.tag in ("int", "float") and ":" in self.raw:
            return f"number {_yaml11_number(self.raw)}"
        return None


def _yaml11_number(raw: str) -> Any:
    try:
        return yaml.safe_load(raw)
    except (yaml.YAMLError, ValueError):  # e.g. more digits than Python converts
        return raw


def _scalar_value(node: yaml.ScalarNode) -> tuple[str, Any]:
    """Resolve a scalar with YAML 1.2 core rules; return (short tag, value)."""
    raw = node.value
    tag = node.tag
    plain = node.style is None
    if not plain or tag == _STR_TAG:
        return "str", raw
    if tag == _BOOL_TAG:
        low = raw.lower()
        if low in ("true", "false"):
            return "bool", low == "true"
        return "bool", raw  # YAML 1.1 only: keep the text, flagged by YNode.yaml11
    if tag == _NULL_TAG:
        return "null", None
    if tag == _INT_TAG:
        if ":" in raw:
            return "int", raw
        try:
            return "int", int(raw.replace("_", ""), 0)
        except ValueError:
            return "int", _yaml11_number(raw)
    if tag == _FLOAT_TAG:
        if ":" in raw:
            return "float", raw
        try:
            return "float", float(raw.replace("_", ""))
        except ValueError:
            return "float", _yaml11_number(raw)
    return "str", raw


class _Budget:
    def __init__(self) -> None:
        self.nodes = 0
        self.marks: dict[int, Mark] = {}  # id of a PyYAML node -> its mark (aliases share it)


def read_text(path: Path, display: str) -> str:
    """Read a UTF-8 file or raise :class:`YamlFileError` with a diagnostic.

    Only a regular file is read (a device such as ``/dev/zero`` or a named pipe is refused
    before reading), and never more than :data:`MAX_BYTES`."""
    try:
        info = os.stat(path)
    except OSError as exc:
        raise YamlFileError(
            Diagnostic(display, 1, 1, "file-not-found", f"cannot read the file: {exc.strerror}")
        ) from None
    if stat.S_ISDIR(info.st_mode):
        raise YamlFileError(Diagnostic(display, 1, 1, "not-a-file", "this is a folder; give a YAML file"))
    if not stat.S_ISREG(info.st_mode):
        raise YamlFileError(Diagnostic(display, 1, 1, "not-a-file",
                                       "this is not a regular file (a device, a pipe or a socket); give a YAML file"))
    if info.st_size > MAX_BYTES:
        raise YamlFileError(
            Diagnostic(display, 1, 1, "too-large", f"the file has {info.st_size} bytes; at most {MAX_BYTES} are accepted")
        )
    try:
        with open(path, "rb") as stream:
            data = stream.read(MAX_BYTES + 1)
    except OSError as exc:
        raise YamlFileError(
            Diagnostic(display, 1, 1, "file-not-found", f"cannot read the file: {exc.strerror}")
        ) from None
    if len(data) > MAX_BYTES:  # grown since stat
        raise YamlFileError(Diagnostic(display, 1, 1, "too-large", f"the file has more than {MAX_BYTES} bytes"))
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise YamlFileError(
            Diagnostic(display, line, column, "yaml-syntax",
                       f"the file is not UTF-8 text ({exc.reason} at byte {exc.start})")
        ) from None


class YamlFileError(Exception):
    """A file could not be read or parsed as YAML at all (one diagnostic)."""

    def __init__(self, diagnostic: Diagnostic):
        self.diagnostic = diagnostic
        super().__init__(str(diagnostic))


#: PyYAML's own (pure Python) messages are kept for files up to this size [characters]; a
#: larger file with a syntax error is reported with libyaml's wording.
_PURE_MESSAGES_CHARS = 2_000_000


def parse(text: str, display: str) -> tuple[YNode | None, list[Diagnostic]]:
    """Parse ``text`` (one YAML document) into a located tree.

    Returns ``(root, diagnostics)``.  Structural problems that stop parsing (syntax errors,
    too deep, too many nodes, unsupported tags) give ``root = None``; duplicate keys are
    reported in ``diagnostics`` while the first occurrence is kept, so that every problem of
    a file can be reported at once.

    The events come from libyaml when it is available (fast); the nesting depth and the node
    budget are enforced while the document is composed, so a huge or deep document is
    refused after reading only as much of it as the limits allow.
    """
    diagnostics: list[Diagnostic] = []
    fast = getattr(yaml, "CSafeLoader", None)
    try:
        try:
            graph = _compose(fast or yaml.SafeLoader, text, display)
        except yaml.YAMLError as exc:
            if "maximum nesting depth" in str(exc):  # libyaml's own limit, far above ours
                mark = getattr(exc, "problem_mark", None)
                line, column = (mark.line + 1, mark.column + 1) if mark else (1, 1)
                return None, [Diagnostic(display, line, column, "too-deep",
                                         f"the document nests deeper than {MAX_DEPTH} levels")]
            if fast is None or len(text) > _PURE_MESSAGES_CHARS:
                raise
            graph = _compose(yaml.SafeLoader, text, display)  # PyYAML's wording of the error
    except _Abort as abort:
        return None, [abort.diagnostic]
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        what = f"#x{exc.character:04x}" if isinstance(exc.character, int) else repr(exc.character)
        return None, [Diagnostic(display, line, column, "yaml-syntax",
                                 f"control character {what} is not allowed in YAML text")]
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else 0
        col = mark.column + 1 if mark else 0
        problem = (exc.problem or exc.context or "invalid YAML").splitlines()[0]
        if "expected a single document" in str(exc):
            problem = "the file holds more than one YAML document; write one"
        return None, [Diagnostic(display, line, col, "yaml-syntax", problem)]
    except yaml.YAMLError as exc:  # pragma: no cover - unmarked PyYAML errors are rare
        return None, [Diagnostic(display, 1, 1, "yaml-syntax", str(exc).splitlines()[0])]
    if graph is None:
        return None, [Diagnostic(display, 1, 1, "wrong-type", "the file is empty; expected a mapping")]
    budget = _Budget()
    try:
        root = _convert(graph, display, 0, budget, diagnostics)
    except _Abort as abort:
        return None, [abort.diagnostic]
    return root, diagnostics


def _compose(loader_class: Any, text: str, display: str) -> yaml.Node | None:
    """Compose the single document of ``text`` into PyYAML nodes, from ``loader_class``'s
    events, refusing more than :data:`MAX_NODES` nodes or nesting deeper than
    :data:`MAX_DEPTH` as soon as either is reached."""
    loader = loader_class(text)
    try:
        return _EventComposer(loader, display).document()
    finally:
        loader.dispose()


class _EventComposer:
    """PyYAML's composer, with the limits checked on every event (PyYAML's own builds the
    whole tree, recursively, before anything can be checked)."""

    def __init__(self, loader: Any, display: str):
        self.loader = loader
        self.display = display
        self.anchors: dict[str, yaml.Node] = {}
        self.sizes: dict[int, int] = {}  # id of an anchored node -> its size with aliases expanded
        self.nodes = 0

    def document(self) -> yaml.Node | None:
        events = self.loader
        events.get_event()  # stream start
        if events.check_event(yaml.StreamEndEvent):
            return None
        events.get_event()  # document start
        node = self.node(0)
        events.get_event()  # document end
        if not events.check_event(yaml.StreamEndEvent):
            event: Any = events.get_event()
            raise yaml.composer.ComposerError("expected a single document in the stream", node.start_mark,
                                              "but found another document", event.start_mark)
        return node

    def _limit(self, event: Any, depth: int, size: int = 1) -> None:
        self.nodes += size
        line, column = event.start_mark.line + 1, event.start_mark.column + 1
        if self.nodes > MAX_NODES:
            raise _Abort(Diagnostic(self.display, line, column, "too-large",
                                    f"the document has more than {MAX_NODES} nodes (aliases expanded)"))
        if depth > MAX_DEPTH:
            raise _Abort(Diagnostic(self.display, line, column, "too-deep",
                                    f"the document nests deeper than {MAX_DEPTH} levels"))

    def node(self, depth: int) -> yaml.Node:
        events = self.loader
        event: Any = events.get_event()
        if isinstance(event, yaml.AliasEvent):
            if event.anchor not in self.anchors:
                where: Any = event.start_mark
                raise yaml.composer.ComposerError(None, None, f"found undefined alias {event.anchor!r}", where)
            target = self.anchors[event.anchor]
            self._limit(event, depth, self.sizes.get(id(target), 1))  # an alias bomb stops here
            return target
        self._limit(event, depth)
        anchor = event.anchor
        if anchor is None:
            return self._compose(event, depth)
        before = self.nodes
        node = self._compose(event, depth)
        self.sizes[id(node)] = self.nodes - before + 1
        return node

    def _compose(self, event: Any, depth: int) -> yaml.Node:
        events = self.loader
        anchor = event.anchor
        if anchor is not None and anchor in self.anchors:
            raise yaml.composer.ComposerError(f"found duplicate anchor {anchor!r}; first occurrence",
                                              self.anchors[anchor].start_mark, "second occurrence",
                                              event.start_mark)
        tag = event.tag
        start: Any = event.start_mark  # (libyaml's marks have the same fields as PyYAML's)
        node: yaml.Node
        if isinstance(event, yaml.ScalarEvent):
            if tag is None or tag == "!":
                tag = events.resolve(yaml.ScalarNode, event.value, event.implicit)
            end: Any = event.end_mark
            # (libyaml marks a plain scalar with style '', PyYAML with None)
            node = yaml.ScalarNode(tag, event.value, start, end, style=event.style or None)
            if anchor is not None:
                self.anchors[anchor] = node
            return node
        if isinstance(event, yaml.SequenceStartEvent):
            if tag is None or tag == "!":
                tag = events.resolve(yaml.SequenceNode, None, event.implicit)
            node = yaml.SequenceNode(tag, [], start, None, flow_style=event.flow_style)
            if anchor is not None:
                self.anchors[anchor] = node
            while not events.check_event(yaml.SequenceEndEvent):
                node.value.append(self.node(depth + 1))
            node.end_mark = events.get_event().end_mark
            return node
        if tag is None or tag == "!":
            tag = events.resolve(yaml.MappingNode, None, event.implicit)
        node = yaml.MappingNode(tag, [], start, None, flow_style=event.flow_style)
        if anchor is not None:
            self.anchors[anchor] = node
        while not events.check_event(yaml.MappingEndEvent):
            key = self.node(depth + 1)
            node.value.append((key, self.node(depth + 1)))
        node.end_mark = events.get_event().end_mark
        return node


class _Abort(Exception):
    def __init__(self, diagnostic: Diagnostic):
        self.diagnostic = diagnostic


def _mark(node: yaml.Node, display: str) -> Mark:
    return Mark(display, node.start_mark.line + 1, node.start_mark.column + 1)


def _convert(
    node: yaml.Node, display: str, depth: int, budget: _Budget, diagnostics: list[Diagnostic]
) -> YNode:
    budget.nodes += 1
    mark = budget.marks.get(id(node))
    if mark is None:
        mark = budget.marks[id(node)] = _mark(node, display)
    if budget.nodes > MAX_NODES:
        raise _Abort(
            Diagnostic(display, mark.line, mark.column, "too-large",
                       f"the document expands to more than {MAX_NODES} nodes (aliases included)")
        )
    if depth > MAX_DEPTH:
        raise _Abort(
            Diagnostic(display, mark.line, mark.column, "too-deep", f"the document nests deeper than {MAX_DEPTH} levels")
        )
    if isinstance(node, yaml.ScalarNode):
        if node.tag not in (_BOOL_TAG, _INT_TAG, _FLOAT_TAG, _NULL_TAG, _STR_TAG):
            # Timestamps, binary, custom tags: keep the text, typed as a string.
            if node.tag.startswith("!"):
                raise _Abort(Diagnostic(display, mark.line, mark.column, "yaml-syntax",
                                        f"unsupported tag {node.tag}; only plain YAML is accepted"))
            return YNode("scalar", mark, raw=node.value, tag="str", plain=node.style is None, value=node.value)
        if node.tag == _INT_TAG and len(node.value) > _MAX_DIGITS:
            diagnostics.append(Diagnostic(display, mark.line, mark.column, "bad-value",
                                          f"a number of {len(node.value)} digits is too long to read "
                                          f"(at most {_MAX_DIGITS})"))
            return YNode("scalar", mark, raw=node.value, tag="str", plain=False, value=node.value)
        tag, value = _scalar_value(node)
        return YNode("scalar", mark, raw=node.value, tag=tag, plain=node.style is None, value=value)
    if isinstance(node, yaml.SequenceNode):
        if node.tag != _SEQ_TAG:
            raise _Abort(Diagnostic(display, mark.line, mark.column, "yaml-syntax",
                                    f"unsupported tag {node.tag}; only plain YAML is accepted"))
        seq = YNode("seq", mark)
        seq.items = [_convert(child, display, depth + 1, budget, diagnostics) for child in node.value]
        return seq
    assert isinstance(node, yaml.MappingNode)
    if node.tag != _MAP_TAG:
        raise _Abort(Diagnostic(display, mark.line, mark.column, "yaml-syntax",
                                f"unsupported tag {node.tag}; only plain YAML is accepted"))
    out = YNode("map", mark)
    seen: dict[str, Mark] = {}
    for key_node, value_node in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            raise _Abort(Diagnostic(display, key_node.start_mark.line + 1, key_node.start_mark.column + 1,
                                    "yaml-syntax", "merge keys ('<<') are not supported; write the keys out"))
        key = _convert(key_node, display, depth + 1, budget, diagnostics)
        if key.kind != "scalar":
            diagnostics.append(Diagnostic(display, key.mark.line, key.mark.column, "wrong-type",
                                          "a mapping key must be a plain name, not a mapping or a list"))
            continue
        if key.raw in seen:
            first = seen[key.raw]
            diagnostics.append(Diagnostic(
                display, key.mark.line, key.mark.column, "duplicate-key",
                f"key '{key.raw}' appears twice in this mapping (first at line {first.line}); "
                "YAML would silently keep only the last one",
            ))
            continue
        seen[key.raw] = key.mark
        out.items.append((key, _convert(value_node, display, depth + 1, budget, diagnostics)))
    return out


def load_file(path: str | os.PathLike[str]) -> tuple[YNode | None, list[Diagnostic], str]:
    """Read and parse a file.  Returns ``(root, diagnostics, display_name)``."""
    display = str(path)
    try:
        text = read_text(Path(path), display)
    except YamlFileError as exc:
        return None, [exc.diagnostic], display
    root, diagnostics = parse(text, display)
    return root, diagnostics, display
