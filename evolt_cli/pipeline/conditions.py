"""Step 5 (beyond the paper): *when* an effect happens, and what an action requires.

The paper's four steps say what an action does when it does something.  A
robot whose ``move_forward`` is sometimes blocked by a wall shows the gap: the
position changed in five occurrences and not in two, so under ``intersect``
its explanation is wiped, and ``--refine changed`` can only say "5 of 7".
This step looks at the pre-states the learner has already read and finds the
*condition* under which such a *sometimes-effect* happens.

**Tests.**  A test is an atomic statement about one occurrence's pre-state or
parameters.  For an action they are built from the values seen in the
pre-states of its used occurrences:

* ``F = V`` and ``F \\= V`` for a *discrete* subject (every value seen is an
  atom, or of type ``bool``), one pair per value seen; ``\\=`` is also true
  when ``F`` is absent;
* ``F >= V`` and ``F =< V`` for a *numeric* subject (every value seen is a
  number, and it is not ``bool``), one pair per value seen; false when absent;
* ``present(F)`` and ``absent(F)`` for a feature present in some pre-states
  and absent in others;
* ``R(F)`` and ``\\+ R(F)`` for every *condition relation* ``R`` -- a BK
  predicate of arity 1 whose every clause head is typed -- and every subject
  whose value type fits ``R``'s declared type.  ``R`` is proved by the engine
  on the subject's pre-value, in the occurrence's context with no post-state
  (``post/2`` fails: a condition speaks of the state before the action).  A
  proof that hits the step limit or an error counts as not proved.

A *subject* is a feature id or ``param(I)``, the ``I``-th action parameter.

**Recording.**  The learner calls :func:`record` once per used occurrence.  It
keeps, per action, one column of small integers per subject (an index into
that subject's table of distinct values, or :data:`ABSENT`), one byte per
occurrence per relation test, and the occurrences in which each feature had an
effect.  Nothing else of the occurrence is kept, so memory grows with
occurrences times subjects, and a streamed log stays streamable.  Logs of
disjoint episode ranges learned in parallel are joined with :func:`merge`, in
episode order, which gives exactly what one sequential pass records.

**The search.**  For a feature ``F`` the *positives* are the used occurrences
in which ``F`` had an effect (changed, appeared or disappeared) and the
*negatives* all others.  When both exist, ``F`` is a sometimes-effect and its
condition is the conjunction of at most ``max_tests`` tests that is true in
every positive and false in every negative.  Among those that separate, the
one with the fewest tests wins; among those, the first when each conjunction
is written as the sorted list of its tests' texts, lists compared in order.
With ``min_support P < 1`` a conjunction may misclassify up to
``floor((1 - P) * (positives + negatives))`` occurrences, and fewer
misclassified occurrences rank before the text order.  The empty conjunction
is never a condition.

Truth values become Python integers used as bitsets (bit ``i``: occurrence
``i``), so a conjunction is an ``&`` and a count a ``bit_count``.  Two tests
true in exactly the same occurrences are interchangeable in every conjunction,
so only the one with the smaller text is searched: swapping a test for one with
a smaller text never makes a sorted text list larger, and a conjunction holding
both is beaten by the smaller one without the duplicate.  A test false in more
positives than the budget allows cannot be part of any condition and is not
searched either.  Both cuts keep the result exactly the plain definition's.

**Requirements.**  :func:`requirements` lists the tests true in the pre-state
of every used occurrence, restricted to ``F = V`` (a discrete subject with one
value throughout), ``present(F)`` (for a feature that the learner saw absent in
some snapshot) and ``R(F)`` for condition relations: what held every time the
action was taken, never a numeric bound or a negation.
"""

from __future__ import annotations

import functools
import itertools
import math
import operator
from array import array
from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping, Sequence

from ..errors import BKError
from ..knowledge.bk import BackgroundKnowledge, Relation
from ..knowledge.engine import Context, Engine
from ..knowledge.types import TypeSystem, Value
from ..syntax.printer import term_to_text
from ..syntax.terms import Atom, Num, Struct, Term, is_typed
from .lifting import is_lifted, shape

ABSENT = -1
"""The value index of a subject that is absent from a pre-state."""

DEFAULT_MAX_TESTS = 2


def param_subject(index: int) -> Term:
    """``param(I)``: the subject standing for the ``I``-th action parameter."""
    return Struct("param", (Num(index),))


@dataclass(frozen=True, slots=True)
class AtomicTest:
    """One atomic test: its term (as written in theories) and its text."""

    term: Term
    text: str

    @classmethod
    def of(cls, term: Term) -> "AtomicTest":
        return cls(term, term_to_text(term, 999))  # as theories print tests


# ---------------------------------------------------------------------------
# Condition relations


