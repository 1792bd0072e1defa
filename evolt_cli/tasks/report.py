"""``evolt report``: everything the HTML page shows, gathered in one pass over the logs.

The page (:mod:`evolt_cli.reports.html`) shows a theory file against logs:
what the theory claims, what ``evolt test`` says of the logs, what the
learner makes of them, and pictures of both.  :func:`build_report` computes
it all; rendering is not its business.

The algorithm::

    theory  = read THEORY; options = its header (refine, tolerances, conditions, lift)
    bk, log = the background knowledge, the logs (once, in memory)
    none of the theory's actions in the logs -> bad input, located at the first action fact
    test    = check_theory(THEORY, log)              # the verdict of `evolt test`, same code; on logs
                                                     # of many actions in a forked process, meanwhile:
    runs    = the learner's fold (fold_items, as `learn` folds) over the log, with an observer:
                per action, after each occurrence, the candidates in the pool per feature
                (the evolution, kept as the points where a count changes), and for every
                k-th used occurrence (k = ceil(n / max_points)) its transitions and context
    learned = theory_of(runs)                        # what `learn --like THEORY` writes
    the occurrences the test refuted and k did not pick: paired again, their transitions made
    per sampled occurrence and numeric feature of the theory:
        logged = the post-value; per candidate: predicted = predict(candidate)   (tasks.predict)

A feature is *numeric* when its logged values are numbers or lists of
numbers (positions); each component is a point.  With ``--conditions`` in the
theory's header, the conditions step's search (every test tried, its counts
in positives and negatives) comes with the learned runs.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import pickle
from collections import Counter
from dataclasses import dataclass, field, replace
from typing import Sequence

from .. import defaults as D
from ..errors import DataError, UsageError
from ..knowledge.bk import BackgroundKnowledge, load_bk
from ..logs.read import Log, read_logs
from ..pipeline.conditions import Condition
from ..knowledge.engine import Context, Engine
from ..pipeline.effects import effects
from ..pipeline.fold import ActionFold, Step, change_totals, fold_items, occurrence_features
from ..pipeline.occurrences import Occurrence, pair_actions
from ..pipeline.transitions import Transition, transitions
from ..collector import paused_gc
from ..pipeline.settings import LearnOptions, make_condition_prover, make_prover, settings
from ..sld.constants import grounded
from ..syntax.printer import term_to_text
from ..syntax.terms import Struct, Term
from ..theory import ActionTheory, Candidate, Theory, candidate_text, feature_text, read_theory_file
from .theorybuild import conditions_of, theory_of
from .predict import Predictor, numbers
from .claims import Checker
from .tester import ActionReport, TheoryTestOptions, TheoryTestReport, action_claims, check_theory

MAX_POINTS = D.REPORT_MAX_POINTS
"""Occurrences plotted per numeric effect at most (refuted ones are always plotted)."""

DEFAULT_LIMIT = D.REPORT_LIMIT
"""Refutations kept per action (the counts are complete)."""


@dataclass(frozen=True)
class Point:
    """One plotted occurrence of a numeric effect."""

    index: int  # the occurrence's number among its action's, in log order (from 1)
    where: str  # file:line:col of the action fact
    episode: str
    time: int | float
    logged: tuple[float, ...]
    predicted: tuple[tuple[float, ...] | None, ...]  # per candidate of the effect
    refuted: str | None  # the page anchor of the test's refutation of this occurrence and feature, if any


@dataclass
class NumericEffect:
    feature: str
    components: int
    candidates: tuple[str, ...]
    labels: tuple[str, ...]  # short names for legends: relation and constants
    points: list[Point] = field(default_factory=list)
    occurrences: int = 0  # occurrences in which the feature changed (all, sampled or not)
    stride: int = 1


@dataclass
class Evolution:
    """Candidates in the pool per feature, against the action's occurrences folded."""

    steps: int = 0  # occurrences folded (used and skipped)
    series: dict[str, list[tuple[int, int]]] = field(default_factory=dict)  # feature -> (after k, count) change points


@dataclass
class ActionPage:
    name: str
    theory: ActionTheory
    test: ActionReport
    learned: ActionTheory | None
    numeric: list[NumericEffect]
    evolution: Evolution
    conditions: tuple[Condition, ...]


@dataclass
class Report:
    theory_file: str
    theory: Theory
    test: TheoryTestReport
    learned: Theory
    actions: list[ActionPage]
    max_points: int
    features: tuple[str, ...] = ()  # the --feature filter ('' = all)
    notes: list[str] = field(default_factory=list)


