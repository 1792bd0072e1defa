"""Candidate clauses compiled once to Python closures (issue 6, SPEC 5.2, 5.3).

The learner proves the same few candidate relations on every transition of a
long log, and most of them are a line of arithmetic: ``add_to(X:num, Y:num,
Z:num) :- Z =:= X + Y``.  Running such a body through the SLD machine of
:mod:`evolt_cli.knowledge.engine` means building goal terms, pushing frames and
dereferencing variables on every proof.  This module translates a clause, once,
into Python closures that do only the arithmetic.

**What compiles.**  A clause whose body is a conjunction of *simple goals*:
``=:=``, ``=\\=``, ``<``, ``>``, ``=<``, ``>=``, ``is``, ``=``, ``==``,
``\\==``, ``true``, ``fail``, ``pre/2``, ``post/2`` and ``param/2``, and calls
to helper predicates whose clauses are all simple in the same sense (no
recursion), like ``orientation_we(1) :- pre(r_orient, 0)``.  Arithmetic may
use every function of SPEC 5.2 on numbers, ``pi`` and ``e``.  Anything else --
disjunction, if-then-else, negation, cut, ``member/2``, a non-evaluable
literal in arithmetic, a type written as a variable -- leaves the clause to the
interpreter (:func:`compile_relation` gives ``None`` for it).

**The environment.**  One activation of a clause is a Python list with one
entry per clause variable (the engine's slots): ``None`` while unbound, else a
*ground* term.  Everything a compiled clause ever binds is ground -- data
values, numbers computed by ``is``, constants of helper heads -- so no logic
variables, dereferencing or occurs checks are needed.  Bindings that a later
choice might have to undo go on a small trail, as in the machine.

**Goals.**  A deterministic goal is a closure ``goal(env, state) -> bool``.  A
helper call is a :class:`_Call`, which tries the helper's clauses in file
order, each with a fresh environment, and runs the rest of the caller's body
as a continuation for each solution: depth-first, exactly the machine's
order.  A caller variable passed unbound to a helper comes back either bound to
a ground head constant (``orientation_we(Z)``) or copied out of the helper's
environment when the helper's body has bound it.

**Equal to the interpreter, by construction.**  Unification mirrors the
machine's (the head match left to right with typed heads meeting plain
values, ``=`` in the machine's stack order, numbers within the tolerance of
SPEC 4 with the same argument order, which matters for ``rtol``); arithmetic
uses the engine's own function table and its non-finite check; theory
constants are solved with the engine's linear forms, including the zero
coefficient, and a division that fails or is not finite makes the goal fail
(SPEC 5.3).  Steps are counted exactly as the machine counts them -- one per
goal, one per retry of a helper's remaining clauses -- against the same
budget, so the step limit and its warning are unchanged.  The engine's
variable counter, which shows in the text of error messages, is advanced by
the number of variables the machine would have created.

**Doubt means the interpreter.**  Whenever a compiled clause meets something
it does not model -- an unbound variable where the machine would raise an
instantiation error or enumerate, a value that is not a number in arithmetic,
any arithmetic error, two unbound variables unified -- it raises
:class:`_Doubt`; :meth:`FastClause.run` then restores the step budget and
returns ``None``, and the engine proves that clause with the interpreter from
scratch.  Errors are therefore always reported by the interpreter, word for
word.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Callable, Mapping

from .engine import (
    _CONSTANTS,
    _FUNCTIONS,
    BUILTIN_PREDICATES,
    _apply,
    _Compiled,
    _div,
    _EvalError,
    _lin,
    _Lin,
    _linear_apply,
    _PStruct,
    _Slot,
    _StepLimit,
)
from ..syntax.terms import Atom, Num, Struct, Var

if TYPE_CHECKING:  # pragma: no cover
    from .engine import Context, Engine
    from .types import Value

__all__ = ["FastClause", "compile_relation"]

Env = list[Any]
Goal = Callable[[Env, "_State"], bool]

_COMPARISONS: Mapping[str, Callable[[Any, Any], bool]] = {
    "<": lambda a, b: a < b,
    ">": lambda a, b: a > b,
    "=<": lambda a, b: a <= b,
    ">=": lambda a, b: a >= b,
}
_CONTEXT_GOALS = {("pre", 2): "pre", ("post", 2): "post"}


class _Doubt(Exception):
    """The compiled form cannot decide this proof; the interpreter must."""


class _Unknown(_Doubt):
    """Arithmetic met an unbound variable (a theory constant, or an error)."""


class _NotSimple(Exception):
    """Raised while compiling: this clause stays with the interpreter."""


# ---------------------------------------------------------------------------
# Run-time state of one compiled proof


class _State:
    """Budget, trail and solved constants of one clause proof."""

    __slots__ = ("budget", "ctx", "engine", "trail", "solved", "top", "eligible", "fresh")

    def __init__(self, engine: "Engine", ctx: "Context", budget: list[int], top: Env) -> None:
        self.engine = engine
        self.ctx = ctx
        self.budget = budget
        self.trail: list[tuple[Env, int]] = []
        self.solved: list[tuple[int, int]] = []  # (trail height, slot of the candidate clause)
        self.top = top
        self.eligible: frozenset[int] = frozenset()
        self.fresh = 0  # variables the machine would have created

    def step(self) -> None:
        budget = self.budget
        budget[0] -= 1
        if budget[0] < 0:
            raise _StepLimit()

    def bind(self, env: Env, i: int, term: Any) -> None:
        env[i] = term
        self.trail.append((env, i))

    def undo(self, mark: int) -> None:
        trail = self.trail
        while len(trail) > mark:
            env, i = trail.pop()
            env[i] = None
        solved = self.solved
        while solved and solved[-1][0] >= mark:
            solved.pop()


# ---------------------------------------------------------------------------
# Ground terms: building, comparing, matching patterns against them


def _ground_eq(a: Any, b: Any, eq: Callable[[Any, Any], bool]) -> bool:
    """The machine's unification of two ground terms (numbers within tolerance, ``eq(a, b)``)."""
    stack = [(a, b)]
    while stack:
        x, y = stack.pop()
        if x is y:
            continue
        tx, ty = type(x), type(y)
        if tx is Var or ty is Var:
            raise _Doubt()
        if tx is Num:
            if ty is not Num or not eq(x.value, y.value):
                return False
        elif tx is Atom:
            if ty is not Atom or x.name != y.name:
                return False
        elif ty is not Struct or x.name != y.name or len(x.args) != len(y.args):
            return False
        else:
            stack.extend(zip(x.args, y.args))
    return True


