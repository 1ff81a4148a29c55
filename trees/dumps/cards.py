"""The pictures of a compiled policy that fit a screen: the overview and the detail view.

**Overview**: one card per state branch, in process order, :data:`COLUMNS` to a row and as
many rows as fit :data:`PAGE_HEIGHT`; more branches go on further pages.  Every page is at most
:data:`PAGE_WIDTH` × :data:`PAGE_HEIGHT` px (readable at 100 % on a 1920 × 1080 screen: text
is 11 to 18 px).  Each page starts with the tree's shape in one sentence and the teach
fallback, drawn prominently in red, with the deviations of a run and what was taught.  A card
says when (the state, the facts that tell it apart from its siblings), what (the action) and,
after a run, what happened (runs in order with outcome and times; spliced in by teaching).
The full state key and action id are in each card's tooltip (SVG ``<title>``).

**Detail**: one branch down to its guards and atomic skills, one node per row, indented by
depth, each with its node type and parameters.
"""

from __future__ import annotations

from trees.dumps import style
from trees.dumps.model import DumpNode
from trees.dumps.policy import Branch, PolicyView
from trees.dumps.scene import Box, Group, Line, Scene, Text, char_width, chars_fitting
from trees.dumps.text import branch_mark, spliced_as, status_note, wrap

PAGE_WIDTH = 1900  # [px]
PAGE_HEIGHT = 1080  # [px]
MARGIN = 16.0  # [px]
COLUMNS = 4
GAP = 12.0  # [px] between cards
CARD_WIDTH = (PAGE_WIDTH - 2 * MARGIN - (COLUMNS - 1) * GAP) / COLUMNS  # [px]
PAD = 10.0  # [px] inside a card
TEXT = 13.0  # [px] font sizes
SMALL = 11.0
HEADING = 18.0
LEADING = 1.3  # line height / font size

RUN_FILLS = {"ok": "#d3f9d8", "failed": "#ffe3e3", "running": "#d0ebff", "idle": "#f1f3f5"}
PATH_STROKE = "#1c7ed6"
OTHER_STROKE = "#868e96"
SPLICED_STROKE = "#7048e8"
TEACH_STROKE = "#e03131"
LEGEND = ("P: on the taught path.  After a run: green ran and succeeded, red failed, blue still "
          "running, grey not run; dashed purple border: spliced in by teaching during the run.")


def _lines(text: str, width_px: float, size: float, first: str = "", rest: str = "") -> list[str]:
    return wrap(text, first, rest, chars_fitting(width_px, size))


def _fill(b: Branch, with_run: bool) -> str:
    if not with_run:
        return "#ffffff"
    if not b.runs:
        return RUN_FILLS["idle"]
    last = b.runs[-1].ok
    if last is None:
        return RUN_FILLS["running"]
    return RUN_FILLS["ok"] if last else RUN_FILLS["failed"]


def _tooltip(b: Branch) -> str:
    lines = [f"branch {b.order}: from {b.key}", f"action: {b.action}", f"state: {b.state_words}",
             f"tree: child {b.index + 1} of dispatch (sorted by state key)"]
    mark = branch_mark(b)
    if mark:
        lines.append(mark)
    return "\n".join(lines)


def _card(b: Branch, x: float, y: float, with_run: bool) -> tuple[Group, float]:
    inner = CARD_WIDTH - 2 * PAD
    head = f"{b.order}" + ("  P taught path" if b.on_path else "  other taught state")
    rows: list[tuple[str, float, str, bool]] = [(head, SMALL, "#495057", False)]
    rows += [(t, TEXT, "#212529", False) for t in _lines(f"when {b.when}", inner, TEXT, "", "  ")]
    rows += [(t, TEXT, "#212529", True) for t in _lines(f"→ {b.does}", inner, TEXT, "", "  ")]
    mark = branch_mark(b) or ("not run" if with_run else "")
    if mark:
        rows += [(t, SMALL, "#343a40", False) for t in _lines(mark, inner, SMALL, "", "  ")]
    height = 2 * PAD + sum(size * LEADING for _, size, _, _ in rows)
    stroke = SPLICED_STROKE if b.spliced else (PATH_STROKE if b.on_path else OTHER_STROKE)
    group = Group(_tooltip(b), "branch" + (" path" if b.on_path else "") + (" spliced" if b.spliced else ""),
                  data=(("order", str(b.order)), ("key", b.key), ("action", b.action)))
    group.items.append(Box(x, y, CARD_WIDTH, height, _fill(b, with_run), stroke,
                           2.5 if (b.on_path or b.spliced) else 1.2, 6.0, dash=bool(b.spliced)))
    cursor = y + PAD
    for text, size, colour, bold in rows:
        cursor += size * LEADING
        group.items.append(Text(x + PAD, cursor - 0.3 * size, text, size, colour, bold))
    return group, height


