"""The run-time pieces of compiled clauses: environment, goals, helper calls.

:mod:`evolt_cli.sld.compile` turns a candidate clause into a tree of the
closures and small objects defined here; this module is what runs.

* :class:`State` -- one proof: the environment (one entry per variable,
  ``None`` while unbound, else a ground term), the trail that undoes bindings
  on backtracking, the solved theory constants, and the step budget shared
  with the machine;
* :func:`match` -- a pattern unified with a ground term, in the machine's
  order: a clause head left to right (a typed head meeting a plain value
  matches its value part), ``=`` in the machine's stack order, numbers through
  the tolerance with the machine's argument order;
* :class:`Expr` -- an arithmetic expression as two closures, its value and its
  linear form (for solving a theory constant), both built from the shared
  functions of :mod:`evolt_cli.sld.arith`;
* :class:`Test` (a deterministic goal) and :class:`Call` (a helper call, its
  clauses tried in order, each a choice) run by :func:`run_goals` depth first
  with a continuation per solution; a goal that raises an
  :class:`~evolt_cli.sld.builtins.EvalError` is reported with
  :func:`~evolt_cli.sld.builtins.located`, the goal shown with the
  values its variables have, in the machine's words.
"""

from __future__ import annotations

from typing import Any, Callable

from ..syntax.terms import Atom, Num, Struct, Var
from .arith import CONSTANTS, FUNCTIONS, Lin, NonLinear, apply, evaluate, linear_apply, solve_linear
from .builtins import EvalError, StepLimit, Unbound, located, type_error
from .clauses import ClauseCode, PStruct, Slot, is_typed_pattern, rebuild
from .predicates import admits
from .termops import ground_params

Env = list[Any]


class Declined(Exception):
    """Raised while compiling: this clause stays with the machine, for ``reason``."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


# ---------------------------------------------------------------------------
# Run time: state, ground terms, patterns met with ground terms


class State:
    """Budget, trail and solved constants of one clause proof."""

    __slots__ = ("budget", "ctx", "engine", "trail", "solved", "eligible", "names", "env")

    def __init__(self, engine: Any, ctx: Any, budget: list[int], names: tuple[str, ...], env: Env) -> None:
        self.engine = engine
        self.ctx = ctx
        self.budget = budget
        self.names = names
        self.env = env
        self.trail: list[int] = []
        self.solved: list[tuple[int, int]] = []  # (trail height, entry of the candidate clause)
        self.eligible: frozenset[int] = frozenset()

    def step(self) -> None:
        budget = self.budget
        budget[0] -= 1
        if budget[0] < 0:
            raise StepLimit()

    def charge(self, steps: int) -> None:
        """Pay ``steps`` more steps (list cells walked or built), as the machine's ``charge``."""
        if steps > 0:
            budget = self.budget
            budget[0] -= steps
            if budget[0] < 0:
                raise StepLimit()

    def bind(self, i: int, term: Any) -> None:
        self.env[i] = term
        self.trail.append(i)

    def undo(self, mark: int) -> None:
        trail, env = self.trail, self.env
        while len(trail) > mark:
            env[trail.pop()] = None
        solved = self.solved
        while solved and solved[-1][0] >= mark:
            solved.pop()


def build(p: Any, env: Env) -> Any:
    """The ground term a pattern stands for, or None while one of its variables is unbound."""
    tp = type(p)
    if tp is Slot:
        return env[p.index]
    if tp is not PStruct:
        return p
    args = []
    for a in p.args:
        t = build(a, env)
        if t is None:
            return None
        args.append(t)
    return Struct(p.name, tuple(args))


def shown(p: Any, env: Env, names: tuple[str, ...]) -> Any:
    """Pattern ``p`` as a term for a message: values where bound, names where not."""

    def leaf(t: Any) -> Any:
        if type(t) is Slot:
            v = env[t.index]
            return Var(names[t.index]) if v is None else v
        return t

    return rebuild(p, leaf, lambda t, args: Struct(t.name, args, pattern_pos(t)))


def pattern_pos(p: Any) -> Any:
    if type(p) is PStruct:
        return p.code[-1].pos
    return getattr(p, "pos", None)


def is_typed_term(t: Any) -> bool:
    return type(t) is Struct and t.name == ":" and len(t.args) == 2


def match(p: Any, t: Any, st: State, terms_eq: Callable, left: bool, head: bool) -> bool:
    """Unify pattern ``p`` with the ground term ``t`` as the machine would.

    ``left``: ``p`` is the left operand (numbers compare as ``eq(p, t)``);
    ``head``: a clause head meeting an argument -- left to right, and a typed
    head ``X:num`` meeting a plain value matches its value part.
    """
    env = st.env
    stack = [(p, t)]
    while stack:
        p, t = stack.pop()
        tp = type(p)
        if tp is Slot:
            cur = env[p.index]
            if cur is None:
                st.bind(p.index, t)
            elif not (terms_eq(cur, t) if left else terms_eq(t, cur)):
                return False
            continue
        if head and is_typed_pattern(p) and not is_typed_term(t):
            stack.append((p.args[0], t))
        elif tp is PStruct:
            if type(t) is not Struct or t.name != p.name or len(t.args) != len(p.args):
                return False
            stack.extend(zip(reversed(p.args), reversed(t.args)) if head else zip(p.args, t.args))
        elif not (terms_eq(p, t) if left else terms_eq(t, p)):
            return False
    return True


