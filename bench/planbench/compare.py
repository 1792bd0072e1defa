"""The learned domain against the true one, action by action, on real states.

A small evaluator of the PDDL the planbench domains and the exports use
(``and or not imply``, the comparisons, ``+ - * /``, atoms, numeric fluents,
``when``, ``increase decrease assign scale-up scale-down``), on states as
`planning.State` holds them (ground atoms and fluents to values; an atom not
in the state is false, the closed world of PDDL).  Two uses:

* `refused_by`: the conjuncts of an action's precondition that are false in a
  state, so a true step that the learned domain refuses says why;
* `effects_check`: every effect of every true action is compared with the
  learned domain on every grounding of the action in a set of states (the
  states of the true plans of the held-out problems).  Where the true action
  is applicable, the learned effects (taken as written, whatever the learned
  precondition says) must give the true new value of each of its targets.
  Where it is not applicable but the learned precondition holds, and the
  domain logs failed steps (attempts that change nothing), the learned effects
  must change nothing; in the other domains such a grounding is one the
  learned domain allows although the true one forbids (counted apart:
  ``allowed_but_forbidden``, each a way to an invalid plan).  An effect is
  **exact** when the learned action has a plain effect on its target and
  every grounding agrees, **conditioned** when the learned effect on its
  target is a ``when`` effect and every grounding agrees (so the condition is
  exact on these states), otherwise **wrong** (some grounding disagrees),
  **missing** (the learned action never writes its target), **left out**
  (the learned domain has no such action) or **unchecked** (no grounding
  applicable in the states).  Parameters are matched by position.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from fractions import Fraction

from planbench.planning import State, sexprs

COMPARE = {">=": lambda a, b: a >= b, "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, "<": lambda a, b: a < b,
           "=": lambda a, b: a == b}
NUMERIC = {"increase", "decrease", "assign", "scale-up", "scale-down"}


class Undefined(Exception):
    """A numeric fluent without a value in the state."""


@dataclass
class Action:
    name: str
    params: list[tuple[str, str]]  # (?var, type)
    precondition: list  # the conjuncts
    effects: list  # the conjuncts (a `when` kept whole)


@dataclass
class Domain:
    name: str
    supertypes: dict[str, str] = field(default_factory=dict)
    actions: dict[str, Action] = field(default_factory=dict)
    functions: frozenset[str] = frozenset()

    def is_a(self, t: str, wanted: str) -> bool:
        while True:
            if t == wanted or wanted == "object":
                return True
            if t not in self.supertypes:
                return False
            t = self.supertypes[t]


def typed_list(words: list) -> list[tuple[str, str]]:
    """``?a ?b - t ?c`` as [(?a, t), (?b, t), (?c, object)]."""
    out, pending, i = [], [], 0
    while i < len(words):
        if words[i] == "-" and i + 1 < len(words):
            out += [(w, words[i + 1]) for w in pending]
            pending, i = [], i + 2
        else:
            pending.append(words[i])
            i += 1
    return out + [(w, "object") for w in pending]


def conjuncts(x) -> list:
    if isinstance(x, list) and x and x[0] == "and":
        return [c for part in x[1:] for c in conjuncts(part)]
    return [] if x in (None, []) else [x]


def read_domain(text: str) -> Domain:
    """The actions, type hierarchy and function names of a domain file."""
    (define,) = [x for x in sexprs(text) if isinstance(x, list) and x and x[0] == "define"][:1]
    domain = Domain("unknown")
    for part in define[1:]:
        if not isinstance(part, list) or not part:
            continue
        if part[0] == "domain":
            domain.name = part[1]
        elif part[0] == ":types":
            domain.supertypes.update({t: s for t, s in typed_list(part[1:]) if t != s})
        elif part[0] == ":functions":
            domain.functions = frozenset(x[0] for x in part[1:] if isinstance(x, list) and x)
        elif part[0] == ":action":
            fields = dict(zip(part[2::2], part[3::2]))
            domain.actions[part[1]] = Action(part[1], typed_list(fields.get(":parameters", [])),
                                             conjuncts(fields.get(":precondition")), conjuncts(fields.get(":effect")))
    return domain


def text(x) -> str:
    return x if isinstance(x, str) else "(" + " ".join(text(i) for i in x) + ")"


def _arg(a: str, binding: dict[str, str]) -> str:
    return binding.get(a, a)


def value(x, binding: dict[str, str], state: State) -> Fraction:
    if isinstance(x, str):
        try:
            return Fraction(x)
        except ValueError:
            raise Undefined(x) from None
    if x[0] in ("+", "*") and len(x) >= 2:
        vals = [value(a, binding, state) for a in x[1:]]
        out = vals[0]
        for v in vals[1:]:
            out = out + v if x[0] == "+" else out * v
        return out
    if x[0] == "-" and len(x) == 2:
        return -value(x[1], binding, state)
    if x[0] in ("-", "/") and len(x) == 3:
        a, b = value(x[1], binding, state), value(x[2], binding, state)
        if x[0] == "/":
            if b == 0:
                raise Undefined(text(x))
            return a / b
        return a - b
    key = (x[0], *(_arg(a, binding) for a in x[1:]))
    v = state.get(key)
    if v is None or isinstance(v, bool):
        raise Undefined(" ".join(key))
    return Fraction(v)


def holds(x, binding: dict[str, str], state: State, functions: frozenset[str]) -> bool:
    head = x[0]
    if head == "and":
        return all(holds(c, binding, state, functions) for c in x[1:])
    if head == "or":
        return any(holds(c, binding, state, functions) for c in x[1:])
    if head == "not":
        return not holds(x[1], binding, state, functions)
    if head == "imply":
        return not holds(x[1], binding, state, functions) or holds(x[2], binding, state, functions)
    if head == "=" and all(isinstance(a, str) and not _is_number(a) for a in x[1:]):
        return _arg(x[1], binding) == _arg(x[2], binding)  # objects
    if head in COMPARE and len(x) == 3:
        return COMPARE[head](value(x[1], binding, state), value(x[2], binding, state))
    return state.get((head, *(_arg(a, binding) for a in x[1:]))) is True


def _is_number(a: str) -> bool:
    try:
        Fraction(a)
    except ValueError:
        return False
    return True


def changes(effects: list, binding: dict[str, str], state: State, functions: frozenset[str]) -> State:
    """The new values the effects give (only the targets they write; deletes before adds)."""
    dels, adds, nums = {}, {}, {}

    def walk(e) -> None:
        if e[0] == "and":
            for c in e[1:]:
                walk(c)
        elif e[0] == "when":
            if holds(e[1], binding, state, functions):
                for c in conjuncts(e[2]):
                    walk(c)
        elif e[0] == "not":
            dels[(e[1][0], *(_arg(a, binding) for a in e[1][1:]))] = False
        elif e[0] in NUMERIC:
            key = (e[1][0], *(_arg(a, binding) for a in e[1][1:]))
            old = value(e[1], binding, state)
            v = value(e[2], binding, state)
            nums[key] = {"increase": old + v, "decrease": old - v, "assign": v, "scale-up": old * v,
                         "scale-down": old / v if v else old}[e[0]]
        else:
            adds[(e[0], *(_arg(a, binding) for a in e[1:]))] = True

    for e in effects:
        walk(e)
    return {**dels, **adds, **nums}


def refused_by(action: Action, args: list[str], state: State, functions: frozenset[str]) -> list[str]:
    """The conjuncts of the action's precondition that are false (or unreadable) in the state."""
    binding = {v: a for (v, _), a in zip(action.params, args)}
    out = []
    for c in action.precondition:
        try:
            ok = holds(c, binding, state, functions)
        except Undefined as exc:
            out.append(f"{text(c)} (undefined: {exc})")
            continue
        if not ok:
            out.append(text(c))
    return out


