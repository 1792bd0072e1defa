"""The built-in predicates of the SLD machine (docs/background-knowledge.md#built-in-predicates).

Each built-in is a function ``(machine, args)`` that returns ``True`` (succeed,
bindings made), ``False`` (fail), or an iterator of *alternatives*: tuples of
``(term, term)`` pairs to unify, tried in order on backtracking.  The machine
(:mod:`evolt_cli.sld.machine`) owns bindings and choicepoints; a
built-in only reads through ``m.deref`` and binds through ``m.unify``.
Arithmetic is :mod:`evolt_cli.sld.arith`; the term built-ins ``=..``,
``functor/3`` and ``arg/3``, the list walk and ``param(I)`` inside the feature
id of ``pre/2`` and ``post/2`` are :mod:`evolt_cli.sld.termops`.

**Bounded work per step.**  A step is one goal resolved, but some built-ins
do an amount of work that the data decides: ``length(L, 100000000)`` would
build a hundred million cells in one step.  So list cells *built* by
``length/2``, ``nth0/3`` and ``nth1/3`` are paid for in steps, one each, and
walking a list costs one step per 16 cells beyond the first 16; a proof can
never do more than a constant times ``max_steps`` of work.

**Partial lists grow incrementally.**  ``member(X, L)`` and ``length(L, N)``
on an unbound tail enumerate longer and longer lists, as SWI-Prolog does.
Building the k-th candidate from scratch would make k solutions cost k**2;
instead the generator yields a :class:`Keep`: one new cell bound to the open
tail *and kept* across the remaining alternatives (the machine moves the
choicepoint's trail mark past it), exactly as Prolog's recursive definition
``member(X, [_|T]) :- member(X, T)`` keeps it.  Each new cell costs a step.
"""

from __future__ import annotations

import functools
import itertools
import math
from typing import Any, Callable, Iterator, Mapping

from ..syntax.terms import CONS, NIL, Atom, Num, Struct, Term, Var
from .arith import ORDERINGS
from .builtins import LIBRARY_PREDICATES, EvalError, Unbound, type_error
from .termops import TERM_BUILTINS, ground_params
from .termops import int_arg as _int_arg
from .termops import list_walk as _list_walk

__all__ = ["BUILTINS", "Keep", "admits"]


class Keep:
    """An alternative's bindings that every later alternative keeps (a new list cell)."""

    __slots__ = ("pairs",)

    def __init__(self, pairs: tuple[tuple[Term, Term], ...]) -> None:
        self.pairs = pairs


def _b_unify(m: Any, args: tuple[Term, ...]) -> bool:
    return m.unify(args[0], args[1])


def _b_not_unify(m: Any, args: tuple[Term, ...]) -> bool:
    mark = len(m.trail)
    ok = m.unify(args[0], args[1])
    m.undo(mark)
    return not ok


def _identical(m: Any, a: Term, b: Term) -> bool:
    stack = [(a, b)]
    while stack:
        x, y = stack.pop()
        x, y = m.deref(x), m.deref(y)
        if x is y:
            continue
        tx = type(x)
        if tx is not type(y):
            return False
        if tx is Struct:
            if x.name != y.name or len(x.args) != len(y.args):
                return False
            stack.extend(zip(x.args, y.args))
        elif x != y:  # Num compares by value (3 == 3.0), Var and Atom by identity
            return False
    return True


def _b_identical(m: Any, args: tuple[Term, ...]) -> bool:
    return _identical(m, args[0], args[1])


def _b_not_identical(m: Any, args: tuple[Term, ...]) -> bool:
    return not _identical(m, args[0], args[1])


def _b_is(m: Any, args: tuple[Term, ...]) -> bool:
    target = m.deref(args[0])
    try:
        value = m.eval(args[1])
    except Unbound as err:
        if type(target) is Var:
            raise
        if type(target) is not Num:
            return False
        return m.solve_constant(args[1], target, err)
    return m.unify(target, Num(value))


def _b_arith_eq(m: Any, args: tuple[Term, ...]) -> bool:
    return m.compare_equal(args[0], args[1])


def _b_arith_ne(m: Any, args: tuple[Term, ...]) -> bool:
    return not m.tol.eq(m.eval(args[0]), m.eval(args[1]))


def _ordering(op: Callable[[Any, Any], bool]) -> Callable[[Any, tuple[Term, ...]], bool]:
    def compare(m: Any, args: tuple[Term, ...]) -> bool:
        return op(m.eval(args[0]), m.eval(args[1]))

    return compare


