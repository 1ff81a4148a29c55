"""A tidy layered layout of a tree for the pictures, without Graphviz.

Each node is a box sized from its label; each subtree gets the width of the larger of its own
box and its children's subtrees side by side; a parent is centred over its children (or its
children under it when it is the wider); rows are as tall as their tallest node.  Subtrees
never overlap, and the same tree always gets the same coordinates.  Units are SVG pixels
[px], y pointing down.
"""

from __future__ import annotations

import unicodedata
from dataclasses import dataclass

from trees.dumps import style
from trees.dumps.model import DumpNode

CHAR_WIDTH = 7.2  # [px] of the 12 px monospace title font
DETAIL_CHAR_WIDTH = 6.0  # [px] of the 10 px detail font
TITLE_HEIGHT = 16.0  # [px]
DETAIL_HEIGHT = 13.0  # [px]
PAD_X = 12.0  # [px] inside a box, each side
PAD_Y = 8.0  # [px] inside a box, top and bottom
GAP_X = 16.0  # [px] between sibling subtrees
GAP_Y = 36.0  # [px] between rows
MARGIN = 12.0  # [px] around the picture
# Ellipses and hexagons need more room than a box for the same text.
SHAPE_WIDTH_FACTOR: dict[str, float] = {"ellipse": 1.3, "hexagon": 1.15, "parallelogram": 1.15}


def text_width(text: str, char_width: float) -> float:
    """Width of a monospace text [px]; wide East Asian characters count twice."""
    cells = sum(2 if unicodedata.east_asian_width(c) in "WF" else 1 for c in text)
    return cells * char_width


@dataclass(frozen=True)
class Placed:
    """A node with its box: centre x, top y, width and height [px]; ``index`` is preorder."""

    node: DumpNode
    index: int
    parent: int | None
    depth: int
    x: float
    y: float
    width: float
    height: float
    title: str
    details: tuple[str, ...]


@dataclass(frozen=True)
class Layout:
    nodes: tuple[Placed, ...]
    width: float
    height: float


def _size(node: DumpNode) -> tuple[float, float, str, tuple[str, ...]]:
    title = style.title(node)
    details = tuple(style.details(node))
    text = max(
        [text_width(title, CHAR_WIDTH)] + [text_width(d, DETAIL_CHAR_WIDTH) for d in details]
    )
    factor = SHAPE_WIDTH_FACTOR.get(style.KIND_STYLES[node.kind].shape, 1.0)
    width = round(factor * (text + 2 * PAD_X))
    height = TITLE_HEIGHT + DETAIL_HEIGHT * len(details) + 2 * PAD_Y
    return float(width), height, title, details


def layout(root: DumpNode) -> Layout:
    """Lay a tree out (see the module docstring)."""
    sizes: dict[int, tuple[float, float, str, tuple[str, ...]]] = {}
    flat: list[tuple[DumpNode, int | None, int]] = []  # node, parent index, depth

    def collect(node: DumpNode, parent: int | None, depth: int) -> int:
        index = len(flat)
        flat.append((node, parent, depth))
        sizes[index] = _size(node)
        kids = [collect(child, index, depth + 1) for child in node.children]
        children[index] = kids
        return index

    children: dict[int, list[int]] = {}
    collect(root, None, 0)

    subtree: dict[int, float] = {}

    def measure(index: int) -> float:
        kids = children[index]
        span = sum(measure(k) for k in kids) + GAP_X * max(len(kids) - 1, 0)
        subtree[index] = max(sizes[index][0], span)
        return subtree[index]

    measure(0)

    centre: dict[int, float] = {}

    def place(index: int, left: float) -> None:
        kids = children[index]
        width = sizes[index][0]
        span = sum(subtree[k] for k in kids) + GAP_X * max(len(kids) - 1, 0)
        cursor = left + (subtree[index] - span) / 2
        for k in kids:
            place(k, cursor)
            cursor += subtree[k] + GAP_X
        if kids and width < span:
            middle = (centre[kids[0]] + centre[kids[-1]]) / 2
            low, high = left + width / 2, left + subtree[index] - width / 2
            centre[index] = min(max(middle, low), high)
        else:
            centre[index] = left + subtree[index] / 2

    place(0, MARGIN)

    depth_count = max(d for _, _, d in flat) + 1
    row_height = [0.0] * depth_count
    for index, (_, _, depth) in enumerate(flat):
        row_height[depth] = max(row_height[depth], sizes[index][1])
    row_top = [MARGIN]
    for depth in range(1, depth_count):
        row_top.append(row_top[-1] + row_height[depth - 1] + GAP_Y)

    placed = tuple(
        Placed(
            node=node,
            index=index,
            parent=parent,
            depth=depth,
            x=centre[index],
            y=row_top[depth] + (row_height[depth] - sizes[index][1]) / 2,
            width=sizes[index][0],
            height=sizes[index][1],
            title=sizes[index][2],
            details=sizes[index][3],
        )
        for index, (node, parent, depth) in enumerate(flat)
    )
    width = subtree[0] + 2 * MARGIN
    height = row_top[-1] + row_height[-1] + MARGIN
    return Layout(nodes=placed, width=width, height=height)