def options_of(theory: Theory) -> LearnOptions:
    """The learner's options as the theory's header records them (what ``--like THEORY`` reads)."""
    return LearnOptions(
        refine=theory.refine,
        min_support=theory.min_support,
        atol=theory.atol,
        rtol=theory.rtol,
        max_steps=theory.max_steps,
        conditions=theory.max_tests is not None,
        max_tests=theory.max_tests if theory.max_tests is not None else LearnOptions().max_tests,
        lift=theory.lift,
    )


class _Recorder:
    """The observer of one action: evolution and sampled transitions."""

    def __init__(self, run_of, name: str, stride: int, numeric: dict[Term, NumericEffect], hyps) -> None:
        self.run_of, self.name, self.stride = run_of, name, stride
        self.numeric, self.hyps = numeric, hyps
        self.evolution = Evolution()
        self.last: dict[Term, int] = {}
        self.series: dict[Term, list[tuple[int, int]]] = {}  # by feature term; texts at the end
        self.samples: list[tuple[int, Occurrence, tuple[Transition, ...], Context]] = []
        self.used = 0

    def __call__(self, step: Step) -> None:
        ev = self.evolution
        ev.steps += 1
        pool = self.run_of(self.name).state.pool
        counts = {f: sum(map(len, slots.values())) for f, slots in pool.items()}
        if counts != self.last:
            for f in self.last.keys() | counts.keys():
                n = counts.get(f, 0)
                if self.last.get(f, 0) != n:
                    self.series.setdefault(f, [(0, 0)]).append((ev.steps, n))
            self.last = counts
        if not isinstance(step.item, Occurrence):
            return
        self.used += 1
        changed = {t.feature for t in step.trans}
        for f, effect in self.numeric.items():
            if f in changed:
                effect.occurrences += 1
        if (self.used - 1) % self.stride == 0:
            self.samples.append((ev.steps, step.item, step.trans, step.ctx))


def _points(numeric, hyps, samples, predictor: Predictor, bk) -> None:
    """Logged and predicted values of the sampled occurrences (module docs)."""
    for k, occ, trans, ctx in samples:
        act = occ.action
        by_slot = {(t.feature, t.param): t for t in trans}
        for f, effect in numeric.items():
            any_t = next((t for t in trans if t.feature == f), None)
            if any_t is None:
                continue
            logged = numbers(any_t.after.term)
            if logged is None or any_t.after.type == "bool":  # two values: a plot would say nothing
                continue
            predicted = []
            for h in hyps[f]:
                t = by_slot.get((f, h.param))
                value = None
                if t is not None:
                    constants = dict(grounded(h.constants, ctx.params))
                    term = predictor.predict(bk.candidates[h.relation], t.args[:-1], t.after.type, ctx, constants)
                    value = numbers(term)
                    if value is not None and len(value) != len(logged):
                        value = None
                predicted.append(value)
            where = str(act.pos) if act.pos else "?"
            effect.points.append(Point(k, where, act.episode, act.time, logged, tuple(predicted), None))


def _refuted_samples(log, wanted: dict[str, set], fold) -> dict[str, list]:
    """The occurrences the test refuted, as samples (index, occurrence, transitions, context)."""
    out: dict[str, list] = {name: [] for name in wanted}
    index: Counter = Counter()
    for item in pair_actions(log):
        act = item.action
        index[act.name] += 1
        keys = wanted.get(act.name)
        if not keys or (act.episode, act.time) not in keys or not isinstance(item, Occurrence):
            continue
        pre, post, plain_pre, plain_post = occurrence_features(item, log.features, fold)
        trans = transitions(effects(pre, post, fold.tol), pre, post, act.params)
        out[act.name].append((index[act.name], item, trans, Context(plain_pre, plain_post, act.params)))
    return out


def narrowed_items(test: ActionReport) -> list:
    """The test's narrowed candidates ((feature, candidate) -> [occurrences, first failure]), in the page's order."""
    narrowed = getattr(test, "narrowed", None) or {}
    return sorted(narrowed.items(), key=lambda kv: (feature_text(kv[0][0]), str(kv[0][1])))


def _label(candidate: Candidate) -> str:
    head = candidate.head
    name = head.name if isinstance(head, Struct) else term_to_text(head)
    constants = ", ".join(f"{n} = {v}" for n, v in candidate.constants if isinstance(v, (int, float)))
    return f"{name} ({constants})" if constants else name


