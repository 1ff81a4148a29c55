"""The learning rule of teach-by-choosing: one-step Q-learning on the teacher's choices.

A *state* is identified by its canonical key (a string) and an *action* by its stable id
(``human:pick_and_hold:base``).  A :class:`Profile` is one teacher's Q-table for one process.

The rule
--------
``Q(s, a)`` starts at 0 for every pair.  When the teacher, in state ``s``, chooses action
``a`` and the process reaches ``s'``:

1. the chosen action gets the reward ``r`` and is backed up with standard one-step
   Q-learning::

       Q(s, a) <- Q(s, a) + alpha * (r + gamma * V(s') - Q(s, a))
       V(s')    = 0                              if s' is final (terminal: no bootstrap)
                = max(0, max_a' Q(s', a'))        otherwise (unknown actions count 0)

2. every *other* action already known in ``s`` (taught there earlier, now passed over) is
   pulled towards 0, keeping the fraction ``decay`` of its value::

       Q(s, b) <- decay * Q(s, b)                for every known b != a in s

   This is the same update with target 0 and step size ``1 - decay``: being proposed and
   not chosen earns nothing and leads nowhere the teacher wanted.

Only the row of ``s`` changes; every other state keeps its values, so several taught
variants coexist: a state reached only by one variant keeps that variant's choice.

Parameters (:class:`LearningParams`, written into every policy file):

=========  =======  ===============================================================
``alpha``  1.0      the cell is deterministic (``s' = f(s, a)``), so nothing needs
                    averaging: one choice is enough, as in the paper, where a chosen
                    state–action pair "is stored with the highest Q value possible"
``gamma``  0.5      the value of a choice also says how much taught process follows it
                    (``Q`` grows towards ``r / (1 - gamma) = 2`` along a long taught path)
``reward`` 1.0      the scale; every bound below is proportional to it
``decay``  0.25     must satisfy ``0 < decay < alpha * (1 - gamma)`` (here 0.25 < 0.5)
=========  =======  ===============================================================

The promise: the most recent choice wins
----------------------------------------
After *any* teaching history, in every state ``s`` that was taught, the greedy action is the
one chosen there most recently, and the actions taught in ``s`` rank by how recently each was
last chosen, ahead of every action never taught in ``s`` (which counts 0).

Why recency, not frequency: a teacher who chooses differently in a state is correcting the
process, and one click must be enough for the correction to take effect (a mistaken click is
taken back with undo, not by teaching the old choice several times more).

Proof (``r > 0``).  Let ``M = r / (1 - gamma)``.

* All values stay in ``[0, M]``: they start at 0; the chosen update is a convex combination
  (``alpha <= 1``) of the old value and the target ``r + gamma V(s')`` with
  ``0 <= V(s') <= M``, so the target and the result lie in ``[0, M]``; a decay keeps the sign
  and shrinks.
* A value just chosen is at least ``alpha * r``: the old value is ``>= 0`` and the target is
  ``>= r``.
* A row changes only when its own state is taught.  Consider ``s`` after its teaching
  history, and an action ``b`` taught there; let ``j(b)`` be the number of times ``s`` was
  taught since ``b`` was last chosen there (``j = 0`` for the latest choice).  Each of those
  times decayed ``b`` once, so::

      decay**j(b) * alpha * r  <=  Q(s, b)  <=  decay**j(b) * M

* If ``b`` was last chosen more recently than ``c``, then ``j(c) >= j(b) + 1`` and
  ``Q(s, c) <= decay**(j(b)+1) * M < decay**j(b) * alpha * r <= Q(s, b)``, because
  ``decay * M < alpha * r`` is exactly ``decay < alpha * (1 - gamma)``; and every taught
  action has ``Q > 0`` (``decay > 0``), ahead of the untaught ones.

In floating point the order among actions passed over several hundred times in a row (values
below ~1e-300) is lost when they underflow to 0; the greedy action, ``>= alpha * r``, never is.

With the default parameters every value is a dyadic fraction, so short histories are exact in
floating point and the tests compare hand-computed values with ``==``.

Ranking and undo
----------------
:func:`rank` orders proposals by this teacher's Q, then by the sum of the other teachers'
Q-values (a prior: what colleagues taught, for states this teacher has not taught), then by
action id.  :meth:`Profile.undo` takes back the last update and restores every value exactly.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

#: Default step size of the chosen action's update.
ALPHA = 1.0
#: Default discount factor.
GAMMA = 0.5
#: Default reward of the teacher's choice.
REWARD = 1.0
#: Default fraction of its value that a passed-over action keeps.
DECAY = 0.25


@dataclass(frozen=True)
class LearningParams:
    """The parameters of the rule; see the module docstring for the constraint and the proof.

    Raises ``ValueError`` (naming the parameter, the value and the allowed range) when the
    parameters would break the promise that the most recent choice wins.
    """

    alpha: float = ALPHA
    gamma: float = GAMMA
    reward: float = REWARD
    decay: float = DECAY

    def __post_init__(self) -> None:
        for problem in self.problems():
            raise ValueError(problem[1])

    def problems(self) -> list[tuple[str, str]]:
        """``(parameter, message)`` for each violated constraint (empty when valid)."""
        return check_params(self.alpha, self.gamma, self.reward, self.decay)

    @property
    def bound(self) -> float:
        """The largest value any Q can reach: ``reward / (1 - gamma)``."""
        return self.reward / (1.0 - self.gamma)

    def as_dict(self) -> dict[str, float]:
        return {"alpha": self.alpha, "gamma": self.gamma, "reward": self.reward, "decay": self.decay}


def check_params(alpha: float, gamma: float, reward: float, decay: float) -> list[tuple[str, str]]:
    """The constraints of :class:`LearningParams` as ``(parameter, message)`` pairs."""
    out: list[tuple[str, str]] = []
    values = {"alpha": alpha, "gamma": gamma, "reward": reward, "decay": decay}
    for name, value in values.items():
        if not math.isfinite(value):
            out.append((name, f"{name} must be a finite number, got {value!r}"))
    if out:
        return out
    if not 0.0 < alpha <= 1.0:
        out.append(("alpha", f"alpha must be in (0, 1], got {alpha!r}"))
    if not 0.0 <= gamma < 1.0:
        out.append(("gamma", f"gamma must be in [0, 1), got {gamma!r}"))
    if not reward > 0.0:
        out.append(("reward", f"reward must be > 0, got {reward!r}"))
    if out:
        return out
    limit = alpha * (1.0 - gamma)
    if not 0.0 < decay < limit:
        out.append((
            "decay",
            f"decay must be in (0, alpha*(1-gamma)) = (0, {limit!r}) so that the most recent "
            f"choice wins, got {decay!r}",
        ))
    return out


@dataclass(frozen=True)
class Step:
    """One taught step of an episode: in ``state`` the teacher chose ``action``; the process
    reached ``next``.  ``n`` is the profile's update number that recorded it."""

    n: int
    state: str
    action: str
    next: str


