"""Clauses compiled to slot patterns, shared by the machine and the compiler.

A clause is compiled once: its variables are numbered in order of first
appearance (head first, then body), and the head arguments and the body's
top-level conjunction become *patterns* in which every variable is a
:class:`Slot`.  One activation of the clause is then a plain Python list with
one entry per slot, ``None`` while the variable is unbound.

* a ground subterm stays the term it is (nothing to build at run time);
* a compound with variables inside becomes a :class:`PStruct`, which keeps its
  arguments (for matching) and a small postfix *build code* (for building an
  instance: push the terms and slots, and an :class:`Mk` pops ``arity`` of
  them into a ``Struct``).

The SLD machine (:mod:`evolt_cli.sld.machine`) matches a head pattern
directly against a call's arguments and builds the body goals from the slots;
the closure compiler (:mod:`evolt_cli.sld.compile`) reads the same
patterns.  Everything here is iterative, so a very deep term costs no Python
recursion.

>>> from evolt_cli.syntax.terms import Struct, Var, Num
>>> c = compile_clause(Struct("p", (Var("X"), Var("Y"))), Struct("is", (Var("Y"), Struct("+", (Var("X"), Num(1))))), None)
>>> c.head_args, c.names, c.indicator
((Slot(index=0), Slot(index=1)), ('X', 'Y'), 'p/2')
>>> c.goals[0].name, c.goals[0].args[0]
('is', Slot(index=1))
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping

from ..errors import Pos
from ..syntax.terms import Atom, Struct, Term, Var

__all__ = [
    "ClauseCode",
    "Mk",
    "PStruct",
    "Slot",
    "compile_clause",
    "conjuncts",
    "is_typed_pattern",
    "rebuild",
    "slot_occurrences",
]


@dataclass(frozen=True, slots=True)
class Slot:
    """A clause variable: its index in the slot array of one activation."""

    index: int


@dataclass(frozen=True, slots=True)
class Mk:
    """Build instruction: pop ``arity`` terms, push ``name(...)``."""

    name: str
    arity: int
    pos: Pos | None


@dataclass(frozen=True, slots=True)
class PStruct:
    """A compound pattern with variables inside; ``code`` builds an instance."""

    name: str
    args: tuple[Any, ...]
    code: tuple[Any, ...]


@dataclass(frozen=True, slots=True)
class ClauseCode:
    """A clause as patterns: head arguments, body goals, one name per slot."""

    head_args: tuple[Any, ...]
    goals: tuple[Any, ...]  # the body's top-level conjunction, as patterns
    names: tuple[str, ...]  # variable name per slot
    slot_of: Mapping[str, int]
    pos: Pos | None
    indicator: str


def _clause_vars(terms: tuple[Term, ...]) -> list[Var]:
    seen: dict[Var, None] = {}
    stack = list(reversed(terms))
    while stack:
        t = stack.pop()
        if isinstance(t, Var):
            seen.setdefault(t)
        elif isinstance(t, Struct):
            stack.extend(reversed(t.args))
    return list(seen)


def rebuild(term: Any, leaf: Callable[[Any], Any], node: Callable[[Any, tuple[Any, ...]], Any]) -> Any:
    """Rebuild ``term`` bottom-up (iterative post-order).

    ``leaf`` maps every subterm on the way down: a Struct or PStruct it
    returns is entered, anything else is the result for that place;
    ``node(s, args)`` gives the result for the compound ``s`` from its
    arguments' results.
    """
    out: list[Any] = []
    stack: list[tuple[bool, Any]] = [(False, term)]
    while stack:
        leaving, t = stack.pop()
        if leaving:
            n = len(t.args)
            args = tuple(out[len(out) - n :])
            del out[len(out) - n :]
            out.append(node(t, args))
            continue
        t = leaf(t)
        if type(t) is Struct or type(t) is PStruct:
            stack.append((True, t))
            stack.extend((False, a) for a in reversed(t.args))
        else:
            out.append(t)
    return out[0]


def pattern_node(t: Any, args: tuple[Any, ...]) -> Any:
    """The pattern for compound ``t`` with argument patterns ``args``."""
    pos = t.code[-1].pos if type(t) is PStruct else getattr(t, "pos", None)
    if any(type(a) is Slot or type(a) is PStruct for a in args):
        code: list[Any] = []
        for a in args:
            code.extend(a.code if type(a) is PStruct else (a,))
        code.append(Mk(t.name, len(args), pos))
        return PStruct(t.name, args, tuple(code))
    if type(t) is Struct and all(a is b for a, b in zip(args, t.args)):
        return t
    return Struct(t.name, args, pos)


def _to_pattern(term: Term, slots: Mapping[Var, int]) -> Any:
    """``term`` with variables replaced by slots; ground subterms stay as they are."""

    def leaf(t: Term) -> Any:
        return Slot(slots[t]) if type(t) is Var else t

    return rebuild(term, leaf, pattern_node)


def conjuncts(body: Term) -> list[Term]:
    """The goals of a conjunction, left to right, without ``true``."""
    goals: list[Term] = []
    stack = [body]
    while stack:
        g = stack.pop()
        if isinstance(g, Struct) and g.name == "," and len(g.args) == 2:
            stack.append(g.args[1])
            stack.append(g.args[0])
        elif not (isinstance(g, Atom) and g.name == "true"):
            goals.append(g)
    return goals


def compile_clause(head: Term, body: Term, pos: Pos | None) -> ClauseCode:
    """Number the clause's variables and turn head and body into patterns."""
    variables = _clause_vars((head, body))
    slots = {v: i for i, v in enumerate(variables)}
    args = head.args if isinstance(head, Struct) else ()
    name = head.name if isinstance(head, (Atom, Struct)) else "?"
    return ClauseCode(
        head_args=tuple(_to_pattern(a, slots) for a in args),
        goals=tuple(_to_pattern(g, slots) for g in conjuncts(body)),
        names=tuple(v.name for v in variables),
        slot_of={v.name: i for v, i in slots.items() if v.name != "_"},
        pos=pos,
        indicator=f"{name}/{len(args)}",
    )


def slot_occurrences(patterns: tuple[Any, ...]) -> list[int]:
    """The slot indices in ``patterns``, with repetitions."""
    out: list[int] = []
    stack = list(patterns)
    while stack:
        p = stack.pop()
        if type(p) is Slot:
            out.append(p.index)
        elif type(p) is PStruct:
            stack.extend(p.args)
    return out


def is_typed_pattern(p: Any) -> bool:
    """``X:type`` written in a clause (a pattern with or without slots)."""
    return (type(p) is PStruct or type(p) is Struct) and p.name == ":" and len(p.args) == 2


def rename(p: Any, mapping: Callable[[int], int]) -> Any:
    """Pattern ``p`` with every slot ``i`` replaced by slot ``mapping(i)``."""

    def leaf(t: Any) -> Any:
        return Slot(mapping(t.index)) if type(t) is Slot else t

    return rebuild(p, leaf, pattern_node)