# ---------------------------------------------------------------------------
# Arithmetic expressions: the shared functions, read from the environment


class Expr:
    """An evaluable expression: numeric and linear evaluators, and its variable occurrences."""

    __slots__ = ("num", "lin", "slots")

    def __init__(self, num: Callable[[Env], Any], lin: Callable[[Env], Any], slots: tuple[int, ...]) -> None:
        self.num = num
        self.lin = lin
        self.slots = slots


def _ground(t: Any) -> Any:
    return t


def slot_expr(i: int, name: str) -> Expr:
    def num(env: Env) -> Any:
        t = env[i]
        if type(t) is Num:
            return t.value
        if t is None:
            raise Unbound(Var(name))
        return evaluate(t, _ground)  # a bound term that is an expression, or not evaluable

    def lin(env: Env) -> Any:
        return Lin(0, 1) if env[i] is None else num(env)

    return Expr(num, lin, (i,))


def const_expr(value: int | float) -> Expr:
    def num(env: Env) -> Any:
        return value

    return Expr(num, num, ())


def function_expr(key: tuple[str, int], args: list[Expr]) -> Expr:
    fn = FUNCTIONS[key]
    nums = tuple(a.num for a in args)
    lins = tuple(a.lin for a in args)
    if len(nums) == 2:
        a, b = nums

        def num(env: Env) -> Any:
            return apply(fn, [a(env), b(env)], key)

    else:

        def num(env: Env) -> Any:
            return apply(fn, [f(env) for f in nums], key)

    def lin(env: Env) -> Any:
        return linear_apply(key, [f(env) for f in lins])

    return Expr(num, lin, tuple(i for a in args for i in a.slots))


def compile_expr(p: Any, names: tuple[str, ...]) -> Expr:
    tp = type(p)
    if tp is Slot:
        return slot_expr(p.index, names[p.index])
    if tp is Num:
        return const_expr(p.value)
    if tp is Atom and p.name in CONSTANTS:
        return const_expr(CONSTANTS[p.name])
    if (tp is Struct or tp is PStruct) and (p.name, len(p.args)) in FUNCTIONS:
        return function_expr((p.name, len(p.args)), [compile_expr(a, names) for a in p.args])
    raise Declined("an arithmetic expression that is not evaluable")


def solve(env: Env, st: State, left: Expr, right: Expr, err: Unbound, eq: Callable) -> bool:
    """``left =:= right`` met an unbound variable: the machine's ``solve_constant``."""
    unbound = [i for i in left.slots + right.slots if env[i] is None]
    if len(unbound) != 1 or unbound[0] not in st.eligible:
        raise err
    i = unbound[0]
    try:
        lhs, rhs = left.lin(env), right.lin(env)
    except NonLinear:
        raise EvalError("instantiation", f"{st.names[i]} is unbound and the expression is not linear in it") from None
    holds, value = solve_linear(lhs, rhs, eq)
    if value is None:
        return holds
    st.solved.append((len(st.trail), i))
    st.bind(i, Num(value))
    return True


# ---------------------------------------------------------------------------
# Goals: a test of the environment, located like the machine's goal on error


class Test:
    """A deterministic goal: ``test(env, st) -> bool``, and where it is written."""

    __slots__ = ("test", "pattern", "clause")

    def __init__(self, test: Callable[[Env, State], bool], pattern: Any, clause: ClauseCode) -> None:
        self.test = test
        self.pattern = pattern
        self.clause = clause

    def error(self, err: EvalError, st: State) -> Exception:
        c = self.clause
        return located(err, shown(self.pattern, st.env, st.names), c.pos, c.indicator, pattern_pos(self.pattern))


def run_goals(goals: tuple[Any, ...], i: int, env: Env, st: State, k: Callable[[], None]) -> None:
    """Prove ``goals[i:]`` depth first, calling ``k`` once per solution."""
    n = len(goals)
    budget = st.budget
    while i < n:
        g = goals[i]
        budget[0] -= 1  # st.step(), inlined: one step per goal
        if budget[0] < 0:
            raise StepLimit()
        if type(g) is Call:
            g.call(env, st, goals, i + 1, k)
            return
        try:
            ok = g.test(env, st)
        except EvalError as err:
            raise g.error(err, st) from None
        if not ok:
            return
        i += 1
    k()


class Inlined:
    """One helper clause inlined at one call site: head operations, body goals."""

    __slots__ = ("head", "goals")

    def __init__(self, head: tuple[Callable[[Env, State], bool], ...], goals: tuple[Any, ...]) -> None:
        self.head = head
        self.goals = goals


