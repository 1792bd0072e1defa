"""The built-in predicates by name, and the errors a proof can raise (docs/background-knowledge.md#built-in-predicates).

Three parts of the knowledge layer need to know which predicates the engine
defines itself: the loader (:mod:`evolt_cli.knowledge.bk`), which refuses a
clause that would redefine one; the SLD machine
(:mod:`evolt_cli.sld.machine` and :mod:`evolt_cli.sld.predicates`),
which implements them; and the closure compiler
(:mod:`evolt_cli.sld.compile`), which compiles some of them.  The
tables here are the single list of names and arities; the implementing
modules check at import time that they cover exactly these.

The second half is what goes wrong inside a proof, shared by both ways of
proving so that both report a failure in the same words:

* :class:`EvalError` -- an instantiation, type, evaluation, domain or
  existence error raised by a built-in or by arithmetic; :func:`located` turns
  it into a :class:`~evolt_cli.errors.BKError` that names the clause's file and
  line and shows the goal (with the values its variables have at that moment);
* :class:`StepLimit` -- the internal signal that the step budget of a proof is
  spent, and :class:`StepLimitExceeded`, the warning a caller sees.
"""

from __future__ import annotations

from typing import Any, Callable

from ..errors import BKError, Pos, Related
from ..syntax.printer import term_to_text
from ..syntax.terms import Atom, Num, Struct, Term, Var

__all__ = [
    "BUILTIN_PREDICATES",
    "CONTROL_PREDICATES",
    "LIBRARY_PREDICATES",
    "EvalError",
    "StepLimit",
    "StepLimitExceeded",
    "Unbound",
    "display",
    "located",
    "term_text",
    "type_error",
]

CONTROL_PREDICATES: frozenset[tuple[str, int]] = frozenset(
    {(",", 2), ("true", 0), ("fail", 0), ("false", 0), ("!", 0), (";", 2), ("->", 2), ("\\+", 1), ("call", 1)}
)
"""Control constructs: they rewrite the goal list rather than test or bind."""

LIBRARY_PREDICATES: frozenset[tuple[str, int]] = frozenset(
    {
        ("=", 2), ("\\=", 2), ("==", 2), ("\\==", 2),
        ("is", 2), ("=:=", 2), ("=\\=", 2), ("<", 2), (">", 2), ("=<", 2), (">=", 2),
        ("member", 2), ("nth0", 3), ("nth1", 3), ("length", 2), ("between", 3),
        ("pre", 2), ("post", 2), ("param", 2),
        ("var", 1), ("nonvar", 1), ("number", 1), ("integer", 1), ("float", 1),
        ("atom", 1), ("atomic", 1), ("compound", 1), ("is_list", 1),
        ("=..", 2), ("functor", 3), ("arg", 3),
    }
)  # fmt: skip
"""Built-in predicates proper: they succeed, fail, or offer alternatives."""

BUILTIN_PREDICATES: frozenset[tuple[str, int]] = CONTROL_PREDICATES | LIBRARY_PREDICATES
"""Predicates the engine defines itself; background knowledge cannot redefine them."""


class EvalError(Exception):
    """An error inside a built-in: ``kind`` is instantiation, type, evaluation, domain or existence."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind
        self.message = message


class Unbound(EvalError):
    """Arithmetic (or a built-in) met the unbound variable ``var``."""

    def __init__(self, var: Var) -> None:
        super().__init__("instantiation", f"arguments are not sufficiently instantiated ({var.name} is unbound)")
        self.var = var


class StepLimit(Exception):
    """The step budget of one proof is spent (internal; the engine turns it into a warning)."""


class StepLimitExceeded(BKError):
    """A proof took more than ``max_steps`` steps (docs/background-knowledge.md#step-limit-and-errors); it fails."""

    kind = "warning"


def type_error(expected: str, culprit: Any) -> EvalError:
    return EvalError("type", f"{expected} expected, found {term_text(culprit)}")


def term_text(term: Any) -> str:
    """Prolog text of a term for a message, at most 200 characters.

    Variables show their source name (``C``, not the engine's ``_C_17``), so a
    message does not depend on how many variables a proof happened to create.
    """
    if not isinstance(term, (Atom, Num, Var, Struct)):
        return repr(term)
    text = term_to_text(display(term, _unbound))
    return text if len(text) <= 200 else text[:197] + "..."


def _unbound(var: Var) -> None:
    return None


def display(term: Term, value_of: Callable[[Any], Any], limit: int = 100) -> Term:
    """``term`` as a message shows it: bound variables replaced by their values,
    unbound ones by their source name (``C``, not ``_C_17``).

    ``value_of(var)`` gives a variable's value or None; it is how the machine
    (bindings) and the compiler (slots) share this rendering.  At most
    ``limit`` nodes are expanded, so a huge or cyclic value cannot stall a
    message.
    """
    budget = [limit]

    def walk(t: Any) -> Any:
        seen = 0
        while type(t) is Var:
            bound = value_of(t)
            if bound is None:
                return Var(t.name)
            t = bound
            seen += 1
            if seen > limit:
                return Atom("...")
        if type(t) is not Struct:
            if type(t) is Num and type(t.value) is int and t.value.bit_length() > 4096:
                return Atom(f"<an integer of {t.value.bit_length()} bits>")
            return t
        budget[0] -= 1
        if budget[0] < 0:
            return Atom("...")
        return Struct(t.name, tuple(walk(a) for a in t.args), t.pos)

    try:
        return walk(term)
    except RecursionError:  # pragma: no cover - the budget keeps terms shallow
        return Atom("...")


def located(err: EvalError, goal: Term, pos: Pos | None, indicator: str | None, goal_pos: Pos | None) -> BKError:
    """``err`` raised by ``goal`` in the clause at ``pos`` (``indicator``), as a BKError."""
    where = pos if pos is not None else goal_pos
    related = (Related(goal_pos, "while proving this goal"),) if goal_pos and goal_pos != where else ()
    in_clause = f" in {indicator}" if indicator else ""
    return BKError(f"{err.kind} error{in_clause}: {err.message} in `{term_text(goal)}`", where, related=related)