def _check_filters(theory: Theory, actions: Sequence[str], features: Sequence[str]) -> None:
    names = [a.name for a in theory.actions]
    for a in actions:
        if a not in names:
            raise UsageError(f"--action {a}: the theory has no action {a}", hint="its actions: " + (", ".join(names) or "none"))
    known = sorted({feature_text(f) for a in theory.actions if not actions or a.name in actions
                    for f in (*a.changes, *a.preserves, *a.adds, *a.deletes, *(f for f, _ in a.relations))})
    for f in features:
        if f not in known:
            raise UsageError(f"--feature {f}: no such feature in the theory" + (" for these actions" if actions else ""),
                             hint="its features: " + (", ".join(known) or "none"))


PARALLEL_ABOVE = 20_000
"""Actions in the logs above which the test runs in a forked process beside the fold (the same result, sooner)."""


class _Background:
    """A function run in a forked child process; :meth:`result` waits for what it returned, or raises what it raised."""

    def __init__(self, work) -> None:
        ctx = multiprocessing.get_context("fork")
        self._receive, send = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_child, args=(work, send), daemon=True)
        self._proc.start()
        send.close()

    def result(self):
        try:
            kind, value = self._receive.recv()
        except EOFError:
            raise RuntimeError("the test process ended without an answer") from None
        self._proc.join()
        if kind == "error":
            raise value
        return value

    def stop(self) -> None:
        if self._proc.is_alive():
            self._proc.terminate()
        self._proc.join()
        self._receive.close()


def _child(work, conn) -> None:
    try:
        answer = ("ok", work())
    except BaseException as exc:  # reported by the parent
        try:
            pickle.dumps(exc)
        except Exception:
            exc = RuntimeError(f"{type(exc).__name__}: {exc}")
        answer = ("error", exc)
    conn.send(answer)
    conn.close()
    os._exit(0)


def build_report(
    theory_file: str,
    files: Sequence[str],
    bk_files: Sequence[str] = (),
    use_std: bool = True,
    actions: Sequence[str] = (),
    features: Sequence[str] = (),
    max_points: int = MAX_POINTS,
    limit: int = DEFAULT_LIMIT,
    loaded: "tuple[Theory | None, BackgroundKnowledge | None, Log | None]" = (None, None, None),
    parallel_above: int | None = None,
) -> Report:
    """Everything the report page shows (module docs); raises :class:`EvoltError` on bad input.

    ``loaded``: the theory, the background knowledge and the log already in
    memory (the public API's callers); each one given is not read again, and
    ``theory_file`` / ``files`` only name them.  ``parallel_above``: actions
    in the log above which the test runs in a forked process beside the fold
    (default :data:`PARALLEL_ABOVE`; the result is the same either way).
    """
    with paused_gc():
        return _build(str(theory_file), tuple(files), tuple(bk_files), use_std, tuple(actions), tuple(features),
                      max_points, limit, loaded, PARALLEL_ABOVE if parallel_above is None else parallel_above)