def targets(effects: list) -> dict[tuple, str]:
    """Per target written (name and variables), "plain" or "when"."""
    out: dict[tuple, str] = {}

    def walk(e, how: str) -> None:
        if e[0] == "and":
            for c in e[1:]:
                walk(c, how)
        elif e[0] == "when":
            for c in conjuncts(e[2]):
                walk(c, "when")
        else:
            atom = e[1] if e[0] == "not" or e[0] in NUMERIC else e
            key = tuple(atom)
            out[key] = "plain" if out.get(key) == "plain" or how == "plain" else how

    for e in effects:
        walk(e, "plain")
    return out


def effects_check(truth: Domain, learned: Domain, objects: list[list[tuple[str, str]]], states: list[list[State]],
                  failed_steps: bool) -> dict:
    """Every true effect against the learned domain, on every grounding in the states (one list of states and
    of typed objects per problem).  Returns per action and effect its status, and the counts."""
    rows = []
    forbidden_allowed = 0
    for action in truth.actions.values():
        mine = learned.actions.get(action.name)
        true_targets = targets(action.effects)
        if mine is not None and len(mine.params) != len(action.params):
            mine = None
        rename = {} if mine is None else {v: w for (v, _), (w, _) in zip(action.params, mine.params)}
        mine_targets = {} if mine is None else targets(mine.effects)
        tally = {t: [0, 0] for t in true_targets}  # target: [agree, disagree]
        example: dict[tuple, str] = {}
        for objs, run in zip(objects, states):
            choices = [[o for o, t in objs if truth.is_a(t, ptype)] for _, ptype in action.params]
            for args in itertools.product(*choices):
                tb = {v: a for (v, _), a in zip(action.params, args)}
                for state in run:
                    try:
                        applicable = all(holds(c, tb, state, truth.functions) for c in action.precondition)
                    except Undefined:
                        applicable = False
                    if mine is None:
                        continue
                    lb = {w: a for (_, _), (w, _), a in zip(action.params, mine.params, args)}
                    if not applicable:
                        try:
                            allowed = all(holds(c, lb, state, learned.functions) for c in mine.precondition)
                        except Undefined:
                            allowed = False
                        if not allowed:
                            continue
                        if not failed_steps:
                            forbidden_allowed += 1
                            continue
                        want: State = {}
                    else:
                        want = changes(action.effects, tb, state, truth.functions)
                    try:
                        got = changes(mine.effects, lb, state, learned.functions)
                    except Undefined as exc:
                        got = {"undefined": str(exc)}
                    for t in true_targets:
                        key = (t[0], *(_arg(a, tb) for a in t[1:]))
                        before = state.get(key, False)
                        ok = got.get(key, before) == want.get(key, before)
                        tally[t][0 if ok else 1] += 1
                        if not ok and t not in example:
                            example[t] = (f"({action.name} {' '.join(args)}): {' '.join(key)} becomes "
                                          f"{want.get(key, before)} in the true domain, {got.get(key, before)} "
                                          f"in the learned")
        for t, (agree, disagree) in tally.items():
            learned_key = tuple(rename.get(a, a) for a in t)
            how = mine_targets.get(learned_key)
            if mine is None:
                status = "left out"
            elif disagree:
                status = "wrong" if how else "missing"
            elif agree == 0:
                status = "unchecked"
            else:
                status = {"plain": "exact", "when": "conditioned", None: "missing"}[how]
                if how is None:  # never changes on these states, and the learned action does not write it
                    status = "unchecked"
            rows.append({"action": action.name, "effect": text(list(t)), "status": status, "agree": agree,
                         "disagree": disagree, **({"example": example[t]} if t in example else {})})
    counts: dict[str, int] = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    return {"effects": len(rows), "counts": counts, "allowed_but_forbidden": forbidden_allowed, "rows": rows}