def _build(p: Any, env: Env) -> Any:
    """The ground term a pattern stands for, or None while one of its variables is unbound."""
    tp = type(p)
    if tp is _Slot:
        return env[p.index]
    if tp is not _PStruct:
        return p
    args = []
    for a in p.args:
        t = _build(a, env)
        if t is None:
            return None
        args.append(t)
    return Struct(p.name, tuple(args))


def _is_typed(p: Any) -> bool:
    return type(p) in (_PStruct, Struct) and p.name == ":" and len(p.args) == 2


def _match_head(pats: tuple[Any, ...], terms: tuple[Any, ...], env: Env, eq: Callable) -> bool:
    """``unify_head`` of the machine: left to right, a typed head meets a plain value."""
    stack = list(zip(pats, terms))
    stack.reverse()
    while stack:
        p, t = stack.pop()
        if type(t) is Var:
            raise _Doubt()
        tp = type(p)
        if tp is _Slot:
            cur = env[p.index]
            if cur is None:
                env[p.index] = t
            elif not _ground_eq(cur, t, eq):
                return False
            continue
        if _is_typed(p) and not (type(t) is Struct and t.name == ":" and len(t.args) == 2):
            stack.append((p.args[0], t))
        elif tp is _PStruct:
            if type(t) is not Struct or t.name != p.name or len(t.args) != len(p.args):
                return False
            stack.extend(zip(reversed(p.args), reversed(t.args)))
        elif not _ground_eq(p, t, eq):
            return False
    return True


def _head_matcher(pats: tuple[Any, ...], eq: Callable) -> Callable[[tuple[Any, ...], Env], bool]:
    """:func:`_match_head` for one fixed head, unrolled into closures (a fresh environment).

    Whether a variable is met for the first time is known statically, in the
    head's left-to-right order; a typed pattern whose type part has variables
    keeps the generic matcher.
    """
    seen: set[int] = set()
    parts = tuple(_arg_matcher(p, eq, seen) for p in pats)
    if None in parts:
        return lambda terms, env: _match_head(pats, terms, env, eq)
    n = len(parts)

    def match(terms: tuple[Any, ...], env: Env) -> bool:
        for i in range(n):
            if not parts[i](terms[i], env):
                return False
        return True

    return match


