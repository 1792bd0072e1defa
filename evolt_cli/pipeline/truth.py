"""The tests of the conditions step and where each is true (docs/conditions.md#tests).

:mod:`~evolt_cli.pipeline.conditions` records, per action, one column of
value indices per *subject* (a feature id as the occurrence observed it, or
``param(I)``).  This module turns those columns into every test of 11.1 with
two bitsets over the occurrences (bit ``i``: occurrence ``i``):

* ``true``: the occurrences in which the test holds;
* ``undefined``: the occurrences that are no evidence about the test at all.

**The tests.**  For a subject ``S`` with values seen ``V``:

* ``S = V`` / ``S \\= V`` when every value seen is an atom or a ``bool``;
* ``S >= V`` / ``S =< V`` when every value seen is a number and not a ``bool``
  (exact comparison);
* ``present(S)`` / ``absent(S)`` when ``S`` is missing from some pre-states;
* ``R(S)`` / ``\\+ R(S)`` for condition relations (the proofs are recorded);
* ``F = param(I)`` / ``F \\= param(I)`` for a feature ``F`` and a parameter
  ``I`` whose values are of one kind (atoms, ``bool``, or other numbers):
  ``F`` present and equal to the parameter under the tolerance (not equal, or
  absent) -- a set effect that found its value already there;
* ``F >= G`` / ``F < G`` for two numeric features of the action's *own* state
  (lifted ids or 0-ary ids): both present and comparing so, exactly -- a step
  that did nothing because the fuel was below what it needs.

**Evidence under lifting.**  Tests are built from the ids each occurrence
observes.  A plain keyed id (``locked(d1)``) is *undefined* in an occurrence

* whose parameters lift it (in ``push(d1)`` the feature is observed as
  ``locked(param(1))``: its plain id is not a feature of that occurrence), or
* of an episode in which one of its key objects does not exist (no feature of
  the pre-states of the action's occurrences in that episode names it, and no
  parameter is it).

An undefined occurrence counts neither for nor against a test: a condition
must be *true* in every positive occurrence and *false* in every negative
one, so the search (:func:`adjusted`) reads an undefined bit as false in the
positives and as true in the negatives.  ``absent(locked(d1))`` then explains
nothing it did not observe.

**Closed world.**  Background knowledge may declare a feature name
*closed-world*, ``closed_world(at, 2).`` (``evolt import pddl`` does so for
every PDDL predicate): an atom that is not listed does not hold.  For a
``bool`` subject of such a name (``at(param(1), param(3))``, ``at(r1, w2)``,
or a 0-ary ``handempty`` for ``closed_world(handempty, 0)``) an occurrence
that does not list it reads it as ``0`` -- except where it is undefined as
above -- so ``F = 0`` and ``F \\= 1`` are true there, and ``present(F)`` /
``absent(F)`` are never tests of it: being absent is being false.  Logs
that list every atom with ``0:bool`` and logs that list only some give the
same tests.  Names not declared so keep the open reading of the table above.
"""

from __future__ import annotations

import functools
import itertools
import operator
from dataclasses import dataclass
from typing import Callable, Iterable, Mapping, Sequence

from ..knowledge.types import TypeSystem, Value
from ..sld.tolerance import Tolerance
from ..syntax.printer import term_to_text
from ..syntax.terms import Atom, Num, Struct, Term
from .lifting import atom_positions, is_lifted, is_param, lifted_ids

ABSENT = -1
"""The value index of a subject that is absent from a pre-state."""

FALSE = Value(Num(0), "bool")
"""What an absent closed-world subject reads as."""

ClosedWorld = frozenset  # of (name, arity): the closed-world declarations of the BK


def closed_world(predicates: Mapping[tuple[str, int], Sequence]) -> ClosedWorld:
    """The ``(name, arity)`` pairs of the BK's ``closed_world(Name, Arity)`` facts (module docs)."""
    out = set()
    for clause in predicates.get(("closed_world", 2), ()):
        head = getattr(clause, "head", None)
        if isinstance(head, Struct) and isinstance(head.args[0], Atom) and isinstance(head.args[1], Num):
            arity = head.args[1].value
            if isinstance(arity, int) and arity >= 0:
                out.add((head.args[0].name, arity))
    return frozenset(out)


def is_closed(subject: Term, closed: ClosedWorld) -> bool:
    """Is ``subject`` a feature id of a closed-world name (by name and number of key components)?"""
    if not closed:
        return False
    if isinstance(subject, Atom):
        return (subject.name, 0) in closed
    if isinstance(subject, Struct) and subject.name != "/" and not is_param(subject):
        return (subject.name, len(subject.args)) in closed
    return False


