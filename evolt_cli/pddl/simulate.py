"""Plans run under a domain's semantics: the states a plan goes through (``import pddl`` of plans).

A :class:`World` is a PDDL state: the ground atoms that hold and the values of
the numeric fluents, kept exact (:class:`~fractions.Fraction`, so ``0.1 + 0.2``
is ``3/10`` and a long plan accumulates no rounding).  :func:`run_plan`
starts from a problem's ``:init`` and, step by step:

1. checks the step: the action exists, takes this many objects, each object
   is one of the problem's and of the parameter's type (or a subtype);
2. checks the precondition in the current state under the step's binding --
   ``and``, ``or``, ``not``, ``imply``, ``forall`` / ``exists`` over the
   problem's objects of the variable's type, atoms, ``(= ?x ?y)`` between
   objects, and numeric comparisons of expressions built with ``+ - * /`` from
   numbers and fluents; a reference to a fluent without a value is false (as
   planners read it);
3. applies the effect with PDDL's semantics: every part is evaluated in the
   state *before* the step (the conditions of ``when`` and the right-hand
   sides of ``increase``, ``decrease``, ``assign``, ``scale-up``,
   ``scale-down``), ``forall`` effects for every matching object, deletes
   before adds.

Every refusal is a :class:`~evolt_cli.errors.DataError` located in the plan
file, at the step, and names what failed: ``(at t1 l2) does not hold``, ``(>=
(fuel a1) 12) is false: (fuel a1) is 5``.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Iterator

from ..errors import DataError, Pos, Related
from .reading import OBJECT, Domain, Problem
from .sexpr import PlanStep


@dataclass(frozen=True, slots=True)
class World:
    atoms: frozenset[tuple[str, ...]]
    fluents: tuple[tuple[tuple[str, ...], Fraction], ...]  # sorted
    floats: frozenset[tuple[str, ...]] = frozenset()  # fluents a float took part in (as Python would type them)


class _Unmet(Exception):
    """A precondition part that does not hold, as text."""


def _ancestors(domain: Domain, t: str) -> list[str]:
    out = [t]
    while out[-1] in domain.types and domain.types[out[-1]] != out[-1] and len(out) < 64:
        out.append(domain.types[out[-1]])
    return out if out[-1] == OBJECT else [*out, OBJECT]


def is_a(domain: Domain, t: str, declared: str) -> bool:
    """Is a value of type ``t`` one of type ``declared`` (``(either a b)`` included)?"""
    if declared.startswith("(either "):
        return any(is_a(domain, t, d) for d in declared[8:-1].split())
    return declared in _ancestors(domain, t)


class _Eval:
    def __init__(self, domain: Domain, problem: Problem, atoms: frozenset, fluents: dict, floats: frozenset = frozenset()) -> None:
        self.domain, self.problem = domain, problem
        self.atoms, self.fluents = atoms, fluents
        self.floats, self.float_seen = floats, False

    def ground(self, term: Any, binding: dict[str, str]) -> str:
        name = str(term.name)
        return binding.get(name, name) if type(term).__name__ == "Variable" else name

    def atom(self, x: Any, binding: dict[str, str]) -> tuple[str, ...]:
        return (str(x.name), *(self.ground(t, binding) for t in x.terms))

    def value(self, x: Any, binding: dict[str, str]) -> Fraction:
        kind = type(x).__name__
        if kind == "NumericValue":
            self.float_seen |= isinstance(x.value, float)
            return Fraction(str(x.value))
        if kind == "NumericFunction":
            key = self.atom(x, binding)
            if key not in self.fluents:
                raise _Unmet(f"{_show(key)} has no value")
            self.float_seen |= key in self.floats
            return self.fluents[key]
        if kind == "UnaryMinus":
            return -self.value(x.argument if hasattr(x, "argument") else x.operands[0], binding)
        values = [self.value(o, binding) for o in x.operands]
        if kind == "Minus" and len(values) == 1:
            return -values[0]
        out = values[0]
        for v in values[1:]:
            if kind == "Plus":
                out += v
            elif kind == "Minus":
                out -= v
            elif kind == "Times":
                out *= v
            elif kind == "Divide":
                if v == 0:
                    raise _Unmet(f"{x} divides by zero")
                out /= v
            else:
                raise _Unmet(f"cannot evaluate {x}")
        return out

    def objects(self, variables: Any) -> Iterator[dict[str, str]]:
        names = sorted(variables, key=lambda v: str(v.name))
        choices = []
        for v in names:
            declared = sorted(str(t) for t in v.type_tags) or [OBJECT]
            kind = declared[0] if len(declared) == 1 else "(either " + " ".join(declared) + ")"
            choices.append([o for o, t in sorted(self.problem.objects.items()) if is_a(self.domain, t, kind)])
        def rec(i: int, acc: dict[str, str]) -> Iterator[dict[str, str]]:
            if i == len(names):
                yield dict(acc)
                return
            for o in choices[i]:
                acc[str(names[i].name)] = o
                yield from rec(i + 1, acc)
        yield from rec(0, {})

    def check(self, x: Any, binding: dict[str, str]) -> None:
        """Raise :class:`_Unmet` naming the first part of ``x`` that does not hold."""
        if not self.holds(x, binding):
            kind = type(x).__name__
            if kind == "And":
                for part in x.operands:
                    self.check(part, binding)
            raise _Unmet(self.text(x, binding) + self.why(x, binding))

    def why(self, x: Any, binding: dict[str, str]) -> str:
        kind = type(x).__name__
        if kind in _COMPARE:
            parts = []
            for o in x.operands:
                if type(o).__name__ != "NumericValue":
                    try:
                        parts.append(f"{self.text(o, binding)} is {_num(self.value(o, binding))}")
                    except _Unmet as err:
                        parts.append(str(err))
            return " is false" + (": " + ", ".join(parts) if parts else "")
        if kind == "Predicate":
            return " does not hold"
        return " is false"

    def text(self, x: Any, binding: dict[str, str]) -> str:
        text = str(x)
        for var, obj in sorted(binding.items(), key=lambda kv: -len(kv[0])):
            text = text.replace(f"?{var}", obj)
        return text

    def holds(self, x: Any, binding: dict[str, str]) -> bool:
        kind = type(x).__name__
        if kind == "And":
            return all(self.holds(o, binding) for o in x.operands)
        if kind == "Or":
            return any(self.holds(o, binding) for o in x.operands)
        if kind == "Not":
            return not self.holds(x.argument, binding)
        if kind == "Imply":
            a, b = x.operands
            return not self.holds(a, binding) or self.holds(b, binding)
        if kind == "Predicate":
            return self.atom(x, binding) in self.atoms
        if kind == "EqualTo" and hasattr(x, "left"):  # between objects
            return self.ground(x.left, binding) == self.ground(x.right, binding)
        if kind in ("ForallCondition", "ExistsCondition"):
            cases = (self.holds(x.condition, {**binding, **b}) for b in self.objects(x.variables))
            return all(cases) if kind == "ForallCondition" else any(cases)
        if kind in _COMPARE:
            try:
                values = [self.value(o, binding) for o in x.operands]
            except _Unmet:
                return False
            return all(_COMPARE[kind](a, b) for a, b in zip(values, values[1:]))
        raise _Unmet(f"cannot evaluate {x}")

    def effects(self, x: Any, binding: dict[str, str], out: tuple[set, set, dict, set]) -> None:
        adds, deletes, updates, floats = out
        kind = type(x).__name__
        if kind == "And":
            for o in x.operands:
                self.effects(o, binding, out)
        elif kind == "Not":
            deletes.add(self.atom(x.argument, binding))
        elif kind == "Predicate":
            adds.add(self.atom(x, binding))
        elif kind == "When":
            if self.holds(x.condition, binding):
                self.effects(x.effect, binding, out)
        elif kind == "Forall":
            for b in self.objects(x.variables):
                self.effects(x.effect, {**binding, **b}, out)
        elif kind in _UPDATE:
            target, expr = x.operands
            key = self.atom(target, binding)
            self.float_seen = kind != "Assign" and key in self.floats
            rhs = self.value(expr, binding)
            if self.float_seen or kind == "ScaleDown":
                floats.add(key)
            if kind != "Assign" and key not in self.fluents:
                raise _Unmet(f"{_show(key)} has no value to {_UPDATE[kind]}")
            old = self.fluents.get(key, Fraction(0))
            if kind == "ScaleDown" and rhs == 0:
                raise _Unmet(f"{x} divides by zero")
            new = {"Increase": old + rhs, "Decrease": old - rhs, "Assign": rhs, "ScaleUp": old * rhs}.get(kind, old / rhs if rhs else old)
            if key in updates and updates[key] != new:
                raise _Unmet(f"two effects give {_show(key)} different values")
            updates[key] = new
        else:
            raise _Unmet(f"cannot apply {x}")


_COMPARE = {
    "GreaterEqualThan": lambda a, b: a >= b,
    "GreaterThan": lambda a, b: a > b,
    "LesserEqualThan": lambda a, b: a <= b,
    "LesserThan": lambda a, b: a < b,
    "EqualTo": lambda a, b: a == b,
}
_UPDATE = {"Increase": "increase", "Decrease": "decrease", "Assign": "assign", "ScaleUp": "scale up", "ScaleDown": "scale down"}


def _num(v: Fraction) -> str:
    return str(v.numerator) if v.denominator == 1 else str(float(v)) if float(v) == v else f"{v.numerator}/{v.denominator}"


def _show(key: tuple[str, ...]) -> str:
    return "(" + " ".join(key) + ")"


def initial(problem: Problem) -> World:
    return World(problem.atoms, tuple(sorted(problem.fluents.items())), problem.floats)


def _close(name: str, known: list[str]) -> str:
    near = difflib.get_close_matches(name, known, n=1)
    return f"did you mean {near[0]}?" if near else "known: " + (", ".join(known[:12]) or "none")


def step(domain: Domain, problem: Problem, world: World, s: PlanStep) -> World:
    """The state after plan step ``s`` (module docstring); a located error when it cannot be taken."""
    action = domain.actions.get(s.name)
    if action is None:
        raise DataError(f"action {s.name} is not in domain {domain.name}", s.name_pos, _close(s.name, sorted(domain.actions)))
    params = action.signature.params
    if len(params) != len(s.args):
        usage = " ".join([s.name, *(v for v, _ in params)])
        raise DataError(f"action {s.name} takes {len(params)} object(s), not {len(s.args)}", s.name_pos, f"write ({usage})", (Related(action.signature.pos, "declared here"),))
    binding = {}
    for (var, declared), obj, pos in zip(params, s.args, s.arg_pos):
        if obj not in problem.objects:
            raise DataError(f"object {obj} is not in problem {problem.name}", pos, _close(obj, sorted(problem.objects)))
        if not is_a(domain, problem.objects[obj], declared):
            raise DataError(f"{obj} is a {problem.objects[obj]}, but {var} of {s.name} takes a {declared}", pos, "check the order of the step's objects")
        binding[var[1:]] = obj
    fluents = dict(world.fluents)
    ev = _Eval(domain, problem, world.atoms, fluents, world.floats)
    where = f"({' '.join([s.name, *s.args])})"
    try:
        ev.check(action.precondition, binding)
    except _Unmet as err:
        raise DataError(f"step {where} is not applicable: {err}", s.pos, "the plan does not fit this problem and domain: check the steps before it") from None
    out: tuple[set, set, dict, set] = (set(), set(), {}, set())
    try:
        ev.effects(action.effect, binding, out)
    except _Unmet as err:
        raise DataError(f"step {where} cannot be applied: {err}", s.pos) from None
    adds, deletes, updates, floats = out
    fluents.update(updates)
    floats = (world.floats - updates.keys()) | floats
    return World(frozenset((world.atoms - deletes) | adds), tuple(sorted(fluents.items())), frozenset(floats))


def run_plan(domain: Domain, problem: Problem, steps: list[PlanStep], plan_file: str) -> list[World]:
    """The states of the plan: the initial state, then one after each step."""
    worlds = [initial(problem)]
    try:
        for s in steps:
            worlds.append(step(domain, problem, worlds[-1], s))
    except RecursionError:
        raise DataError("the domain's formulas are nested too deeply to simulate", Pos(plan_file, 1, 1), "flatten nested (and ...) forms") from None
    return worlds
