"""Proving background knowledge: the engine other layers call (docs/background-knowledge.md#built-in-predicates, docs/background-knowledge.md#theory-constants).

A candidate relation such as ``add_to(X:num, Y:num, Z:num) :- Z =:= X + Y``
explains a transition when its body can be *proved* once the head has been
unified with the observed values.  :class:`Engine` is the entry point:

* :meth:`Engine.prove` proves a candidate relation on typed values -- every
  clause whose declared head types admit the values, every solution -- and
  returns an :class:`Outcome`: the distinct :class:`Solution` s (the clause
  and its solved theory constants), whether the step limit was hit, and the
  BK error if there was one.  A step-limit overrun or an error makes the whole
  proof fail and is recorded once per relation in :attr:`Engine.warnings`;
* :meth:`Engine.solve` proves any goal and yields substitutions (tests, tools).

Two provers stand behind it, sharing one budget of steps per proof and one
semantic core (clause patterns in :mod:`~evolt_cli.sld.clauses`,
built-in names in :mod:`~evolt_cli.sld.builtins`, arithmetic in
:mod:`~evolt_cli.sld.arith`): the SLD machine of
:mod:`~evolt_cli.sld.machine`, which proves everything, and the closure
compiler of :mod:`~evolt_cli.sld.compile`, which proves the simple
clauses that make up most of a learning run faster.  Which clause goes where
is decided once, when the relation is first proved; :meth:`compile_report`
lists the reason for every clause left to the machine.  ``Engine(bk,
compile=False)`` uses the machine only; a differential test requires both to
give identical outcomes.

The values a relation is proved on are ground (a validated
:class:`~evolt_cli.knowledge.types.Value` never holds a variable).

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
from dataclasses import dataclass, field
from typing import Any, Iterator, Mapping

from .. import defaults as D
from ..errors import BKError, EvoltError
from ..syntax.terms import Atom, Num, Struct, Term, Var, mklist  # noqa: F401 -- the doctests use them
from .bk import BackgroundKnowledge, Relation
from ..sld.builtins import BUILTIN_PREDICATES, StepLimit, StepLimitExceeded, term_text
from ..sld.clauses import ClauseCode, compile_clause
from ..sld.compile import CompiledClause, compile_relation
from ..sld.constants import ConstantValue, Constants, constant_term, constants_match
from ..sld.machine import Machine
from ..sld.tolerance import Tolerance
from .types import Value

Subst = dict[Var, Term]

_NO_NAMES: frozenset[str] = frozenset()

__all__ = [
    "BUILTIN_PREDICATES",
    "ConstantValue",
    "Constants",
    "Context",
    "Engine",
    "Outcome",
    "Solution",
    "StepLimitExceeded",
    "constant_term",
    "constants_match",
    "Subst",
]


# ---------------------------------------------------------------------------
# Public records


@dataclass(frozen=True, slots=True)
class Context:
    """The occurrence being explained: what ``pre/2``, ``post/2``, ``param/2`` read.

    :meth:`entries` is the index a ``pre(F, V:num)`` that enumerates features
    reads (docs/background-knowledge.md#bindings-which-feature-a-relation-read): the state's entries of one type, or of one name and
    arity, built once per context and kept in it.
    """

    pre: Mapping[Term, "Value"] = field(default_factory=dict)
    post: Mapping[Term, "Value"] = field(default_factory=dict)
    params: tuple["Value", ...] = ()
    index: dict = field(default_factory=dict, compare=False, repr=False)

    def entries(
        self, which: str, functor: tuple[str, int] | None, declared: str | None, admits: Any
    ) -> list[tuple[Term, "Value"]]:
        """The entries of ``pre`` or ``post`` (``which``), in the state's order, with
        the functor ``functor`` (None: any) and, when ``declared`` names a type, a
        value whose type ``admits(type)`` (called once per distinct value type)."""
        key = (which, functor, declared)
        found = self.index.get(key)
        if found is not None:
            return found
        if declared is None:
            state = self.pre if which == "pre" else self.post
            found = list(state.items()) if functor is None else [
                (k, v) for k, v in state.items() if _functor(k) == functor
            ]
        else:
            verdict: dict[str, bool] = {}
            found = []
            for k, v in self.entries(which, functor, None, None):
                ok = verdict.get(v.type)
                if ok is None:
                    ok = verdict[v.type] = bool(admits(v.type))
                if ok:
                    found.append((k, v))
        self.index[key] = found
        return found


def _functor(term: Term) -> tuple[str, int] | None:
    if type(term) is Struct:
        return term.name, len(term.args)
    if type(term) is Atom:
        return term.name, 0
    return None


@dataclass(frozen=True, slots=True)
class Solution:
    """One way a relation was proved: its theory constants and the clause used."""

    constants: Constants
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


class Engine:
    """Proves goals and candidate relations against one background knowledge."""

    def __init__(
        self, bk: BackgroundKnowledge, tol: Tolerance = Tolerance(), max_steps: int = D.MAX_STEPS, compile: bool = True
    ) -> None:
        self.bk = bk
        self.compile = compile  # prove simple candidate clauses with closures (evolt_cli.sld.compile)
        self.tol = tol
        self.max_steps = max_steps
        self.types = getattr(bk, "types", None)
        self.warnings: list[EvoltError] = []
        self.steps = 0  # steps the last prove() took (past the limit: max_steps + 1)
        self.serial = itertools.count(1)  # fresh variables of the machine
        self._predicates: dict[tuple[str, int], tuple[ClauseCode, ...] | None] = {}
        self._relations: dict[tuple[int, frozenset[str]], tuple[Any, tuple[ClauseCode, ...], tuple[CompiledClause | str, ...]]] = {}
        self._matches: dict[tuple[str, str], bool] = {}
        self._row_fits: dict[tuple[tuple[str, ...], tuple[str, ...]], bool] = {}  # (head types, value types)
        self._warned: set[tuple[str, str]] = set()

    # -- clauses --------------------------------------------------------------------
    def clauses(self, key: tuple[str, int]) -> tuple[ClauseCode, ...] | None:
        """The compiled clauses of predicate ``key`` (None: no such predicate)."""
        try:
            return self._predicates[key]
        except KeyError:
            clauses = self.bk.predicates.get(key)
            compiled = None if clauses is None else tuple(compile_clause(c.head, c.body, c.pos) for c in clauses)
            self._predicates[key] = compiled
            return compiled

    def _relation(
        self, relation: Relation, bound: frozenset[str] = frozenset()
    ) -> tuple[tuple[ClauseCode, ...], tuple[CompiledClause | str, ...]]:
        """The relation's clause patterns and, per clause, its closures or why it has none.

        ``bound`` names the constants and bindings the proof starts with: a
        clause is compiled once per such set, so a clause that enumerates
        features when proved freely (``pre(F, V)``, F unbound) is compiled
        for the proofs that have ``F`` bound (docs/background-knowledge.md#bindings-which-feature-a-relation-read).
        """
        entry = self._relations.get((id(relation.clauses), bound))
        if entry is None or entry[0] is not relation.clauses:
            code = tuple(compile_clause(c.head, c.body, c.pos) for c in relation.clauses)
            if self.compile:
                fast = compile_relation(self, code, bound)
            else:
                fast = ("compilation is off",) * len(code)
            entry = self._relations[(id(relation.clauses), bound)] = (relation.clauses, code, fast)
        return entry[1], entry[2]

    def compile_report(self, bound: Mapping[str, frozenset[str]] | None = None) -> dict[str, tuple[str | None, ...]]:
        """Per candidate relation (``name/arity``), per clause: None when it is
        compiled to closures, else the reason it is left to the machine.

        ``bound`` (relation name/arity -> variable names) reports the clauses
        as compiled for proofs that start with those constants or bindings bound.
        """
        report = {}
        for key in sorted(self.bk.candidates):
            names = (bound or {}).get(f"{key[0]}/{key[1]}", frozenset())
            _, fast = self._relation(self.bk.candidates[key], frozenset(names))
            report[f"{key[0]}/{key[1]}"] = tuple(None if isinstance(f, CompiledClause) else f for f in fast)
        return report

    def head_fits(self, row: tuple[str, ...], types: tuple[str, ...]) -> bool:
        """Do values of ``types`` fit a clause head whose arguments are declared ``row`` (remembered)?"""
        fit = self._row_fits.get((row, types))
        if fit is None:
            fit = self._row_fits[(row, types)] = all(self.type_matches(t, d) for t, d in zip(types, row))
        return fit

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
        m = Machine(self, ctx, [self.max_steps])
        m.bindings = dict(subst)
        try:
            for _ in m.run((goal, 0, None, None)):
                yield dict(m.bindings)
        except StepLimit:
            raise StepLimitExceeded(
                f"the proof of `{term_text(goal)}` exceeded the step limit ({self.max_steps} steps)",
                getattr(goal, "pos", None),
            ) from None

    # -- proving candidate relations ------------------------------------------------
    def prove(
        self,
        relation: Relation,
        args: tuple[Value, ...],
        ctx: Context,
        constants: Mapping[str, ConstantValue] | None = None,
    ) -> Outcome:
        """Prove ``relation`` on typed values: every clause, every solution (docs/refinement.md#the-steps-of-learning).

        Each clause whose declared head types match the values' types is tried;
        ``constants`` (by BK variable name; numbers, or terms for bindings,
        docs/background-knowledge.md#bindings-which-feature-a-relation-read) are bound before its body runs.  A
        step-limit overrun or a BK error makes the whole proof fail and is
        recorded once per relation in :attr:`warnings`.
        """
        code, fast = self._relation(relation, frozenset(constants) if constants else _NO_NAMES)
        budget = [self.max_steps]
        found: list[Solution] = []
        fixed = constants or {}
        terms = tuple([v.term for v in args])
        types = tuple([v.type for v in args])
        fits = self._row_fits
        try:
            for index, clause in enumerate(code):
                row = relation.head_types[index]
                fit = fits.get((row, types))
                if fit is None:
                    fit = self.head_fits(row, types)
                if not fit:
                    continue
                compiled = fast[index]
                if type(compiled) is not str:
                    solutions: Any = compiled.run(self, terms, ctx, budget, fixed)  # type: ignore[union-attr]
                else:
                    solutions = self._prove_clause(clause, terms, ctx, budget, fixed)
                for consts in solutions:
                    self._add_distinct(found, Solution(consts, index))
        except StepLimit:
            self.steps = self.max_steps + 1
            self._warn(relation, "steps", self._step_warning(relation))
            return Outcome((), True, None)
        except BKError as err:
            self.steps = self.max_steps - budget[0]
            self._warn(relation, "error", err)
            return Outcome((), False, err)
        self.steps = self.max_steps - budget[0]
        return Outcome(tuple(found), False, None)

    def _prove_clause(
        self,
        c: ClauseCode,
        terms: tuple[Term, ...],
        ctx: Context,
        budget: list[int],
        constants: Mapping[str, ConstantValue],
    ) -> Iterator[Constants]:
        m = Machine(self, ctx, budget)
        slots: list[Any] = [None] * len(c.names)
        if not m.unify_head(c, terms, slots):
            return
        fixed: list[tuple[str, ConstantValue]] = []
        for name, value in constants.items():
            i = c.slot_of.get(name)
            if i is None:
                continue
            if slots[i] is None:
                slots[i] = constant_term(value)
                fixed.append((name, value))
            elif not m.unify(slots[i], constant_term(value)):
                return
        m.eligible = {m.slot(slots, c.names, i) for i in range(len(slots)) if slots[i] is None}
        frames = m.push_body(c, slots, 0, None)
        for _ in m.run(frames):
            yield tuple(sorted(fixed + m.constants()))

    def _add_distinct(self, found: list[Solution], new: Solution) -> None:
        for old in found:
            if old.clause == new.clause and constants_match(old.constants, new.constants, self.tol):
                return
        found.append(new)

    def _step_warning(self, relation: Relation) -> StepLimitExceeded:
        pos = relation.clauses[0].pos if relation.clauses else None
        return StepLimitExceeded(
            f"proving {relation.name}/{relation.arity} exceeded the step limit ({self.max_steps} steps); "
            "the proof fails",
            pos,
            hint="raise --max-steps, or check the relation's helpers for a loop",
        )

    def _warn(self, relation: Relation, kind: str, err: EvoltError) -> None:
        key = (f"{relation.name}/{relation.arity}", kind)
        if key not in self._warned:
            self._warned.add(key)
            self.warnings.append(err)