def _open_list(m: Any, n: int, tail: Term) -> Term:
    """``[_1, ..., _n | tail]`` of fresh variables, each cell paid for with a step."""
    m.charge(n)
    out = tail
    for _ in range(n):
        out = Struct(CONS, (m.fresh(), out))
    return out


def _b_member(m: Any, args: tuple[Term, ...]) -> Iterator[Any]:
    x = args[0]
    items, tail = _list_walk(m, args[1])

    def alternatives() -> Iterator[Any]:
        for item in items:
            yield ((x, item),)
        if type(tail) is Var:  # a partial list: grow it one kept cell at a time
            open_tail = tail
            while True:
                yield ((open_tail, Struct(CONS, (x, m.fresh()))),)
                m.charge(1)
                nxt = m.fresh()
                yield Keep(((open_tail, Struct(CONS, (m.fresh(), nxt))),))
                open_tail = nxt

    return alternatives()


def _nth(base: int) -> Callable[[Any, tuple[Term, ...]], Any]:
    def nth(m: Any, args: tuple[Term, ...]) -> Any:
        index = _int_arg(m, args[0])
        items, tail = _list_walk(m, args[1])
        if index is not None:
            k = index - base
            if k < 0:
                return False
            if k < len(items):
                return m.unify(items[k], args[2])
            if type(tail) is not Var:
                return False
            cell = Struct(CONS, (args[2], m.fresh()))
            return m.unify(tail, _open_list(m, k - len(items), cell))
        return iter([((args[0], Num(i + base)), (args[2], item)) for i, item in enumerate(items)])

    return nth


def _b_length(m: Any, args: tuple[Term, ...]) -> Any:
    items, tail = _list_walk(m, args[0])
    n = _int_arg(m, args[1])
    if n is not None and n < 0:
        raise EvalError("domain", f"not_less_than_zero expected, found {n}")
    if tail == NIL:
        return m.unify(args[1], Num(len(items)))
    if type(tail) is not Var:
        raise type_error("list", m.resolve(args[0]))
    if n is not None:
        if n < len(items):
            return False
        return m.unify(tail, _open_list(m, n - len(items), NIL))

    def alternatives() -> Iterator[Any]:
        open_tail, k = tail, len(items)
        while True:
            yield ((open_tail, NIL), (args[1], Num(k)))
            m.charge(1)
            nxt = m.fresh()
            yield Keep(((open_tail, Struct(CONS, (m.fresh(), nxt))),))
            open_tail, k = nxt, k + 1

    return alternatives()


def _b_between(m: Any, args: tuple[Term, ...]) -> Any:
    low = _int_arg(m, args[0], allow_var=False)
    high_term = m.deref(args[1])
    if type(high_term) is Atom and high_term.name in ("inf", "infinite"):
        high: float | int = math.inf
    else:
        high = _int_arg(m, args[1], allow_var=False)  # type: ignore[assignment]
    x = _int_arg(m, args[2])
    if x is not None:
        return low <= x <= high  # type: ignore[operator]
    numbers = itertools.count(low) if high == math.inf else range(low, int(high) + 1)  # type: ignore[arg-type]
    return (((args[2], Num(i)),) for i in numbers)


def admits(engine: Any, declared: str, value_type: str) -> bool:
    """Does a value of ``value_type`` meet a pattern typed ``declared`` (``A:angle``)?

    An unknown type name is a type error.  Shared with the closure compiler.
    """
    types = engine.types
    if types is None:
        return declared == value_type
    resolved = types.resolve(declared)
    if resolved is None:
        raise EvalError("type", f"unknown type '{declared}'")
    return engine.type_matches(value_type, resolved)


def _typed_pairs(m: Any, pattern: Term, value: Any) -> tuple[tuple[Term, Term], ...] | None:
    """How ``pattern`` (``A``, or typed ``A:angle``) meets a context value; None if the type excludes it."""
    p = m.deref(pattern)
    if not (type(p) is Struct and p.name == ":" and len(p.args) == 2):
        return ((p, value.term),)
    declared = m.deref(p.args[1])
    if type(declared) is Var:
        return ((p.args[0], value.term), (declared, Atom(value.type)))
    if type(declared) is not Atom:
        raise type_error("type name", declared)
    if not admits(m.engine, declared.name, value.type):
        return None
    return ((p.args[0], value.term),)


