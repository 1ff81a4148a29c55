"""How each kind of node and each status looks in the pictures (DOT, SVG, PNG).

One table, so that DOT, SVG and the matplotlib PNG agree: composites show their symbol
(sequence ``→``, selector ``?``, parallel ``⇉``), decorators are hexagons, actions boxes and
conditions ellipses.  With statuses, the fill colour is the status colour.
"""

from __future__ import annotations

from dataclasses import dataclass

from trees.dumps.model import DumpNode


@dataclass(frozen=True)
class KindStyle:
    symbol: str
    shape: str  # "rounded", "hexagon", "box", "ellipse", "parallelogram"
    fill: str
    stroke: str


KIND_STYLES: dict[str, KindStyle] = {
    "Sequence": KindStyle("→", "rounded", "#ffd8a8", "#e8590c"),
    "Selector": KindStyle("?", "rounded", "#c5f6fa", "#1098ad"),
    "Parallel": KindStyle("⇉", "parallelogram", "#fff3bf", "#f08c00"),
    "Decorator": KindStyle("◇", "hexagon", "#f1f3f5", "#495057"),
    "Action": KindStyle("", "box", "#ffffff", "#343a40"),
    "Condition": KindStyle("", "ellipse", "#ffffff", "#5f3dc4"),
}

STATUS_FILLS: dict[str, str] = {
    "SUCCESS": "#b2f2bb",
    "FAILURE": "#ffc9c9",
    "RUNNING": "#a5d8ff",
    "INVALID": "#e9ecef",
}

MAX_ATTRIBUTE_LINES = 4
MAX_LINE_CHARS = 40


def _clip(text: str) -> str:
    return text if len(text) <= MAX_LINE_CHARS else text[: MAX_LINE_CHARS - 1] + "…"


def title(node: DumpNode) -> str:
    """The first label line: the symbol of a composite, then the name."""
    symbol = KIND_STYLES[node.kind].symbol
    if node.kind == "Decorator":
        return _clip(node.name)
    return _clip(f"{symbol} {node.name}" if symbol else node.name)


def details(node: DumpNode) -> list[str]:
    """The smaller label lines: memory (and a composite skill's type), decorator type,
    parallel policy, leaf attributes."""
    if node.skill:  # a composite skill: its type (the skill class), then memory
        return [_clip(f"{node.type}, {'memory' if node.memory else 'reactive'}")]
    if node.kind in ("Sequence", "Selector"):
        return ["memory" if node.memory else "reactive"]
    if node.kind == "Parallel":
        policy = node.attribute("policy") or ""
        sync = " sync" if node.attribute("synchronise") == "true" else ""
        return [policy + sync]
    pairs = [f"{k}={v}" for k, v in node.attributes]
    lines = [node.type] if node.kind == "Decorator" else []
    if len(pairs) > MAX_ATTRIBUTE_LINES:
        pairs = pairs[: MAX_ATTRIBUTE_LINES - 1] + [
            f"… {len(pairs) - MAX_ATTRIBUTE_LINES + 1} more"
        ]
    return lines + [_clip(p) for p in pairs]


def fill(node: DumpNode) -> str:
    if node.status is not None:
        return STATUS_FILLS.get(node.status, STATUS_FILLS["INVALID"])
    return KIND_STYLES[node.kind].fill
