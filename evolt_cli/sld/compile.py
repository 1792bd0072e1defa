"""Candidate clauses compiled once to Python closures (docs/background-knowledge.md#built-in-predicates, docs/background-knowledge.md#theory-constants).

The learner proves the same few candidate relations on every transition of a
long log, and most of them are a line of arithmetic: ``add_to(X:num, Y:num,
Z:num) :- Z =:= X + Y``.  Running such a body through the SLD machine
(:mod:`evolt_cli.sld.machine`) means building goal terms, pushing frames
and dereferencing variables on every proof.  This module translates a clause,
once, into closures that do only the work.

**One environment, helpers inlined.**  A compiled clause runs on one Python
list, one entry per variable: the clause's own, then those of every helper
clause it calls, each call site inlined with its own range of entries (helpers
may not be recursive).  An entry is ``None`` while unbound, else a *ground*
term.  A helper's head variable that receives a caller's variable *is* that
caller's entry, so a helper binding it binds the caller's -- exactly the
machine's sharing -- and a theory constant is the same entry wherever it is
met.  Bindings go on a trail, undone on backtracking as in the machine.

**Decided at compile time.**  The compiler follows which entries are surely
bound at each goal (the head's, then whatever each goal is sure to bind) and
*declines* a clause -- leaves it to the machine, with a reason that
:meth:`~evolt_cli.knowledge.engine.Engine.compile_report` lists -- when it
meets something it does not compile: a control construct (``;``, ``->``,
``\\+``, ``!``), a list built-in, a recursive helper, a ``pre/2`` feature or
``param/2`` index that may be unbound, a term built-in (``=..``,
``functor/3``, ``arg/3``) in a mode that would make unbound variables or
enumerate (:mod:`~evolt_cli.sld.termgoals`), or a unification in which
both sides may hold unbound variables (the only way a variable could be bound
to a non-ground term).  Everything else is proved here to the end; nothing at run
time sends a proof back to the machine.

**One semantic core.**  Arithmetic, the linear solve of theory constants, the
comparisons and the tolerance are the shared ones
(:mod:`~evolt_cli.sld.arith`, :class:`~evolt_cli.sld.tolerance.Tolerance`),
and every goal is proved in the machine's order: the head left to right with
typed heads meeting plain values, ``=`` in the machine's stack order, numbers
compared with the same argument order (which matters for ``rtol``).  Steps are
counted as the machine counts them -- one per goal, one per retry of a helper's
remaining clauses -- against the same budget.  An error is raised with the
machine's words: :func:`~evolt_cli.sld.builtins.located` with the goal
as it stands, its variables shown with their values.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

from ..syntax.terms import Atom, Num, Struct, Var
from .builtins import BUILTIN_PREDICATES, CONTROL_PREDICATES, EvalError
from .arith import ORDERINGS
from .constants import constant_term
from .clauses import ClauseCode, PStruct, Slot, is_typed_pattern, rename, slot_occurrences
from .termgoals import TERM_GOALS, term_goal
from .closures import (
    Call,
    Declined,
    Env,
    Inlined,
    State,
    Test,
    build,
    arith_eq,
    compile_expr,
    identical_goal,
    is_typed_term,
    is_goal,
    match,
    param_goal,
    run_goals,
    state_goal,
    unify_goal,
)

__all__ = ["CompiledClause", "compile_relation"]

Bound = frozenset[int]
MAX_ENTRIES = 2048
"""Largest environment a compiled clause may have (its helpers inlined)."""


# ---------------------------------------------------------------------------
# The compiler: one candidate clause, its helpers inlined, surely-bound entries followed


def _surely_ground(p: Any, bound: Bound) -> bool:
    return all(i in bound for i in slot_occurrences((p,)))


class _Compiler:
    """Compiles one candidate clause against one engine (its tolerance, its helpers)."""

    def __init__(self, engine: Any, top: ClauseCode) -> None:
        self.engine = engine
        self.eq = engine.tol.eq
        self.terms_eq = engine.tol.terms_eq
        self.names: list[str] = list(top.names)
        self.open: list[tuple[str, int]] = []

    def allocate(self, names: tuple[str, ...]) -> int:
        base = len(self.names)
        self.names.extend(names)
        if len(self.names) > MAX_ENTRIES:
            raise Declined("too many variables once its helpers are inlined")
        return base

    def body(self, goals: tuple[Any, ...], clause: ClauseCode, bound: Bound) -> tuple[tuple[Any, ...], Bound]:
        out = []
        for g in goals:
            compiled, bound = self.goal(g, clause, bound)
            out.append(compiled)
        return tuple(out), bound

    def goal(self, g: Any, clause: ClauseCode, bound: Bound) -> tuple[Any, Bound]:
        tg = type(g)
        if tg is Slot or tg is Num or tg is Var:
            raise Declined("a variable or a number as a goal")
        args = g.args if tg in (Struct, PStruct) else ()
        key = (g.name, len(args))
        if key in CONTROL_PREDICATES and key not in (("true", 0), ("fail", 0), ("false", 0)):
            raise Declined(f"the control construct {key[0]}/{key[1]}")
        if key in BUILTIN_PREDICATES:
            test, bound = self.builtin(key, args, bound)
            return Test(test, g, clause), bound
        return self.call(key, args, g, clause, bound)

    def builtin(self, key: tuple[str, int], args: tuple[Any, ...], bound: Bound) -> tuple[Callable, Bound]:
        names, name = tuple(self.names), key[0]
        if key in (("fail", 0), ("false", 0)):
            return (lambda env, st: False), bound
        if key == ("true", 0):
            return (lambda env, st: True), bound
        if key == ("=:=", 2):
            return arith_eq(compile_expr(args[0], names), compile_expr(args[1], names), self.eq), bound
        if key == ("=\\=", 2):
            a, b, eq = compile_expr(args[0], names).num, compile_expr(args[1], names).num, self.eq
            return (lambda env, st: not eq(a(env), b(env))), bound
        if name in ORDERINGS and len(args) == 2:
            a, b, op = compile_expr(args[0], names).num, compile_expr(args[1], names).num, ORDERINGS[name]
            return (lambda env, st: op(a(env), b(env))), bound
        if key == ("is", 2):
            test = is_goal(args[0], compile_expr(args[1], names), self.eq)
            return test, bound | (frozenset((args[0].index,)) if type(args[0]) is Slot else frozenset())
        if key == ("=", 2):
            if not (_surely_ground(args[0], bound) or _surely_ground(args[1], bound)):
                raise Declined("a unification in which both sides may hold unbound variables")
            return unify_goal(args[0], args[1], self.terms_eq), bound | frozenset(slot_occurrences(args))
        if key in (("==", 2), ("\\==", 2)):
            return identical_goal(args[0], args[1], negate=name == "\\=="), bound
        if key in TERM_GOALS:
            test = term_goal(key, args, lambda p: _surely_ground(p, bound), self.terms_eq)
            return test, bound | frozenset(slot_occurrences(args))
        if key in (("pre", 2), ("post", 2), ("param", 2)):
            if not _surely_ground(args[0], bound):
                raise Declined(f"{name}/2 whose first argument may be unbound (it would enumerate)")
            make = param_goal if name == "param" else (lambda f, p, t: state_goal(name, f, p, t))
            return make(args[0], args[1], self.terms_eq), bound | frozenset(slot_occurrences((args[1],)))
        raise Declined(f"the built-in {name}/{len(args)}")

    def call(self, key: tuple[str, int], args: tuple[Any, ...], g: Any, clause: ClauseCode, bound: Bound) -> Any:
        clauses = self.engine.clauses(key)
        if clauses is None:
            message = f"unknown procedure {key[0]}/{key[1]}"

            def unknown(env: Env, st: State) -> bool:
                raise EvalError("existence", message)

            return Test(unknown, g, clause), bound
        if key in self.open:
            raise Declined(f"the recursive helper {key[0]}/{key[1]}")
        self.open.append(key)
        inlined, exits = [], []
        for c in clauses:
            head, body_bound = self.head(c, args, bound)
            goals, out = self.body(tuple(rename(p, head[1]) for p in c.goals), c, body_bound)
            inlined.append(Inlined(head[0], goals))
            exits.append(out)
        self.open.pop()
        after = frozenset.intersection(*exits) if exits else bound
        return Call(tuple(inlined)), after | bound

    def head(self, c: ClauseCode, args: tuple[Any, ...], bound: Bound) -> tuple[Any, Bound]:
        """Head operations of helper clause ``c`` called with ``args``, the slot mapping, what is bound after."""
        if any(is_typed_pattern(p) for p in _subpatterns(c.head_args)):
            raise Declined(f"the helper {c.indicator} has a typed head")
        base = self.allocate(c.names)
        alias: dict[int, int] = {}
        seen: set[int] = set()
        firsts: list[bool] = []
        for h, a in zip(c.head_args, args):
            first = type(h) is Slot and h.index not in seen
            if first and type(a) is Slot:
                alias[h.index] = a.index
            firsts.append(first)
            seen.update(slot_occurrences((h,)))

        def mapping(i: int) -> int:
            return alias.get(i, base + i)

        ops, terms_eq = [], self.terms_eq
        for h, a, first in zip(c.head_args, args, firsts):
            hr = rename(h, mapping)
            if first and type(a) is Slot:
                continue  # the caller's variable itself
            if first or _surely_ground(a, bound):
                if not _surely_ground(a, bound):
                    raise Declined("a helper argument that may hold unbound variables")
                ops.append(head_bind(hr.index, a) if first else head_match(hr, a, terms_eq))
                bound = bound | frozenset(slot_occurrences((hr, a)))
            elif type(a) is Slot and type(h) is Slot and _surely_ground(hr, bound):
                ops.append(unify_goal(hr, a, terms_eq))  # a repeated head variable meets the caller's
                bound = bound | frozenset((a.index,))
            elif type(a) is Slot and not slot_occurrences((h,)):
                ops.append(head_constant(h, a.index, terms_eq))
                bound = bound | frozenset((a.index,))
            else:
                raise Declined(f"a call of {c.indicator} whose unbound argument meets a compound head")
        return (tuple(ops), mapping), bound


def _subpatterns(patterns: tuple[Any, ...]) -> list[Any]:
    out, stack = [], list(patterns)
    while stack:
        p = stack.pop()
        out.append(p)
        if type(p) is PStruct or type(p) is Struct:
            stack.extend(p.args)
    return out


def head_bind(i: int, a: Any) -> Callable[[Env, State], bool]:
    """A helper's head variable, first met, takes the caller's (ground) argument."""

    def bind(env: Env, st: State) -> bool:
        st.bind(i, build(a, env))
        return True

    return bind


def head_match(h: Any, a: Any, terms_eq: Callable) -> Callable[[Env, State], bool]:
    """A helper's head pattern meets the caller's ground argument (head order, ``h`` left)."""

    def meet_head(env: Env, st: State) -> bool:
        return match(h, build(a, env), st, terms_eq, left=True, head=True)

    return meet_head


def head_constant(h: Any, i: int, terms_eq: Callable) -> Callable[[Env, State], bool]:
    """A ground head argument meets a caller's variable: binds it, or compares (``h`` left)."""

    def constant(env: Env, st: State) -> bool:
        cur = env[i]
        if cur is None:
            st.bind(i, h)
            return True
        return terms_eq(h, cur)

    return constant