def _state_lookup(which: str) -> Callable[[Any, tuple[Term, ...]], Any]:
    def lookup(m: Any, args: tuple[Term, ...]) -> Any:
        state: Mapping[Term, Any] = getattr(m.ctx, which)
        feature = m.resolve(args[0])
        if not m.unbound_vars((feature,)):
            value = state.get(ground_params(feature, m.ctx.params))  # type: ignore[arg-type]
            if value is None:
                return False
            pairs = _typed_pairs(m, args[1], value)
            return pairs is not None and m.unify_pairs(pairs)
        options = []
        for key, value in _enumerated(m, which, feature, args[1]):
            pairs = _typed_pairs(m, args[1], value)
            if pairs is not None:
                options.append(((feature, key),) + pairs)
        return _offer(m, feature, options)

    return lookup


def _offer(m: Any, first: Term, options: list[Any]) -> Any:
    """The alternatives of an enumeration; a binding when ``first`` is the candidate's own variable."""
    if type(first) is Var and first in m.eligible:
        return m.binding(first, options)
    return iter(options)


def _enumerated(m: Any, which: str, feature: Term, pattern: Term) -> Any:
    """The state entries a ``pre/post`` with a non-ground feature may meet (docs/background-knowledge.md#bindings-which-feature-a-relation-read).

    Read from the context's index: only entries with the feature's functor
    (when it is a compound or an atom), and only values of the type the
    pattern names (``V:num``); anything else is the whole state, in order.
    """
    entries = getattr(m.ctx, "entries", None)
    if entries is None:
        return getattr(m.ctx, which).items()
    functor = (feature.name, len(feature.args)) if type(feature) is Struct else None
    p = m.deref(pattern)
    if type(p) is Struct and p.name == ":" and len(p.args) == 2:
        declared = m.deref(p.args[1])
        if type(declared) is Atom:
            return entries(which, functor, declared.name, functools.partial(admits, m.engine, declared.name))
    return entries(which, functor, None, None)


def _b_param(m: Any, args: tuple[Term, ...]) -> Any:
    params = m.ctx.params
    n = _int_arg(m, args[0])
    if n is not None:
        if not 1 <= n <= len(params):
            return False
        pairs = _typed_pairs(m, args[1], params[n - 1])
        return pairs is not None and m.unify_pairs(pairs)
    options = []
    for i, value in enumerate(params, start=1):
        pairs = _typed_pairs(m, args[1], value)
        if pairs is not None:
            options.append(((args[0], Num(i)),) + pairs)
    return _offer(m, m.deref(args[0]), options)


def _type_test(test: Callable[[Any, Term], bool]) -> Callable[[Any, tuple[Term, ...]], bool]:
    def check(m: Any, args: tuple[Term, ...]) -> bool:
        return test(m, m.deref(args[0]))

    return check


def _is_list(m: Any, t: Term) -> bool:
    return _list_walk(m, t)[1] == NIL


BUILTINS: Mapping[tuple[str, int], Callable[[Any, tuple[Term, ...]], Any]] = {
    ("=", 2): _b_unify,
    ("\\=", 2): _b_not_unify,
    ("==", 2): _b_identical,
    ("\\==", 2): _b_not_identical,
    ("is", 2): _b_is,
    ("=:=", 2): _b_arith_eq,
    ("=\\=", 2): _b_arith_ne,
    **{(name, 2): _ordering(op) for name, op in ORDERINGS.items()},
    ("member", 2): _b_member,
    ("nth0", 3): _nth(0),
    ("nth1", 3): _nth(1),
    ("length", 2): _b_length,
    ("between", 3): _b_between,
    ("pre", 2): _state_lookup("pre"),
    ("post", 2): _state_lookup("post"),
    ("param", 2): _b_param,
    ("var", 1): _type_test(lambda m, t: type(t) is Var),
    ("nonvar", 1): _type_test(lambda m, t: type(t) is not Var),
    ("number", 1): _type_test(lambda m, t: type(t) is Num),
    ("integer", 1): _type_test(lambda m, t: type(t) is Num and isinstance(t.value, int)),
    ("float", 1): _type_test(lambda m, t: type(t) is Num and isinstance(t.value, float)),
    ("atom", 1): _type_test(lambda m, t: type(t) is Atom),
    ("atomic", 1): _type_test(lambda m, t: type(t) in (Atom, Num)),
    ("compound", 1): _type_test(lambda m, t: type(t) is Struct),
    ("is_list", 1): _type_test(_is_list),
    **TERM_BUILTINS,
}
assert frozenset(BUILTINS) == LIBRARY_PREDICATES, "the built-in table and builtins.LIBRARY_PREDICATES disagree"
