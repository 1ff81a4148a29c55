"""The cross-reference checks of a model file (after the schema): names that refer to other
names, action classes whose parameter kinds fit their steps, compounds without cycles; then the
typed :class:`~knowledge.model.Model`.  :func:`knowledge.model.load_model` runs them."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from knowledge.errors import did_you_mean, one_of
from knowledge.model import (
    ANY_LOCATION,
    SELF_ROLE,
    Agent,
    AtomicAction,
    CompositeAction,
    Compound,
    Location,
    Model,
    Param,
    PartType,
    Step,
)
from knowledge.schema import (
    Ctx,
    LDict,
    LStr,
    join,
)
from knowledge.yamlio import Mark


class Semantics:
    """Cross-reference checks on a schema-valid document, then the typed :class:`Model`."""

    def __init__(self, doc: LDict, ctx: Ctx):
        self.doc = doc
        self.ctx = ctx

    # -- helpers ---------------------------------------------------------------------------

    def ref(self, name: LStr, known: Iterable[str], what: str, hint: str = "") -> bool:
        known = list(known)
        if name in known:
            return True
        self.ctx.error(name.mark, "dangling-reference", name.path,
                       f"no {what} named '{name}'; expected one of {one_of(known)}"
                       + did_you_mean(name, known) + hint)
        return False

    def key_mark(self, mapping: LDict, key: str) -> Mark:
        return mapping.key_marks.get(key, mapping.mark)

    def inconsistent(self, mark: Mark, path: str, message: str) -> None:
        self.ctx.error(mark, "inconsistent", path, message)

    # -- the checks --------------------------------------------------------------------------

    def build(self) -> Model | None:
        d = self.doc
        agents: LDict = d["agents"]
        locations: LDict = d["locations"]
        parts: LDict = d["parts"]
        compounds: LDict = d.get("compounds") or _empty(d, "compounds")
        actions: LDict = d["actions"]
        groups: LDict = d.get("action_groups") or _empty(d, "action_groups")
        agent_types = sorted({a["type"] for a in agents.values()})

        # Names shared across namespaces.
        for name in compounds:
            if name in parts:
                self.ctx.error(self.key_mark(compounds, name), "duplicate-name", join("compounds", name),
                               f"'{name}' is already a part type (line {self.key_mark(parts, name).line})")
        objects = list(parts) + [c for c in compounds if c not in parts]
        for name in locations:
            if name in objects or name == ANY_LOCATION:
                self.ctx.error(self.key_mark(locations, name), "duplicate-name", join("locations", name),
                               f"'{name}' is already {'reserved' if name == ANY_LOCATION else 'an object name'}")
        for name in groups:
            if name in actions:
                self.ctx.error(self.key_mark(groups, name), "duplicate-name", join("action_groups", name),
                               f"'{name}' is already an action class (line {self.key_mark(actions, name).line})")
        for name in agents:
            if "+" in name:
                pass  # excluded by the name pattern; kept for clarity

        # Compounds: references, one compound per pair, no cycles.
        pairs: dict[tuple[str, str], str] = {}
        for name, comp in compounds.items():
            ok = self.ref(comp["insert"], objects, "object") & self.ref(comp["onto"], objects, "object")
            if not ok:
                continue
            if comp["insert"] == name or comp["onto"] == name:
                self.ctx.error(self.key_mark(compounds, name), "compound-cycle", join("compounds", name),
                               f"'{name}' is made from itself")
                continue
            pair = (str(comp["insert"]), str(comp["onto"]))
            if pair in pairs:
                self.ctx.error(comp["insert"].mark, "duplicate-name", comp.path,
                               f"'{pair[0]}' onto '{pair[1]}' already makes '{pairs[pair]}'; "
                               "one pair can make only one compound")
            pairs[pair] = name
        self._check_cycles(compounds, parts)

        # Action classes.
        atomic_names = [n for n, a in actions.items() if a["level"] == "atomic"]
        for name, act in actions.items():
            self._check_action(name, act, actions, groups, atomic_names, agent_types, locations)

        # Groups.
        for members in groups.values():
            for m in members:
                self.ref(m, actions, "action class")

        # Capabilities and affordances.
        caps: LDict = d["capabilities"]
        for t, names in caps.items():
            self.ref(LStr(t, self.key_mark(caps, t), join("capabilities", t)), agent_types, "agent type",
                     " (capabilities are keyed by agent type)")
            for n in names:
                if self.ref(n, actions, "action class") and n not in atomic_names:
                    self.inconsistent(n.mark, n.path, f"'{n}' is a {actions[n]['level']} action; capabilities "
                                      "list atomic action classes (basic and collaborative ones follow from their steps)")
        affs: LDict = d["affordances"]
        for obj, per_type in affs.items():
            self.ref(LStr(obj, self.key_mark(affs, obj), join("affordances", obj)), objects, "object")
            for t, names in per_type.items():
                self.ref(LStr(t, self.key_mark(per_type, t), join(join("affordances", obj), t)), agent_types,
                         "agent type")
                for n in names:
                    if not self.ref(n, actions, "action class"):
                        continue
                    if actions[n]["level"] != "atomic" or actions[n].get("acts_on") != "part":
                        self.inconsistent(n.mark, n.path, f"'{n}' is not an atomic action that acts on a part; "
                                          "affordances list those")

        # Initial and final states.
        init: LDict = d["initial"]
        for loc, objs in init["objects"].items():
            lname = LStr(loc, self.key_mark(init["objects"], loc), join("initial.objects", loc))
            if self.ref(lname, locations, "location") and locations[loc]["kind"] != "surface":
                self.inconsistent(lname.mark, lname.path, f"'{loc}' is a pose; objects lie on surfaces")
            for o in objs:
                self.ref(o, objects, "object")
        last: LDict = init.get("last") or _empty(init, "initial.last")
        for agent, prev in last.items():
            self.ref(LStr(agent, self.key_mark(last, agent), join("initial.last", agent)), agents, "agent")
            self.ref(prev, actions, "action class")
        if any(a not in last for a in agents) and "idle" not in actions:
            self.ctx.error(init.mark, "missing-key", "initial.last",
                           "agents not listed here start after 'idle', but there is no action class 'idle'")
        fin: LDict = d["final"]
        for loc, objs in fin["objects"].items():
            lname = LStr(loc, self.key_mark(fin["objects"], loc), join("final.objects", loc))
            if loc != ANY_LOCATION and self.ref(lname, list(locations) + [ANY_LOCATION], "location") \
                    and locations[loc]["kind"] != "surface":
                self.inconsistent(lname.mark, lname.path, f"'{loc}' is a pose; objects lie on surfaces")
            for o in objs:
                self.ref(o, objects, "object")

        if self.ctx.diagnostics:
            return None
        return self._typed(agents, locations, parts, compounds, caps, affs, groups, actions, init, fin)

    def _check_cycles(self, compounds: LDict, parts: LDict) -> None:
        """Report each cycle of compounds made from each other once, at its first member."""
        state: dict[str, int] = {}
        reported: set[frozenset[str]] = set()

        def visit(name: str, stack: list[str]) -> None:
            if name not in compounds or name in parts or state.get(name) == 2:
                return
            if state.get(name) == 1:
                cycle = stack[stack.index(name):]
                if frozenset(cycle) not in reported:
                    reported.add(frozenset(cycle))
                    first = min(cycle, key=lambda n: self.key_mark(compounds, n).line)
                    i = cycle.index(first)
                    ordered = cycle[i:] + cycle[:i] + [first]
                    self.ctx.error(self.key_mark(compounds, first), "compound-cycle", join("compounds", first),
                                   "compounds are made from each other in a cycle: " + " -> ".join(ordered))
                return
            state[name] = 1
            comp = compounds[name]
            for child in (comp["insert"], comp["onto"]):
                if child != name:
                    visit(str(child), stack + [name])
            state[name] = 2

        for name in compounds:
            visit(name, [])

    def _check_action(self, name: str, act: LDict, actions: LDict, groups: LDict, atomic_names: list[str],
                      agent_types: list[str], locations: LDict) -> None:
        path = join("actions", name)
        level = act["level"]
        if level == "atomic":
            for key in ("roles", "part", "after", "steps"):
                if key in act:
                    self.inconsistent(self.key_mark(act, key), join(path, key),
                                      f"'{key}' belongs to basic and collaborative actions, not atomic ones")
            target = act.get("target")
            if target is not None and (not isinstance(target, str) or target not in ("part", "location", "pose")):
                self.inconsistent(self.key_mark(act, "target"), join(path, "target"),
                                  "an atomic action's target is `part`, `location` or `pose`")
            return
        for key in ("acts_on", "step_only"):
            if key in act:
                self.inconsistent(self.key_mark(act, key), join(path, key), f"'{key}' belongs to atomic actions")
        if "steps" not in act:
            self.ctx.error(act.mark, "missing-key", join(path, "steps"), f"a {level} action needs `steps`")
            return
        if level == "basic":
            if "roles" in act:
                self.inconsistent(self.key_mark(act, "roles"), join(path, "roles"),
                                  "a basic action has one agent (role `self`); roles belong to collaborative actions")
            roles = {SELF_ROLE: None}
        else:
            if "roles" not in act:
                self.ctx.error(act.mark, "missing-key", join(path, "roles"),
                               "a collaborative action needs `roles` (role name -> agent type)")
                return
            roles = dict(act["roles"])
            for t in act["roles"].values():
                self.ref(t, agent_types, "agent type")
        role_names = list(roles)
        target = act.get("target")
        if isinstance(target, str) and target not in ("object", "location"):
            self.inconsistent(self.key_mark(act, "target"), join(path, "target"),
                              f"a {level} action's target is `object`, `location` or {{held_by: ROLE}}")
        holds: dict[str, set[str]] = {}  #: parameter -> the roles holding its object, step by step
        for key in ("part", "target"):
            binding = act.get(key)
            if isinstance(binding, dict):
                self.ref(binding["held_by"], role_names, "role", f" of action '{name}'")
                holds[key] = {str(binding["held_by"])}
        if len(holds) == 2 and holds["part"] == holds["target"]:
            self.inconsistent(self.key_mark(act, "target"), join(path, "target"),
                              f"part and target are both what role '{min(holds['part'])}' holds, "
                              "but a hand holds one object")
        # Prerequisites.
        after = act.get("after")
        if after is not None:
            alternatives = after if isinstance(after, list) else [after]
            names_form = all(isinstance(a, str) for a in alternatives)
            maps_form = all(isinstance(a, dict) for a in alternatives)
            if not (names_form or maps_form):
                self.inconsistent(self.key_mark(act, "after"), join(path, "after"),
                                  "write `after` either as a list of names or as role mappings, not both")
            elif names_form and level != "basic":
                self.inconsistent(self.key_mark(act, "after"), join(path, "after"),
                                  "a collaborative action's prerequisites name the role: {ROLE: [actions]}")
            else:
                for alt in alternatives:
                    if isinstance(alt, LStr):
                        self.ref(alt, list(actions) + list(groups), "action class or group")
                        continue
                    for role, names in alt.items():
                        self.ref(LStr(role, self.key_mark(alt, role), join(join(path, "after"), role)),
                                 role_names, "role", f" of action '{name}'")
                        for n in names:
                            self.ref(n, list(actions) + list(groups), "action class or group")
        # Steps.
        used_roles = set()
        uses = set()
        for i, step in enumerate(act["steps"]):
            spath = join(join(path, "steps"), i)
            role = step.get("by", LStr(SELF_ROLE, step.mark, join(spath, "by")))
            if not self.ref(role, role_names, "role", f" of action '{name}'"):
                continue
            used_roles.add(str(role))
            do = step["do"]
            if not self.ref(do, atomic_names, "atomic action class",
                            " (steps are atomic actions)" if do in actions else ""):
                continue
            atom = actions[do]
            acts = atom.get("acts_on") == "part"
            atarget = atom.get("target")
            if acts and "part" not in step:
                self.inconsistent(step.mark, spath, f"a '{do}' step acts on a part: give `part: part` or `part: target`")
            if not acts and "part" in step:
                self.inconsistent(self.key_mark(step, "part"), join(spath, "part"), f"'{do}' does not act on a part")
            if "part" in step:
                uses.add(str(step["part"]))
                self._check_param_kind(act, step, "part", do, role, spath, holds)
            if "onto" in step:
                self._check_param_kind(act, step, "onto", do, role, spath, holds)
            _follow(holds, step, do, str(role))
            wants_onto = atarget == "part"
            wants_at = atarget in ("location", "pose")
            if wants_onto != ("onto" in step):
                self.inconsistent(step.mark, spath, f"a '{do}' step " + ("needs `onto`" if wants_onto else "takes no `onto`"))
            elif "onto" in step:
                uses.add(str(step["onto"]))
                if step["onto"] == step.get("part"):
                    self.inconsistent(self.key_mark(step, "onto"), join(spath, "onto"), "a part cannot go onto itself")
            if wants_at != ("at" in step):
                self.inconsistent(step.mark, spath, f"a '{do}' step " + ("needs `at`" if wants_at else "takes no `at`"))
            elif "at" in step:
                at = step["at"]
                if at == "target":
                    uses.add("target")
                    if not (isinstance(target, str) and target == "location"):
                        self.inconsistent(self.key_mark(step, "at"), join(spath, "at"),
                                          "`at: target` needs the action's target to be `location`")
                elif self.ref(at, locations, "location", " (or `target`)"):
                    kind = locations[at]["kind"]
                    if kind != ("surface" if atarget == "location" else "pose"):
                        self.inconsistent(self.key_mark(step, "at"), join(spath, "at"),
                                          f"'{do}' goes to a {'surface' if atarget == 'location' else 'pose'}; "
                                          f"'{at}' is a {kind}")
            if do == "receive" or "from" in step:
                if "from" not in step:
                    self.inconsistent(step.mark, spath, "a 'receive' step needs `from: ROLE`")
                elif self.ref(step["from"], role_names, "role", f" of action '{name}'") and step["from"] == role:
                    self.inconsistent(self.key_mark(step, "from"), join(spath, "from"), "a role cannot receive from itself")
        if "target" in uses and target is None:
            self.inconsistent(act.mark, path, "the steps use `target` but the action declares no `target`")
        if target is not None and "target" not in uses:
            self.inconsistent(self.key_mark(act, "target"), join(path, "target"), "no step uses the target")
        if "part" not in uses:
            self.inconsistent(act.mark, path, "no step acts on `part`")
        if level == "collaborative" and len(used_roles) < 2:
            self.inconsistent(act.mark, path, "a collaborative action needs steps by two or more roles")

    def _check_param_kind(self, act: LDict, step: LDict, key: str, do: str, role: str, spath: str,
                          holds: dict[str, set[str]]) -> None:
        """The parameter a step acts on (``part:``) or inserts onto (``onto:``) must be of a
        kind the step can handle: an object, never a location; a ``pick`` takes an object
        lying on a surface (not one that a role holds at that step); an insert goes onto what
        another role holds, never onto what the inserting role holds itself.  ``holds`` says
        which roles hold each parameter's object when the step starts."""
        param = str(step[key])
        mark = self.key_mark(step, key)
        holders = holds.get(param, set())
        if param == "target" and act.get(param) == "location":
            self.inconsistent(mark, join(spath, key),
                              f"a '{do}' step {'acts on' if key == 'part' else 'goes onto'} an object; "
                              "the action's target is a location")
        elif key == "part" and do == "pick" and holders:
            self.inconsistent(mark, join(spath, key),
                              f"a 'pick' step takes an object lying on a surface; '{param}' is what role "
                              f"'{min(holders)}' holds (a step takes it over with `receive`)")
        elif key == "onto" and role in holders:
            self.inconsistent(mark, join(spath, key),
                              f"role '{role}' inserts onto '{param}', which it holds itself; an insert goes "
                              "onto an object on a surface or in another role's hand")

    def _typed(self, agents: LDict, locations: LDict, parts: LDict, compounds: LDict, caps: LDict, affs: LDict,
               groups: LDict, actions: LDict, init: LDict, fin: LDict) -> Model:
        group_sets = {g: frozenset(str(m) for m in members) for g, members in groups.items()}

        def expand(names: Iterable[str]) -> frozenset[str]:
            out: set[str] = set()
            for n in names:
                out |= group_sets.get(n, {n})
            return frozenset(out)

        atomic: dict[str, AtomicAction] = {}
        composite: dict[str, CompositeAction] = {}
        for name, act in actions.items():
            if act["level"] == "atomic":
                atomic[name] = AtomicAction(name, act.get("acts_on") == "part", act.get("target"),
                                            bool(act.get("step_only", False)), act.get("doc", ""))
                continue
            if act["level"] == "basic":
                roles: tuple[tuple[str, str | None], ...] = ((SELF_ROLE, None),)
            else:
                roles = tuple((str(r), str(t)) for r, t in act["roles"].items())
            part_b = act.get("part")
            part = Param("held", str(part_b["held_by"])) if isinstance(part_b, dict) else Param("object")
            tgt_b = act.get("target")
            if isinstance(tgt_b, dict):
                target: Param | None = Param("held", str(tgt_b["held_by"]))
            elif tgt_b is None:
                target = None
            else:
                target = Param(str(tgt_b))
            after_b = act.get("after")
            if after_b is None:
                after: tuple[Mapping[str, frozenset[str]], ...] = ()
            elif isinstance(after_b, list) and all(isinstance(a, str) for a in after_b):
                after = ({SELF_ROLE: expand(after_b)},)
            else:
                alts = after_b if isinstance(after_b, list) else [after_b]
                after = tuple({str(r): expand(ns) for r, ns in alt.items()} for alt in alts)
            steps = tuple(
                Step(str(s.get("by", SELF_ROLE)), str(s["do"]), _opt(s.get("part")), _opt(s.get("onto")),
                     _opt(s.get("at")), _opt(s.get("from")))
                for s in act["steps"]
            )
            composite[name] = CompositeAction(name, act["level"], roles, part, target, after, steps,
                                              act.get("doc", ""))
        return Model(
            name=str(self.doc["name"]),
            title=self.doc.get("title", ""),
            description=self.doc.get("description", ""),
            source=self.ctx.file,
            agents={n: Agent(n, str(a["type"])) for n, a in agents.items()},
            locations={n: Location(n, str(loc["kind"]), _tuple(loc.get("position")), loc.get("doc", ""))
                       for n, loc in locations.items()},
            parts={n: PartType(n, _tuple(p["size"]), p["mass"], _tuple(p.get("color")) or (0.6, 0.6, 0.6, 1.0),
                               p.get("mesh")) for n, p in parts.items()},
            compounds={n: Compound(n, str(c["insert"]), str(c["onto"]),
                                   _tuple(c.get("offset")) or (0.0, 0.0, 0.0)) for n, c in compounds.items()},
            capabilities={str(t): frozenset(str(x) for x in names) for t, names in caps.items()},
            affordances={str(o): {str(t): frozenset(str(x) for x in ns) for t, ns in per.items()}
                         for o, per in affs.items()},
            groups=group_sets,
            atomic=atomic,
            composite=composite,
            initial_objects=tuple((str(o), str(loc)) for loc, objs in init["objects"].items() for o in objs),
            initial_last={a: str((init.get("last") or {}).get(a, "idle")) for a in agents},
            final_objects=tuple((str(o), str(loc)) for loc, objs in fin["objects"].items() for o in objs),
        )


def _follow(holds: dict[str, set[str]], step: LDict, do: str, role: str) -> None:
    """Which roles hold each parameter's object after ``step`` (as the engine runs it)."""
    part, onto = str(step.get("part")), str(step.get("onto"))
    if do in ("pick", "receive") and "part" in step:
        holds[part] = {role} | ({str(step["from"])} if do == "receive" and "from" in step else set())
    elif do == "place" and "part" in step:
        holds.pop(part, None)
    elif do == "insert" and "part" in step and "onto" in step:
        under = holds.get(onto, set())
        if under:
            holds[part] = holds[onto] = under | {role}
        else:
            holds.pop(part, None)
    elif do == "release":
        for roles in holds.values():
            roles.discard(role)


def _empty(doc: LDict, key: str) -> LDict:
    out = LDict()
    out.mark = doc.mark
    out.path = key
    out.key_marks = {}
    return out


def _opt(value: Any) -> str | None:
    return None if value is None else str(value)


def _tuple(value: Any) -> Any:
    return None if value is None else tuple(float(v) for v in value)
