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

* ``F = V`` / ``F \\= V`` (discrete subjects), ``F >= V`` / ``F =< V``
  (numeric ones), ``present(F)`` / ``absent(F)``;
* ``R(F)`` and ``\\+ R(F)`` for every *condition relation* ``R`` -- a BK
  predicate of arity 1 whose every clause head is typed -- and every subject
  whose value type fits ``R``'s declared type.  ``R`` is proved by the engine
  on the subject's pre-value, in the occurrence's context with no post-state
  (``post/2`` fails: a condition speaks of the state before the action).  A
  proof that hits the step limit or an error counts as not proved;
* ``F = param(I)`` / ``F \\= param(I)`` and ``F >= G`` / ``F < G``.

:mod:`~evolt_cli.pipeline.truth` builds them from the record, with the
occurrences in which each is true and those that are no evidence about it
(under lifting, a plain id that a parameter renamed, or of an object that
does not exist in the episode).

A *subject* is a feature id or ``param(I)``, the ``I``-th action parameter.

**Recording.**  The learner calls :func:`record` once per used occurrence.  It
keeps, per action, one column of small integers per subject (an index into
that subject's table of distinct values, or :data:`ABSENT`), one byte per
occurrence per relation test, the occurrences in which each feature had an
effect, and each occurrence's episode.  Nothing else of the occurrence is kept, so memory grows with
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
searched either.  An occurrence that is no evidence about a test counts as
false among the positives and as true among the negatives.  Both cuts keep the result exactly the plain definition's.

**Explained everywhere.**  ``conditions`` takes an ``explained`` callback
(:mod:`~evolt_cli.pipeline.everywhere`): a sometimes-effect that no
conjunction separates, but whose candidates also hold on every occurrence in
which it had no effect (a set effect that found its value already there),
needs no condition.

**Requirements.**  :func:`requirements` lists the tests true in the pre-state
of every used occurrence, restricted to ``F = V`` (a discrete subject with one
value throughout), ``present(F)`` (for a feature that the learner saw absent in
some snapshot), ``R(F)`` for condition relations and ``param(I) \\= param(J)``
for two object parameters of one type that never held the same object: what
held every time the action was taken, never a numeric bound, and no other
negation.  A feature of a
closed-world name (:mod:`~evolt_cli.pipeline.truth`) that an occurrence does
not list counts as ``0`` there, so ``at(param(1), param(3)) = 0`` is a
requirement when the destination was never where the rover stood.
"""

from __future__ import annotations

import itertools
import math
from array import array
from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping, Sequence

from ..errors import BKError
from ..knowledge.bk import BackgroundKnowledge, Relation
from .. import defaults as D
from ..knowledge.engine import Context, Engine
from ..knowledge.types import TypeSystem, Value
from ..syntax.terms import Atom, Num, Struct, Term, is_typed
from ..sld.tolerance import Tolerance
from .hypotheses import Hypothesis
from .lifting import is_lifted, is_param, shape
from .truth import ABSENT, AtomicTest, ClosedWorld, Evidence, adjusted, bitset, closed_subject, closed_values, is_discrete
from .truth import distinct_params, param_subject, truth_rows

DEFAULT_MAX_TESTS = D.MAX_TESTS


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
    closed: ClosedWorld = frozenset()  # the closed-world names (docs/conditions.md#closed-world-predicates)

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
    episodes: array = field(default_factory=lambda: array("i"))  # episode index per occurrence (empty: one episode)
    episode_names: dict[str, int] = field(default_factory=dict)  # episode -> its index
    closed: ClosedWorld = frozenset()  # names whose absent bool ids read as 0 (docs/conditions.md#closed-world-predicates)
    lift: bool = False  # the subjects are lifted ids (docs/conditions.md#tests-under-lifting): plain ids that a parameter lifts are no evidence

    def episode_index(self, name: str) -> int:
        found = self.episode_names.get(name)
        if found is None:
            found = self.episode_names[name] = len(self.episode_names)
        return found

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
    episode: str | None = None,
    lifted: bool = False,
) -> None:
    """Append one used occurrence to ``log`` (the truth values of the tests, docs/conditions.md#tests).

    ``plain_pre`` / ``plain_post``: the states by real feature ids when
    ``pre`` and ``post`` are lifted (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids); condition relations read
    ``plain_pre`` through ``pre/2``, and what was absent from a snapshot is
    counted on them (:func:`sometimes_absent`).  ``episode``: the
    occurrence's episode (a plain id of an object that does not exist in an
    episode is no evidence there); ``lifted``: ``pre`` is lifted (``--lift``).
    """
    i = log.n
    if episode is not None:
        if len(log.episodes) < i:  # the earlier occurrences came without episodes: one episode
            log.episodes.extend(array("i", [log.episode_index("")]) * (i - len(log.episodes)))
        log.episodes.append(log.episode_index(episode))
    log.lift = log.lift or lifted
    if prover is not None and prover.closed:
        log.closed = prover.closed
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
    out.lift = first.lift or second.lift
    out.closed = first.closed | second.closed
    if first.episodes or second.episodes:
        for part in (first, second):
            if part.episodes or not part.n:
                names = list(part.episode_names)
                out.episodes.extend(out.episode_index(names[k]) for k in part.episodes)
            else:
                out.episodes.extend(array("i", [out.episode_index("")]) * part.n)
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


def truth_table(log: "ConditionLog", tol: Tolerance | None = None) -> list[tuple[AtomicTest, int]]:
    """Every test of docs/conditions.md#tests with its truth bitset, in text order (:func:`~evolt_cli.pipeline.truth.truth_rows`)."""
    return [(t, bits) for t, bits, _ in truth_rows(log, tol)]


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
    everywhere: frozenset[Hypothesis] = frozenset()  # candidates that hold where it had no effect too: no condition needed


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
    tol: Tolerance | None = None,
    explained: Callable[[Term], frozenset[Hypothesis]] | None = None,
) -> dict[Term, Condition]:
    """The condition of every sometimes-effect among ``features`` (``tol``: for ``F = param(I)``).

    ``explained(F)``: the candidates of ``F`` that hold on every used
    occurrence (:func:`~evolt_cli.pipeline.everywhere.explained_everywhere`),
    asked only when no conjunction separates: when there are any, ``F`` needs
    no condition (:attr:`Condition.everywhere`).
    """
    everyone = (1 << log.n) - 1
    rows: list | None = None  # the tests, built when the first sometimes-effect needs them
    out = {}
    for feature in features:
        positive = bitset(log.effects.get(feature, ()), log.n)
        negative = everyone & ~positive
        if not positive or not negative:
            continue
        if rows is None:
            rows = truth_rows(log, tol)
        pos, neg = positive.bit_count(), negative.bit_count()
        allowed = budget(pos, neg, min_support)
        found = search(adjusted(rows, negative), positive, negative, max_tests, allowed)
        tried = tuple(Tried(t.text, (b & positive).bit_count(), (b & negative).bit_count()) for t, b, _ in rows)
        everywhere = explained(feature) if found is None and explained is not None else frozenset()
        out[feature] = Condition(
            feature,
            pos,
            neg,
            allowed,
            None if found is None else found[0],
            0 if found is None else found[1],
            tried,
            everywhere,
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


def requirements(
    log: ConditionLog, sometimes_absent: Callable[[Term], bool], types: TypeSystem | None = None
) -> tuple[AtomicTest, ...]:
    """docs/conditions.md#what-an-action-requires: the tests that held in the pre-state of every used occurrence.

    Only ``F = V`` (a discrete subject with a single value throughout),
    ``present(F)`` (a feature that ``sometimes_absent`` says was missing from
    some snapshot the learner used: a pre- or post-state of any action), proved condition relations ``R(F)``
    and ``param(I) \\= param(J)`` (:func:`distinct_params`; ``types``: the BK's, for which types may
    name one object).
    """
    if log.n == 0:
        return ()
    found: list[AtomicTest] = []
    evidence = Evidence(log)
    for subject, column in log.columns.items():
        table = log.tables[subject]
        if closed_subject(log, subject):  # absent reads as 0, and is never "absent"
            if ABSENT in column:
                if evidence.undefined(subject, column):
                    continue
                values, zero = closed_values(table)
                table = list(dict.fromkeys(values[zero if j == ABSENT else j] for j in sorted(set(column))))
            if len(table) == 1:
                found.append(AtomicTest.of(Struct("=", (subject, table[0].term))))
            continue
        if ABSENT in column:
            continue
        if len(table) == 1 and is_discrete(table):
            found.append(AtomicTest.of(Struct("=", (subject, table[0].term))))
        if not is_param(subject) and sometimes_absent(subject):
            found.append(AtomicTest.of(Struct("present", (subject,))))
    for (key, subject), raw in log.proved.items():
        if all(raw):
            found.append(AtomicTest.of(Struct(key[0], (subject,))))
    found.extend(distinct_params(log, types))
    unique = {t.text: t for t in found}
    return tuple(unique[k] for k in sorted(unique))

