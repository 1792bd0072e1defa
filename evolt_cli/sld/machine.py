"""The SLD machine: one proof in progress (docs/background-knowledge.md#built-in-predicates, docs/background-knowledge.md#theory-constants).

Proving is Prolog's SLD resolution: take the first goal of the goal list, find
the clauses whose head unifies with it (in file order), replace the goal by
the clause body, and keep going until the goal list is empty (a solution) or
no clause applies (backtrack to the most recent choice).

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
* a **step counter**: every goal resolved and every retry is one step, and a
  built-in that builds or walks many list cells pays for them in steps too;
  past ``max_steps`` the proof fails (docs/background-knowledge.md#step-limit-and-errors).

Cut is a barrier on the choicepoint stack: every frame carries the height of
the stack when its clause was called, and ``!`` truncates the stack to it.
If-then-else ``(C -> T ; E)`` pushes a choicepoint for ``E``, runs ``C`` with a
barrier just above it, and then an internal cut removes both that choicepoint
and whatever ``C`` left behind before running ``T``.  ``\\+ G`` is
``(G -> fail ; true)``.  The control constructs themselves are in
:mod:`evolt_cli.sld.control`.

Clauses arrive compiled to slot patterns (:mod:`evolt_cli.sld.clauses`).
Calling a clause unifies the head pattern directly with the call's arguments,
filling the slots, then builds the body goals from the slots; variables still
empty get fresh ``Var(name, serial)``.  A head argument written typed,
``X:num``, called with a plain argument unifies its value part.

**Unification has the occurs check.**  A variable is never bound to a term
that contains it, so ``A = f(A)`` fails (as in SWI-Prolog with
``occurs_check=true``) and no cyclic term ever exists -- a list built-in can
never walk a cyclic list.  The check only runs when a variable meets a
compound term, so binding a variable to a number or an atom costs nothing.

Numbers unify within the tolerance of docs/refinement.md#tolerance, and so does ``=:=``; arithmetic
itself is :mod:`evolt_cli.sld.arith`, shared with the closure compiler.
**Theory constants** (docs/background-knowledge.md#theory-constants): when ``A =:= B`` meets exactly one unbound
variable, occurring once, and that variable belongs to the candidate's own
clause (the *eligible* variables), the equation is solved for it with
:func:`~evolt_cli.sld.arith.solve_linear`; the solved constant is an
ordinary binding (so backtracking undoes it) and is noted on a small trail of
its own, from which a solution reads its constants.  **Bindings** (docs/background-knowledge.md#bindings-which-feature-a-relation-read)
use the same trail: when ``pre/2``, ``post/2`` or ``param/2`` enumerates
(its first argument an unbound eligible variable), each alternative it offers
notes that variable (:meth:`Machine.binding`), and a solution reports the
feature id or position it was bound to beside the constants.
"""

from __future__ import annotations

from typing import Any, Iterator

from ..syntax.terms import Atom, Num, Struct, Term, Var
from .arith import FUNCTIONS, NonLinear, apply, evaluate, solve_linear
from .builtins import (
    EvalError,
    StepLimit,
    Unbound,
    display,
    located,
    type_error,
)
from .clauses import ClauseCode, Mk, PStruct, Slot, rebuild
from .control import ALT, CLAUSES, CONTROL, FAIL, GEN, Cut
from .predicates import BUILTINS, Keep

__all__ = ["Machine"]

def _resolved_node(t: Struct, args: tuple[Term, ...]) -> Term:
    return t if all(a is b for a, b in zip(args, t.args)) else Struct(t.name, args, t.pos)


