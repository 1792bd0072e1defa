"""Building and taking apart terms: ``=..``, ``functor/3``, ``arg/3``, and
``param(I)`` inside feature ids (docs/background-knowledge.md#features-named-by-a-parameter-parami).

Background knowledge that reads "the weight of the object passed as
parameter 2" has to name a feature through a parameter.  Two things make
that possible, and this module owns both:

* **``param(I)`` in a feature id.**  :func:`ground_params` replaces every
  ``param(I)`` (``I`` an integer) inside a ground feature id by the term of
  action parameter ``I`` before ``pre/2`` or ``post/2`` looks it up; an index
  out of range makes the lookup fail.  It is the one rule, called by the SLD
  machine's ``pre/2``/``post/2`` and by the compiled ones alike.
* **The ISO term built-ins**, with SWI-Prolog's answers and errors:
  ``T =.. L`` (univ) takes a term apart into ``[Name|Args]`` (an atomic term
  into ``[T]``) or, ``T`` unbound, builds it from the list; ``functor(T, N,
  A)`` reads a term's name and arity or builds ``N(_, .., _)``; ``arg(N, T,
  A)`` reads argument ``N``, or enumerates the arguments when ``N`` is
  unbound.

The decisions a built-in makes -- what a list must look like, which error
comes first -- are written once here (:func:`univ_compose`,
:func:`univ_parts`, :func:`functor_compose`, :func:`arg_at`), and both the
machine's built-ins below and the compiled goals of
:mod:`evolt_cli.sld.termgoals` call them, so the two provers cannot
drift apart.  Errors come first in SWI-Prolog's order: for ``functor/3`` the
name (unbound, then compound), then the arity (unbound, not an integer,
negative), then a non-atom name with a positive arity; for ``=..`` building a
term, the list's head before its tail.

**Work is paid for in steps** as for the list built-ins of
:mod:`evolt_cli.sld.predicates`: walking or building a list costs one
step per :data:`FREE_CELLS` cells beyond the first :data:`FREE_CELLS`
(:func:`walk_cost`), and ``functor/3`` pays one step per fresh argument it
builds, so ``functor(T, f, 100000000)`` runs into the step limit instead of
filling the memory.
"""

from __future__ import annotations

from typing import Any, Callable, Iterator, Mapping, Sequence

from ..syntax.terms import CONS, NIL, Atom, Num, Struct, Term, Var, mklist
from .builtins import EvalError, Unbound, type_error
from .clauses import rebuild

__all__ = [
    "FREE_CELLS",
    "TERM_BUILTINS",
    "arg_at",
    "functor_compose",
    "functor_of",
    "ground_params",
    "int_arg",
    "list_walk",
    "read_int",
    "univ_compose",
    "univ_parts",
    "univ_tail_check",
    "walk_cost",
]

FREE_CELLS = 16
"""List cells a built-in may walk before walking costs steps (one per 16 cells)."""


def walk_cost(cells: int) -> int:
    """Steps a walk (or copy) of ``cells`` list cells costs beyond the free ones."""
    return (cells - FREE_CELLS) // FREE_CELLS if cells > FREE_CELLS else 0


def list_walk(m: Any, term: Term) -> tuple[list[Term], Term]:
    """The elements of a (possibly partial) list and the dereferenced tail.

    Terms are never cyclic (the machine unifies with the occurs check), so the
    walk ends; its length is paid for in steps beyond the free cells.
    """
    items = []
    t = m.deref(term)
    while type(t) is Struct and t.name == CONS and len(t.args) == 2:
        items.append(t.args[0])
        t = m.deref(t.args[1])
    m.charge(walk_cost(len(items)))
    return items, t


def int_arg(m: Any, term: Term, allow_var: bool = True) -> int | None:
    """An integer argument's value; None when it is unbound and ``allow_var``."""
    t = m.deref(term)
    if type(t) is Var and allow_var:
        return None
    return read_int(t, m.resolve)


def read_int(t: Term, resolve: Callable[[Term], Term]) -> int:
    """The value of the dereferenced integer argument ``t``, else the error."""
    if type(t) is Var:
        raise Unbound(t)
    if type(t) is not Num or not isinstance(t.value, int):
        raise type_error("integer", resolve(t))
    return t.value