class Call:
    """A call of a helper predicate: its clauses in order, each a choice (docs/background-knowledge.md#built-in-predicates)."""

    __slots__ = ("clauses",)

    def __init__(self, clauses: tuple[Inlined, ...]) -> None:
        self.clauses = clauses

    def call(self, env: Env, st: State, goals: tuple[Any, ...], nxt: int, k: Callable[[], None]) -> None:
        clauses = self.clauses
        n, i, mark = len(clauses), 0, len(st.trail)

        def then() -> None:
            run_goals(goals, nxt, env, st, k)

        while True:
            while i < n:
                c = clauses[i]
                i += 1
                for op in c.head:
                    if not op(env, st):
                        break
                else:
                    break
                st.undo(mark)
            else:
                return
            run_goals(c.goals, 0, env, st, then)
            st.undo(mark)
            if i >= n:
                return
            st.step()  # backtracking into the remaining clauses


def unify_goal(a: Any, b: Any, terms_eq: Callable) -> Callable[[Env, State], bool]:
    """``a = b`` where one side is surely ground when it runs (the compiler checked)."""

    def unify(env: Env, st: State) -> bool:
        ta = build(a, env)
        if ta is not None:
            tb = build(b, env)
            if tb is not None:
                return terms_eq(ta, tb)
            return match(b, ta, st, terms_eq, left=False, head=False)
        return match(a, build(b, env), st, terms_eq, left=True, head=False)

    return unify


def identical_goal(a: Any, b: Any, negate: bool) -> Callable[[Env, State], bool]:
    def marked(p: Any, env: Env) -> Any:
        def leaf(t: Any) -> Any:
            if type(t) is Slot:
                v = env[t.index]
                return Var("_", -1 - t.index) if v is None else v  # an unbound variable: itself only
            return t

        return rebuild(p, leaf, lambda t, args: Struct(t.name, args))

    def identical(env: Env, st: State) -> bool:
        return (marked(a, env) == marked(b, env)) != negate

    return identical


def meet(p: Any, declared: str | None, value: Any, st: State, terms_eq: Callable) -> bool:
    """A context value met by ``p`` (typed ``declared`` when written ``P:type``): ``_typed_pairs``."""
    if declared is None and type(p) is Slot:
        cur = st.env[p.index]
        if is_typed_term(cur):  # a typed term bound at run time
            d = cur.args[1]
            if type(d) is not Atom:
                raise type_error("type name", d)
            return admits(st.engine, d.name, value.type) and terms_eq(cur.args[0], value.term)
    if declared is not None and not admits(st.engine, declared, value.type):
        return False
    return match(p, value.term, st, terms_eq, left=True, head=False)


def value_pattern(p: Any) -> tuple[Any, str | None]:
    """A ``pre/post/param`` value pattern: plain, or typed with a literal type name."""
    if not is_typed_pattern(p):
        return p, None
    declared = p.args[1]
    if type(declared) is not Atom:
        raise Declined("a context value typed with something other than a type name")
    return p.args[0], declared.name


def state_goal(which: str, feature: Any, pattern: Any, terms_eq: Callable) -> Callable[[Env, State], bool]:
    p, declared = value_pattern(pattern)
    if declared is None and type(p) is not Slot and type(p) is not PStruct and type(feature) is Atom:
        # ``pre(r_orient, 0)``: a fixed id and a ground value; meet() is then terms_eq (match of a ground term)

        def lookup_ground(env: Env, st: State) -> bool:
            value = (st.ctx.pre if which == "pre" else st.ctx.post).get(feature)
            return value is not None and terms_eq(p, value.term)

        return lookup_ground

    def lookup(env: Env, st: State) -> bool:
        value = getattr(st.ctx, which).get(ground_params(build(feature, env), st.ctx.params))
        return value is not None and meet(p, declared, value, st, terms_eq)

    return lookup


def param_goal(index: Any, pattern: Any, terms_eq: Callable) -> Callable[[Env, State], bool]:
    p, declared = value_pattern(pattern)

    def param(env: Env, st: State) -> bool:
        n = build(index, env)
        if type(n) is not Num or not isinstance(n.value, int):
            raise type_error("integer", n)
        params = st.ctx.params
        if not 1 <= n.value <= len(params):
            return False
        return meet(p, declared, params[n.value - 1], st, terms_eq)

    return param


def arith_eq(left: Expr, right: Expr, eq: Callable) -> Callable[[Env, State], bool]:
    a, b = left.num, right.num

    def equal(env: Env, st: State) -> bool:
        try:
            x = a(env)
            y = b(env)
        except Unbound as err:
            return solve(env, st, left, right, err, eq)
        return eq(x, y)

    return equal


def is_goal(target: Any, expr: Expr, eq: Callable) -> Callable[[Env, State], bool]:
    """``target is expr``, as the machine's ``is/2`` (a bound number target may solve a constant)."""
    value_of = expr.num
    i = target.index if type(target) is Slot else None

    def is_(env: Env, st: State) -> bool:
        tgt = target if i is None else env[i]
        try:
            v = value_of(env)
        except Unbound as err:
            if tgt is None:
                raise
            if type(tgt) is not Num:
                return False
            return solve(env, st, expr, const_expr(tgt.value), err, eq)
        if tgt is None:
            st.bind(i, Num(v))  # type: ignore[arg-type]
            return True
        return type(tgt) is Num and eq(tgt.value, v)

    return is_