def _teach_card(view: PolicyView, y: float) -> tuple[Group, float]:
    width = PAGE_WIDTH - 2 * MARGIN
    inner = width - 2 * PAD
    rows: list[tuple[str, float, bool]] = [("TEACH  (the fallback after every branch)", 14.0, True)]
    rows += [(t, TEXT, False) for t in _lines(
        "a state without a branch, or a branch whose action failed, goes to teaching: the step "
        "taught is learned and spliced into the running tree as a branch (or replaces the "
        "state's branch)", inner, TEXT)]
    for d in view.deviations:
        what = (f"taught {d.taught_words}; {spliced_as(view, d.state, d.branch)}" if d.taught
                else f"{d.how or 'unresolved'}{': ' + d.resolution if d.resolution else ''}")
        rows += [(t, TEXT, True) for t in _lines(
            f"deviation {d.n} at {d.t:.1f} s: {d.kind}: {d.message}; in: {d.state_words} → {what}",
            inner, TEXT, "", "    ")]
    height = 2 * PAD + sum(size * LEADING for _, size, _ in rows)
    tip = "teach: " + "; ".join(f"deviation {d.n}: {d.kind} in {d.state}" for d in view.deviations)
    group = Group(tip if view.deviations else "teach: reached when no branch runs or a branch fails", "teach")
    group.items.append(Box(MARGIN, y, width, height, "#fff5f5", TEACH_STROKE, 3.0, 6.0))
    cursor = y + PAD
    for text, size, bold in rows:
        cursor += size * LEADING
        group.items.append(Text(MARGIN + PAD, cursor - 0.3 * size, text, size,
                                TEACH_STROKE if bold else "#212529", bold))
    return group, height


def _header(view: PolicyView, page: int, pages: int) -> tuple[Group, float]:
    width = PAGE_WIDTH - 2 * MARGIN
    title = f"{view.name}: {len(view.branches)} state branches in process order"
    if pages > 1:
        title += f"  (page {page} of {pages})"
    rows: list[tuple[str, float, bool]] = [(title, HEADING, True)]
    text = ("Each tick: 'final state reached?' ends the run; otherwise perceive the state and run "
            "its branch (the tree tries branches sorted by state key; exactly one matches).")
    if view.common:
        text += f" Every branch's state also has: {view.common}."
    if view.with_run:
        text += f" Run: {view.run_end or 'no end recorded'}."
    rows += [(t, 12.0, False) for t in _lines(text, width, 12.0)]
    rows += [(t, SMALL, False) for t in _lines(LEGEND, width, SMALL)]
    group = Group("", "header")
    cursor = MARGIN
    for t, size, bold in rows:
        cursor += size * LEADING
        group.items.append(Text(MARGIN, cursor - 0.3 * size, t, size, "#212529", bold))
    return group, cursor - MARGIN


def overview_pages(view: PolicyView) -> list[Scene]:
    """The overview (see the module docstring), one scene per page."""
    heights = [_card(b, 0, 0, view.with_run)[1] for b in view.branches]
    rows = [list(range(i, min(i + COLUMNS, len(view.branches))))
            for i in range(0, len(view.branches), COLUMNS)]
    row_heights = [max(heights[i] for i in row) for row in rows]
    header_h = _header(view, 1, 2)[1]
    teach_h = _teach_card(view, 0)[1]
    top = MARGIN + header_h + GAP + teach_h + GAP
    pages_rows: list[list[int]] = [[]]
    y = top
    for r, h in enumerate(row_heights):
        if pages_rows[-1] and y + h > PAGE_HEIGHT - MARGIN:
            pages_rows.append([])
            y = top
        pages_rows[-1].append(r)
        y += h + GAP
    scenes = []
    for number, page_rows in enumerate(pages_rows, start=1):
        scene = Scene(PAGE_WIDTH, 0, f"{view.name}: overview")
        header, header_h = _header(view, number, len(pages_rows))
        scene.groups.append(header)
        teach, teach_h = _teach_card(view, MARGIN + header_h + GAP)
        scene.groups.append(teach)
        y = MARGIN + header_h + GAP + teach_h + GAP
        for r in page_rows:
            for column, i in enumerate(rows[r]):
                x = MARGIN + column * (CARD_WIDTH + GAP)
                scene.groups.append(_card(view.branches[i], x, y, view.with_run)[0])
            y += row_heights[r] + GAP
        scene.height = min(max(y - GAP + MARGIN, 200.0), float(PAGE_HEIGHT))
        scenes.append(scene)
    return scenes


# -- the detail view ---------------------------------------------------------------------------

DETAIL_WIDTH = 1400  # [px]
INDENT = 28.0  # [px] per level
ROW_GAP = 6.0  # [px]