# ---------------------------------------------------------------------------
# param(I) inside a feature id


class _Param:
    """Where ``param(I)`` stood: the parameter's term (None: ``I`` out of range)."""

    __slots__ = ("term",)

    def __init__(self, term: Term | None) -> None:
        self.term = term


def param_index(t: Any) -> int | None:
    """``I`` of a ``param(I)`` key component, the one rule for every layer: ``I`` is an integer from 1.

    Anything else -- ``param(0)``, ``param(1.0)``, ``param(a)``, ``param(1, 2)`` -- is no parameter
    reference, just a term (docs/background-knowledge.md#features-named-by-a-parameter-parami).

    >>> [param_index(Struct("param", (a,))) for a in (Num(2), Num(0), Num(1.0), Num(True), Atom("a"))]
    [2, None, None, None, None]
    """
    if type(t) is Struct and t.name == "param" and len(t.args) == 1:
        i = t.args[0]
        if type(i) is Num and type(i.value) is int and i.value >= 1:
            return i.value
    return None


def ground_params(feature: Term, params: Sequence[Any]) -> Term | None:
    """``feature`` with every ``param(I)`` replaced by parameter ``I``'s term (docs/background-knowledge.md#features-named-by-a-parameter-parami).

    ``params`` are the occurrence's parameters (typed values, counted from 1).
    Replacement is one pass from the outside in: a parameter's own term is not
    searched again.  An ``I`` out of range gives None, and the lookup fails
    (None is never a feature); ``param(x)``, ``param(0)`` or ``param(1.0)`` is left alone
    (:func:`param_index`).

    >>> from evolt_cli.knowledge.types import Value
    >>> from evolt_cli.syntax.printer import term_to_text
    >>> from evolt_cli.syntax.parser import parse_text
    >>> load = (Value(Atom("h1"), "obj"), Value(Atom("c1"), "obj"), Value(Num(3), "num"))
    >>> term_to_text(ground_params(parse_text("weight(param(2)).")[0], load))
    'weight(c1)'
    >>> term_to_text(ground_params(parse_text("dist(param(1), f(param(3)), param(x)).")[0], load))
    'dist(h1, f(3), param(x))'
    >>> ground_params(parse_text("weight(param(4)).")[0], load) is None
    True
    >>> ground_params(Atom("fuel_cost"), load)
    Atom(name='fuel_cost')
    """
    if type(feature) is not Struct:
        return feature
    stack = [feature]
    while stack:  # most ids hold no param(I): leave them as they are
        t = stack.pop()
        if param_index(t) is not None:
            break
        stack.extend(a for a in t.args if type(a) is Struct)
    else:
        return feature
    missing = False

    def leaf(t: Any) -> Any:
        nonlocal missing
        i = param_index(t)
        if i is None:
            return t
        if 1 <= i <= len(params):
            return _Param(params[i - 1].term)
        missing = True
        return _Param(None)

    def node(t: Struct, args: tuple[Any, ...]) -> Term:
        return Struct(t.name, tuple(a.term if type(a) is _Param else a for a in args), t.pos)

    out = rebuild(feature, leaf, node)
    if missing:
        return None
    return out.term if type(out) is _Param else out


# ---------------------------------------------------------------------------
# The shared decisions of =.., functor/3, arg/3


def univ_parts(t: Term) -> list[Term]:
    """``T =.. L`` with ``T`` bound: the elements of ``L``."""
    if type(t) is Struct:
        return [Atom(t.name), *t.args]
    return [t]


def univ_compose(items: list[Term], tail: Term, whole: Term, resolve: Callable[[Term], Term]) -> Term:
    """``T =.. L`` with ``T`` unbound: the term ``L`` (``items`` then ``tail``) describes.

    ``tail`` is dereferenced; ``resolve`` gives a term with its bindings (for
    messages and the head's type).
    """
    if not items:
        if type(tail) is Var:
            raise Unbound(tail)
        if tail == NIL:
            raise EvalError("domain", "non_empty_list expected, found []")
        raise type_error("list", resolve(whole))
    head = resolve(items[0])
    if type(head) is Var:
        raise Unbound(head)
    if len(items) == 1 and tail == NIL:
        if type(head) is Struct:
            raise type_error("atomic", head)
        return head
    if type(head) is not Atom:
        raise type_error("atom", head)
    if type(tail) is Var:
        raise Unbound(tail)
    if tail != NIL:
        raise type_error("list", resolve(whole))
    return Struct(head.name, tuple(items[1:]))