def _arg_matcher(p: Any, eq: Callable, seen: set[int]) -> Callable[[Any, Env], bool] | None:
    tp = type(p)
    if tp is _Slot:
        return _slot_matcher(p.index, eq, p.index in seen or seen.add(p.index))  # type: ignore[func-returns-value]
    if _is_typed(p):
        if _slot_occurrences((p.args[1],)):
            return None
        inner = _arg_matcher(p.args[0], eq, seen)
        plain = _struct_matcher(p, eq, set(seen)) if tp is _PStruct else None
        return None if inner is None else _typed_matcher(p, inner, plain, eq)
    if tp is _PStruct:
        return _struct_matcher(p, eq, seen)
    return _ground_matcher(p, eq)


def _slot_matcher(i: int, eq: Callable, again: bool) -> Callable[[Any, Env], bool]:
    def first(t: Any, env: Env) -> bool:
        if type(t) is Var:
            raise _Doubt()
        env[i] = t
        return True

    def later(t: Any, env: Env) -> bool:
        if type(t) is Var:
            raise _Doubt()
        return _ground_eq(env[i], t, eq)

    return later if again else first


def _ground_matcher(p: Any, eq: Callable) -> Callable[[Any, Env], bool]:
    def match(t: Any, env: Env) -> bool:
        if type(t) is Var:
            raise _Doubt()
        return _ground_eq(p, t, eq)

    return match


def _typed_matcher(p: Any, inner: Callable, plain: Callable | None, eq: Callable) -> Callable[[Any, Env], bool]:
    def match(t: Any, env: Env) -> bool:
        if type(t) is Struct and t.name == ":" and len(t.args) == 2:
            if plain is None:
                return _ground_eq(p, t, eq)
            return plain(t, env)
        return inner(t, env)

    return match


def _struct_matcher(p: Any, eq: Callable, seen: set[int]) -> Callable[[Any, Env], bool] | None:
    parts = tuple(_arg_matcher(a, eq, seen) for a in p.args)
    if None in parts:
        return None
    name, n = p.name, len(p.args)

    def match(t: Any, env: Env) -> bool:
        if type(t) is not Struct or t.name != name or len(t.args) != n:
            if type(t) is Var:
                raise _Doubt()
            return False
        args = t.args
        for i in range(n):
            if not parts[i](args[i], env):
                return False
        return True

    return match


def _match_eq(p: Any, t: Any, env: Env, st: _State, eq: Callable, left: bool) -> bool:
    """The machine's ``unify`` of pattern ``p`` with ground ``t`` (``p`` on the left when ``left``)."""
    stack = [(p, t)]
    while stack:
        x, y = stack.pop()
        tx = type(x)
        if tx is _Slot:
            cur = env[x.index]
            if cur is None:
                if type(y) is Var:
                    raise _Doubt()
                st.bind(env, x.index, y)
                continue
            x, tx = cur, type(cur)
        if tx is _PStruct:
            if type(y) is Var:
                raise _Doubt()
            if type(y) is not Struct or y.name != x.name or len(y.args) != len(x.args):
                return False
            stack.extend(zip(x.args, y.args))
        elif not (_ground_eq(x, y, eq) if left else _ground_eq(y, x, eq)):
            return False
    return True


# ---------------------------------------------------------------------------
# Arithmetic expressions


class _Expr:
    """An evaluable expression: numeric and linear evaluators, and its variable occurrences."""

    __slots__ = ("num", "lin", "slots")

    def __init__(self, num: Callable[[Env], Any], lin: Callable[[Env], Any], slots: tuple[int, ...]) -> None:
        self.num = num
        self.lin = lin
        self.slots = slots


def _finite(v: Any) -> Any:
    if type(v) is float and not math.isfinite(v):
        raise _Doubt()
    return v


def _eval_ground(t: Any) -> Any:
    """A ground term bound to a variable, evaluated as the machine's ``eval_tree`` would."""
    tt = type(t)
    if tt is Num:
        return t.value
    if tt is Atom and t.name in _CONSTANTS:
        return _CONSTANTS[t.name]
    if tt is Struct and (t.name, len(t.args)) in _FUNCTIONS:
        return _apply(_FUNCTIONS[(t.name, len(t.args))], [_eval_ground(a) for a in t.args], t)
    raise _Doubt()  # not evaluable: the interpreter's type error