def head_matcher(pats: tuple[Any, ...], terms_eq: Callable) -> Callable[[tuple[Any, ...], Env, State], bool]:
    """:func:`match` of a candidate's head (head mode) unrolled into closures, for a fresh environment.

    Whether a variable is met for the first time is known statically, in the
    head's left-to-right order.
    """
    seen: set[int] = set()
    parts = tuple(_arg_matcher(p, terms_eq, seen) for p in pats)

    def match_head(terms: tuple[Any, ...], env: Env, st: State) -> bool:
        for part, t in zip(parts, terms):
            if not part(t, env, st):
                return False
        return True

    return match_head


def _arg_matcher(p: Any, terms_eq: Callable, seen: set[int]) -> Callable[[Any, Env, State], bool]:
    tp = type(p)
    if tp is Slot:
        i = p.index
        if i in seen:  # the reader shares equal values: identity first
            return lambda t, env, st: env[i] is t or terms_eq(env[i], t)
        seen.add(i)

        def first(t: Any, env: Env, st: State) -> bool:
            env[i] = t
            return True

        return first
    if is_typed_pattern(p):
        inner = _arg_matcher(p.args[0], terms_eq, seen)
        seen.update(slot_occurrences((p,)))

        def typed(t: Any, env: Env, st: State) -> bool:
            if is_typed_term(t):  # a typed term as data meets the whole pattern
                return match(p, t, st, terms_eq, left=True, head=True)
            return inner(t, env, st)

        return typed
    if tp is PStruct:
        parts = tuple(_arg_matcher(a, terms_eq, seen) for a in p.args)
        name, n = p.name, len(p.args)

        def compound(t: Any, env: Env, st: State) -> bool:
            if type(t) is not Struct or t.name != name or len(t.args) != n:
                return False
            for part, a in zip(parts, t.args):
                if not part(a, env, st):
                    return False
            return True

        return compound
    if tp is Atom:  # terms_eq of an atom is plain equality (`[]` ends every list pattern)
        return lambda t, env, st: t is p or t == p
    return lambda t, env, st: terms_eq(p, t)


