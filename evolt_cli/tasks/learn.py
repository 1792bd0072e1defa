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

A run pauses the cyclic garbage collector (:func:`~evolt_cli.collector.paused_gc`).

At the end every action's folded state becomes an
:class:`~evolt_cli.theory.ActionTheory` (:mod:`~evolt_cli.tasks.theorybuild`):
candidates printed with their BK heads, one per printed text.  Occurrences are
processed in a canonical order and the theory is sorted when written, so the
result never depends on the order in which files were given.

A run that learns nothing -- no action, no snapshot, or every occurrence
skipped by pairing -- raises :class:`NothingLearned` saying which
(:func:`nothing_learned`); an action without a used occurrence among others
that have some is a warning (:func:`learn_warnings`), and so is an entry
name that looks like a typo of a frequent one
(:func:`~evolt_cli.tasks.loglint.typo_warnings`, from the census of
:mod:`~evolt_cli.logs.census` that each way of reading gathers).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Mapping, Protocol, Sequence

from .. import defaults as D
from ..errors import EvoltError
from ..knowledge.bk import BackgroundKnowledge, load_bk
from ..logs.census import NameCensus, census_of
from ..logs.read import FeatureCache, Log, log_bytes, read_logs
from ..logs.stream import STREAM_ABOVE_BYTES, KeysChanged, NotStreamable, merged_facts, peek, snapshot_check, survey
from ..pipeline.conditions import condition_relations
from ..pipeline.failures import merged_warnings
from ..pipeline.fold import ActionFold, Observer, change_totals, fold_items
from ..pipeline.hypotheses import Prover
from ..pipeline.merge import finish_merge, mergeable, plan_merge
from ..pipeline.occurrences import pair_actions, pair_stream
from ..collector import paused_gc
from ..pipeline.settings import LearnOptions, make_condition_prover, make_prover, settings
from ..run.pool import run_parallel, run_rounds, split_evenly
from ..run.shares import ShareRunner, fold_share, learn_shares, refold_share
from ..syntax.terms import Pos
from ..theory import Theory, feature_text
from .loglint import typo_warnings
from .theorybuild import action_theory, candidates_of, theory_of

__all__ = [  # action_theory and candidates_of: the building of the theory (theorybuild), named here for callers
    "ActionSummary", "LearnOptions", "LearnResult", "LearnWarning", "NothingLearned", "Progress", "action_theory",
    "candidates_of", "episodes_of", "learn", "learn_from_log", "learn_log", "learn_warnings", "make_prover",
    "nothing_learned", "prepare", "skip_reasons", "sub_log", "theory_of",
]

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


class NothingLearned(EvoltError):
    """The logs gave no action a used occurrence: a theory would claim nothing (docs/commands.md, evolt learn)."""


def nothing_learned(runs: Mapping[str, ActionFold], files: Sequence[str], snapshots: int) -> NothingLearned | None:
    """The error of a run that learns nothing, saying why; None when some action has a used occurrence.

    No action at all, no snapshot at all (an empty states file), or every
    occurrence skipped by pairing: the same rule, one located error.
    """
    if any(run.state.used for run in runs.values()):
        return None
    if not runs:
        where = Pos(files[0], 0, 0) if len(files) == 1 else None  # no one file of several is to blame
        read = f" (read: {', '.join(files)})" if len(files) > 1 else ""
        return NothingLearned(f"nothing to learn: the logs have no actions{read}", where,
                              hint="an action is a fact action(Name, Time, [Params]) between two state snapshots")
    seen = sum(run.seen for run in runs.values())
    first = min((run.first for run in runs.values() if run.first is not None),
                key=lambda p: (p.file, p.line, p.column), default=None)
    counted = f"{seen} occurrence{'s' if seen != 1 else ''} of the {len(runs)} action{'s' if len(runs) != 1 else ''}"
    if not snapshots:
        return NothingLearned(f"nothing to learn: the logs hold no state snapshot, so none of the {counted} "
                              "can be used", first,
                              hint="give the states file too (state_spec/2 or state/2 facts); is it empty?")
    totals: dict[str, int] = {}
    for run in runs.values():
        for reason, n in skip_reasons(run):
            totals[reason] = totals.get(reason, 0) + n
    reasons = ", ".join(f"{r} {n}" for r, n in totals.items())
    return NothingLearned(f"nothing to learn: no action has a used occurrence (all {counted} were skipped: "
                          f"{reasons})", first, hint=_PAIRING_HINT)