def _slot_expr(i: int) -> _Expr:
    def num(env: Env) -> Any:
        t = env[i]
        if type(t) is Num:
            return t.value
        if t is None:
            raise _Unknown()
        return _eval_ground(t)

    def lin(env: Env) -> Any:
        t = env[i]
        if t is None:
            return _Lin(0, 1)
        return _eval_ground(t)

    return _Expr(num, lin, (i,))


def _const_expr(value: int | float) -> _Expr:
    def num(env: Env) -> Any:
        return value

    return _Expr(num, num, ())


def _binary_num(name: str, a: Callable, b: Callable) -> Callable[[Env], Any] | None:
    if name == "+":
        return lambda env: _finite(a(env) + b(env))
    if name == "-":
        return lambda env: _finite(a(env) - b(env))
    if name == "*":
        return lambda env: _finite(a(env) * b(env))
    return None


def _function_expr(key: tuple[str, int], args: list[_Expr]) -> _Expr:
    fn = _FUNCTIONS[key]
    nums = tuple(a.num for a in args)
    lins = tuple(a.lin for a in args)
    num = _binary_num(key[0], *nums) if len(nums) == 2 else None
    if num is None:

        def num(env: Env) -> Any:
            return _apply(fn, [f(env) for f in nums], None)  # type: ignore[arg-type]

    def lin(env: Env) -> Any:
        return _linear_apply(key, [f(env) for f in lins], None)  # type: ignore[arg-type]

    return _Expr(num, lin, tuple(i for a in args for i in a.slots))


def _expr(p: Any) -> _Expr:
    tp = type(p)
    if tp is _Slot:
        return _slot_expr(p.index)
    if tp is Num:
        return _const_expr(p.value)
    if tp is Atom and p.name in _CONSTANTS:
        return _const_expr(_CONSTANTS[p.name])
    if tp in (Struct, _PStruct) and (p.name, len(p.args)) in _FUNCTIONS:
        return _function_expr((p.name, len(p.args)), [_expr(a) for a in p.args])
    raise _NotSimple(f"not evaluable: {p!r}")


def _solve(env: Env, st: _State, left: _Expr, right: _Expr, eq: Callable) -> bool:
    """``left =:= right`` with one unbound variable: the machine's ``solve_constant``."""
    unbound = [i for i in left.slots + right.slots if env[i] is None]
    if len(unbound) != 1 or env is not st.top or unbound[0] not in st.eligible:
        raise _Doubt()  # an instantiation error: the interpreter reports it
    lhs, rhs = _lin(left.lin(env)), _lin(right.lin(env))
    coef, const = lhs.b - rhs.b, rhs.a - lhs.a
    if coef == 0:
        return eq(lhs.a, rhs.a)
    try:
        value = _div(const, coef)
    except (_EvalError, OverflowError):
        return False
    if isinstance(value, float) and not math.isfinite(value):
        return False
    st.solved.append((len(st.trail), unbound[0]))
    st.bind(env, unbound[0], Num(value))
    return True


# ---------------------------------------------------------------------------
# Simple goals


def _arith_eq(left: _Expr, right: _Expr, eq: Callable) -> Goal:
    a, b = left.num, right.num

    def goal(env: Env, st: _State) -> bool:
        try:
            x, y = a(env), b(env)
        except _Unknown:
            return _solve(env, st, left, right, eq)
        return eq(x, y)

    return goal


def _arith_ne(left: _Expr, right: _Expr, eq: Callable) -> Goal:
    a, b = left.num, right.num
    return lambda env, st: not eq(a(env), b(env))


def _ordering(op: Callable[[Any, Any], bool], left: _Expr, right: _Expr) -> Goal:
    a, b = left.num, right.num
    return lambda env, st: op(a(env), b(env))


def _is(target: Any, expr: _Expr, eq: Callable) -> Goal:
    if type(target) is Num:
        target_expr = _const_expr(target.value)
        return _arith_is(None, target_expr, expr, eq, lambda env: target)
    if type(target) is not _Slot:
        raise _NotSimple("is/2 with a compound or atom target")
    i = target.index
    return _arith_is(i, _slot_expr(i), expr, eq, lambda env: env[i])


