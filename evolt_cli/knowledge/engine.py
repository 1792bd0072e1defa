"""Proving background knowledge: an iterative SLD machine (SPEC 5.2, 5.3).

A candidate relation such as ``add_to(X:num, Y:num, Z:num) :- Z =:= X + Y``
explains a transition when its body can be *proved* once the head has been
unified with the observed values.  Proving is Prolog's SLD resolution: take
the first goal of the goal list, find the clauses whose head unifies with it
(in file order), replace the goal by the clause body, and keep going until the
goal list is empty (a solution) or no clause applies (backtrack to the most
recent choice).

The classic way to write this is a recursive ``solve``; here it is a *machine*
so that no Python recursion grows with the depth of a proof, and a BK
predicate that recurses a million times runs into the step limit instead of a
``RecursionError``.  The machine has four parts:

* the **goal list**, an immutable linked list of frames
  ``(goal, cut_barrier, clause, rest)``.  Pushing a clause body shares the
  rest of the list, so a last call does not grow anything;
* the **bindings**, a dict from variables to terms, with a **trail** that
  remembers which variables were bound in which order;
* the **choicepoint stack**.  A choicepoint remembers the trail height and
  what to try next: the remaining clauses of a call, the other branch of a
  disjunction, or a generator of alternatives of a built-in such as
  ``member/2``.  Backtracking pops the trail back to that height (undoing the
  bindings) and resumes from the choicepoint;
* a **step counter**: every goal resolved and every retry is one step; past
  ``max_steps`` the proof fails (SPEC 5.2).

Cut is a barrier on the choicepoint stack: every frame carries the height of
the stack when its clause was called, and ``!`` truncates the stack to it.
If-then-else ``(C -> T ; E)`` pushes a choicepoint for ``E``, runs ``C`` with a
barrier just above it, and then an internal cut removes both that choicepoint
and whatever ``C`` left behind before running ``T``: the condition is
committed to its first solution and the else branch is gone.  ``\\+ G`` is
``(G -> fail ; true)``.

The bindings dict is mutated by the machine and restored by the trail; what
:meth:`Engine.solve` hands out are copies, so a substitution a caller holds
never changes under it (a dict copied on every bind would make a proof of
``n`` steps cost ``n**2``).

Clauses are *compiled* once into patterns in which variables are numbered
slots.  Calling a clause unifies the head pattern directly with the call's
arguments, filling the slots (a head variable meets the caller's term without
a binding), then builds the body goals from the slots; variables still empty
get fresh ``Var(name, serial)``, the serial from a counter owned by the engine.
A head argument written typed, ``X:num``, called with a plain argument unifies
its value part: types are checked once, by :meth:`Engine.prove`.

Numbers unify within the tolerance of SPEC 4, and so does ``=:=``; the
ordering comparisons and ``==`` are exact.

**Theory constants** (SPEC 5.3).  When ``A =:= B`` (or ``B is A`` with ``B``
bound) meets exactly one unbound variable, occurring once, and that variable
belongs to the candidate's own clause, both sides are evaluated to linear
forms ``a + b*C`` and the equation is solved for ``C``.  The solved constant
is an ordinary binding (so backtracking undoes it) and is also noted on a
small trail of its own, from which a solution reads its constants.

A small knowledge base, proved goal by goal:

>>> from evolt_cli.syntax.parser import parse_text
>>> from evolt_cli.knowledge.bk import knowledge_from_terms
>>> bk = knowledge_from_terms(parse_text('''
...     add_to(X:num, Y:num, Z:num) :- Z =:= X + Y.
...     twice(X, Y) :- Y is 2 * X.
...     sign_of(X, S) :- ( X < 0 -> S = neg ; X =:= 0 -> S = zero ; S = pos ).
... ''', "doc.pl"))
>>> engine = Engine(bk)
>>> X, Y = Var("X"), Var("Y")
>>> [s[Y] for s in engine.solve(Struct("twice", (Num(21), Y)), {}, Context())]
[Num(value=42)]
>>> [s[Y] for s in engine.solve(Struct("sign_of", (Num(-3), Y)), {}, Context())]
[Atom(name='neg')]
>>> [s[X] for s in engine.solve(Struct("member", (X, mklist([Atom("a"), Atom("b")]))), {}, Context())]
[Atom(name='a'), Atom(name='b')]

Numbers meet within the tolerance:

>>> len(list(engine.solve(Struct("=:=", (Num(0.1 + 0.2), Num(0.3))), {}, Context())))
1
>>> len(list(engine.solve(Struct("<", (Num(0.30000000000000004), Num(0.3))), {}, Context())))
0

Proving a candidate relation against typed values:

>>> from evolt_cli.knowledge.types import Value
>>> add_to = bk.candidates[("add_to", 3)]
>>> vals = (Value(Num(2), "num"), Value(Num(3), "num"), Value(Num(5), "num"))
>>> engine.prove(add_to, vals, Context()).solutions
(Solution(constants=(), clause=0),)
>>> engine.prove(add_to, vals[:2] + (Value(Num(6), "num"),), Context()).solutions
()

A theory constant is solved from the data, and must hold again when a later
observation is proved with it bound:

>>> robot = knowledge_from_terms(parse_text('''
...     travel_x([X1, Y]:pos, D:dist, [X2, Y]:pos) :- orientation_we(Z), X2 =:= X1 + Z * C * D.
...     orientation_we(1) :- pre(r_orient, 0).
...     orientation_we(-1) :- pre(r_orient, 180).
... ''', "robot.pl"))
>>> travel_x = robot.candidates[("travel_x", 3)]
>>> def pos(x, y): return Value(mklist([Num(x), Num(y)]), "pos")
>>> west = Context(pre={Atom("r_orient"): Value(Num(180), "angle")})
>>> r = Engine(robot)
>>> r.prove(travel_x, (pos(15, 14), Value(Num(3), "dist"), pos(9, 14)), west).solutions
(Solution(constants=(('C', 2),), clause=0),)
>>> r.prove(travel_x, (pos(9, 14), Value(Num(1), "dist"), pos(7, 14)), west, constants={"C": 2}).proved
True
>>> r.prove(travel_x, (pos(9, 14), Value(Num(1), "dist"), pos(6, 14)), west, constants={"C": 2}).proved
False

A loop runs into the step limit, never into Python's recursion limit:

>>> looping = knowledge_from_terms(parse_text("spin(X:num, Y:num) :- spin(Y, X).", "loop.pl"))
>>> l = Engine(looping, max_steps=1000)
>>> l.prove(looping.candidates[("spin", 2)], vals[:2], Context())
Outcome(solutions=(), step_limited=True, error=None)
>>> print(l.warnings[0].message)
proving spin/2 exceeded the step limit (1000 steps); the proof fails
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Iterator, Mapping

from ..errors import BKError, EvoltError, Related
from ..syntax.terms import CONS, NIL, Atom, Num, Pos, Struct, Term, Var, mklist
from .tolerance import Tolerance

if TYPE_CHECKING:  # pragma: no cover
    from .bk import BackgroundKnowledge, Relation
    from .types import Value

Subst = dict[Var, Term]

__all__ = [
    "Context",
    "Engine",
    "Outcome",
    "Solution",
    "StepLimitExceeded",
    "Subst",
]


# ---------------------------------------------------------------------------
# Public records


@dataclass(frozen=True, slots=True)
class Context:
    """The occurrence being explained: what ``pre/2``, ``post/2``, ``param/2`` read."""

    pre: Mapping[Term, "Value"] = field(default_factory=dict)
    post: Mapping[Term, "Value"] = field(default_factory=dict)
    params: tuple["Value", ...] = ()


@dataclass(frozen=True, slots=True)
class Solution:
    """One way a relation was proved: its theory constants and the clause used."""

    constants: tuple[tuple[str, int | float], ...]
    clause: int


@dataclass(frozen=True, slots=True)
class Outcome:
    """Everything :meth:`Engine.prove` found out about one relation and one transition."""

    solutions: tuple[Solution, ...]
    step_limited: bool = False
    error: BKError | None = None

    @property
    def proved(self) -> bool:
        return bool(self.solutions)


class StepLimitExceeded(BKError):
    """A proof took more than ``max_steps`` steps (SPEC 5.2); it fails."""

    kind = "warning"


# ---------------------------------------------------------------------------
# Compiled clauses


@dataclass(frozen=True, slots=True)
class _Slot:
    """A clause variable: its index in the slot array of one activation."""

    index: int


@dataclass(frozen=True, slots=True)
class _Mk:
    """Build instruction: pop ``arity`` terms, push ``name(...)``."""

    name: str
    arity: int
    pos: Pos | None


@dataclass(frozen=True, slots=True)
class _PStruct:
    """A compound pattern with variables inside; ``code`` builds an instance."""

    name: str
    args: tuple[Any, ...]
    code: tuple[Any, ...]


@dataclass(frozen=True, slots=True)
class _Compiled:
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


def _rebuild(term: Term, leaf: Callable[[Term], Any], node: Callable[[Struct, tuple[Any, ...]], Any]) -> Any:
    """Rebuild ``term`` bottom-up (iterative post-order).

    ``leaf`` maps every subterm on the way down: a Struct it returns is
    entered, anything else is the result for that place; ``node(s, args)``
    gives the result for the compound ``s`` from its arguments' results.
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
        if type(t) is Struct:
            stack.append((True, t))
            stack.extend((False, a) for a in reversed(t.args))
        else:
            out.append(t)
    return out[0]