def _node_texts(node: DumpNode) -> tuple[str, str]:
    symbol = style.KIND_STYLES[node.kind].symbol
    title = f"{symbol} {node.name}" if symbol else node.name
    title += status_note(node)
    if node.skill:
        detail = f"skill {node.type} (sequence, memory)"
        if node.attributes:
            detail += ": " + ", ".join(f"{k}={v}" for k, v in node.attributes)
    elif node.kind in ("Sequence", "Selector"):
        detail = f"{node.kind.lower()}, {'memory' if node.memory else 'reactive'}"
    else:
        detail = f"{node.kind.lower()} {node.type}"
        if node.attributes:
            detail += ": " + ", ".join(f"{k}={v}" for k, v in node.attributes)
    return title, detail


def detail_scene(view: PolicyView, branch: Branch, root: DumpNode) -> Scene:
    """One branch down to its guards and atomic skills (see the module docstring)."""
    width = DETAIL_WIDTH - 2 * MARGIN
    scene = Scene(DETAIL_WIDTH, 0, f"{view.name}: branch {branch.order}")
    header = Group(_tooltip(branch), "header")
    y = MARGIN
    texts = _lines(f"branch {branch.order} of {len(view.branches)}"
                   + (" (taught path)" if branch.on_path else "") + f": when {branch.state_words}",
                   width, 16.0, "", "  ")
    texts_small = _lines(f"→ {branch.does}", width, 16.0, "", "  ")
    for t in texts:
        y += 16.0 * LEADING
        header.items.append(Text(MARGIN, y - 5, t, 16.0, "#212529", True))
    for t in texts_small:
        y += 16.0 * LEADING
        header.items.append(Text(MARGIN, y - 5, t, 16.0, "#1c7ed6", True))
    mark = branch_mark(branch)
    if mark or view.with_run:
        for t in _lines(mark or "not run", width, 12.0):
            y += 12.0 * LEADING
            header.items.append(Text(MARGIN, y - 4, t, 12.0, "#343a40"))
    if view.with_run:
        for t in _lines("Statuses are those of the tree's last tick; a '-' node was not ticked "
                        "then, and its '(stale: …)' note is from an earlier tick.", width, SMALL):
            y += SMALL * LEADING
            header.items.append(Text(MARGIN, y - 3, t, SMALL, "#495057"))
    scene.groups.append(header)
    y += GAP
    anchors: list[tuple[float, float]] = []  # (x of the connector, bottom y) by depth

    def visit(node: DumpNode, depth: int) -> None:
        nonlocal y
        x = MARGIN + depth * INDENT
        inner = DETAIL_WIDTH - MARGIN - x - 2 * PAD
        title, detail = _node_texts(node)
        rows = [(t, TEXT, "#212529") for t in _lines(title, inner, TEXT, "", "  ")]
        rows += [(t, SMALL, "#495057") for t in _lines(detail, inner, SMALL, "", "  ")]
        longest = max(len(t) * char_width(s) for t, s, _ in rows)
        box_w = longest + 2 * PAD
        height = 2 * PAD * 0.6 + sum(s * LEADING for _, s, _ in rows)
        kind = style.KIND_STYLES[node.kind]
        lines = [f"{node.name} ({node.kind}: {node.type})"] + [f"{k}={v}" for k, v in node.attributes]
        group = Group("\n".join(lines), f"node {node.kind.lower()}" + (f" {node.status.lower()}" if node.status else ""),
                      data=(("name", node.name),))
        if depth > 0:
            px, _ = anchors[depth - 1]
            group.items.append(Line(((px, anchors[depth - 1][1]), (px, y + height / 2), (x, y + height / 2))))
        group.items.append(Box(x, y, box_w, height, style.fill(node), kind.stroke, 1.5,
                               8.0 if kind.shape in ("rounded", "ellipse") else 0.0))
        cursor = y + PAD * 0.6
        for t, s, colour in rows:
            cursor += s * LEADING
            group.items.append(Text(x + PAD, cursor - 0.3 * s, t, s, colour))
        scene.groups.append(group)
        if len(anchors) <= depth:
            anchors.append((0.0, 0.0))
        anchors[depth] = (x + INDENT / 2, y + height)
        y += height + ROW_GAP
        for child in node.children:
            visit(child, depth + 1)

    visit(root, 0)
    scene.height = y + MARGIN
    right = 0.0
    for group in scene.groups:
        for item in group.items:
            if isinstance(item, Box):
                right = max(right, item.x + item.width)
            elif isinstance(item, Text):
                right = max(right, item.x + len(item.text) * char_width(item.size))
    scene.width = min(float(DETAIL_WIDTH), right + MARGIN)
    return scene