def _build(theory_file, files, bk_files, use_std, actions, features, max_points, limit, loaded, parallel_above):
    theory = loaded[0] or read_theory_file(theory_file)
    _check_filters(theory, actions, features)
    options = options_of(theory)
    bk = loaded[1] or load_bk(list(bk_files), use_std=use_std)
    log = loaded[2] or read_logs(files, bk.types, {k: v[0] for k, v in bk.keys.items()})
    names = {a.name for a in theory.actions}
    seen = Counter(a.name for a in log.actions)
    if not names & set(seen):
        first = log.actions[0].pos if log.actions else None
        raise DataError(
            "none of the theory's actions (" + (", ".join(sorted(names)) or "none") + ") occurs in the logs; "
            "they hold: " + (", ".join(sorted(seen)) or "no action at all"),
            first,
            "give the logs the theory is about, or a theory learned from these logs",
        )
    shown = [a for a in theory.actions if not actions or a.name in actions]
    claims = action_claims(theory, bk, Checker(bk, options.tol, options.max_steps, options.lift), theory_file)

    def test_part():
        return check_theory(theory_file, files, options=TheoryTestOptions(limit=limit), stream=False,
                            loaded=(theory, bk, log))

    background = _Background(test_part) if len(log.actions) > parallel_above else None
    try:
        folded = _fold_part(theory, log, bk, options, files, shown, claims, features, max_points, seen)
        test = background.result() if background is not None else test_part()
    finally:
        if background is not None:
            background.stop()
    learned, notes, found, parts = folded
    tests = {a.name: a for a in test.actions}
    fold = settings(options)
    refuted: dict[str, dict] = {}
    for a in shown:
        mine = refuted[a.name] = {}
        for i, fail in enumerate(tests[a.name].failures):
            r = fail.refutation
            if r.feature is not None and r.claim == "relation":
                mine.setdefault((fail.episode, fail.time, feature_text(r.feature)), f"fail-{a.name}-{i}")
        for j, ((f, _), (_, first)) in enumerate(narrowed_items(tests[a.name])):
            mine.setdefault((first.episode, first.time, feature_text(f)), f"narrowed-{a.name}-{j}")
    wanted = {}
    for a in shown:
        numeric = parts[a.name][0]
        have = {(p.episode, p.time) for e in numeric.values() for p in e.points}
        wanted[a.name] = {(e, t) for e, t, f in refuted[a.name] if (e, t) not in have}
    extra = _refuted_samples(log, wanted, fold) if any(wanted.values()) else {}
    learned_by_name = {a.name: a for a in learned.actions}
    predictor = Predictor(Engine(bk, options.tol, options.max_steps))
    pages = []
    for a in shown:
        numeric, hyps, evolution = parts[a.name]
        if extra.get(a.name):
            _points(numeric, hyps, extra[a.name], predictor, bk)
            for effect in numeric.values():  # an extra occurrence is plotted where it was refuted only
                effect.points = [p for p in effect.points if (p.episode, p.time) not in wanted[a.name]
                                 or (p.episode, p.time, effect.feature) in refuted[a.name]]
        effects_ = []
        for effect in numeric.values():
            if not effect.points:
                continue
            marks = refuted[a.name]
            effect.points = sorted(
                (replace(p, refuted=marks.get((p.episode, p.time, effect.feature))) for p in effect.points),
                key=lambda p: p.index,
            )
            effect.components = len(effect.points[0].logged)
            effects_.append(effect)
        conditions = tuple(
            c for f, c in sorted(found.get(a.name, {}).items(), key=lambda item: feature_text(item[0]))
            if not features or feature_text(f) in features
        )
        pages.append(ActionPage(a.name, a, tests[a.name], learned_by_name.get(a.name), effects_, evolution, conditions))
    return Report(theory_file, theory, test, learned, pages, max_points, features, list(test.notes) + notes)


def _fold_part(theory, log, bk, options, files, shown, claims, features, max_points, seen):
    """The learner's fold with the recorders; returns what the page needs of it (picklable)."""
    runs: dict[str, ActionFold] = {}
    recorders: dict[str, _Recorder] = {}
    for a in shown:
        numeric, hyps = {}, {}
        for f, pairs in claims[a.name].relations:
            if (features and feature_text(f) not in features) or not pairs:
                continue
            numeric[f] = NumericEffect(feature_text(f), 0, tuple(candidate_text(c) for c, _ in pairs),
                                       tuple(_label(c) for c, _ in pairs))
            hyps[f] = tuple(h for _, h in pairs)
        stride = max(1, math.ceil(seen[a.name] / max_points))
        recorders[a.name] = _Recorder(runs.__getitem__, a.name, stride, numeric, hyps)
        for effect in numeric.values():
            effect.stride = stride

    def observe(name: str, step: Step) -> None:
        rec = recorders.get(name)
        if rec is not None:
            rec(step)

    fold = settings(options)
    prover = make_prover(bk, options)
    totals = change_totals(pair_actions(log), log.features, fold) if fold.needs_totals else None
    cond = make_condition_prover(bk, prover, options)
    fold_items(pair_actions(log), log.features, prover, fold, totals, observe, runs=runs, conditions=cond)
    learned, notes = theory_of(runs, bk, options, files)
    every = conditions_of(runs, options, bk)
    found = {a.name: every.get(a.name, {}) for a in shown}
    predictor = Predictor(Engine(bk, options.tol, options.max_steps))
    parts = {}
    for a in shown:
        rec = recorders[a.name]
        _points(rec.numeric, rec.hyps, rec.samples, predictor, bk)
        series = {feature_text(f): s for f, s in rec.series.items()}
        rec.evolution.series = {f: s for f, s in series.items() if not features or f in features}
        parts[a.name] = (rec.numeric, rec.hyps, rec.evolution)
    return learned, notes, found, parts