def closed_subject(log, subject: Term) -> bool:
    """Does an absent ``subject`` of ``log`` read as ``0``: closed-world, and ``bool`` wherever it was seen?"""
    return is_closed(subject, log.closed) and all(v.type == "bool" for v in log.tables[subject])


def param_subject(index: int) -> Term:
    """``param(I)``: the subject standing for the ``I``-th action parameter."""
    return Struct("param", (Num(index),))


def is_param_subject(subject: Term) -> bool:
    """Is ``subject`` the ``param(I)`` of an action parameter (the one rule: :func:`~evolt_cli.pipeline.lifting.is_param`)?"""
    return is_param(subject)


@dataclass(frozen=True, slots=True)
class AtomicTest:
    """One atomic test: its term (as written in theories) and its text."""

    term: Term
    text: str

    @classmethod
    def of(cls, term: Term) -> "AtomicTest":
        return cls(term, term_to_text(term, 999))  # as theories print tests


Row = tuple[AtomicTest, int, int]  # test, true bits, undefined bits


def bitset(indices: Iterable[int], n: int) -> int:
    """The integer whose bit ``i`` is set for every ``i`` of ``indices`` (all below ``n``)."""
    raw = bytearray((n >> 3) + 1)
    for i in indices:
        raw[i >> 3] |= 1 << (i & 7)
    return int.from_bytes(raw, "little")


def is_discrete(values: Sequence[Value]) -> bool:
    return all(isinstance(v.term, Atom) or v.type == "bool" for v in values)


def is_numeric(values: Sequence[Value]) -> bool:
    return all(isinstance(v.term, Num) and v.type != "bool" for v in values)


def is_own(subject: Term) -> bool:
    """A lifted id or a 0-ary id (``fuel(param(1))``, ``max_int``, ``obj_grab/2``): the action's own state."""
    if isinstance(subject, Atom):
        return True
    if isinstance(subject, Struct) and subject.name == "/" and len(subject.args) == 2:
        if isinstance(subject.args[0], Atom) and isinstance(subject.args[1], Num):
            return True
    return is_lifted(subject)


def _kind(values: Sequence[Value]) -> str | None:
    if all(isinstance(v.term, Atom) for v in values):
        return "atom"
    if all(v.type == "bool" for v in values):
        return "bool"
    if is_numeric(values):
        return "number"
    return None


def _thresholds(table: Sequence[Value], eq: Mapping[int, int]) -> list[tuple[Term, int, int]]:
    """``(V, bits of >= V, bits of =< V)`` for every value of a numeric subject.

    One pass up and one pass down the sorted values: the bits of ``=< V`` are
    those of every value up to ``V``, ties included (``3`` and ``3.0:dist``
    compare equal), and symmetrically for ``>=``.
    """
    order = sorted(range(len(table)), key=lambda j: table[j].term.value)  # type: ignore[union-attr]
    groups: list[list[int]] = []
    for j in order:
        if groups and table[groups[-1][0]].term.value == table[j].term.value:  # type: ignore[union-attr]
            groups[-1].append(j)
        else:
            groups.append([j])
    group_bits = [functools.reduce(operator.or_, (eq[j] for j in g), 0) for g in groups]
    up, down = [], []
    acc = 0
    for bits in group_bits:
        acc |= bits
        up.append(acc)
    acc = 0
    for bits in reversed(group_bits):
        acc |= bits
        down.append(acc)
    down.reverse()
    return [(table[j].term, down[k], up[k]) for k, g in enumerate(groups) for j in g]


def _key_atoms(subject: Term) -> frozenset[str] | None:
    """The atom key components of a plain keyed id (``None``: not a plain keyed id)."""
    base = subject
    if isinstance(base, Struct) and base.name == "/" and len(base.args) == 2 and isinstance(base.args[1], Num):
        base = base.args[0]
    if not isinstance(base, Struct) or not base.args or is_param_subject(subject) or is_lifted(subject):
        return None
    return frozenset(k.name for k in base.args if isinstance(k, Atom))