def _to_pattern(term: Term, slots: Mapping[Var, int]) -> Any:
    """``term`` with variables replaced by slots; ground subterms stay as they are."""

    def leaf(t: Term) -> Any:
        return _Slot(slots[t]) if type(t) is Var else t

    return _rebuild(term, leaf, _pattern_node)


def _pattern_node(t: Struct, args: tuple[Any, ...]) -> Any:
    if any(type(a) in (_Slot, _PStruct) for a in args):
        code: list[Any] = []
        for a in args:
            code.extend(a.code if type(a) is _PStruct else (a,))
        code.append(_Mk(t.name, len(args), t.pos))
        return _PStruct(t.name, args, tuple(code))
    return t


def _resolved_node(t: Struct, args: tuple[Term, ...]) -> Term:
    return t if all(a is b for a, b in zip(args, t.args)) else Struct(t.name, args, t.pos)


def _conjuncts(body: Term) -> list[Term]:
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


def compile_clause(head: Term, body: Term, pos: Pos | None) -> _Compiled:
    """Number the clause's variables and turn head and body into patterns."""
    variables = _clause_vars((head, body))
    slots = {v: i for i, v in enumerate(variables)}
    args = head.args if isinstance(head, Struct) else ()
    name = head.name if isinstance(head, (Atom, Struct)) else "?"
    return _Compiled(
        head_args=tuple(_to_pattern(a, slots) for a in args),
        goals=tuple(_to_pattern(g, slots) for g in _conjuncts(body)),
        names=tuple(v.name for v in variables),
        slot_of={v.name: i for v, i in slots.items() if v.name != "_"},
        pos=pos,
        indicator=f"{name}/{len(args)}",
    )


# ---------------------------------------------------------------------------
# Errors raised inside built-ins, turned into located BKErrors by the machine


