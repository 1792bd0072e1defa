"""``evolt learn``: the whole method, from log files to a theory.

This module is the driver.  It reads the background knowledge and the logs,
pairs actions with their states (docs/logs.md#how-an-action-is-paired-with-its-states, :mod:`~evolt_cli.pipeline.occurrences`),
and hands the paired items to the one per-occurrence fold,
:func:`~evolt_cli.pipeline.fold.fold_items` (docs/refinement.md#the-steps-of-learning, steps 1-4), in one of three
ways that give the same theory:

* in memory (:func:`learn_log`);
* streaming, for logs too large to hold (:func:`_learn_streaming`);
* ``--jobs N`` and ``--dask``: workers read and fold shares of the episodes
  themselves, each from an empty state, all at once
  (:mod:`~evolt_cli.run.shares`), and the partial folds are merged into
  the sequential one (:mod:`~evolt_cli.pipeline.merge`; a second round asks
  a share about the hypotheses only it can tell).  When the files cannot be
  cut or a share has an error, :func:`_learn_jobs` does the same with the
  whole log read here; with ``--min-support`` below 1, which does not merge,
  it folds in order with the workers' proofs at hand.

A run pauses the cyclic garbage collector (:func:`~evolt_cli.pipeline.settings.paused_gc`).

At the end every action's folded state becomes an
:class:`~evolt_cli.theory.ActionTheory` (:func:`action_theory`):
candidates printed with their BK heads, one per printed text.  Occurrences are
processed in a canonical order and the theory is sorted when written, so the
result never depends on the order in which files were given.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Protocol, Sequence

from .. import defaults as D
from ..knowledge.bk import BackgroundKnowledge, Relation, load_bk
from ..logs.read import FeatureCache, Log, log_bytes, read_logs
from ..logs.stream import STREAM_ABOVE_BYTES, KeysChanged, NotStreamable, merged_facts, peek, snapshot_check, survey
from ..errors import EvoltError
from ..pipeline.conditions import (
    Condition,
    condition_relations,
    conditions,
    requirements,
    sometimes_absent,
)
from ..pipeline.failures import merged_warnings
from ..pipeline.region import Region, action_region, metric_names
from ..pipeline.fold import ActionFold, Observer, change_totals, fold_items
from ..pipeline.everywhere import everywhere_prover, explainer, facts_of
from ..pipeline.merge import finish_merge, mergeable, plan_merge
from ..pipeline.hypotheses import Hypothesis, Prover
from ..pipeline.occurrences import pair_actions, pair_stream
from ..syntax.terms import Atom, Struct, Term, Var, variable_names
from ..theory import ActionTheory, Candidate, Theory, candidate_text, canonical_constant, feature_text
from ..sld.tolerance import Tolerance
from ..run.pool import run_parallel, run_rounds, split_evenly
from ..pipeline.settings import LearnOptions, make_condition_prover, make_prover, paused_gc, settings
from ..run.shares import ShareRunner, fold_share, learn_shares, refold_share

REFINE_MODES = D.REFINE_MODES


class Progress(Protocol):
    """What ``learn`` reports while it works (the CLI shows it as a bar)."""

    def stage(self, description: str, total: int | None) -> None: ...

    def advance(self, n: int) -> None: ...


@dataclass(frozen=True)
class ActionSummary:
    name: str
    seen: int
    used: int
    skipped: int
    changed: int  # features in action_changes
    candidates: int  # surviving candidates
    skip_reasons: tuple[tuple[str, int], ...] = ()  # (reason, count), reasons in SKIP_REASONS order


class LearnWarning(EvoltError):
    """Something the theory is silent about that the user should know (printed as a warning)."""

    kind = "warning"


SKIP_REASONS = {
    "no pre-state": "no pre-state",
    "no post-state": "no post-state",
    "shares its states with another action": "shares its states",
}
"""Why an occurrence was skipped (docs/logs.md#how-an-action-is-paired-with-its-states), and the short name the messages use."""


def skip_reasons(run: ActionFold) -> tuple[tuple[str, int], ...]:
    return tuple((SKIP_REASONS.get(r, r), run.skipped[r]) for r in SKIP_REASONS if run.skipped[r]) + tuple(
        (r, n) for r, n in sorted(run.skipped.items()) if r not in SKIP_REASONS and n
    )


_PAIRING_HINT = ("log a snapshot at or before each action and one after it, in the same episode (the actions' file "
                 "needs the states' episode(Id). markers), with no other action in between; evolt check says more")


_NO_STATE = {"no pre-state", "no post-state"}


def nothing_usable(runs: dict[str, ActionFold]) -> LearnWarning:
    """One warning, not one per action, when no action could be paired with states (an empty states file)."""
    seen = sum(run.seen for run in runs.values())
    totals: dict[str, int] = {}
    for run in runs.values():
        for reason, n in skip_reasons(run):
            totals[reason] = totals.get(reason, 0) + n
    reasons = ", ".join(f"{r} {n}" for r, n in totals.items())
    first = min((run.first for run in runs.values() if run.first is not None),
                key=lambda p: (p.file, p.line, p.column), default=None)
    return LearnWarning(f"no action has a used occurrence: all {seen} occurrences of the {len(runs)} actions were "
                        f"skipped ({reasons}), so the theory is empty", first, hint=_PAIRING_HINT)


def learn_warnings(runs: dict[str, ActionFold], options: LearnOptions) -> list[LearnWarning]:
    """Warnings about the input as learned: unusable actions, sometimes-effects (issue 14).

    With ``--conditions`` the sometimes-effects are not warned about: the
    conditions step explains them, or a note names those it cannot.
    """
    out: list[LearnWarning] = []
    if not runs:
        out.append(LearnWarning("the logs have no actions: the theory is empty",
                                hint="an action is a fact action(Name, Time, [Params]) between two state snapshots"))
    if len(runs) > 1 and all(run.state.used == 0 and set(run.skipped) <= _NO_STATE for run in runs.values()):
        out.append(nothing_usable(runs))  # no action ever paired with states: one warning, not one per action
        return out
    for name in sorted(runs):
        run = runs[name]
        if run.state.used == 0:
            reasons = ", ".join(f"{r} {n}" for r, n in skip_reasons(run))
            out.append(LearnWarning(
                f"action {name} has no used occurrence: {run.seen} seen, all skipped ({reasons})",
                run.first,
                hint=_PAIRING_HINT,
            ))
        elif options.refine == "intersect" and not options.conditions:
            used = run.state.used
            for f, n in sorted(run.state.changed.items(), key=lambda item: feature_text(item[0])):
                if 0 < n < used:
                    out.append(LearnWarning(
                        f"action {name}: {feature_text(f)} changed in {n} of {used} used occurrences, so it is in "
                        "neither action_changes nor action_preserves and none of its candidates survives",
                        run.first,
                        hint="--refine changed refines it over the occurrences in which it changed; "
                        "--conditions learns when it changes",
                    ))
    return out


@dataclass
class LearnResult:
    theory: Theory
    summary: tuple[ActionSummary, ...]
    inferred_keys: tuple[str, ...]
    notes: list[str] = field(default_factory=list)
    warnings: list[EvoltError] = field(default_factory=list)


def _advance(progress: "Progress | None"):
    return None if progress is None else progress.advance


def learn_log(
    log: Log,
    bk: BackgroundKnowledge,
    options: LearnOptions,
    progress: "Progress | None" = None,
    prover: Prover | None = None,
    observer: Observer | None = None,
) -> tuple[dict[str, ActionFold], Prover]:
    """Learn from a log held in memory: pair (docs/logs.md#how-an-action-is-paired-with-its-states), then fold (docs/refinement.md#the-steps-of-learning)."""
    prover = prover or make_prover(bk, options)
    fold = settings(options)
    totals = change_totals(pair_actions(log), log.features, fold) if fold.needs_totals else None
    cond = make_condition_prover(bk, prover, options)
    runs = fold_items(
        pair_actions(log), log.features, prover, fold, totals, observer, _advance(progress), conditions=cond
    )
    return runs, prover


# -- --jobs: workers prove, the parent folds --------------------------------------


def episodes_of(log: Log) -> list[str]:
    """Every episode, with or without snapshots, in the order the pairing visits them."""
    seen = dict.fromkeys(a.episode for a in log.actions)
    seen.update(dict.fromkeys(e for e in log.snapshots if e not in seen))
    return list(seen)


def sub_log(log: Log, episodes: tuple[str, ...]) -> Log:
    wanted = set(episodes)
    return Log(
        {e: log.snapshots[e] for e in episodes if e in log.snapshots},
        [a for a in log.actions if a.episode in wanted],
        log.keys,
        log.inferred_keys,
        log.files,
    )


def _learn_jobs(log: Log, bk: BackgroundKnowledge, options: LearnOptions, jobs: int, progress):
    """``--jobs N`` on a log read here: its episodes in ``N`` consecutive shares, one forked worker each.

    With ``P = 1`` every worker folds its share from an empty state and the
    partial folds are merged (:mod:`~evolt_cli.pipeline.merge`), as for the
    shares the workers read themselves.  With ``P < 1`` the fold is
    sequential: the workers fold their shares only to record their proofs,
    and the parent folds the whole log in order with those proofs at hand,
    proving itself only what no worker proved.
    """
    fold = settings(options)
    shares = split_evenly(episodes_of(log), jobs)
    if mergeable(fold):
        planned = []

        def start(share: tuple[int, tuple[str, ...]]):
            part = sub_log(log, share[1])
            return (share[0], part), fold_share(part, bk, options, share[0])

        def finish(kept, request):
            (index, part), _ = kept
            return refold_share(part, bk, options, index, request)

        def plan(reports):
            planned.append(plan_merge([r[0] for r in reports], fold))
            return planned[0].requests

        reports, answers = run_rounds(start, lambda kept: kept[1], finish, list(enumerate(shares)), plan)
        assert answers is not None
        runs = finish_merge(planned[0], [a[0] for a in answers], bk.types)
        warnings = merged_warnings(planned[0], [r[1] for r in reports] + [a[1] for a in answers])
        if progress is not None:
            progress.advance(sum(run.seen for run in runs.values()))
        return runs, warnings
    totals = change_totals(pair_actions(log), log.features, fold) if fold.needs_totals else None

    def record(episodes: tuple[str, ...]):
        part = sub_log(log, episodes)
        prover = make_prover(bk, options)
        prover.record = {}
        fold_items(pair_actions(part), part.features, prover, fold, totals)
        return prover.record

    prover = make_prover(bk, options)
    prover.table = {}
    for recorded in run_parallel(record, shares):
        prover.table.update(recorded)
    cond = make_condition_prover(bk, prover, options)
    runs = fold_items(pair_actions(log), log.features, prover, fold, totals, None, _advance(progress), conditions=cond)
    return runs, list(prover.engine.warnings)


# -- from folded state to the theory ----------------------------------------------


def candidate_head(relation: Relation, param: int, param_types: Sequence[str]) -> Term:
    """The relation's first head, the parameter slot replaced by ``Pi:ti``.

    For an action with parameters, a head variable named like some ``Pi`` is
    renamed (binary candidates too), to a name fresh among the head's
    variables and all the ``Pi``: appending ``_`` until it is.
    """
    head = relation.clauses[0].head
    assert isinstance(head, Struct)
    if not param_types:
        return head
    reserved = {f"P{i}" for i in range(1, len(param_types) + 1)}
    taken = variable_names(head) | reserved
    renames: dict[str, str] = {}
    for name in sorted(variable_names(head) & reserved):
        new = name + "_"
        while new in taken:
            new += "_"
        taken.add(new)
        renames[name] = new
    renamed = _rename_vars(head, renames) if renames else head
    assert isinstance(renamed, Struct)
    if param == 0:
        return renamed
    slot = Struct(":", (Var(f"P{param}"), Atom(param_types[param - 1])))
    args = list(renamed.args)
    args[1] = slot
    return Struct(head.name, tuple(args))


def _rename_vars(term: Term, renames: dict[str, str]) -> Term:
    if isinstance(term, Var):
        new = renames.get(term.name)
        return term if new is None else Var(new, term.serial)
    if isinstance(term, Struct):
        return Struct(term.name, tuple(_rename_vars(a, renames) for a in term.args))
    return term


def candidates_of(
    hyps: Iterable[Hypothesis], bk: BackgroundKnowledge, params: Sequence[str], tol: Tolerance
) -> dict[Term, list[Candidate]]:
    """Printed candidates per feature, one per printed text (docs/background-knowledge.md#theory-constants: those are one)."""
    out: dict[Term, dict[str, Candidate]] = {}
    for h in sorted(hyps, key=repr):
        head = candidate_head(bk.candidates[h.relation], h.param, params)
        shown = Candidate(head, tuple((n, canonical_constant(v, tol.atol, tol.rtol)) for n, v in h.constants))
        out.setdefault(h.feature, {}).setdefault(candidate_text(shown), Candidate(head, h.constants))
    return {f: list(c.values()) for f, c in out.items()}


def conditions_of(
    runs: Mapping[str, ActionFold], options: LearnOptions, bk: BackgroundKnowledge | None = None
) -> dict[str, dict[Term, Condition]]:
    """The conditions step (docs/conditions.md#the-condition-of-a-sometimes-effect) for every action: its sometimes-effects' searches.

    With ``bk`` and ``--refine intersect``, a sometimes-effect whose candidates
    also hold where it had no effect needs no condition (docs/conditions.md#set-effects).
    """
    if not options.conditions:
        return {}
    prover = everywhere_prover(bk, options)
    out = {}
    for name, run in runs.items():
        if run.conditions is not None:
            out[name] = conditions(
                run.conditions, run.conditions.effects, options.max_tests, options.min_support, options.tol,
                None if prover is None else explainer(run, prover),
            )
    return out


def condition_notes(found: Mapping[str, Mapping[Term, Condition]], options: LearnOptions) -> list[str]:
    """One note per sometimes-effect that no condition separates."""
    notes = []
    for name in sorted(found):
        for f, c in sorted(found[name].items(), key=lambda item: feature_text(item[0])):
            if c.tests is None and not c.everywhere:
                notes.append(
                    f"{name}: {feature_text(f)} had an effect in {c.positives} of {c.positives + c.negatives} "
                    f"used occurrences and no conjunction of at most {options.max_tests} tests separates them; "
                    "it is refined as without --conditions"
                )
    return notes


def numeric_region(run: ActionFold, bk: BackgroundKnowledge, options: LearnOptions, survivors) -> Region | None:
    """The safe numeric region of an action with ``--conditions`` (docs/conditions.md#the-safe-numeric-region), or None."""
    if not options.conditions or run.conditions is None or not run.conditions.n:
        return None
    return action_region(run.conditions, survivors, metric_names(bk.predicates), options.precondition_degree)


def region_note(name: str, region: Region) -> str | None:
    """The note for an action whose region is a simplex of observed points instead of the hull."""
    if region.fallback is None:
        return None
    return (
        f"{name}: its numeric region is a simplex of {region.dimension + 1} observed points, inside their hull, "
        f"not the hull itself ({region.fallback}); some observed pre-states fall outside it"
    )


def action_theory(
    name: str,
    run: ActionFold,
    bk: BackgroundKnowledge,
    options: LearnOptions,
    found: Mapping[Term, Condition] | None = None,
    absent=None,
    notes: list[str] | None = None,
) -> ActionTheory:
    found = found or {}
    when = tuple((f, tuple(t.term for t in c.tests)) for f, c in found.items() if c.tests is not None)
    facts = facts_of(run, options, found)
    relations = candidates_of(facts.survivors, bk, run.params, options.tol)
    requires: tuple = ()
    if options.conditions and run.conditions is not None and absent is not None:
        requires = tuple(t.term for t in requirements(run.conditions, absent, bk.types))
        region = numeric_region(run, bk, options, facts.survivors)
        if region is not None:
            requires += region.tests
            note = region_note(name, region)
            if note is not None and notes is not None:
                notes.append(note)
    return ActionTheory(
        name=name,
        params=run.params,
        relations=tuple((f, tuple(c)) for f, c in relations.items()),
        used=run.state.used,
        seen=run.seen,
        preserves=facts.preserves,
        changes=facts.changes,
        adds=facts.adds,
        deletes=facts.deletes,
        support=facts.support,
        when=when,
        requires=requires,
    )


def theory_of(
    runs: Mapping[str, ActionFold], bk: BackgroundKnowledge, options: LearnOptions, files: Sequence[str]
) -> tuple[Theory, list[str]]:
    """The theory of folded states (the conditions step included), and the notes it makes."""
    found = conditions_of(runs, options, bk)
    absent = sometimes_absent(r.conditions for r in runs.values() if r.conditions is not None)
    notes: list[str] = []
    actions = tuple(
        action_theory(name, runs[name], bk, options, found.get(name), absent, notes) for name in sorted(runs)
    )
    theory = Theory(
        actions=actions,
        inputs=tuple(sorted(files)),
        bk=tuple(bk.files),
        refine=options.refine,
        atol=options.atol,
        rtol=options.rtol,
        min_support=options.min_support,
        max_steps=options.max_steps,
        max_tests=options.max_tests if options.conditions else None,
        precondition_degree=options.precondition_degree if options.conditions and options.precondition_degree != 1 else None,
        lift=options.lift,
    )
    return theory, condition_notes(found, options) + notes


def _learn_streaming(files: Sequence[str], bk: BackgroundKnowledge, options: LearnOptions, progress):
    """Learn while reading, holding only a window of the log (stream.py)."""
    declared = {k: v[0] for k, v in bk.keys.items()}
    watch = peek(files, bk.types, declared)
    try:
        return _stream_once(files, bk, options, progress, watch)
    except KeysChanged:
        return _stream_once(files, bk, options, progress, survey(files, bk.types, declared))


def _stream_once(files, bk, options, progress, watch):
    watch.strict = True
    fold = settings(options)

    def items(tell=None):
        return pair_stream(merged_facts(files, bk.types, watch, tell), snapshot_check(watch.keys))

    totals = change_totals(items(), FeatureCache(watch.keys), fold) if fold.needs_totals else None
    prover = make_prover(bk, options)
    cond = make_condition_prover(bk, prover, options)
    # the bar counts the bytes the learning pass has read (the fold keeps up with the reading)
    runs = fold_items(items(_advance(progress)), FeatureCache(watch.keys), prover, fold, totals, None, None, conditions=cond)
    return runs, list(prover.engine.warnings), tuple(sorted(watch.inferred))


def prepare(files: Sequence[str], bk_files: Sequence[str], use_std: bool) -> tuple[BackgroundKnowledge, Log]:
    """Load the background knowledge, then the logs validated against its types."""
    bk = load_bk(list(bk_files), use_std=use_std)
    log = read_logs(files, bk.types, {k: v[0] for k, v in bk.keys.items()})
    return bk, log


def learn(
    files: Iterable[str],
    bk_files: Sequence[str] = (),
    use_std: bool = True,
    options: LearnOptions = LearnOptions(),
    progress: "Progress | None" = None,
    jobs: int = 1,
    stream: bool | None = None,
    runner: ShareRunner | None = None,
) -> LearnResult:
    """Read, learn and build the theory; raises :class:`EvoltError` on bad input.

    ``stream``: True streams the logs with bounded memory (falling back to
    memory, with a note, when they are not sorted by time), False never
    streams, None (the default) streams logs larger than
    :data:`~evolt_cli.logs.stream.STREAM_ABOVE_BYTES`.
    """
    with paused_gc():
        return _learn(tuple(files), bk_files, use_std, options, progress, jobs, stream, runner)


def _learn(files, bk_files, use_std, options, progress, jobs, stream, runner) -> LearnResult:
    bk = load_bk(list(bk_files), use_std=use_std)
    if options.conditions:
        condition_relations(bk)  # an undeclared head type is bad input: say so before reading the logs
    notes = list(bk.notes)
    streamed = None
    if jobs > 1 or runner is not None:
        if progress is not None:
            progress.stage("learning (workers read their shares)", None)
        streamed = learn_shares(files, bk, bk_files, use_std, options, max(jobs, 2), runner)
        if streamed is not None and progress is not None:
            progress.advance(sum(run.seen for run in streamed[0].values()))
    elif jobs == 1 and (stream or (stream is None and log_bytes(files) > STREAM_ABOVE_BYTES)):
        try:
            if progress is not None:
                progress.stage("learning (streaming)", log_bytes(files) or None)  # bytes read
            streamed = _learn_streaming(files, bk, options, progress)
        except NotStreamable as why:
            notes.append(f"learned in memory, not streaming: {why}")
    if streamed is not None:
        runs, warnings, inferred = streamed
    else:
        if progress is not None:
            progress.stage("reading logs", log_bytes(files) or None)  # bytes: a percentage from the start
        log = read_logs(files, bk.types, {k: v[0] for k, v in bk.keys.items()}, _advance(progress))
        inferred = log.inferred_keys
        if progress is not None:
            progress.stage("learning", len(log.actions))
        runs, warnings = _fold_log(log, bk, options, jobs, progress)
    return _result(runs, warnings, inferred, bk, options, files, notes)


def learn_from_log(
    log: Log,
    bk: BackgroundKnowledge,
    options: LearnOptions = LearnOptions(),
    progress: "Progress | None" = None,
    jobs: int = 1,
) -> LearnResult:
    """Learn from a log already read (:func:`~evolt_cli.logs.read.read_logs`, or records built in memory).

    The theory's header names ``log.files`` as its inputs; ``jobs > 1`` folds
    the episodes in worker processes, as ``--jobs`` does for a log read here.
    """
    with paused_gc():
        if options.conditions:
            condition_relations(bk)
        if progress is not None:
            progress.stage("learning", len(log.actions))
        runs, warnings = _fold_log(log, bk, options, jobs, progress)
        return _result(runs, warnings, log.inferred_keys, bk, options, log.files, list(bk.notes))


def _fold_log(log: Log, bk: BackgroundKnowledge, options: LearnOptions, jobs: int, progress):
    if jobs > 1 and len(episodes_of(log)) > 1:
        return _learn_jobs(log, bk, options, jobs, progress)
    runs, prover = learn_log(log, bk, options, progress)
    return runs, list(prover.engine.warnings)


def _result(runs, warnings, inferred, bk, options, files, notes) -> LearnResult:
    theory, more = theory_of(runs, bk, options, files)
    notes += more
    actions = theory.actions
    summary = tuple(
        ActionSummary(
            a.name,
            a.seen,
            a.used,
            sum(runs[a.name].skipped.values()),
            len(a.changes),
            sum(len(c) for _, c in a.relations),
            skip_reasons(runs[a.name]),
        )
        for a in actions
    )
    return LearnResult(theory, summary, inferred, notes, warnings + learn_warnings(runs, options))