def condition_relations(bk: BackgroundKnowledge) -> dict[tuple[str, int], Relation]:
    """The BK predicates of arity 1 whose every clause head is typed.

    A declared type that is not known is a located error with a "did you mean"
    hint, as for candidate relations.
    """
    found: dict[tuple[str, int], Relation] = {}
    errors: list[BKError] = []
    for key in sorted(bk.predicates):
        if key[1] != 1:
            continue
        clauses = bk.predicates[key]
        heads = [c.head.args[0] for c in clauses if isinstance(c.head, Struct)]
        if len(heads) != len(clauses) or not all(is_typed(h) for h in heads):
            continue
        row: list[tuple[str, ...]] = []
        for clause, head in zip(clauses, heads):
            declared = head.args[1]  # type: ignore[union-attr]
            resolved = bk.types.resolve(declared.name) if isinstance(declared, Atom) else None
            if resolved is None:
                name = declared.name if isinstance(declared, Atom) else str(declared)
                errors.append(
                    BKError(
                        f"unknown type '{name}' in the head of the condition relation {key[0]}/1",
                        declared.pos or head.pos or clause.pos,
                        hint=bk.types.unknown_type_hint(name),
                    )
                )
                break
            row.append((resolved,))
        else:
            found[key] = Relation(key[0], 1, clauses, tuple(row))
    if errors:
        raise errors[0]
    return found


@dataclass
class ConditionProver:
    """Proves condition relations on one occurrence's subjects."""

    engine: Engine
    types: TypeSystem
    relations: Mapping[tuple[str, int], Relation]
    _fits: dict[tuple[tuple[str, int], str], bool] = field(default_factory=dict)
    failed: Callable | None = None  # called as failed(key, value, ctx, outcome) at every failed proof

    def fits(self, key: tuple[str, int], value: Value) -> bool:
        memo = (key, value.type)
        found = self._fits.get(memo)
        if found is None:
            found = any(self.engine.head_fits(row, (value.type,)) for row in self.relations[key].head_types)
            self._fits[memo] = found
        return found

    def proved(self, key: tuple[str, int], value: Value, ctx: Context) -> bool:
        outcome = self.engine.prove(self.relations[key], (value,), ctx)
        if self.failed is not None and (outcome.step_limited or outcome.error is not None):
            self.failed(key, value, ctx, outcome)
        return outcome.proved and not outcome.step_limited and outcome.error is None


# ---------------------------------------------------------------------------
# Recording, occurrence by occurrence


@dataclass
class ConditionLog:
    """What the conditions step keeps about one action's used occurrences."""

    n: int = 0
    columns: dict[Term, array] = field(default_factory=dict)  # subject -> value index per occurrence
    tables: dict[Term, list[Value]] = field(default_factory=dict)  # subject -> distinct values
    index: dict[Term, dict[Value, int]] = field(default_factory=dict)
    effects: dict[Term, list[int]] = field(default_factory=dict)  # feature -> occurrences with an effect
    proved: dict[tuple[tuple[str, int], Term], bytearray] = field(default_factory=dict)
    present: Counter = field(default_factory=Counter)  # feature -> states (pre and post) that hold it
    states: int = 0  # states counted in ``present``

    def _intern(self, subject: Term, value: Value) -> int:
        index = self.index.get(subject)
        if index is None:
            index = self.index[subject] = {}
            self.tables[subject] = []
        i = index.get(value)
        if i is None:
            i = index[value] = len(self.tables[subject])
            self.tables[subject].append(value)
        return i


def subjects_of(pre: Mapping[Term, Value], params: Sequence[Value]) -> list[tuple[Term, Value]]:
    """The subjects of one occurrence with their pre-values (params last)."""
    return list(pre.items()) + [(param_subject(i), v) for i, v in enumerate(params, start=1)]


def record(
    log: ConditionLog,
    pre: Mapping[Term, Value],
    params: Sequence[Value],
    had_effect: Iterable[Term],
    post: Mapping[Term, Value],
    prover: ConditionProver | None,
    plain_pre: Mapping[Term, Value] | None = None,
    plain_post: Mapping[Term, Value] | None = None,
) -> None:
    """Append one used occurrence to ``log`` (the truth values of the tests, docs/conditions.md#tests).

    ``plain_pre`` / ``plain_post``: the states by real feature ids when
    ``pre`` and ``post`` are lifted (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids); condition relations read
    ``plain_pre`` through ``pre/2``, and what was absent from a snapshot is
    counted on them (:func:`sometimes_absent`).
    """
    i = log.n
    log.present.update((pre if plain_pre is None else plain_pre).keys())
    log.present.update((post if plain_post is None else plain_post).keys())
    log.states += 2
    seen = subjects_of(pre, params)
    touched = set()
    for subject, value in seen:
        column = log.columns.get(subject)
        if column is None:
            column = log.columns[subject] = array("i", [ABSENT]) * i
        column.append(log._intern(subject, value))
        touched.add(subject)
    for subject, column in log.columns.items():
        if subject not in touched:
            column.append(ABSENT)
    for feature in had_effect:
        log.effects.setdefault(feature, []).append(i)
    if prover is not None and prover.relations:
        ctx = Context(pre if plain_pre is None else plain_pre, {}, tuple(params))
        done = set()
        for key in prover.relations:
            for subject, value in seen:
                if prover.fits(key, value):
                    bits = log.proved.get((key, subject))
                    if bits is None:
                        bits = log.proved[(key, subject)] = bytearray(i)
                    bits.append(1 if prover.proved(key, value, ctx) else 0)
                    done.add((key, subject))
        for slot, bits in log.proved.items():
            if slot not in done:
                bits.append(0)
    log.n = i + 1