def _arith_is(i: int | None, target_expr: _Expr, expr: _Expr, eq: Callable, get: Callable) -> Goal:
    value_of = expr.num

    def goal(env: Env, st: _State) -> bool:
        tgt = get(env)
        try:
            v = value_of(env)
        except _Unknown:
            if tgt is None:
                raise
            if type(tgt) is not Num:
                return False
            return _solve(env, st, expr, target_expr, eq)
        if tgt is None:
            st.bind(env, i, Num(v))  # type: ignore[arg-type]
            return True
        return type(tgt) is Num and eq(tgt.value, v)

    return goal


def _unify(a: Any, b: Any, eq: Callable) -> Goal:
    def goal(env: Env, st: _State) -> bool:
        ta = _build(a, env)
        if ta is not None:
            tb = _build(b, env)
            if tb is not None:
                return _ground_eq(ta, tb, eq)
            return _match_eq(b, ta, env, st, eq, left=False)
        tb = _build(b, env)
        if tb is None:
            raise _Doubt()
        return _match_eq(a, tb, env, st, eq, left=True)

    return goal


def _identical(a: Any, b: Any, negate: bool) -> Goal:
    def goal(env: Env, st: _State) -> bool:
        ta, tb = _build(a, env), _build(b, env)
        if ta is None or tb is None:
            raise _Doubt()
        return (ta == tb) != negate

    return goal


def _value_pattern(p: Any) -> tuple[Any, str | None]:
    """A ``pre/post/param`` value pattern: plain, or typed with a literal type name."""
    if not _is_typed(p):
        return p, None
    declared = p.args[1]
    if type(declared) is not Atom:
        raise _NotSimple("a type that is not an atom")
    return p.args[0], declared.name


def _admits(engine: "Engine", declared: str | None, value: "Value") -> bool:
    if declared is None:
        return True
    types = engine.types
    if types is None:
        return declared == value.type
    resolved = types.resolve(declared)
    if resolved is None:
        raise _Doubt()  # unknown type: the interpreter's error
    return engine.type_matches(value.type, resolved)


def _meet_value(p: Any, declared: str | None, value: "Value", env: Env, st: _State, eq: Callable) -> bool:
    if declared is None and type(p) is _Slot:
        cur = env[p.index]
        if type(cur) is Struct and cur.name == ":" and len(cur.args) == 2:
            raise _Doubt()  # a typed pattern only known at run time
    if not _admits(st.engine, declared, value):
        return False
    return _match_eq(p, value.term, env, st, eq, left=True)


def _state_goal(which: str, feature: Any, pattern: Any, eq: Callable) -> Goal:
    p, declared = _value_pattern(pattern)

    def goal(env: Env, st: _State) -> bool:
        key = _build(feature, env)
        if key is None:
            raise _Doubt()  # the machine would enumerate the state
        value = getattr(st.ctx, which).get(key)
        return value is not None and _meet_value(p, declared, value, env, st, eq)

    return goal


def _param_goal(index: Any, pattern: Any, eq: Callable) -> Goal:
    p, declared = _value_pattern(pattern)

    def goal(env: Env, st: _State) -> bool:
        n = _build(index, env)
        if type(n) is not Num or type(n.value) is not int:
            raise _Doubt()  # enumeration or a type error
        params = st.ctx.params
        if not 1 <= n.value <= len(params):
            return False
        return _meet_value(p, declared, params[n.value - 1], env, st, eq)

    return goal


def _simple_goal(g: Any, eq: Callable) -> Goal:
    name = g.name if type(g) in (Atom, Struct, _PStruct) else None
    args = g.args if type(g) in (Struct, _PStruct) else ()
    key = (name, len(args))
    if key in (("fail", 0), ("false", 0)):
        return lambda env, st: False
    if key == ("true", 0):
        return lambda env, st: True
    if key == ("=:=", 2):
        return _arith_eq(_expr(args[0]), _expr(args[1]), eq)
    if key == ("=\\=", 2):
        return _arith_ne(_expr(args[0]), _expr(args[1]), eq)
    if name in _COMPARISONS and len(args) == 2:
        return _ordering(_COMPARISONS[name], _expr(args[0]), _expr(args[1]))
    if key == ("is", 2):
        return _is(args[0], _expr(args[1]), eq)
    if key == ("=", 2):
        return _unify(args[0], args[1], eq)
    if key in (("==", 2), ("\\==", 2)):
        return _identical(args[0], args[1], negate=name == "\\==")
    if key in _CONTEXT_GOALS:
        return _state_goal(_CONTEXT_GOALS[key], args[0], args[1], eq)
    if key == ("param", 2):
        return _param_goal(args[0], args[1], eq)
    raise _NotSimple(f"not a simple goal: {name}/{len(args)}")


