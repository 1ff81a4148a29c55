"""Which branch of a compiled policy the detail view shows.

A branch is named by its number in process order (``3``), its state key
(``base@fixture,heater@table,ring@table,tray@table|human=pick_and_place,robot=idle``) or the
action id of its step (``robot:pick_and_insert:heater:base``, when only one branch has it).
Without a choice: the branch spliced in by teaching, else the first whose action failed, else
branch 1.
"""

from __future__ import annotations

from trees.dumps.policy import PolicyView

#: At most this many branches are listed in the error for an unknown name.
LISTED = 60


class BranchChoiceError(ValueError):
    """A detail branch that the tree does not have; the message lists the branches it has."""


def _listing(view: PolicyView) -> str:
    lines = [f"  {b.order}: {b.action}  (from {b.key})" for b in view.branches[:LISTED]]
    if len(view.branches) > LISTED:
        lines.append(f"  ... and {len(view.branches) - LISTED} more")
    return "\n".join(lines)


def choose_branch(view: PolicyView, detail: int | str | None) -> int:
    """The process-order number of the detail view's branch (see the module docstring).
    Raises :class:`BranchChoiceError` naming the choice and listing the branches."""
    if detail is None:
        for b in view.branches:
            if b.spliced:
                return b.order
        for b in view.branches:
            if any(r.ok is False for r in b.runs):
                return b.order
        return 1
    text = str(detail).strip()
    count = len(view.branches)
    if text.isdigit():
        number = int(text)
        if 1 <= number <= count:
            return number
        raise BranchChoiceError(f"branch {number}: the tree has branches 1 to {count}:\n{_listing(view)}")
    for b in view.branches:
        if b.key == text:
            return b.order
    having = [b for b in view.branches if b.action == text]
    if len(having) == 1:
        return having[0].order
    if having:
        numbers = ", ".join(str(b.order) for b in having)
        raise BranchChoiceError(f"'{text}' is the step of branches {numbers}: name one by its number "
                                f"or state key:\n{_listing(view)}")
    raise BranchChoiceError(f"'{text}' is no branch number, state key or action id of this tree; "
                            f"its branches:\n{_listing(view)}")