def merge(first: ConditionLog, second: ConditionLog) -> ConditionLog:
    """``second``'s occurrences after ``first``'s, as one pass would record them."""
    out = ConditionLog()
    out.n = first.n + second.n
    out.present = first.present + second.present
    out.states = first.states + second.states
    for part, offset in ((first, 0), (second, first.n)):
        for subject in part.columns:
            if subject not in out.columns:
                out.columns[subject] = array("i", [ABSENT]) * offset
        for subject, column in out.columns.items():
            mine = part.columns.get(subject)
            if mine is None:
                column.extend(array("i", [ABSENT]) * part.n)
                continue
            table = part.tables[subject]
            ids = [out._intern(subject, v) for v in table]
            column.extend(ABSENT if j == ABSENT else ids[j] for j in mine)
        for feature, occ in part.effects.items():
            out.effects.setdefault(feature, []).extend(k + offset for k in occ)
        for slot in part.proved:
            if slot not in out.proved:
                out.proved[slot] = bytearray(offset)
        for slot, bits in out.proved.items():
            bits.extend(part.proved.get(slot, bytearray(part.n)))
    return out


# ---------------------------------------------------------------------------
# From the record to tests with truth bitsets


def _bitset(indices: Iterable[int], n: int) -> int:
    raw = bytearray((n >> 3) + 1)
    for i in indices:
        raw[i >> 3] |= 1 << (i & 7)
    return int.from_bytes(raw, "little")


def _discrete(values: Sequence[Value]) -> bool:
    return all(isinstance(v.term, Atom) or v.type == "bool" for v in values)


def _numeric(values: Sequence[Value]) -> bool:
    return all(isinstance(v.term, Num) and v.type != "bool" for v in values)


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


def truth_table(log: ConditionLog) -> list[tuple[AtomicTest, int]]:
    """Every test of docs/conditions.md#tests with its truth bitset, in text order."""
    n = log.n
    out: dict[str, tuple[AtomicTest, int]] = {}

    def add(term: Term, bits: int, combine: Callable[[int, int], int] = operator.or_) -> None:
        # values of different types may print alike (`3:num`, `3:dist`): one test
        test = AtomicTest.of(term)
        old = out.get(test.text)
        out[test.text] = (test, bits if old is None else combine(old[1], bits))

    everyone = (1 << n) - 1
    for subject, column in log.columns.items():
        table = log.tables[subject]
        where: dict[int, list[int]] = {}
        for i, j in enumerate(column):
            where.setdefault(j, []).append(i)
        eq = {j: _bitset(where.get(j, ()), n) for j in range(len(table))}
        present = everyone & ~_bitset(where.get(ABSENT, ()), n)
        if ABSENT in where and present:
            add(Struct("present", (subject,)), present)
            add(Struct("absent", (subject,)), everyone & ~present)
        if _discrete(table):
            for j, value in enumerate(table):
                add(Struct("=", (subject, value.term)), eq[j])
                add(Struct("\\=", (subject, value.term)), everyone & ~eq[j], operator.and_)
        elif _numeric(table):
            for term, ge, le in _thresholds(table, eq):
                add(Struct(">=", (subject, term)), ge)
                add(Struct("=<", (subject, term)), le)
    for (key, subject), raw in log.proved.items():
        bits = _bitset((i for i, b in enumerate(raw) if b), n)
        goal = Struct(key[0], (subject,))
        add(goal, bits)
        add(Struct("\\+", (goal,)), everyone & ~bits)
    return [out[t] for t in sorted(out)]


# ---------------------------------------------------------------------------
# The search (docs/conditions.md#the-condition-of-a-sometimes-effect)


@dataclass(frozen=True, slots=True)
class Tried:
    """One test as the search saw it: true in how many positives and negatives."""

    text: str
    in_positives: int
    in_negatives: int


@dataclass(frozen=True, slots=True)
class Condition:
    """The outcome of the search for one sometimes-effect."""

    feature: Term
    positives: int
    negatives: int
    budget: int  # occurrences a condition may misclassify
    tests: tuple[AtomicTest, ...] | None  # the chosen conjunction, None when none separates
    misclassified: int
    tried: tuple[Tried, ...]  # every test, in text order


