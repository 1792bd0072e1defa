"""``=..``, ``functor/3`` and ``arg/3`` compiled to closures (docs/background-knowledge.md#features-named-by-a-parameter-parami).

The closure compiler (:mod:`evolt_cli.sld.compile`) keeps one ground
term or None per variable, so it compiles a term built-in only in the modes
where every term it meets or makes is ground, and declines the others -- the
SLD machine proves them -- with a reason for
:meth:`~evolt_cli.knowledge.engine.Engine.compile_report`:

* ``T =.. L`` when ``T`` is surely bound (taking it apart: the list
  ``[Name|Args]`` meets ``L``, which may hold unbound variables), or when
  ``L`` is surely bound and ``T`` is a variable (building ``T`` from ``L`` if
  ``T`` is unbound when the goal runs, else taking ``T`` apart);
* ``functor(T, N, A)`` when ``T`` is surely bound (building ``N(_, .., _)``
  would make fresh variables);
* ``arg(N, T, A)`` when ``N`` and ``T`` are surely bound (an unbound ``N``
  enumerates).

Each goal makes the machine's decisions through the same functions of
:mod:`evolt_cli.sld.termops` (errors, their order, the step cost of
walking a list), and meets the result with :func:`~evolt_cli.sld.closures.match`
in the machine's unification order (``L`` on the left for ``=..``, ``N`` then
``A`` for ``functor/3``, ``A`` for ``arg/3``), so a differential test can hold
both provers to identical outcomes and step counts.
"""

from __future__ import annotations

from typing import Any, Callable

from ..syntax.terms import CONS, NIL, Struct, Term, mklist
from .closures import Declined, Env, State, build, match, shown
from .clauses import PStruct, Slot
from .termops import arg_at, functor_of, read_int, univ_compose, univ_parts, univ_tail_check, walk_cost

__all__ = ["TERM_GOALS", "term_goal"]

TERM_GOALS = frozenset({("=..", 2), ("functor", 3), ("arg", 3)})
"""The built-ins :func:`term_goal` compiles (in some modes)."""

Goal = Callable[[Env, State], bool]


def _same(t: Term) -> Term:
    return t


def term_goal(key: tuple[str, int], args: tuple[Any, ...], ground: Callable[[Any], bool], terms_eq: Callable) -> Goal:
    """The closure of one term built-in; ``ground(p)``: is pattern ``p`` surely bound here?"""
    if key == ("=..", 2):
        t, lst = args
        if ground(t) or (type(t) is Slot and ground(lst)):
            return _univ(t, lst, terms_eq)
        raise Declined("=../2 with neither a bound term nor a bound list (it would hold unbound variables)")
    if key == ("functor", 3):
        if not ground(args[0]):
            raise Declined("functor/3 whose term may be unbound (it would build fresh variables)")
        return _functor(args[0], args[1], args[2], terms_eq)
    if not ground(args[1]):
        raise Declined("arg/3 whose term may be unbound")
    if not ground(args[0]):
        raise Declined("arg/3 whose position may be unbound (it would enumerate)")
    return _arg(args[0], args[1], args[2], terms_eq)


def _pattern_walk(p: Any, env: Env) -> tuple[int, Any]:
    """Cells of the list pattern ``p`` and its tail (None: an unbound variable)."""
    cells = 0
    while True:
        if type(p) is Slot:
            p = env[p.index]
            if p is None:
                return cells, None
        elif (type(p) is PStruct or type(p) is Struct) and p.name == CONS and len(p.args) == 2:
            cells += 1
            p = p.args[1]
        else:
            return cells, p


def _univ(t_pat: Any, l_pat: Any, terms_eq: Callable) -> Goal:
    def univ(env: Env, st: State) -> bool:
        t = build(t_pat, env)
        if t is None:  # T is an unbound variable and L is ground: build T
            lst = build(l_pat, env)
            items, tail = [], lst
            while type(tail) is Struct and tail.name == CONS and len(tail.args) == 2:
                items.append(tail.args[0])
                tail = tail.args[1]
            st.charge(walk_cost(len(items)))
            st.bind(t_pat.index, univ_compose(items, tail, lst, _same))
            return True
        cells, tail = _pattern_walk(l_pat, env)
        st.charge(walk_cost(cells))
        if tail is not None:
            univ_tail_check(tail, lambda term: shown(term, env, st.names))
        parts = univ_parts(t)
        st.charge(walk_cost(len(parts)))
        return match(l_pat, mklist(parts, NIL), st, terms_eq, left=True, head=False)

    return univ


def _functor(t_pat: Any, n_pat: Any, a_pat: Any, terms_eq: Callable) -> Goal:
    def functor(env: Env, st: State) -> bool:
        name, arity = functor_of(build(t_pat, env))
        return match(n_pat, name, st, terms_eq, left=True, head=False) and match(
            a_pat, arity, st, terms_eq, left=True, head=False
        )

    return functor


def _arg(n_pat: Any, t_pat: Any, a_pat: Any, terms_eq: Callable) -> Goal:
    def arg(env: Env, st: State) -> bool:
        t = build(t_pat, env)
        arg_at(t, None)
        found = arg_at(t, read_int(build(n_pat, env), _same))
        return found is not None and match(a_pat, found, st, terms_eq, left=True, head=False)

    return arg