def learn_warnings(runs: dict[str, ActionFold], options: LearnOptions) -> list[LearnWarning]:
    """Warnings about the input as learned: unusable actions, sometimes-effects (issue 14).

    With ``--conditions`` the sometimes-effects are not warned about: the
    conditions step explains them, or a note names those it cannot.
    """
    out: list[LearnWarning] = []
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


def _learn_streaming(files: Sequence[str], bk: BackgroundKnowledge, options: LearnOptions, progress):
    """Learn while reading, holding only a window of the log (stream.py)."""
    declared = {k: v[0] for k, v in bk.keys.items()}
    watch = peek(files, bk.types, declared)
    try:
        return _stream_once(files, bk, options, progress, watch)
    except KeysChanged:
        return _stream_once(files, bk, options, progress, survey(files, bk.types, declared))


def _counted(check, census: NameCensus):
    """``check`` of every streamed snapshot, which also counts it in ``census``."""

    def both(prev, snapshot) -> None:
        check(prev, snapshot)
        census.add(snapshot)

    return both


def _stream_once(files, bk, options, progress, watch):
    watch.strict = True
    fold = settings(options)

    census = NameCensus()

    def items(tell=None, counted=False):
        check = snapshot_check(watch.keys)
        return pair_stream(merged_facts(files, bk.types, watch, tell), _counted(check, census) if counted else check)

    totals = change_totals(items(), FeatureCache(watch.keys), fold) if fold.needs_totals else None
    prover = make_prover(bk, options)
    cond = make_condition_prover(bk, prover, options)
    # the bar counts the bytes the learning pass has read (the fold keeps up with the reading)
    runs = fold_items(items(_advance(progress), True), FeatureCache(watch.keys), prover, fold, totals, None, None,
                      conditions=cond)
    return runs, list(prover.engine.warnings), tuple(sorted(watch.inferred)), census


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
        if streamed is not None and not any(run.state.used for run in streamed[0].values()):
            streamed = None  # nothing learned: read in memory, whose positions the error then names exactly
    if streamed is None:
        if progress is not None:
            progress.stage("reading logs", log_bytes(files) or None)  # bytes: a percentage from the start
        log = read_logs(files, bk.types, {k: v[0] for k, v in bk.keys.items()}, _advance(progress))
        inferred = log.inferred_keys
        if progress is not None:
            progress.stage("learning", len(log.actions))
        runs, warnings = _fold_log(log, bk, options, jobs, progress)
        census = log_census(log)
    else:
        runs, warnings, inferred, census = streamed
    return _result(runs, warnings, inferred, bk, options, files, notes, census)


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
        return _result(runs, warnings, log.inferred_keys, bk, options, log.files, list(bk.notes), log_census(log))


def _fold_log(log: Log, bk: BackgroundKnowledge, options: LearnOptions, jobs: int, progress):
    if jobs > 1 and len(episodes_of(log)) > 1:
        return _learn_jobs(log, bk, options, jobs, progress)
    runs, prover = learn_log(log, bk, options, progress)
    return runs, list(prover.engine.warnings)


def log_census(log: Log) -> NameCensus:
    """The entry-name census of a log held in memory."""
    return census_of(s for snapshots in log.snapshots.values() for s in snapshots)


def _result(runs, warnings, inferred, bk, options, files, notes, census: NameCensus) -> LearnResult:
    empty = nothing_learned(runs, files, census.total)
    if empty is not None:
        raise empty
    later: list = []  # warnings of the conditions step's proofs (docs/conditions.md#set-effects)
    theory, more = theory_of(runs, bk, options, files, later)
    notes += more
    told = {str(w) for w in warnings}
    warnings = warnings + [w for w in later if str(w) not in told]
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
    return LearnResult(theory, summary, inferred, notes, warnings + typo_warnings(census) + learn_warnings(runs, options))