# ---------------------------------------------------------------------------
# Candidate clauses


class CompiledClause:
    """A candidate clause compiled to closures; :meth:`run` proves it."""

    __slots__ = ("head", "goals", "size", "free", "names", "slot_of", "terms_eq", "_eligible")

    def __init__(self, c: ClauseCode, goals: tuple[Any, ...], names: tuple[str, ...], terms_eq: Callable) -> None:
        self.head = head_matcher(c.head_args, terms_eq)
        self.goals = goals
        self.size = len(names)
        self.free = frozenset(range(len(c.names))) - frozenset(slot_occurrences(c.head_args))
        self.names = names
        self.slot_of = c.slot_of
        self.terms_eq = terms_eq
        self._eligible: dict[tuple[str, ...], frozenset[int]] = {}  # names fixed by constants -> eligible slots

    def run(
        self,
        engine: Any,
        terms: tuple[Any, ...],
        ctx: Any,
        budget: list[int],
        constants: Mapping[str, int | float],
    ) -> list[tuple[tuple[str, int | float], ...]]:
        """The constants of every solution, in the machine's order."""
        env: Env = [None] * self.size
        st = State(engine, ctx, budget, self.names, env)
        found: list[tuple[tuple[str, int | float], ...]] = []
        if not self.head(terms, env, st):
            return found
        terms_eq = self.terms_eq
        fixed: list[tuple[str, int | float]] = []
        for name, value in constants.items():
            i = self.slot_of.get(name)
            if i is None:
                continue
            if env[i] is None:
                env[i] = constant_term(value)
                fixed.append((name, value))
            elif not terms_eq(env[i], constant_term(value)):
                return found
        # the head binds every head variable (the values are ground): the rest are eligible constants
        if fixed:
            names_fixed = tuple([name for name, _ in fixed])
            eligible = self._eligible.get(names_fixed)
            if eligible is None:
                eligible = self._eligible[names_fixed] = frozenset(i for i in self.free if env[i] is None)
            st.eligible = eligible
        else:
            st.eligible = self.free
        st.trail.clear()
        names = self.names

        def solution() -> None:
            found.append(tuple(sorted(fixed + [(names[i], env[i].value) for _, i in st.solved])))

        run_goals(self.goals, 0, env, st, solution)
        return found


def compile_relation(
    engine: Any, clauses: tuple[ClauseCode, ...], prebound: frozenset[str] = frozenset()
) -> tuple[CompiledClause | str, ...]:
    """Each clause compiled, or the reason it stays with the machine.

    ``prebound`` names the clause variables that every proof of this
    compilation starts with bound (the constants and bindings given to
    :meth:`CompiledClause.run`); they count as surely bound from the start.
    """
    out: list[CompiledClause | str] = []
    for c in clauses:
        compiler = _Compiler(engine, c)
        given = frozenset(c.slot_of[name] for name in prebound if name in c.slot_of)
        bound = frozenset(slot_occurrences(c.head_args)) | given
        try:
            goals, _ = compiler.body(c.goals, c, bound)
        except Declined as declined:
            out.append(declined.reason)
            continue
        out.append(CompiledClause(c, goals, tuple(compiler.names), compiler.terms_eq))
    return tuple(out)