class _EvalError(Exception):
    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind
        self.message = message


class _Unbound(_EvalError):
    def __init__(self, var: Var) -> None:
        super().__init__("instantiation", f"arguments are not sufficiently instantiated ({var.name} is unbound)")
        self.var = var


class _StepLimit(Exception):
    pass


def _type_error(expected: str, culprit: Any) -> _EvalError:
    return _EvalError("type", f"{expected} expected, found {_text(culprit)}")


def _text(term: Any) -> str:
    try:
        from ..syntax.printer import term_to_text
    except ImportError:  # pragma: no cover - the printer ships with the package
        return repr(term)
    if not isinstance(term, (Atom, Num, Var, Struct)):
        return repr(term)
    try:
        text = term_to_text(term)
    except RecursionError:  # a term built at run time can be arbitrarily deep
        name = term.name if isinstance(term, Struct) else "?"
        return f"{name}/{len(term.args) if isinstance(term, Struct) else 0}(...)"
    return text if len(text) <= 200 else text[:197] + "..."


# ---------------------------------------------------------------------------
# Arithmetic (SPEC 5.2): SWI-Prolog's functions, iso flag off


def _need_int(*values: int | float) -> None:
    for v in values:
        if not isinstance(v, int):
            raise _type_error("integer", Num(v))


def _div(a: int | float, b: int | float) -> int | float:
    if b == 0:
        raise _EvalError("evaluation", "division by zero")
    if isinstance(a, int) and isinstance(b, int) and a % b == 0:
        return a // b
    return a / b


def _intdiv(a: int | float, b: int | float) -> int:
    _need_int(a, b)
    if b == 0:
        raise _EvalError("evaluation", "division by zero")
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b >= 0) else -q


def _mod(a: int | float, b: int | float) -> int | float:
    if b == 0:
        raise _EvalError("evaluation", "division by zero")
    return a % b


def _rem(a: int | float, b: int | float) -> int:
    _need_int(a, b)
    if b == 0:
        raise _EvalError("evaluation", "division by zero")
    return a - b * _intdiv(a, b)


def _sign(a: int | float) -> int | float:
    if isinstance(a, int):
        return (a > 0) - (a < 0)
    return 0.0 if a == 0 else math.copysign(1.0, a)


def _power(a: int | float, b: int | float) -> int | float:
    if isinstance(a, int) and isinstance(b, int):
        if b >= 0:
            return a**b
        if a == 0:
            raise _EvalError("evaluation", "division by zero")
    return float(a) ** float(b)


def _round(a: int | float) -> int:
    if isinstance(a, int):
        return a
    return int(math.floor(abs(a) + 0.5)) * (1 if a >= 0 else -1)


def _to_int(fn: Callable[[float], int]) -> Callable[[int | float], int]:
    def apply(a: int | float) -> int:
        return a if isinstance(a, int) else fn(a)

    return apply


def _sqrt(a: int | float) -> float:
    if a < 0:
        raise _EvalError("evaluation", "undefined: sqrt of a negative number")
    return math.sqrt(a)


def _log(a: int | float) -> float:
    if a <= 0:
        raise _EvalError("evaluation", "undefined: log of a non-positive number")
    return math.log(a)


def _log2(b: int | float, a: int | float) -> float:
    return _log(a) / _log(b)


