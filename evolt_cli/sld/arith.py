"""Arithmetic inside background knowledge (docs/background-knowledge.md#built-in-predicates) and the linear solve (docs/background-knowledge.md#theory-constants).

One module owns what a number means to the engine, and both ways of proving
(the SLD machine and the closure compiler) call it, so that they cannot
disagree:

* :data:`FUNCTIONS` -- SWI-Prolog's evaluable functions (iso flag off) by
  name and arity, and :data:`CONSTANTS` (``pi``, ``e``);
* :func:`apply` -- one function applied to numbers, every failure turned into
  an :class:`~evolt_cli.sld.builtins.EvalError` (division by zero, an
  undefined result, float overflow, a complex or non-finite result, an
  integer too large);
* :func:`evaluate` -- a whole expression, iteratively (no Python recursion,
  however deep the term), reading variables through a ``deref`` function;
  with ``linear=True`` the one unknown variable evaluates to the linear form
  :class:`Lin` ``0 + 1*C`` and :func:`linear_apply` combines forms;
* :func:`solve_linear` -- the equation ``lhs = rhs`` of two linear forms solved
  for the unknown (docs/background-knowledge.md#theory-constants): a zero coefficient only tests the equation, a
  division that fails or is not finite makes the goal fail;
* :data:`ORDERINGS` -- the exact comparisons ``<``, ``>``, ``=<``, ``>=``.

**Integers are bounded.**  Python integers are exact and unbounded, so
``10 ** (10 ** 10)`` would compute for hours and fill the memory.  SWI-Prolog
raises a resource error there; here an integer result of more than
:data:`MAX_INT_BITS` bits is an evaluation error, checked *before* a power is
computed and after every other integer operation (the inputs being bounded,
one operation cannot grow a number much).

>>> evaluate(Struct("+", (Num(1), Struct("*", (Num(2), Num(3))))), lambda t: t)
7
>>> evaluate(Struct("-", (Num(5), Var("C"))), lambda t: t, linear=True)
Lin(a=5, b=-1)
>>> solve_linear(Lin(9, 3), Lin(15, 0), lambda a, b: a == b)
(True, 2)
>>> apply(FUNCTIONS[("**", 2)], [10, 10**10], ("**", 2))
Traceback (most recent call last):
...
evolt_cli.sld.builtins.EvalError: integer too large: 10**10000000000 has more than 8192 bits
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from ..syntax.terms import Atom, Num, Struct, Term, Var
from .builtins import EvalError, Unbound, term_text, type_error

__all__ = [
    "CONSTANTS",
    "FUNCTIONS",
    "MAX_INT_BITS",
    "ORDERINGS",
    "Lin",
    "NonLinear",
    "apply",
    "div",
    "evaluate",
    "linear_apply",
    "solve_linear",
]

Number = int | float

MAX_INT_BITS = 8192
"""The largest integer arithmetic may produce, in bits (about 2,470 digits, so that
it can still be printed: Python refuses to print integers of more than 4,300 digits)."""


class _TooLarge(Exception):
    """An integer result would exceed :data:`MAX_INT_BITS` (checked before computing it)."""


def _need_int(*values: Number) -> None:
    for v in values:
        if not isinstance(v, int):
            raise type_error("integer", Num(v))


def div(a: Number, b: Number) -> Number:
    """``/``: exact when both are integers and the division leaves no remainder."""
    if b == 0:
        raise EvalError("evaluation", "division by zero")
    if isinstance(a, int) and isinstance(b, int) and a % b == 0:
        return a // b
    return a / b


def _intdiv(a: Number, b: Number) -> int:
    _need_int(a, b)
    if b == 0:
        raise EvalError("evaluation", "division by zero")
    q = abs(a) // abs(b)  # type: ignore[operator]
    return q if (a >= 0) == (b >= 0) else -q


def _mod(a: Number, b: Number) -> Number:
    if b == 0:
        raise EvalError("evaluation", "division by zero")
    return a % b


def _rem(a: Number, b: Number) -> int:
    _need_int(a, b)
    if b == 0:
        raise EvalError("evaluation", "division by zero")
    return a - b * _intdiv(a, b)  # type: ignore[return-value]


def _sign(a: Number) -> Number:
    if isinstance(a, int):
        return (a > 0) - (a < 0)
    return 0.0 if a == 0 else math.copysign(1.0, a)


def _power(a: Number, b: Number) -> Number:
    if isinstance(a, int) and isinstance(b, int):
        if b >= 0:
            if abs(a) > 1 and b * (abs(a).bit_length() - 1) > MAX_INT_BITS:
                raise _TooLarge()
            return a**b
        if a == 0:
            raise EvalError("evaluation", "division by zero")
    return float(a) ** float(b)


def _round(a: Number) -> int:
    if isinstance(a, int):
        return a
    return int(math.floor(abs(a) + 0.5)) * (1 if a >= 0 else -1)


def _to_int(fn: Callable[[float], int]) -> Callable[[Number], int]:
    def to_int(a: Number) -> int:
        return a if isinstance(a, int) else fn(a)

    return to_int


def _sqrt(a: Number) -> float:
    if a < 0:
        raise EvalError("evaluation", "undefined: sqrt of a negative number")
    return math.sqrt(a)


def _log(a: Number) -> float:
    if a <= 0:
        raise EvalError("evaluation", "undefined: log of a non-positive number")
    return math.log(a)


def _log2(b: Number, a: Number) -> float:
    return _log(a) / _log(b)


FUNCTIONS: Mapping[tuple[str, int], Callable[..., Number]] = {
    ("+", 2): operator.add,
    ("-", 2): operator.sub,
    ("*", 2): operator.mul,
    ("/", 2): div,
    ("//", 2): _intdiv,
    ("mod", 2): _mod,
    ("rem", 2): _rem,
    ("-", 1): operator.neg,
    ("+", 1): operator.pos,
    ("abs", 1): abs,
    ("sign", 1): _sign,
    ("min", 2): lambda a, b: b if b < a else a,
    ("max", 2): lambda a, b: b if b > a else a,
    ("sqrt", 1): _sqrt,
    ("sin", 1): math.sin,
    ("cos", 1): math.cos,
    ("tan", 1): math.tan,
    ("asin", 1): math.asin,
    ("acos", 1): math.acos,
    ("atan", 1): math.atan,
    ("atan", 2): math.atan2,
    ("atan2", 2): math.atan2,
    ("exp", 1): math.exp,
    ("log", 1): _log,
    ("log", 2): _log2,
    ("**", 2): _power,
    ("^", 2): _power,
    ("round", 1): _round,
    ("integer", 1): _round,
    ("floor", 1): _to_int(math.floor),
    ("ceiling", 1): _to_int(math.ceil),
    ("truncate", 1): _to_int(math.trunc),
    ("float", 1): float,
}

CONSTANTS: Mapping[str, float] = {"pi": math.pi, "e": math.e}

ORDERINGS: Mapping[str, Callable[[Any, Any], bool]] = {
    "<": operator.lt,
    ">": operator.gt,
    "=<": operator.le,
    ">=": operator.ge,
}


def apply(fn: Callable[..., Number], args: list[Number], key: tuple[str, int]) -> Number:
    """``fn(*args)``, the function ``key``; any failure is an :class:`EvalError`.

    A message shows the function applied to the values (``sqrt(-1)``), never
    the expression with its variables, so both ways of proving word it alike.
    """
    try:
        value = fn(*args)
    except ZeroDivisionError:
        raise EvalError("evaluation", "division by zero") from None
    except ValueError:
        raise EvalError("evaluation", f"undefined: {_shown(key, args)}") from None
    except _TooLarge:
        raise EvalError("evaluation", f"integer too large: {_shown(key, args)} has more than {MAX_INT_BITS} bits") from None
    except OverflowError:
        raise EvalError("evaluation", f"float overflow in {_shown(key, args)}") from None
    tv = type(value)
    if tv is float:
        if not math.isfinite(value):
            raise EvalError("evaluation", f"undefined: {_shown(key, args)} is not a finite number")
    elif tv is int:
        if value.bit_length() > MAX_INT_BITS:  # type: ignore[union-attr]
            raise EvalError("evaluation", f"integer too large: {_shown(key, args)} has more than {MAX_INT_BITS} bits")
    elif tv is complex:
        raise EvalError("evaluation", f"undefined: {_shown(key, args)} is not a real number")
    return value


def _shown(key: tuple[str, int], args: list[Number]) -> str:
    if len(args) == 0:
        return key[0]
    return term_text(Struct(key[0], tuple(Num(a) for a in args)))


@dataclass(frozen=True, slots=True)
class Lin:
    """``a + b * C`` for the one theory constant ``C`` being solved."""

    a: Number
    b: Number


class NonLinear(Exception):
    """The expression is not linear in the unknown (docs/background-knowledge.md#theory-constants)."""


def lin(x: Number | Lin) -> Lin:
    return x if isinstance(x, Lin) else Lin(x, 0)


def linear_apply(key: tuple[str, int], args: list[Any]) -> Any:
    """Combine linear forms; anything but + - * / by a known number is non-linear."""
    if not any(isinstance(a, Lin) for a in args):
        return apply(FUNCTIONS[key], args, key)
    try:
        return _combine(key, args)
    except OverflowError:
        raise EvalError("evaluation", f"float overflow in {key[0]}/{key[1]} of a linear form") from None


def _combine(key: tuple[str, int], args: list[Any]) -> Lin:
    if key == ("+", 2):
        x, y = lin(args[0]), lin(args[1])
        return Lin(x.a + y.a, x.b + y.b)
    if key == ("-", 2):
        x, y = lin(args[0]), lin(args[1])
        return Lin(x.a - y.a, x.b - y.b)
    if key == ("-", 1):
        return Lin(-args[0].a, -args[0].b)
    if key == ("+", 1):
        return args[0]
    if key == ("*", 2) and not (isinstance(args[0], Lin) and isinstance(args[1], Lin)):
        form, k = (args[0], args[1]) if isinstance(args[0], Lin) else (args[1], args[0])
        return Lin(form.a * k, form.b * k)
    if key == ("/", 2) and isinstance(args[0], Lin) and not isinstance(args[1], Lin):
        if args[1] == 0:
            raise EvalError("evaluation", "division by zero")
        return Lin(div(args[0].a, args[1]), div(args[0].b, args[1]))
    raise NonLinear()


def evaluate(term: Term, deref: Callable[[Any], Any], linear: bool = False) -> Any:
    """The value of ``term``; with ``linear`` its one unbound variable is ``Lin(0, 1)``.

    Without ``linear`` an unbound variable raises :class:`Unbound`; a term that
    is not evaluable raises a type error.
    """
    vals: list[Any] = []
    work: list[Any] = [term]
    while work:
        x = work.pop()
        if type(x) is tuple:
            key = x[0]
            n = key[1]
            args = vals[len(vals) - n :]
            del vals[len(vals) - n :]
            vals.append(linear_apply(key, args) if linear else apply(FUNCTIONS[key], args, key))
            continue
        x = deref(x)
        tx = type(x)
        if tx is Num:
            vals.append(x.value)
        elif tx is Var:
            if not linear:
                raise Unbound(x)
            vals.append(Lin(0, 1))
        elif tx is Atom and x.name in CONSTANTS:
            vals.append(CONSTANTS[x.name])
        elif tx is Struct and (x.name, len(x.args)) in FUNCTIONS:
            work.append(((x.name, len(x.args)),))
            work.extend(reversed(x.args))
        else:
            raise type_error("evaluable", x if tx is not Struct else Struct("/", (Atom(x.name), Num(len(x.args)))))
    return vals[0]


def solve_linear(lhs: Any, rhs: Any, eq: Callable[[Any, Any], bool]) -> tuple[bool, Number | None]:
    """Solve ``lhs = rhs`` (linear forms or numbers) for the unknown.

    ``(holds, value)``: with a zero coefficient ``value`` is None and ``holds``
    tells whether the equation holds as it is; otherwise ``value`` is the
    solution, or the goal fails (``(False, None)``) when the division fails or
    its result is not a finite number.
    """
    left, right = lin(lhs), lin(rhs)
    try:
        coef, const = left.b - right.b, right.a - left.a
    except OverflowError:
        raise EvalError("evaluation", "float overflow while solving for a theory constant") from None
    if coef == 0:
        return eq(left.a, right.a), None
    try:
        value = div(const, coef)
    except (EvalError, OverflowError):
        return False, None
    if isinstance(value, float) and not math.isfinite(value):
        return False, None
    if isinstance(value, int) and value.bit_length() > MAX_INT_BITS:
        return False, None
    return True, value