# ---------------------------------------------------------------------------
# Bodies and helper calls


def _run(goals: tuple[Any, ...], i: int, env: Env, st: _State, k: Callable[[], None]) -> None:
    """Prove ``goals[i:]`` depth first, calling ``k`` once per solution."""
    n = len(goals)
    while i < n:
        g = goals[i]
        st.step()
        if type(g) is _Call:
            g.call(env, st, goals, i + 1, k)
            return
        if not g(env, st):
            return
        i += 1
    k()


class _HelperClause:
    """One clause of a helper predicate, compiled."""

    __slots__ = ("head", "goals", "size", "fresh", "once", "eq")

    def __init__(self, c: _Compiled, goals: tuple[Any, ...], eq: Callable) -> None:
        self.head = c.head_args
        self.goals = goals
        self.size = len(c.names)
        head_slots = _slot_occurrences(c.head_args)
        self.fresh = len(set(range(self.size)) - set(head_slots))
        self.once = frozenset(i for i in head_slots if head_slots.count(i) == 1)
        self.eq = eq

    def enter(self, args: list[Any], env: Env, st: _State) -> tuple[Env, list[tuple[int, int]]] | None:
        """Match the head against the call's arguments: the new environment and its outputs."""
        henv: Env = [None] * self.size
        pats, terms, outputs = [], [], []
        for p, a in zip(self.head, args):
            if type(a) is not int:
                pats.append(p)
                terms.append(a)
            elif type(p) is _Slot and p.index in self.once:
                outputs.append((p.index, a))  # the caller's unbound variable, bound by the body
            else:
                st.bind(env, a, _ground_head_argument(p))  # the caller's variable takes it
        if not _match_head(tuple(pats), tuple(terms), henv, self.eq):
            return None
        return henv, outputs


def _ground_head_argument(p: Any) -> Any:
    """What a caller's unbound variable is bound to by head argument ``p`` (typed: its value)."""
    while _is_typed(p):
        p = p.args[0]
    if type(p) in (_Slot, _PStruct):
        raise _Doubt()
    return p


class _Call:
    """A call of a helper predicate: its clauses in order, each a choice (SPEC 5.2)."""

    __slots__ = ("args", "clauses")

    def __init__(self, args: tuple[Any, ...], clauses: tuple[_HelperClause, ...]) -> None:
        self.args = args
        self.clauses = clauses

    def arguments(self, env: Env) -> list[Any]:
        """Ground terms, or the slot index of a caller variable that is still unbound."""
        out: list[Any] = []
        for p in self.args:
            t = _build(p, env)
            if t is None:
                if type(p) is not _Slot or p.index in out:
                    raise _Doubt()
                t = p.index
            out.append(t)
        return out

    def call(self, env: Env, st: _State, goals: tuple[Any, ...], nxt: int, k: Callable[[], None]) -> None:
        args = self.arguments(env)
        clauses = self.clauses
        n, i, mark = len(clauses), 0, len(st.trail)
        while True:
            entered = None
            while i < n:
                c = clauses[i]
                i += 1
                entered = c.enter(args, env, st)
                if entered is not None:
                    break
                st.undo(mark)
            if entered is None:
                return
            henv, outputs = entered
            st.fresh += c.fresh
            _run(c.goals, 0, henv, st, _returning(henv, outputs, env, st, goals, nxt, k))
            st.undo(mark)
            if i >= n:
                return
            st.step()  # backtracking into the remaining clauses


def _returning(
    henv: Env, outputs: list[tuple[int, int]], env: Env, st: _State, goals: tuple[Any, ...], nxt: int, k: Callable
) -> Callable[[], None]:
    def back() -> None:
        for h, c in outputs:
            t = henv[h]
            if t is None:
                raise _Doubt()
            st.bind(env, c, t)
        _run(goals, nxt, env, st, k)

    return back


def _slot_occurrences(patterns: tuple[Any, ...]) -> list[int]:
    out: list[int] = []
    stack = list(patterns)
    while stack:
        p = stack.pop()
        if type(p) is _Slot:
            out.append(p.index)
        elif type(p) is _PStruct:
            stack.extend(p.args)
    return out


