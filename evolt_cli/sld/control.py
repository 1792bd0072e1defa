"""Control constructs of the SLD machine: they rewrite the goal list (docs/background-knowledge.md#built-in-predicates).

The machine (:mod:`evolt_cli.sld.machine`) keeps the goal list as linked
frames ``(goal, cut_barrier, clause, rest)`` and a stack of choicepoints.  A
control construct does not test or bind anything: it returns the new goal
list, after pushing a choicepoint where there is an alternative.

* ``(A, B)`` pushes ``A`` then ``B``; ``true`` is the rest, ``fail`` is
  :data:`FAIL`;
* ``(A ; B)`` pushes an :data:`ALT` choicepoint for ``B`` and goes on with ``A``;
* ``!`` truncates the choicepoint stack to the frame's cut barrier (the
  height of the stack when its clause was called);
* ``(C -> T ; E)`` pushes a choicepoint for ``E``, runs ``C`` with a barrier
  just above it, then an internal :class:`Cut` removes both that choicepoint
  and whatever ``C`` left behind before running ``T``: the condition is
  committed to its first solution and the else branch is gone;
* ``\\+ G`` is ``(G -> fail ; true)``; ``call(G)`` runs ``G`` with its own
  cut barrier.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

from ..syntax.terms import Atom, Struct, Term
from .builtins import CONTROL_PREDICATES

__all__ = ["ALT", "CLAUSES", "CONTROL", "FAIL", "GEN", "Cut"]

FAIL = object()
"""What a step returns when the current branch fails."""

ALT, CLAUSES, GEN = 0, 1, 2
"""Choicepoint kinds: another branch, the remaining clauses of a call, a built-in's alternatives."""

_FAIL_GOAL = Atom("fail")
_TRUE_GOAL = Atom("true")


class Cut:
    """Internal goal: truncate the choicepoint stack to ``height``."""

    __slots__ = ("height",)

    def __init__(self, height: int) -> None:
        self.height = height


def _c_conj(m: Any, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return (args[0], cutb, clause, (args[1], cutb, clause, rest))


def _c_true(m: Any, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return rest


def _c_fail(m: Any, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return FAIL


def _c_cut(m: Any, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    del m.choices[cutb:]
    return rest


def _if_then_else(m: Any, cond: Term, then: Term, other: Term, cutb: int, clause: Any, rest: Any) -> Any:
    h = len(m.choices)
    m.choices.append((ALT, len(m.trail), (other, cutb, clause, rest)))
    return (cond, h + 1, clause, (Cut(h), cutb, clause, (then, cutb, clause, rest)))


def _c_disj(m: Any, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    left = m.deref(args[0])
    if type(left) is Struct and left.name == "->" and len(left.args) == 2:
        return _if_then_else(m, left.args[0], left.args[1], args[1], cutb, clause, rest)
    m.choices.append((ALT, len(m.trail), (args[1], cutb, clause, rest)))
    return (left, cutb, clause, rest)


def _c_ifthen(m: Any, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return _if_then_else(m, args[0], args[1], _FAIL_GOAL, cutb, clause, rest)


def _c_not(m: Any, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return _if_then_else(m, args[0], _FAIL_GOAL, _TRUE_GOAL, cutb, clause, rest)


def _c_call(m: Any, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return (args[0], len(m.choices), clause, rest)


CONTROL: Mapping[tuple[str, int], Callable[..., Any]] = {
    (",", 2): _c_conj,
    ("true", 0): _c_true,
    ("fail", 0): _c_fail,
    ("false", 0): _c_fail,
    ("!", 0): _c_cut,
    (";", 2): _c_disj,
    ("->", 2): _c_ifthen,
    ("\\+", 1): _c_not,
    ("call", 1): _c_call,
}
assert frozenset(CONTROL) == CONTROL_PREDICATES, "the control table and builtins.CONTROL_PREDICATES disagree"