class Evidence:
    """Which occurrences are no evidence about a plain keyed subject (module docs)."""

    def __init__(self, log) -> None:
        self.log = log
        self._objects: dict[int, set[str]] | None = None
        self._positions: list | None = None

    def _params(self, i: int) -> list[Value]:
        log, out, k = self.log, [], 1
        while param_subject(k) in log.columns:
            j = log.columns[param_subject(k)][i]
            if j != ABSENT:
                out.append(log.tables[param_subject(k)][j])
            k += 1
        return out

    def positions(self) -> list:
        if self._positions is None:
            self._positions = [atom_positions(self._params(i)) for i in range(self.log.n)]
        return self._positions

    def objects(self) -> dict[int, set[str]]:
        """Per episode index: the objects that its pre-states name or its parameters are."""
        if self._objects is None:
            log, found = self.log, {}
            episodes = log.episodes
            for subject, column in log.columns.items():
                atoms = _key_atoms(subject)
                if is_param_subject(subject):
                    table = log.tables[subject]
                    for i, j in enumerate(column):
                        if j != ABSENT and isinstance(table[j].term, Atom):
                            found.setdefault(episodes[i] if episodes else 0, set()).add(table[j].term.name)  # type: ignore[union-attr]
                    continue
                if not atoms:
                    continue
                for e in {episodes[i] if episodes else 0 for i, j in enumerate(column) if j != ABSENT}:
                    found.setdefault(e, set()).update(atoms)
            self._objects = found
        return self._objects

    def undefined(self, subject: Term, column) -> int:
        atoms = _key_atoms(subject)
        if atoms is None or ABSENT not in column:
            return 0
        log = self.log
        episodes = log.episodes
        out = []
        for i, j in enumerate(column):
            if j != ABSENT:
                continue
            if log.lift and lifted_ids(subject, self.positions()[i]) is not None:
                out.append(i)
            elif not atoms <= self.objects().get(episodes[i] if episodes else 0, set()):
                out.append(i)
        return bitset(out, log.n)


def truth_rows(log, tol: Tolerance | None = None) -> list[Row]:
    """Every test of docs/conditions.md#tests with its true and undefined bitsets, in text order.

    ``log`` is a :class:`~evolt_cli.pipeline.conditions.ConditionLog`.
    """
    tol = tol or Tolerance()
    n = log.n
    out: dict[str, Row] = {}

    def add(term: Term, bits: int, undef: int = 0, combine: Callable[[int, int], int] = operator.or_) -> None:
        # values of different types may print alike (`3:num`, `3:dist`): one test
        test = AtomicTest.of(term)
        bits &= ~undef
        old = out.get(test.text)
        out[test.text] = (test, bits, undef) if old is None else (test, combine(old[1], bits), old[2] | undef)

    everyone = (1 << n) - 1
    evidence = Evidence(log)
    undefined: dict[Term, int] = {}
    present_bits: dict[Term, int] = {}
    for subject, column in log.columns.items():
        table = log.tables[subject]
        where: dict[int, list[int]] = {}
        for i, j in enumerate(column):
            where.setdefault(j, []).append(i)
        eq = {j: bitset(where.get(j, ()), n) for j in range(len(table))}
        present = everyone & ~bitset(where.get(ABSENT, ()), n)
        undef = undefined[subject] = evidence.undefined(subject, column)
        present_bits[subject] = present
        closed = ABSENT in where and closed_subject(log, subject)
        if closed:  # absent reads as 0 (module docs: closed world)
            table, eq = _closed_table(table, eq, everyone & ~present & ~undef)
        if ABSENT in where and present and not closed:
            add(Struct("present", (subject,)), present, undef)
            add(Struct("absent", (subject,)), everyone & ~present, undef)
        if is_discrete(table):
            for j, value in enumerate(table):
                add(Struct("=", (subject, value.term)), eq[j], undef)
                add(Struct("\\=", (subject, value.term)), everyone & ~eq[j], undef, operator.and_)
        elif is_numeric(table):
            for term, ge, le in _thresholds(table, eq):
                add(Struct(">=", (subject, term)), ge, undef)
                add(Struct("=<", (subject, term)), le, undef)
    for (key, subject), raw in log.proved.items():
        bits = bitset((i for i, b in enumerate(raw) if b), n)
        goal = Struct(key[0], (subject,))
        undef = undefined.get(subject, 0)
        add(goal, bits, undef)
        add(Struct("\\+", (goal,)), everyone & ~bits, undef)
    _param_rows(log, tol, add, undefined, everyone)
    _pair_rows(log, add)
    return [out[t] for t in sorted(out)]


def closed_values(table: Sequence[Value]) -> tuple[list[Value], int]:
    """A closed-world subject's values with ``0`` among them, and its index: where the subject is
    absent it reads as that value (module docs: closed world).  The one place of the rule."""
    values = list(table)
    j = next((k for k, v in enumerate(values) if v == FALSE), None)
    if j is None:
        values.append(FALSE)
        j = len(values) - 1
    return values, j


