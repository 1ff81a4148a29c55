"""Why an action id a user gave is not a feasible action: the message of
:meth:`knowledge.proposals.Engine.action` (an unknown place, an ambiguous or redundant
``@SURFACE``, an infeasible or unknown action)."""

from __future__ import annotations

from knowledge.actions import Proposal
from knowledge.errors import Diagnostic, UsageError, did_you_mean
from knowledge.model import Model


def not_found(model: Model, proposal: Proposal, explained: Proposal, action_id: str,
              argument: str) -> UsageError:
    """The error for ``action_id``, which is not among ``proposal``'s actions; ``explained`` is
    the same proposal with every rejection."""
    state = proposal.state
    base_id = strip_at(action_id)
    same = sorted(aid for aid in proposal.by_id() if strip_at(aid) == base_id)
    why = {r.id: r for r in explained.rejected}.get(base_id)
    surfaces = surfaces_named(action_id)
    unknown = [x for x in surfaces if x not in model.locations]
    if unknown:
        message = (f"'{action_id}': '{unknown[0]}' is not a location of this model"
                   + did_you_mean(unknown[0], model.locations)
                   + (f"; the proposed ones are {', '.join(same)}" if same else ""))
    elif same and base_id == action_id:
        message = (f"'{action_id}' is ambiguous: the object lies in more than one place; "
                   f"name the place with @: {', '.join(same)}")
    elif same and len(same) == 1 and same[0] == base_id:
        found = proposal.by_id()[base_id]
        lies = [x for x in (found.part_source, found.target_source) if x is not None]
        if set(surfaces) <= set(lies):
            message = (f"'{action_id}' names where the object lies, but it lies in one place only: "
                       f"write {base_id}")
        else:
            message = (f"'{action_id}': nothing of that lies on {', '.join(sorted(set(surfaces) - set(lies)))}"
                       f" (it lies on {', '.join(lies)}): write {base_id}")
    elif same:
        message = f"'{action_id}': nothing lies there; the proposed ones are {', '.join(same)}"
    elif why is not None:
        message = f"'{action_id}' is not feasible in this state: {why.reason}: {why.detail}"
    else:
        message = f"'{action_id}' is not an action of this model" + did_you_mean(action_id, proposal.by_id())
    message += f" (state {state.key})"
    return UsageError([Diagnostic(argument, 0, 0, "infeasible-action", message)])


def strip_at(action_id: str) -> str:
    """The id without its ``@SURFACE`` places."""
    return ":".join(part.split("@")[0] for part in action_id.split(":"))


def surfaces_named(action_id: str) -> list[str]:
    """The places named with ``@`` in an action id (``PART@SURFACE``, ``TARGET@SURFACE``)."""
    return [part.split("@", 1)[1] for part in action_id.split(":")[2:] if "@" in part]