class Machine:
    """One proof in progress: bindings, trail, choicepoints, step budget.

    ``engine`` provides ``clauses(key)``, ``serial`` (a counter for fresh
    variables), ``tol``, ``types`` and ``type_matches``; ``budget`` is a
    one-element list of steps left, shared by every clause of one proof.
    """

    def __init__(self, engine: Any, ctx: Any, budget: list[int]) -> None:
        self.engine = engine
        self.tol = engine.tol
        self.ctx = ctx
        self.budget = budget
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
        return Var(name, next(self.engine.serial))

    def occurs(self, v: Var, t: Term) -> bool:
        """Does ``v`` occur in the compound ``t`` (through the bindings)?"""
        stack = list(t.args)  # type: ignore[union-attr]
        while stack:
            x = self.deref(stack.pop())
            if x is v or (type(x) is Var and x == v):
                return True
            if type(x) is Struct:
                stack.extend(x.args)
        return False

    def unify(self, a: Term, b: Term) -> bool:
        """Unify (numbers within tolerance, with the occurs check); on failure the caller undoes."""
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
                elif ty is Struct and self.occurs(x, y):
                    return False
                self.bind(x, y)
            elif ty is Var:
                if tx is Struct and self.occurs(y, x):
                    return False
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
        return rebuild(t, self.deref, _resolved_node)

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
        if tp is Slot:
            return self.slot(slots, names, pattern.index)
        if tp is not PStruct:
            return pattern
        vals: list[Any] = []
        for op in pattern.code:
            k = type(op)
            if k is Slot:
                vals.append(self.slot(slots, names, op.index))
            elif k is Mk:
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
            t = slots[i] = Var(names[i], next(self.engine.serial))
        return t

    def unify_head(self, c: ClauseCode, args: tuple[Term, ...], slots: list[Any]) -> bool:
        stack = list(zip(c.head_args, args))
        stack.reverse()
        while stack:
            p, t = stack.pop()
            tp = type(p)
            if tp is Slot:
                cur = slots[p.index]
                if cur is None:
                    slots[p.index] = t
                elif not self.unify(cur, t):
                    return False
                continue
            t = self.deref(t)
            if tp is PStruct or tp is Struct:
                if p.name == ":" and len(p.args) == 2 and not (
                    type(t) is Struct and t.name == ":" and len(t.args) == 2
                ):
                    stack.append((p.args[0], t))  # typed head, plain argument
                    continue
            if type(t) is Var:
                built = self.build(p, slots, c.names)
                if type(built) is Struct and self.occurs(t, built):
                    return False
                self.bind(t, built)
            elif tp is PStruct:
                if type(t) is not Struct or t.name != p.name or len(t.args) != len(p.args):
                    return False
                stack.extend(zip(reversed(p.args), reversed(t.args)))
            elif not self.unify(p, t):
                return False
        return True

    def push_body(self, c: ClauseCode, slots: list[Any], cutb: int, rest: Any) -> Any:
        frames = rest
        for g in reversed(c.goals):
            frames = (self.build(g, slots, c.names), cutb, c, frames)
        return frames

    def call(self, key: tuple[str, int], args: tuple[Term, ...], rest: Any) -> Any:
        clauses = self.engine.clauses(key)
        if clauses is None:
            raise EvalError("existence", f"unknown procedure {key[0]}/{key[1]}")
        return self.try_clauses(args, clauses, 0, rest, len(self.choices), len(self.trail), False)

    def try_clauses(
        self, args: tuple[Term, ...], clauses: tuple[ClauseCode, ...], i: int, rest: Any, h: int, mark: int, pushed: bool
    ) -> Any:
        n = len(clauses)
        while i < n:
            c = clauses[i]
            i += 1
            slots: list[Any] = [None] * len(c.names)
            if self.unify_head(c, args, slots):
                if i < n:
                    cp = (CLAUSES, mark, args, clauses, i, rest)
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
        return FAIL

    # -- the main loop ----------------------------------------------------------
    def step(self) -> None:
        self.budget[0] -= 1
        if self.budget[0] < 0:
            raise StepLimit()

    def charge(self, steps: int) -> None:
        """Pay ``steps`` more steps (list cells built or walked by a built-in)."""
        if steps > 0:
            self.budget[0] -= steps
            if self.budget[0] < 0:
                raise StepLimit()

    def run(self, frames: Any) -> Iterator[None]:
        """Yield once per solution of the goal list ``frames``."""
        while True:
            if frames is None:
                yield None
                frames = FAIL
            elif type(frames[0]) is Cut:
                del self.choices[frames[0].height :]
                frames = frames[3]
                continue
            else:
                self.step()
                try:
                    frames = self.resolve_goal(frames)
                except EvalError as err:
                    raise self.located(err, frames[0], frames[2]) from None
            if frames is FAIL:
                frames = self.backtrack()
                if frames is FAIL:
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
            raise Unbound(goal)
        else:
            raise type_error("callable", goal)
        key = (name, len(args))
        control = CONTROL.get(key)
        if control is not None:
            return control(self, args, cutb, clause, rest)
        builtin = BUILTINS.get(key)
        if builtin is None:
            return self.call(key, args, rest)
        result = builtin(self, args)
        if result is True:
            return rest
        if result is False:
            return FAIL
        self.choices.append((GEN, len(self.trail), result, rest))
        return self.next_alternative(self.choices[-1])

    def next_alternative(self, cp: tuple[Any, ...]) -> Any:
        _, mark, alternatives, rest = cp
        for pairs in alternatives:
            if type(pairs) is Keep:  # bindings every later alternative shares
                self.unify_pairs(pairs.pairs)
                mark = len(self.trail)
                self.choices[-1] = (GEN, mark, alternatives, rest)
                continue
            if self.unify_pairs(pairs):
                return rest
            self.undo(mark)
            self.step()
        self.choices.pop()
        return FAIL

    def backtrack(self) -> Any:
        choices = self.choices
        while choices:
            cp = choices[-1]
            self.undo(cp[1])
            self.step()
            kind = cp[0]
            if kind == ALT:
                choices.pop()
                return cp[2]
            if kind == GEN:
                frames = self.next_alternative(cp)
            else:
                _, mark, args, clauses, i, rest = cp
                frames = self.try_clauses(args, clauses, i, rest, len(choices) - 1, mark, True)
            if frames is not FAIL:
                return frames
        return FAIL

    def located(self, err: EvalError, goal: Any, clause: ClauseCode | None) -> Exception:
        shown = display(goal, self.bindings.get)
        pos = clause.pos if clause is not None else None
        return located(err, shown, pos, clause.indicator if clause is not None else None, getattr(goal, "pos", None))

    # -- arithmetic ---------------------------------------------------------------
    def eval(self, term: Term) -> int | float:
        t = self.deref(term)
        if type(t) is Num:
            return t.value
        if type(t) is Struct:  # fast path: a function of numbers
            fn = FUNCTIONS.get((t.name, len(t.args)))
            if fn is not None:
                vals = []
                for a in t.args:
                    a = self.deref(a)
                    if type(a) is not Num:
                        break
                    vals.append(a.value)
                else:
                    return apply(fn, vals, (t.name, len(t.args)))
        return evaluate(t, self.deref)

    def compare_equal(self, left: Term, right: Term) -> bool:
        """``left =:= right``, solving for a theory constant when one is met."""
        try:
            return self.tol.eq(self.eval(left), self.eval(right))
        except Unbound as err:
            return self.solve_constant(left, right, err)

    def solve_constant(self, left: Term, right: Term, err: Unbound) -> bool:
        unbound = self.unbound_vars((left, right))
        var = unbound[0]
        if len(unbound) != 1 or var not in self.eligible:
            raise err
        try:
            lhs, rhs = evaluate(left, self.deref, True), evaluate(right, self.deref, True)
        except NonLinear:
            raise EvalError("instantiation", f"{var.name} is unbound and the expression is not linear in it") from None
        holds, value = solve_linear(lhs, rhs, self.tol.eq)
        if value is None:
            return holds
        self.solved.append((len(self.trail), var))
        self.bind(var, Num(value))
        return True

    def binding(self, var: Var, alternatives: list[Any]) -> Iterator[Any]:
        """``alternatives`` of an enumerating ``pre/post/param``, each noting that it
        binds the candidate's own variable ``var`` (a binding, docs/background-knowledge.md#bindings-which-feature-a-relation-read).

        The note is made at the trail height the alternative starts from, so
        backtracking past it (:meth:`undo`) forgets it, as for a solved constant.
        """
        for pairs in alternatives:
            self.solved.append((len(self.trail), var))
            yield pairs

    def constants(self) -> list[tuple[str, Any]]:
        """The solved constants (numbers) and bindings (ground terms) of this solution."""
        out: list[tuple[str, Any]] = []
        for _, var in self.solved:
            t = self.deref(var)
            if type(t) is Num:
                out.append((var.name, t.value))
            elif type(t) is Atom or type(t) is Struct:
                out.append((var.name, self.resolve(t)))
        return out