class _Compiler:
    """Compiles clauses against one engine (its tolerance, its helper predicates)."""

    def __init__(self, engine: "Engine") -> None:
        self.engine = engine
        self.eq = engine.tol.eq
        self.helpers: dict[tuple[str, int], tuple[_HelperClause, ...]] = {}
        self.open: set[tuple[str, int]] = set()

    def goals(self, c: _Compiled) -> tuple[Any, ...]:
        return tuple(self.goal(g) for g in c.goals)

    def goal(self, g: Any) -> Any:
        if type(g) is _Slot or type(g) in (Num, Var):
            raise _NotSimple("a variable or number as a goal")
        name = g.name
        args = g.args if type(g) in (Struct, _PStruct) else ()
        key = (name, len(args))
        if key in BUILTIN_PREDICATES:
            return _simple_goal(g, self.eq)
        return _Call(tuple(args), self.helper(key))

    def helper(self, key: tuple[str, int]) -> tuple[_HelperClause, ...]:
        found = self.helpers.get(key)
        if found is not None:
            return found
        if key in self.open:
            raise _NotSimple(f"recursive helper {key}")
        clauses = self.engine._clauses(key)
        if clauses is None:
            raise _NotSimple(f"unknown procedure {key}")
        self.open.add(key)
        try:
            found = tuple(_HelperClause(c, self.goals(c), self.eq) for c in clauses)
        finally:
            self.open.discard(key)
        self.helpers[key] = found
        return found


# ---------------------------------------------------------------------------
# Candidate clauses


class FastClause:
    """A candidate clause compiled to closures; :meth:`run` proves it or declines."""

    __slots__ = ("head", "goals", "size", "names", "slot_of", "eq")

    def __init__(self, c: _Compiled, goals: tuple[Any, ...], eq: Callable) -> None:
        self.head = _head_matcher(c.head_args, eq)
        self.goals = goals
        self.size = len(c.names)
        self.names = c.names
        self.slot_of = c.slot_of
        self.eq = eq

    def run(
        self,
        engine: "Engine",
        args: tuple["Value", ...],
        ctx: "Context",
        budget: list[int],
        constants: Mapping[str, int | float],
    ) -> list[tuple[tuple[str, int | float], ...]] | None:
        """The constants of every solution, in the interpreter's order; None: ask the interpreter."""
        saved = budget[0]
        env: Env = [None] * self.size
        st = _State(engine, ctx, budget, env)
        try:
            return self._solutions(env, st, args, constants)
        except _StepLimit:
            _advance(engine, st.fresh)
            raise
        except Exception:  # doubt, or any arithmetic trouble: the interpreter decides
            budget[0] = saved
            return None

    def _solutions(
        self, env: Env, st: _State, args: tuple["Value", ...], constants: Mapping[str, int | float]
    ) -> list[tuple[tuple[str, int | float], ...]]:
        found: list[tuple[tuple[str, int | float], ...]] = []
        if not self.head(tuple(v.term for v in args), env):
            return found
        fixed: list[tuple[str, int | float]] = []
        for name, value in constants.items():
            i = self.slot_of.get(name)
            if i is None:
                continue
            if env[i] is None:
                env[i] = Num(value)
                fixed.append((name, value))
            elif not _ground_eq(env[i], Num(value), self.eq):
                return found
        st.eligible = frozenset(i for i in range(self.size) if env[i] is None)
        st.fresh = len(st.eligible)
        names = self.names

        def solution() -> None:
            solved = [(names[i], env[i].value) for _, i in st.solved]
            found.append(tuple(sorted(fixed + solved)))

        _run(self.goals, 0, env, st, solution)
        _advance(st.engine, st.fresh)
        return found


def _advance(engine: "Engine", n: int) -> None:
    """Advance the engine's variable counter as the machine would have."""
    serial = engine._serial
    for _ in range(n):
        next(serial)


def compile_relation(engine: "Engine", clauses: tuple[_Compiled, ...]) -> tuple[FastClause | None, ...]:
    """Each clause compiled, or None where it stays with the interpreter."""
    compiler = _Compiler(engine)
    out: list[FastClause | None] = []
    for c in clauses:
        try:
            out.append(FastClause(c, compiler.goals(c), compiler.eq))
        except _NotSimple:
            out.append(None)
    return tuple(out)