_FUNCTIONS: Mapping[tuple[str, int], Callable[..., int | float]] = {
    ("+", 2): lambda a, b: a + b,
    ("-", 2): lambda a, b: a - b,
    ("*", 2): lambda a, b: a * b,
    ("/", 2): _div,
    ("//", 2): _intdiv,
    ("mod", 2): _mod,
    ("rem", 2): _rem,
    ("-", 1): lambda a: -a,
    ("+", 1): lambda a: a,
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

_CONSTANTS: Mapping[str, float] = {"pi": math.pi, "e": math.e}


def _apply(fn: Callable[..., int | float], args: list[int | float], term: Struct) -> int | float:
    try:
        value = fn(*args)
    except ZeroDivisionError:
        raise _EvalError("evaluation", "division by zero") from None
    except ValueError:
        raise _EvalError("evaluation", f"undefined: {_text(term)}") from None
    except OverflowError:
        raise _EvalError("evaluation", f"float overflow in {_text(term)}") from None
    if isinstance(value, float) and not math.isfinite(value):
        raise _EvalError("evaluation", f"undefined: {_text(term)} is not a finite number")
    return value


@dataclass(frozen=True, slots=True)
class _Lin:
    """``a + b * C`` for the one theory constant ``C`` being solved."""

    a: int | float
    b: int | float


def _lin(x: int | float | _Lin) -> _Lin:
    return x if isinstance(x, _Lin) else _Lin(x, 0)


def _linear_apply(key: tuple[str, int], args: list[Any], term: Struct) -> Any:
    """Combine linear forms; anything but + - * / by a known number is non-linear."""
    if not any(isinstance(a, _Lin) for a in args):
        return _apply(_FUNCTIONS[key], args, term)
    if key == ("+", 2):
        x, y = _lin(args[0]), _lin(args[1])
        return _Lin(x.a + y.a, x.b + y.b)
    if key == ("-", 2):
        x, y = _lin(args[0]), _lin(args[1])
        return _Lin(x.a - y.a, x.b - y.b)
    if key == ("-", 1):
        return _Lin(-args[0].a, -args[0].b)
    if key == ("+", 1):
        return args[0]
    if key == ("*", 2):
        lin, k = (args[0], args[1]) if isinstance(args[0], _Lin) else (args[1], args[0])
        return _Lin(lin.a * k, lin.b * k)
    if key == ("/", 2) and isinstance(args[0], _Lin):
        if args[1] == 0:
            raise _EvalError("evaluation", "division by zero")
        return _Lin(_div(args[0].a, args[1]), _div(args[0].b, args[1]))
    raise _NonLinear()


class _NonLinear(Exception):
    pass


# ---------------------------------------------------------------------------
# The machine

_FAIL = object()
_ALT, _CLAUSES, _GEN = 0, 1, 2
_FAIL_GOAL = Atom("fail")


@dataclass(frozen=True, slots=True)
class _Cut:
    """Internal goal: truncate the choicepoint stack to ``height``."""

    height: int


class _Machine:
    """One proof in progress: bindings, trail, choicepoints, step count."""

    def __init__(self, engine: "Engine", ctx: Context, budget: list[int]) -> None:
        self.engine = engine
        self.tol = engine.tol
        self.ctx = ctx
        self.budget = budget  # [steps left], shared by every clause of one prove()
        self.bindings: dict[Var, Term] = {}
        self.trail: list[Var] = []
        self.choices: list[tuple[Any, ...]] = []
        self.eligible: frozenset[Var] | set[Var] = frozenset()
        self.solved: list[tuple[int, Var]] = []

    # -- bindings -----------------------------------------------------------
    def deref(self, t: Term) -> Term:
        b = self.bindings
        while type(t) is Var:
            bound = b.get(t)
            if bound is None:
                return t
            t = bound
        return t

    def bind(self, v: Var, t: Term) -> None:
        self.bindings[v] = t
        self.trail.append(v)

    def undo(self, mark: int) -> None:
        trail, b = self.trail, self.bindings
        while len(trail) > mark:
            del b[trail.pop()]
        solved = self.solved
        while solved and solved[-1][0] >= mark:
            solved.pop()

    def fresh(self, name: str = "_G") -> Var:
        return Var(name, next(self.engine._serial))

    def unify(self, a: Term, b: Term) -> bool:
        """Unify (numbers within tolerance); on failure the caller undoes the trail."""
        stack = [(a, b)]
        eq = self.tol.eq
        while stack:
            x, y = stack.pop()
            x, y = self.deref(x), self.deref(y)
            if x is y:
                continue
            tx, ty = type(x), type(y)
            if tx is Var:
                if ty is Var:
                    if x == y:
                        continue
                    if x.serial < y.serial:  # bind the newer variable to the older
                        x, y = y, x
                self.bind(x, y)
            elif ty is Var:
                self.bind(y, x)
            elif tx is Num:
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

    def unify_pairs(self, pairs: tuple[tuple[Term, Term], ...]) -> bool:
        return all(self.unify(a, b) for a, b in pairs)

    def resolve(self, term: Term) -> Term:
        """``term`` with every bound variable replaced by its value."""
        t = self.deref(term)
        if type(t) is not Struct:
            return t
        return _rebuild(t, self.deref, _resolved_node)

    def unbound_vars(self, terms: tuple[Term, ...]) -> list[Var]:
        """Unbound variables of ``terms`` in order, with repetitions."""
        found: list[Var] = []
        stack = list(reversed(terms))
        while stack:
            t = self.deref(stack.pop())
            if type(t) is Var:
                found.append(t)
            elif type(t) is Struct:
                stack.extend(reversed(t.args))
        return found

    # -- clause activation ----------------------------------------------------
    def build(self, pattern: Any, slots: list[Any], names: tuple[str, ...]) -> Term:
        tp = type(pattern)
        if tp is _Slot:
            return self.slot(slots, names, pattern.index)
        if tp is not _PStruct:
            return pattern
        vals: list[Any] = []
        for op in pattern.code:
            k = type(op)
            if k is _Slot:
                vals.append(self.slot(slots, names, op.index))
            elif k is _Mk:
                n = op.arity
                args = tuple(vals[len(vals) - n :])
                del vals[len(vals) - n :]
                vals.append(Struct(op.name, args, op.pos))
            else:
                vals.append(op)
        return vals[0]

    def slot(self, slots: list[Any], names: tuple[str, ...], i: int) -> Term:
        t = slots[i]
        if t is None:
            t = slots[i] = Var(names[i], next(self.engine._serial))
        return t

    def unify_head(self, c: _Compiled, args: tuple[Term, ...], slots: list[Any]) -> bool:
        stack = list(zip(c.head_args, args))
        stack.reverse()
        while stack:
            p, t = stack.pop()
            tp = type(p)
            if tp is _Slot:
                cur = slots[p.index]
                if cur is None:
                    slots[p.index] = t
                elif not self.unify(cur, t):
                    return False
                continue
            t = self.deref(t)
            if tp is _PStruct or tp is Struct:
                if p.name == ":" and len(p.args) == 2 and not (
                    type(t) is Struct and t.name == ":" and len(t.args) == 2
                ):
                    stack.append((p.args[0], t))  # typed head, plain argument
                    continue
            if type(t) is Var:
                self.bind(t, self.build(p, slots, c.names))
            elif tp is _PStruct:
                if type(t) is not Struct or t.name != p.name or len(t.args) != len(p.args):
                    return False
                stack.extend(zip(reversed(p.args), reversed(t.args)))
            elif not self.unify(p, t):
                return False
        return True

    def push_body(self, c: _Compiled, slots: list[Any], cutb: int, rest: Any) -> Any:
        frames = rest
        for g in reversed(c.goals):
            frames = (self.build(g, slots, c.names), cutb, c, frames)
        return frames

    def call(self, key: tuple[str, int], args: tuple[Term, ...], rest: Any) -> Any:
        clauses = self.engine._clauses(key)
        if clauses is None:
            raise _EvalError("existence", f"unknown procedure {key[0]}/{key[1]}")
        return self.try_clauses(args, clauses, 0, rest, len(self.choices), len(self.trail), False)

    def try_clauses(
        self, args: tuple[Term, ...], clauses: tuple[_Compiled, ...], i: int, rest: Any, h: int, mark: int, pushed: bool
    ) -> Any:
        n = len(clauses)
        while i < n:
            c = clauses[i]
            i += 1
            slots: list[Any] = [None] * len(c.names)
            if self.unify_head(c, args, slots):
                if i < n:
                    cp = (_CLAUSES, mark, args, clauses, i, rest)
                    if pushed:
                        self.choices[h] = cp
                    else:
                        self.choices.append(cp)
                elif pushed:
                    self.choices.pop()
                return self.push_body(c, slots, h, rest)
            self.undo(mark)
        if pushed:
            self.choices.pop()
        return _FAIL

    # -- the main loop ----------------------------------------------------------
    def step(self) -> None:
        self.budget[0] -= 1
        if self.budget[0] < 0:
            raise _StepLimit()

    def run(self, frames: Any) -> Iterator[None]:
        """Yield once per solution of the goal list ``frames``."""
        while True:
            if frames is None:
                yield None
                frames = _FAIL
            elif type(frames[0]) is _Cut:
                del self.choices[frames[0].height :]
                frames = frames[3]
                continue
            else:
                self.step()
                try:
                    frames = self.resolve_goal(frames)
                except _EvalError as err:
                    raise self.located(err, frames[0], frames[2]) from None
            if frames is _FAIL:
                frames = self.backtrack()
                if frames is _FAIL:
                    return

    def resolve_goal(self, frame: tuple[Any, ...]) -> Any:
        goal, cutb, clause, rest = frame
        goal = self.deref(goal)
        tg = type(goal)
        if tg is Struct:
            name, args = goal.name, goal.args
        elif tg is Atom:
            name, args = goal.name, ()
        elif tg is Var:
            raise _Unbound(goal)
        else:
            raise _type_error("callable", goal)
        key = (name, len(args))
        control = _CONTROL.get(key)
        if control is not None:
            return control(self, args, cutb, clause, rest)
        builtin = _BUILTINS.get(key)
        if builtin is None:
            return self.call(key, args, rest)
        result = builtin(self, args)
        if result is True:
            return rest
        if result is False:
            return _FAIL
        mark = len(self.trail)
        self.choices.append((_GEN, mark, result, rest))
        return self.next_alternative(self.choices[-1])

    def next_alternative(self, cp: tuple[Any, ...]) -> Any:
        _, mark, alternatives, rest = cp
        for pairs in alternatives:
            if self.unify_pairs(pairs):
                return rest
            self.undo(mark)
            self.step()
        self.choices.pop()
        return _FAIL

    def backtrack(self) -> Any:
        choices = self.choices
        while choices:
            cp = choices[-1]
            self.undo(cp[1])
            self.step()
            kind = cp[0]
            if kind == _ALT:
                choices.pop()
                return cp[2]
            if kind == _GEN:
                frames = self.next_alternative(cp)
            else:
                _, mark, args, clauses, i, rest = cp
                frames = self.try_clauses(args, clauses, i, rest, len(choices) - 1, mark, True)
            if frames is not _FAIL:
                return frames
        return _FAIL

    def located(self, err: _EvalError, goal: Any, clause: _Compiled | None) -> BKError:
        goal_pos = getattr(goal, "pos", None)
        pos = clause.pos if clause is not None and clause.pos is not None else goal_pos
        where = f" in {clause.indicator}" if clause is not None else ""
        related = (Related(goal_pos, "while proving this goal"),) if goal_pos and goal_pos != pos else ()
        return BKError(f"{err.kind} error{where}: {err.message} in `{_text(goal)}`", pos, related=related)

    # -- arithmetic ---------------------------------------------------------------
    def eval(self, term: Term) -> int | float:
        t = self.deref(term)
        if type(t) is Num:
            return t.value
        if type(t) is Struct:  # fast path: a function of numbers
            fn = _FUNCTIONS.get((t.name, len(t.args)))
            if fn is not None:
                vals = []
                for a in t.args:
                    a = self.deref(a)
                    if type(a) is not Num:
                        break
                    vals.append(a.value)
                else:
                    return _apply(fn, vals, t)
        return self.eval_tree(t, False)

    def eval_tree(self, term: Term, linear: bool) -> Any:
        """Evaluate iteratively; with ``linear`` the one unbound variable is ``_Lin(0, 1)``."""
        vals: list[Any] = []
        work: list[Any] = [term]
        while work:
            x = work.pop()
            if type(x) is tuple:
                key, t = x
                n = key[1]
                args = vals[len(vals) - n :]
                del vals[len(vals) - n :]
                if linear:
                    vals.append(_linear_apply(key, args, t))
                else:
                    vals.append(_apply(_FUNCTIONS[key], args, t))
                continue
            x = self.deref(x)
            tx = type(x)
            if tx is Num:
                vals.append(x.value)
            elif tx is Var:
                if not linear:
                    raise _Unbound(x)
                vals.append(_Lin(0, 1))
            elif tx is Atom and x.name in _CONSTANTS:
                vals.append(_CONSTANTS[x.name])
            elif tx is Struct and (x.name, len(x.args)) in _FUNCTIONS:
                work.append(((x.name, len(x.args)), x))
                work.extend(reversed(x.args))
            else:
                raise _type_error("evaluable", x if tx is not Struct else Struct("/", (Atom(x.name), Num(len(x.args)))))
        return vals[0]

    def compare_equal(self, left: Term, right: Term) -> bool:
        """``left =:= right``, solving for a theory constant when one is met."""
        try:
            return self.tol.eq(self.eval(left), self.eval(right))
        except _Unbound as err:
            return self.solve_constant(left, right, err)

    def solve_constant(self, left: Term, right: Term, err: _Unbound) -> bool:
        unbound = self.unbound_vars((left, right))
        var = unbound[0]
        if len(unbound) != 1 or var not in self.eligible:
            raise err
        try:
            lhs, rhs = _lin(self.eval_tree(left, True)), _lin(self.eval_tree(right, True))
        except _NonLinear:
            raise _EvalError("instantiation", f"{var.name} is unbound and the expression is not linear in it") from None
        coef, const = lhs.b - rhs.b, rhs.a - lhs.a
        if coef == 0:
            return self.tol.eq(lhs.a, rhs.a)
        try:
            value = _div(const, coef)
        except (_EvalError, OverflowError):
            return False
        if isinstance(value, float) and not math.isfinite(value):
            return False
        self.solved.append((len(self.trail), var))
        self.bind(var, Num(value))
        return True

    def constants(self) -> list[tuple[str, int | float]]:
        out = []
        for _, var in self.solved:
            t = self.deref(var)
            if type(t) is Num:
                out.append((var.name, t.value))
        return out


# ---------------------------------------------------------------------------
# Control constructs: they rewrite the goal list


def _c_conj(m: _Machine, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return (args[0], cutb, clause, (args[1], cutb, clause, rest))


def _c_true(m: _Machine, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return rest


def _c_fail(m: _Machine, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return _FAIL


def _c_cut(m: _Machine, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    del m.choices[cutb:]
    return rest


def _if_then_else(m: _Machine, cond: Term, then: Term, other: Term, cutb: int, clause: Any, rest: Any) -> Any:
    h = len(m.choices)
    m.choices.append((_ALT, len(m.trail), (other, cutb, clause, rest)))
    return (cond, h + 1, clause, (_Cut(h), cutb, clause, (then, cutb, clause, rest)))


def _c_disj(m: _Machine, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    left = m.deref(args[0])
    if type(left) is Struct and left.name == "->" and len(left.args) == 2:
        return _if_then_else(m, left.args[0], left.args[1], args[1], cutb, clause, rest)
    m.choices.append((_ALT, len(m.trail), (args[1], cutb, clause, rest)))
    return (left, cutb, clause, rest)


def _c_ifthen(m: _Machine, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return _if_then_else(m, args[0], args[1], _FAIL_GOAL, cutb, clause, rest)


def _c_not(m: _Machine, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return _if_then_else(m, args[0], _FAIL_GOAL, Atom("true"), cutb, clause, rest)


def _c_call(m: _Machine, args: tuple[Term, ...], cutb: int, clause: Any, rest: Any) -> Any:
    return (args[0], len(m.choices), clause, rest)


_CONTROL: Mapping[tuple[str, int], Callable[..., Any]] = {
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


# ---------------------------------------------------------------------------
# Built-in predicates: True / False, or an iterator of alternative unifications


def _b_unify(m: _Machine, args: tuple[Term, ...]) -> bool:
    return m.unify(args[0], args[1])


def _b_not_unify(m: _Machine, args: tuple[Term, ...]) -> bool:
    mark = len(m.trail)
    ok = m.unify(args[0], args[1])
    m.undo(mark)
    return not ok


def _identical(m: _Machine, a: Term, b: Term) -> bool:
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


def _b_identical(m: _Machine, args: tuple[Term, ...]) -> bool:
    return _identical(m, args[0], args[1])


def _b_not_identical(m: _Machine, args: tuple[Term, ...]) -> bool:
    return not _identical(m, args[0], args[1])


def _b_is(m: _Machine, args: tuple[Term, ...]) -> bool:
    target = m.deref(args[0])
    try:
        value = m.eval(args[1])
    except _Unbound as err:
        if type(target) is Var:
            raise
        if type(target) is not Num:
            return False
        return m.solve_constant(args[1], target, err)
    return m.unify(target, Num(value))


def _b_arith_eq(m: _Machine, args: tuple[Term, ...]) -> bool:
    return m.compare_equal(args[0], args[1])


def _b_arith_ne(m: _Machine, args: tuple[Term, ...]) -> bool:
    return not m.tol.eq(m.eval(args[0]), m.eval(args[1]))


def _ordering(op: Callable[[Any, Any], bool]) -> Callable[[_Machine, tuple[Term, ...]], bool]:
    def compare(m: _Machine, args: tuple[Term, ...]) -> bool:
        return op(m.eval(args[0]), m.eval(args[1]))

    return compare


def _list_walk(m: _Machine, term: Term) -> tuple[list[Term], Term]:
    """The elements of a (possibly partial) list and the dereferenced tail."""
    items = []
    t = m.deref(term)
    while type(t) is Struct and t.name == CONS and len(t.args) == 2:
        items.append(t.args[0])
        t = m.deref(t.args[1])
    return items, t


def _b_member(m: _Machine, args: tuple[Term, ...]) -> Iterator[tuple[tuple[Term, Term], ...]]:
    x = args[0]
    items, tail = _list_walk(m, args[1])

    def alternatives() -> Iterator[tuple[tuple[Term, Term], ...]]:
        for item in items:
            yield ((x, item),)
        if type(tail) is Var:  # a partial list: grow it, as SWI-Prolog does
            for k in itertools.count():
                prefix = [m.fresh() for _ in range(k)]
                yield ((tail, mklist(prefix + [x], m.fresh())),)

    return alternatives()


def _int_arg(m: _Machine, term: Term, allow_var: bool = True) -> int | None:
    t = m.deref(term)
    if type(t) is Var and allow_var:
        return None
    if type(t) is Var:
        raise _Unbound(t)
    if type(t) is not Num or not isinstance(t.value, int):
        raise _type_error("integer", t)
    return t.value


def _nth(base: int) -> Callable[[_Machine, tuple[Term, ...]], Any]:
    def nth(m: _Machine, args: tuple[Term, ...]) -> Any:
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
            padding = [m.fresh() for _ in range(k - len(items))]
            return m.unify(tail, mklist(padding + [args[2]], m.fresh()))
        return iter([((args[0], Num(i + base)), (args[2], item)) for i, item in enumerate(items)])

    return nth


def _b_length(m: _Machine, args: tuple[Term, ...]) -> Any:
    items, tail = _list_walk(m, args[0])
    n = _int_arg(m, args[1])
    if n is not None and n < 0:
        raise _EvalError("domain", f"not_less_than_zero expected, found {n}")
    if tail == NIL:
        return m.unify(args[1], Num(len(items)))
    if type(tail) is not Var:
        raise _type_error("list", m.resolve(args[0]))
    if n is not None:
        if n < len(items):
            return False
        return m.unify(tail, mklist([m.fresh() for _ in range(n - len(items))]))

    def alternatives() -> Iterator[tuple[tuple[Term, Term], ...]]:
        for k in itertools.count():
            yield ((tail, mklist([m.fresh() for _ in range(k)])), (args[1], Num(len(items) + k)))

    return alternatives()


def _b_between(m: _Machine, args: tuple[Term, ...]) -> Any:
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


def _typed_pairs(m: _Machine, pattern: Term, value: "Value") -> tuple[tuple[Term, Term], ...] | None:
    """How ``pattern`` (``A``, or typed ``A:angle``) meets a context value; None if the type excludes it."""
    p = m.deref(pattern)
    if not (type(p) is Struct and p.name == ":" and len(p.args) == 2):
        return ((p, value.term),)
    declared = m.deref(p.args[1])
    if type(declared) is Var:
        return ((p.args[0], value.term), (declared, Atom(value.type)))
    if type(declared) is not Atom:
        raise _type_error("type name", declared)
    types = m.engine.types
    if types is None:
        return ((p.args[0], value.term),) if declared.name == value.type else None
    resolved = types.resolve(declared.name)
    if resolved is None:
        raise _EvalError("type", f"unknown type '{declared.name}'")
    if not m.engine.type_matches(value.type, resolved):
        return None
    return ((p.args[0], value.term),)


def _state_lookup(which: str) -> Callable[[_Machine, tuple[Term, ...]], Any]:
    def lookup(m: _Machine, args: tuple[Term, ...]) -> Any:
        state: Mapping[Term, Value] = getattr(m.ctx, which)
        feature = m.resolve(args[0])
        if not m.unbound_vars((feature,)):
            value = state.get(feature)
            if value is None:
                return False
            pairs = _typed_pairs(m, args[1], value)
            return pairs is not None and m.unify_pairs(pairs)
        options = []
        for key, value in state.items():
            pairs = _typed_pairs(m, args[1], value)
            if pairs is not None:
                options.append(((feature, key),) + pairs)
        return iter(options)

    return lookup


def _b_param(m: _Machine, args: tuple[Term, ...]) -> Any:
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
    return iter(options)


def _type_test(test: Callable[[_Machine, Term], bool]) -> Callable[[_Machine, tuple[Term, ...]], bool]:
    def check(m: _Machine, args: tuple[Term, ...]) -> bool:
        return test(m, m.deref(args[0]))

    return check


def _is_list(m: _Machine, t: Term) -> bool:
    return _list_walk(m, t)[1] == NIL


_BUILTINS: Mapping[tuple[str, int], Callable[[_Machine, tuple[Term, ...]], Any]] = {
    ("=", 2): _b_unify,
    ("\\=", 2): _b_not_unify,
    ("==", 2): _b_identical,
    ("\\==", 2): _b_not_identical,
    ("is", 2): _b_is,
    ("=:=", 2): _b_arith_eq,
    ("=\\=", 2): _b_arith_ne,
    ("<", 2): _ordering(lambda a, b: a < b),
    (">", 2): _ordering(lambda a, b: a > b),
    ("=<", 2): _ordering(lambda a, b: a <= b),
    (">=", 2): _ordering(lambda a, b: a >= b),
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
}


BUILTIN_PREDICATES: frozenset[tuple[str, int]] = frozenset(_CONTROL) | frozenset(_BUILTINS)
"""Predicates the engine defines itself; background knowledge cannot redefine them."""


# ---------------------------------------------------------------------------
# The engine


class Engine:
    """Proves goals and candidate relations against one background knowledge."""

    def __init__(
        self, bk: "BackgroundKnowledge", tol: Tolerance = Tolerance(), max_steps: int = 100_000, compile: bool = True
    ) -> None:
        self.bk = bk
        self.compile = compile  # prove simple candidate clauses with closures (evolt_cli.knowledge.compile)
        self.tol = tol
        self.max_steps = max_steps
        self.types = getattr(bk, "types", None)
        self.warnings: list[EvoltError] = []
        self._serial = itertools.count(1)
        self._compiled: dict[tuple[str, int], tuple[_Compiled, ...] | None] = {}
        self._relations: dict[int, tuple[Any, tuple[_Compiled, ...]]] = {}
        self._fast: dict[int, tuple[Any, tuple[Any, ...]]] = {}
        self._matches: dict[tuple[str, str], bool] = {}
        self._warned: set[tuple[str, str]] = set()

    # -- compiled clauses -----------------------------------------------------------
    def _clauses(self, key: tuple[str, int]) -> tuple[_Compiled, ...] | None:
        try:
            return self._compiled[key]
        except KeyError:
            clauses = self.bk.predicates.get(key)
            compiled = None if clauses is None else tuple(compile_clause(c.head, c.body, c.pos) for c in clauses)
            self._compiled[key] = compiled
            return compiled

    def _relation_clauses(self, relation: "Relation") -> tuple[_Compiled, ...]:
        entry = self._relations.get(id(relation.clauses))
        if entry is None or entry[0] is not relation.clauses:
            compiled = tuple(compile_clause(c.head, c.body, c.pos) for c in relation.clauses)
            entry = self._relations[id(relation.clauses)] = (relation.clauses, compiled)
        return entry[1]

    def _fast_clauses(self, relation: "Relation", compiled: tuple[_Compiled, ...]) -> tuple[Any, ...]:
        """The relation's clauses compiled to closures (None where the interpreter proves one)."""
        entry = self._fast.get(id(relation.clauses))
        if entry is None or entry[0] is not relation.clauses:
            from .compile import compile_relation

            entry = self._fast[id(relation.clauses)] = (relation.clauses, compile_relation(self, compiled))
        return entry[1]

    def type_matches(self, value_type: str, declared: str) -> bool:
        key = (value_type, declared)
        found = self._matches.get(key)
        if found is None:
            found = self._matches[key] = bool(self.types and self.types.matches(value_type, declared))
        return found

    # -- solving goals --------------------------------------------------------------
    def solve(self, goal: Term, subst: Subst, ctx: Context) -> Iterator[Subst]:
        """Every solution of ``goal``, as a new substitution extending ``subst``.

        ``subst`` is never modified.  A BK error raises :class:`BKError`; running
        past ``max_steps`` raises :class:`StepLimitExceeded`.
        """
        m = _Machine(self, ctx, [self.max_steps])
        m.bindings = dict(subst)
        try:
            for _ in m.run((goal, 0, None, None)):
                yield dict(m.bindings)
        except _StepLimit:
            raise StepLimitExceeded(
                f"the proof of `{_text(goal)}` exceeded the step limit ({self.max_steps} steps)", getattr(goal, "pos", None)
            ) from None

    # -- proving candidate relations ------------------------------------------------
    def prove(
        self,
        relation: "Relation",
        args: tuple["Value", ...],
        ctx: Context,
        constants: Mapping[str, int | float] | None = None,
    ) -> Outcome:
        """Prove ``relation`` on typed values: every clause, every solution (SPEC 6.3).

        Each clause whose declared head types match the values' types is tried;
        ``constants`` (by BK variable name) are bound before its body runs.  A
        step-limit overrun or a BK error makes the whole proof fail and is
        recorded once per relation in :attr:`warnings`.
        """
        compiled = self._relation_clauses(relation)
        fast = self._fast_clauses(relation, compiled) if self.compile else ()
        budget = [self.max_steps]
        found: list[Solution] = []
        try:
            for index, clause in enumerate(compiled):
                if not all(self.type_matches(v.type, d) for v, d in zip(args, relation.head_types[index])):
                    continue
                solutions = fast[index].run(self, args, ctx, budget, constants or {}) if fast and fast[index] else None
                if solutions is None:  # not compiled, or the compiled form declined: interpret
                    solutions = self._prove_clause(clause, args, ctx, budget, constants or {})
                for consts in solutions:
                    self._add_distinct(found, Solution(consts, index))
        except _StepLimit:
            self._warn(relation, "steps", self._step_warning(relation))
            return Outcome((), True, None)
        except BKError as err:
            self._warn(relation, "error", err)
            return Outcome((), False, err)
        return Outcome(tuple(found), False, None)

    def _prove_clause(
        self,
        c: _Compiled,
        args: tuple["Value", ...],
        ctx: Context,
        budget: list[int],
        constants: Mapping[str, int | float],
    ) -> Iterator[tuple[tuple[str, int | float], ...]]:
        m = _Machine(self, ctx, budget)
        slots: list[Any] = [None] * len(c.names)
        if not m.unify_head(c, tuple(v.term for v in args), slots):
            return
        fixed: list[tuple[str, int | float]] = []
        for name, value in constants.items():
            i = c.slot_of.get(name)
            if i is None:
                continue
            if slots[i] is None:
                slots[i] = Num(value)
                fixed.append((name, value))
            elif not m.unify(slots[i], Num(value)):
                return
        m.eligible = {m.slot(slots, c.names, i) for i in range(len(slots)) if slots[i] is None}
        frames = m.push_body(c, slots, 0, None)
        for _ in m.run(frames):
            yield tuple(sorted(fixed + m.constants()))

    def _add_distinct(self, found: list[Solution], new: Solution) -> None:
        for old in found:
            if old.clause == new.clause and len(old.constants) == len(new.constants) and all(
                a[0] == b[0] and self.tol.eq(a[1], b[1]) for a, b in zip(old.constants, new.constants)
            ):
                return
        found.append(new)

    def _step_warning(self, relation: "Relation") -> StepLimitExceeded:
        pos = relation.clauses[0].pos if relation.clauses else None
        return StepLimitExceeded(
            f"proving {relation.name}/{relation.arity} exceeded the step limit ({self.max_steps} steps); "
            "the proof fails",
            pos,
            hint="raise --max-steps, or check the relation's helpers for a loop",
        )

    def _warn(self, relation: "Relation", kind: str, err: EvoltError) -> None:
        key = (f"{relation.name}/{relation.arity}", kind)
        if key not in self._warned:
            self._warned.add(key)
            self.warnings.append(err)