@dataclass
class Episode:
    """One taught sequence.  ``id`` is the update number of its first step; ``final`` is set
    when the teacher marked its last state final."""

    id: int
    steps: list[Step] = field(default_factory=list)
    final: bool = False


@dataclass(frozen=True)
class Change:
    """What one update did, so that it can be taken back exactly.

    ``before`` holds, for every action of the row of ``state`` that the update wrote, its
    previous value (``None``: absent); ``after`` the values it wrote.  ``kind`` is
    ``"choice"`` (a taught step) or ``"final"`` (a state marked final).
    """

    n: int
    kind: str
    episode: int
    state: str
    action: str | None = None
    next: str | None = None
    before: tuple[tuple[str, float | None], ...] = ()
    after: tuple[tuple[str, float], ...] = ()
    final_before: bool = False
    sets_final: bool = False
    episode_final_before: bool = False
    new_episode: bool = False
    descriptions_before: tuple[tuple[str, str | None], ...] = ()


class Profile:
    """One teacher's Q-table for one process, with its taught episodes.

    ``q[state][action]`` holds the known values (an absent pair is 0); ``final`` the states
    marked final; ``descriptions`` readable text per state; ``updates`` counts every update
    ever made (it never decreases, also not on undo, so that update numbers stay unique).
    """

    def __init__(self, process: str, teacher: str, params: LearningParams | None = None):
        self.process = process
        self.teacher = teacher
        self.params = params or LearningParams()
        self.q: dict[str, dict[str, float]] = {}
        self.final: set[str] = set()
        self.descriptions: dict[str, str] = {}
        self.episodes: list[Episode] = []
        self.updates = 0
        self.history: list[Change] = []

    # -- reading ---------------------------------------------------------------------------

    def value(self, state: str, action: str) -> float:
        """``Q(state, action)``; 0 when unknown."""
        return self.q.get(state, {}).get(action, 0.0)

    def values(self, state: str) -> dict[str, float]:
        """A copy of the known values in ``state``."""
        return dict(self.q.get(state, {}))

    def state_value(self, state: str) -> float:
        """``V(state)``: 0 for a final state (no bootstrap), else ``max(0, max_a Q)``."""
        if state in self.final:
            return 0.0
        return max(self.q.get(state, {}).values(), default=0.0)

    def greedy(self, state: str) -> str | None:
        """The action with the highest value in ``state`` (ties: smallest id), or None when
        nothing was taught there."""
        row = self.q.get(state)
        if not row:
            return None
        return min(row, key=lambda action: (-row[action], action))

    def known_states(self) -> list[str]:
        """Every state the profile says something about (values, final flag or text), sorted."""
        return sorted(set(self.q) | self.final | set(self.descriptions))

    def episode(self, episode_id: int) -> Episode | None:
        for ep in self.episodes:
            if ep.id == episode_id:
                return ep
        return None

    def snapshot(self) -> dict[str, object]:
        """Everything the profile holds, as plain data (for comparisons and tests)."""
        return {
            "process": self.process,
            "teacher": self.teacher,
            "params": self.params.as_dict(),
            "q": {s: dict(sorted(row.items())) for s, row in sorted(self.q.items()) if row},
            "final": sorted(self.final),
            "descriptions": dict(sorted(self.descriptions.items())),
            "episodes": [
                (ep.id, ep.final, [(st.n, st.state, st.action, st.next) for st in ep.steps])
                for ep in self.episodes
            ],
        }

    # -- learning --------------------------------------------------------------------------

    def update(
        self,
        state: str,
        action: str,
        next_state: str,
        *,
        final: bool = False,
        episode: int | None = None,
        descriptions: Mapping[str, str] | None = None,
    ) -> Change:
        """Learn that the teacher chose ``action`` in ``state`` and the process reached
        ``next_state`` (final when ``final``: no bootstrap, and the state is marked final).

        ``episode`` is the id returned in :attr:`Change.episode` by the previous step of the
        same taught sequence; ``None`` starts a new episode.  ``descriptions`` gives readable
        text for states (typically ``state`` and ``next_state``).
        """
        if not state or not action or not next_state:
            raise ValueError("state, action and next_state must be non-empty strings")
        descriptions = dict(descriptions or {})
        desc_before = tuple((s, self.descriptions.get(s)) for s in sorted(descriptions))
        final_before = next_state in self.final
        ep, new_episode = self._episode_for(episode)
        ep_final_before = ep.final
        if final:
            self.final.add(next_state)
            ep.final = True
        row = self.q.setdefault(state, {})
        p = self.params
        target = p.reward + p.gamma * self.state_value(next_state)
        old = row.get(action, 0.0)
        before: list[tuple[str, float | None]] = []
        after: list[tuple[str, float]] = []
        for other in sorted(row):
            if other != action:
                before.append((other, row[other]))
                row[other] = p.decay * row[other]
                after.append((other, row[other]))
        before.append((action, row.get(action)))
        row[action] = old + p.alpha * (target - old)
        after.append((action, row[action]))
        self.descriptions.update(descriptions)
        self.updates += 1
        ep.steps.append(Step(self.updates, state, action, next_state))
        change = Change(
            n=self.updates,
            kind="choice",
            episode=ep.id,
            state=state,
            action=action,
            next=next_state,
            before=tuple(before),
            after=tuple(after),
            final_before=final_before,
            sets_final=final and not final_before,
            episode_final_before=ep_final_before,
            new_episode=new_episode,
            descriptions_before=desc_before,
        )
        self.history.append(change)
        return change

    def mark_final(self, state: str, *, episode: int | None = None) -> Change:
        """Mark ``state`` final (the process is complete there): it will not be bootstrapped
        from.  With ``episode`` (an existing episode's id), that episode is marked as having
        reached a final state."""
        ep_final_before = False
        ep = self.episode(episode) if episode is not None else None
        if ep is not None:
            ep_final_before = ep.final
            ep.final = True
        final_before = state in self.final
        self.final.add(state)
        self.updates += 1
        change = Change(
            n=self.updates,
            kind="final",
            episode=episode if episode is not None else 0,
            state=state,
            final_before=final_before,
            episode_final_before=ep_final_before,
        )
        self.history.append(change)
        return change

    def describe(self, state: str, text: str) -> None:
        """Set the readable description of ``state`` (not an update: not undone)."""
        self.descriptions[state] = text

    def _episode_for(self, episode: int | None) -> tuple[Episode, bool]:
        if episode is not None:
            found = self.episode(episode)
            if found is not None:
                return found, False
            new_id = episode
        else:
            # The update number of its first step: unique for ever, also across sessions and
            # after undo, so that a session never continues another session's episode.
            new_id = self.updates + 1
        ep = Episode(new_id)
        self.episodes.append(ep)
        return ep, True

    # -- undo ------------------------------------------------------------------------------

    def undo(self) -> Change | None:
        """Take back the last update made through this object; returns it (None if none)."""
        if not self.history:
            return None
        change = self.history.pop()
        self.revert(change)
        return change

    def revert(self, change: Change) -> bool:
        """Take back ``change``, which may have been made on another copy of this profile
        (another session, merged through the policy store).

        The values are restored exactly when no later update was made in the same state;
        otherwise that later update is newer and its values are kept (returns False).  The
        step is removed from its episode either way.
        """
        exact = True
        if change.kind == "choice":
            later = any(
                st.n > change.n and st.state == change.state
                for ep in self.episodes
                for st in ep.steps
            )
            ep = self.episode(change.episode)
            if ep is not None:
                ep.steps = [st for st in ep.steps if st.n != change.n]
                ep.final = change.episode_final_before
                if change.new_episode and not ep.steps:
                    self.episodes.remove(ep)
            if later:
                exact = False
            else:
                row = self.q.setdefault(change.state, {})
                for action, value in change.before:
                    if value is None:
                        row.pop(action, None)
                    else:
                        row[action] = value
                if not row:
                    del self.q[change.state]
            if change.sets_final and change.next is not None:
                self.final.discard(change.next)
            for state, text in change.descriptions_before:
                if text is None:
                    self.descriptions.pop(state, None)
                else:
                    self.descriptions[state] = text
        else:
            if not change.final_before:
                self.final.discard(change.state)
            ep = self.episode(change.episode)
            if ep is not None:
                ep.final = change.episode_final_before
        return exact

    # -- copying ---------------------------------------------------------------------------

    def copy(self) -> Profile:
        other = Profile(self.process, self.teacher, self.params)
        other.q = {s: dict(row) for s, row in self.q.items()}
        other.final = set(self.final)
        other.descriptions = dict(self.descriptions)
        other.episodes = [Episode(ep.id, list(ep.steps), ep.final) for ep in self.episodes]
        other.updates = self.updates
        other.history = list(self.history)
        return other


def rank(
    actions: Iterable[str],
    state_key: str,
    profile: Profile | None,
    others: Sequence[Profile] = (),
    remaining: Mapping[str, int] | None = None,
) -> list[str]:
    """Order the proposed ``actions`` in ``state_key``: highest Q of this teacher first; among
    equal values (notably the actions this teacher never taught here, all 0), the highest sum
    of the other teachers' Q-values (their profiles are a prior); then, where the model's state
    space is known, the fewest actions still needed after the action to finish the process
    (``remaining``: action id -> steps; an action that cannot lead to the end comes last);
    then by action id.

    Duplicates in ``actions`` are dropped; the result is deterministic for any input order.
    """
    own = profile.values(state_key) if profile is not None else {}
    rows = [other.values(state_key) for other in others]
    togo = remaining or {}

    def key(action: str) -> tuple[float, float, float, str]:
        prior = math.fsum(row.get(action, 0.0) for row in rows)
        return (-own.get(action, 0.0), -prior, float(togo.get(action, math.inf)), action)

    return sorted(set(actions), key=key)