def univ_tail_check(tail: Term, resolve: Callable[[Term], Term]) -> None:
    """``T =.. L`` with ``T`` bound: ``L`` must be a list or a partial list."""
    if type(tail) is not Var and tail != NIL:
        raise type_error("list", resolve(tail))


def functor_compose(name: Term, arity: Callable[[], int], resolve: Callable[[Term], Term]) -> tuple[Term, int]:
    """``functor(T, N, A)`` with ``T`` unbound: checks, in SWI-Prolog's order.

    Returns the name and the arity to build (0: ``T`` is the name itself).
    ``arity()`` reads ``A`` (raising for an unbound or non-integer ``A``).
    """
    if type(name) is Var:
        raise Unbound(name)
    if type(name) is Struct:
        raise type_error("atomic", resolve(name))
    n = arity()
    if n < 0:
        raise EvalError("domain", f"not_less_than_zero expected, found {n}")
    if n > 0 and type(name) is not Atom:
        raise type_error("atom", name)
    return name, n


def functor_of(t: Term) -> tuple[Term, Num]:
    """``functor(T, N, A)`` with ``T`` bound: ``N`` and ``A``."""
    if type(t) is Struct:
        return Atom(t.name), Num(len(t.args))
    return t, Num(0)


def arg_at(t: Term, n: int | None) -> Term | None | bool:
    """``arg(N, T, A)``: ``T``'s argument ``N`` (None: out of range).

    ``t`` is dereferenced and ``n`` read; with ``n`` None (unbound), only the
    checks of ``T`` run and True is returned.
    """
    if type(t) is Var:
        raise Unbound(t)
    if type(t) is not Struct:
        raise type_error("compound", t)
    if n is None:
        return True
    if n < 0:
        raise EvalError("domain", f"not_less_than_zero expected, found {n}")
    return t.args[n - 1] if 1 <= n <= len(t.args) else None


# ---------------------------------------------------------------------------
# The machine's built-ins (see predicates.py for their protocol)


def _b_univ(m: Any, args: tuple[Term, ...]) -> bool:
    t = m.deref(args[0])
    if type(t) is Var:
        items, tail = list_walk(m, args[1])
        return m.unify(t, univ_compose(items, tail, args[1], m.resolve))
    _, tail = list_walk(m, args[1])
    univ_tail_check(tail, m.resolve)
    parts = univ_parts(t)
    m.charge(walk_cost(len(parts)))
    return m.unify(args[1], mklist(parts))


def _b_functor(m: Any, args: tuple[Term, ...]) -> bool:
    t = m.deref(args[0])
    if type(t) is not Var:
        name, arity = functor_of(t)
        return m.unify(args[1], name) and m.unify(args[2], arity)
    def read_arity() -> int:
        return read_int(m.deref(args[2]), m.resolve)

    name, n = functor_compose(m.deref(args[1]), read_arity, m.resolve)
    if n == 0:
        return m.unify(t, name)
    m.charge(n)
    return m.unify(t, Struct(name.name, tuple(m.fresh() for _ in range(n))))  # type: ignore[union-attr]


def _b_arg(m: Any, args: tuple[Term, ...]) -> Any:
    t = m.deref(args[1])
    arg_at(t, None)
    n = int_arg(m, args[0])
    if n is not None:
        found = arg_at(t, n)
        return found is not None and m.unify(args[2], found)  # type: ignore[arg-type]

    def alternatives() -> Iterator[Any]:
        for i, a in enumerate(t.args, start=1):  # type: ignore[union-attr]
            yield ((args[0], Num(i)), (args[2], a))

    return alternatives()


TERM_BUILTINS: Mapping[tuple[str, int], Callable[[Any, tuple[Term, ...]], Any]] = {
    ("=..", 2): _b_univ,
    ("functor", 3): _b_functor,
    ("arg", 3): _b_arg,
}