def _closed_table(table: Sequence[Value], eq: dict[int, int], missing: int) -> tuple[list[Value], dict[int, int]]:
    """The values of a closed-world subject with its absent occurrences (``missing``) read as ``0``."""
    values, j = closed_values(table)
    eq = dict(eq)
    eq[j] = eq.get(j, 0) | missing
    return values, eq


def _param_rows(log, tol: Tolerance, add, undefined: Mapping[Term, int], everyone: int) -> None:
    """``F = param(I)`` and ``F \\= param(I)`` for features and parameters of one kind."""
    params = [s for s in log.columns if is_param_subject(s)]
    for p in params:
        p_kind = _kind(log.tables[p])
        if p_kind is None:
            continue
        p_col, p_table = log.columns[p], log.tables[p]
        for f, f_col in log.columns.items():
            if is_param_subject(f) or _kind(log.tables[f]) != p_kind:
                continue
            f_table = log.tables[f]
            same: dict[tuple[int, int], bool] = {}
            hits = []
            for i, (j, k) in enumerate(zip(f_col, p_col)):
                if j == ABSENT or k == ABSENT:
                    continue
                s = same.get((j, k))
                if s is None:
                    a, b = f_table[j].term, p_table[k].term
                    s = same[(j, k)] = a == b or tol.terms_eq(a, b)
                if s:
                    hits.append(i)
            bits = bitset(hits, log.n)
            undef = undefined.get(f, 0)
            add(Struct("=", (f, p)), bits, undef)
            add(Struct("\\=", (f, p)), everyone & ~bits, undef, operator.and_)


def _pair_rows(log, add) -> None:
    """``F >= G`` and ``F < G`` for two numeric features of the action's own state."""
    own = []
    for subject, column in log.columns.items():
        table = log.tables[subject]
        if not is_param_subject(subject) and is_own(subject) and is_numeric(table):
            values = [t.term.value for t in table]  # type: ignore[union-attr]
            own.append((subject, [None if j == ABSENT else values[j] for j in column]))
    for f, f_vals in own:
        for g, g_vals in own:
            if f == g:
                continue
            ge, lt = [], []
            for i, (a, b) in enumerate(zip(f_vals, g_vals)):
                if a is None or b is None:
                    continue
                (ge if a >= b else lt).append(i)
            add(Struct(">=", (f, g)), bitset(ge, log.n))
            add(Struct("<", (f, g)), bitset(lt, log.n))


def adjusted(rows: Sequence[Row], negative: int) -> list[tuple[AtomicTest, int]]:
    """The rows as the search reads them for one feature: undefined is false in positives, true in negatives."""
    return [(t, bits | (undef & negative)) for t, bits, undef in rows]


def _position_type(table: Sequence[Value], types: TypeSystem | None) -> str | None:
    """The most specific common supertype of the types seen at a parameter position (None: none)."""
    names = sorted({v.type for v in table})
    common: str | None = names[0]
    for name in names[1:]:
        common = None if types is None or common is None else types.common_supertype(common, name)
    return common


def _may_share(a: str | None, b: str | None, types: TypeSystem | None) -> bool:
    """Can one object be of both position types (the same type, or one under the other)?"""
    if a is None or b is None:
        return False
    if a == b:
        return True
    return types is not None and (types.matches(a, b) or types.matches(b, a))


def distinct_params(log, types: TypeSystem | None = None) -> list[AtomicTest]:
    """``param(I) \\= param(J)`` for two object parameters of one type never bound to the same object.

    Positions ``I < J`` whose values are all atoms, whose types (the most
    specific common supertype of the types seen at each) may name one object
    -- the same type, or one under the other -- and that held different
    objects in every used occurrence: ``move(R, From, To)`` never went from a
    cell to itself, so a planner must not either.  Positions of unrelated
    types (a truck, a place) can never be equal and get no test.
    """
    params = sorted((s for s in log.columns if is_param(s)), key=lambda s: s.args[0].value)  # type: ignore[union-attr]
    out = []
    for a, b in itertools.combinations(params, 2):
        ta, tb = log.tables[a], log.tables[b]
        if not all(isinstance(v.term, Atom) for v in (*ta, *tb)):
            continue
        if not _may_share(_position_type(ta, types), _position_type(tb, types), types):
            continue
        if any(j != ABSENT and k != ABSENT and ta[j].term == tb[k].term for j, k in zip(log.columns[a], log.columns[b])):
            continue
        out.append(AtomicTest.of(Struct("\\=", (a, b))))
    return out