def budget(positives: int, negatives: int, min_support: float) -> int:
    """How many occurrences a condition may misclassify under ``--min-support``."""
    if min_support >= 1:
        return 0
    return math.floor((1 - min_support) * (positives + negatives) + 1e-9)


def search(
    tests: Sequence[tuple[AtomicTest, int]],
    positive: int,
    negative: int,
    max_tests: int,
    allowed: int = 0,
) -> tuple[tuple[AtomicTest, ...], int] | None:
    """The smallest conjunction separating ``positive`` from ``negative`` bitsets.

    Returns the tests (in text order) and the occurrences they misclassify,
    or None.  ``tests`` must be in text order; see the module docstring for
    the ranking and why the two cuts below keep it exact.
    """
    pool: list[tuple[AtomicTest, int]] = []
    seen_bits: set[int] = set()
    for test, bits in tests:  # text order: the first of equal bitsets is kept
        if bits in seen_bits or (positive & ~bits).bit_count() > allowed:
            continue
        seen_bits.add(bits)
        pool.append((test, bits))
    for size in range(1, max_tests + 1):
        best: tuple[int, tuple[int, ...]] | None = None
        for combo in itertools.combinations(range(len(pool)), size):
            bits = pool[combo[0]][1]
            for k in combo[1:]:
                bits &= pool[k][1]
            missed = (positive & ~bits).bit_count() + (negative & bits).bit_count()
            if missed > allowed:
                continue
            if allowed == 0:  # combinations come in text order: the first one wins
                return tuple(pool[k][0] for k in combo), 0
            if best is None or missed < best[0]:
                best = (missed, combo)
        if best is not None:
            return tuple(pool[k][0] for k in best[1]), best[0]
    return None


def conditions(
    log: ConditionLog,
    features: Iterable[Term],
    max_tests: int = DEFAULT_MAX_TESTS,
    min_support: float = 1.0,
) -> dict[Term, Condition]:
    """The condition of every sometimes-effect among ``features``."""
    everyone = (1 << log.n) - 1
    tests = truth_table(log)
    out = {}
    for feature in features:
        positive = _bitset(log.effects.get(feature, ()), log.n)
        negative = everyone & ~positive
        if not positive or not negative:
            continue
        pos, neg = positive.bit_count(), negative.bit_count()
        allowed = budget(pos, neg, min_support)
        found = search(tests, positive, negative, max_tests, allowed)
        tried = tuple(Tried(t.text, (b & positive).bit_count(), (b & negative).bit_count()) for t, b in tests)
        out[feature] = Condition(
            feature,
            pos,
            neg,
            allowed,
            None if found is None else found[0],
            0 if found is None else found[1],
            tried,
        )
    return out


def sometimes_absent(logs: Iterable[ConditionLog]) -> Callable[[Term], bool]:
    """Was a feature missing from some pre- or post-state the learner used (any action)?

    Snapshots hold plain ids; a lifted id (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids) was missing when some
    feature of its shape (name, key length, ``/J``) was.
    """
    logs = list(logs)
    states = sum(log.states for log in logs)
    present: Counter = Counter()
    for log in logs:
        present.update(log.present)
    shapes = {shape(f) for f, n in present.items() if n < states}

    def absent(feature: Term) -> bool:
        return shape(feature) in shapes if is_lifted(feature) else present[feature] < states

    return absent


def requirements(log: ConditionLog, sometimes_absent: Callable[[Term], bool]) -> tuple[AtomicTest, ...]:
    """docs/conditions.md#what-an-action-requires: the tests that held in the pre-state of every used occurrence.

    Only ``F = V`` (a discrete subject with a single value throughout),
    ``present(F)`` (a feature that ``sometimes_absent`` says was missing from
    some snapshot the learner used: a pre- or post-state of any action) and proved condition relations ``R(F)``.
    """
    if log.n == 0:
        return ()
    found: list[AtomicTest] = []
    for subject, column in log.columns.items():
        if ABSENT in column:
            continue
        table = log.tables[subject]
        if len(table) == 1 and _discrete(table):
            found.append(AtomicTest.of(Struct("=", (subject, table[0].term))))
        if not _is_param(subject) and sometimes_absent(subject):
            found.append(AtomicTest.of(Struct("present", (subject,))))
    for (key, subject), raw in log.proved.items():
        if all(raw):
            found.append(AtomicTest.of(Struct(key[0], (subject,))))
    unique = {t.text: t for t in found}
    return tuple(unique[k] for k in sorted(unique))


def _is_param(subject: Term) -> bool:
    return isinstance(subject, Struct) and subject.name == "param" and len(subject.args) == 1
