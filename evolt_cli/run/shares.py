"""Shares of a log read and learned by workers: ``--jobs N`` and ``--dask``.

A log is cut at its episode markers into consecutive runs of whole episodes
(:func:`~evolt_cli.run.pool.plan_shares`: file names and character
offsets, no parsing), and each share is read by the worker that learns it.
Every worker folds its share from an empty state, all at once
(:func:`start_share`), and reports the partial fold; the parent merges the
reports (:mod:`~evolt_cli.pipeline.merge`) and asks each worker, which still
holds its share, to fold again over just the hypotheses whose fate in that
share its own fold does not tell (:func:`finish_share`).  The merged state is
the sequential fold's, whatever the split.  Only the partial folds, the
requests and the summaries travel, never the log.

What only the whole input decides is checked afterwards from each share's
:class:`ShareSummary`: a key inferred in one share must be a key in all (else
everything runs once more with it declared); entry arities and parameter
types must agree.  A share with any error, a file that cannot be cut safely,
or a disagreement sends the caller back to reading the whole log, which
reports the problem with its full context.

The same functions run in forked processes
(:func:`~evolt_cli.run.pool.run_rounds`) and on Dask workers
(:mod:`~evolt_cli.run.cluster`).  ``--min-support`` below 1 is not
merged (:func:`~evolt_cli.pipeline.merge.mergeable`): the caller then folds
the whole log in order.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from typing import Callable, Sequence

from ..errors import EvoltError
from ..knowledge.bk import BackgroundKnowledge, load_bk
from ..logs.census import NameCensus, census_of
from ..logs.read import Log, build_log
from ..pipeline.failures import Failures, merged_warnings
from ..pipeline.fold import Trace, fold_items, fold_pools
from ..pipeline.merge import Answer, FoldPart, MergePlan, Request, finish_merge, mergeable, plan_merge
from ..pipeline.occurrences import pair_actions
from .pool import Share, plan_shares, read_share, run_rounds
from ..collector import paused_gc
from ..pipeline.settings import LearnOptions, make_condition_prover, make_prover, settings


@dataclass(frozen=True)
class ShareJob:
    """One worker's task, picklable: which share, the BK files and the options."""

    share: Share
    index: int  # the share's place in the order
    bk_files: tuple[str, ...]
    use_std: bool
    options: LearnOptions
    declared: tuple[tuple[str, int], ...]  # the keys the share is read with


@dataclass(frozen=True)
class ShareSummary:
    """What only the whole input can check, as seen in one share."""

    inferred: frozenset[str]
    arity: tuple[tuple[str, int], ...]  # components of the first entry of each name
    params: tuple[tuple[str, tuple[str, ...]], ...]  # parameter types of the first action of each name
    names: NameCensus | None = None  # snapshots per entry name (the typo warning of learn)


@dataclass(frozen=True)
class UnreadShare:
    """A share that did not read cleanly: the whole log is read by the caller, which reports why."""

    reason: str


@dataclass
class ShareReport:
    """What a worker reports after folding its share: the partial fold, its failed proofs, the summary."""

    summary: ShareSummary
    part: FoldPart
    failures: dict


@dataclass
class ShareAnswer:
    """A worker's answer to its request: which of the asked hypotheses survive its share."""

    survivors: Answer
    failures: dict


@dataclass
class ShareKept:
    """What a worker keeps between the rounds: its share's log and its report."""

    job: ShareJob
    log: Log
    report: ShareReport


_BK_CACHE: dict[tuple, BackgroundKnowledge] = {}


def _stamp(path: str) -> tuple:
    try:
        st = os.stat(path)
        return (path, st.st_mtime_ns, st.st_size)
    except OSError:
        return (path,)


def share_bk(job: ShareJob) -> BackgroundKnowledge:
    """The job's background knowledge, loaded once per process (and again when a file changed)."""
    key = (tuple(_stamp(f) for f in job.bk_files), job.use_std)
    bk = _BK_CACHE.get(key)
    if bk is None:
        _BK_CACHE.clear()
        bk = _BK_CACHE[key] = load_bk(list(job.bk_files), use_std=job.use_std)
    return bk


def _summary(log: Log, share: Share | None = None) -> ShareSummary:
    arity: dict[str, int] = {}
    shapes: set[int] = set()
    for snaps in log.snapshots.values():
        for snap in snaps:
            if snap.shape is not None:
                if id(snap.shape) in shapes:
                    continue  # the same entries as an earlier snapshot
                shapes.add(id(snap.shape))
            for entry in snap.entries:
                arity.setdefault(entry.name, len(entry.components))
    params: dict[str, tuple[str, ...]] = {}
    for act in log.actions:
        params.setdefault(act.name, tuple(p.type for p in act.params))
    # a tail piece's snapshot (the post-state of the share's last action) is the next share's first: count it there
    tails = {(p[4], p[5].hi) for p in share.pieces if p[5] is not None and p[5].tail} if share is not None else set()
    names = census_of(s for snaps in log.snapshots.values() for s in snaps if (s.episode, s.time) not in tails)
    return ShareSummary(frozenset(log.inferred_keys), tuple(sorted(arity.items())), tuple(sorted(params.items())),
                        names)


def merged_census(summaries: Sequence[ShareSummary]) -> NameCensus:
    """The entry-name census of the whole log, from its shares' (in share order)."""
    census = NameCensus()
    for s in summaries:
        if s.names is not None:
            census.merge(s.names)
    return census


def start_share(job: ShareJob) -> ShareKept | UnreadShare:
    """In a worker: read the share and fold it from an empty state, tracing admissions for the merge."""
    with paused_gc():
        return _start_share(job)


def _start_share(job: ShareJob) -> ShareKept | UnreadShare:
    bk = share_bk(job)
    reader = read_share(job.share, bk.types)
    if reader.errors:
        return UnreadShare(str(reader.errors[0]))
    try:
        log = build_log(reader.snapshots, reader.actions, dict(job.declared), job.share.files, reader.errors, bk.types)
    except EvoltError as err:
        return UnreadShare(str(err))
    part, failures = fold_share(log, bk, job.options, job.index)
    return ShareKept(job, log, ShareReport(_summary(log, job.share), part, failures))


def _ranks(log: Log) -> dict[str, int]:
    return {e: i for i, e in enumerate(dict.fromkeys(a.episode for a in log.actions))}


def fold_share(log: Log, bk: BackgroundKnowledge, options: LearnOptions, index: int) -> tuple[FoldPart, dict]:
    """Round one of share ``index``: its fold from an empty state, traced, and its failed proofs."""
    prover = make_prover(bk, options)
    cond = make_condition_prover(bk, prover, options)
    trace = Trace()
    failures = Failures(index, _ranks(log), trace, fresh=lambda: make_prover(bk, options))
    failures.attach(prover, cond)
    runs = fold_items(pair_actions(log), log.features, prover, settings(options), conditions=cond, trace=trace)
    return FoldPart(runs, trace.admitted), failures.first


def refold_share(log: Log, bk: BackgroundKnowledge, options: LearnOptions, index: int, request: Request):
    """Round two of share ``index``: which requested candidates survive it, and the failed proofs."""
    if not request:
        return {}, {}
    prover = make_prover(bk, options)
    failures = Failures(index, _ranks(log), second=True, fresh=lambda: make_prover(bk, options))
    failures.attach(prover)
    return fold_pools(pair_actions(log), log.features, prover, settings(options), request), failures.first


def share_report(kept: ShareKept | UnreadShare) -> ShareReport | UnreadShare:
    """What the parent learns of a share after the first round."""
    return kept if isinstance(kept, UnreadShare) else kept.report


def finish_share(kept: ShareKept | UnreadShare, request: Request) -> ShareAnswer:
    """In a worker: fold the share again over the requested hypotheses only."""
    assert not isinstance(kept, UnreadShare)
    with paused_gc():
        return ShareAnswer(*refold_share(kept.log, share_bk(kept.job), kept.job.options, kept.job.index, request))


SHARES_PER_WORKER = 2
"""Shares per worker, where the log has episodes enough: a worker that is done takes the next share, so a
slower core holds up no one for long (1, 2, 3 and 4 were measured on the benchmark log: 2 was fastest)."""

ShareRunner = Callable[..., tuple[list, "list | None"]]
"""Runs the two rounds over the jobs, as :func:`~evolt_cli.run.pool.run_rounds` does (forks or Dask)."""


def _consistent(summaries: Sequence[ShareSummary]) -> bool:
    arity: dict[str, int] = {}
    params: dict[str, tuple[str, ...]] = {}
    for s in summaries:
        for name, n in s.arity:
            if arity.setdefault(name, n) != n:
                return False
        for name, types in s.params:
            if params.setdefault(name, types) != types:
                return False
    return True


def learn_shares(
    files: Sequence[str],
    bk: BackgroundKnowledge,
    bk_files: Sequence[str],
    use_std: bool,
    options: LearnOptions,
    jobs: int,
    runner: ShareRunner | None = None,
):
    """``--jobs`` / ``--dask``: workers read and learn shares of the episodes; None: learn the whole log instead.

    The files are cut at episode markers (:func:`~evolt_cli.run.pool.plan_shares`).
    Every worker folds its share; the parent merges the partial folds into
    the sequential one (:mod:`~evolt_cli.pipeline.merge`), with a second
    round for the hypotheses whose fate in a share only that share can tell.
    What only the whole input decides is checked between the rounds: keys
    inferred in some share are the keys of all (else once more, with them
    declared), entry arities and parameter types agree across shares.  Any
    doubt -- a file that cannot be cut, an error in a share, ``P < 1`` --
    returns None.  Else: the merged runs, the warnings, the keys inferred,
    and the entry-name census of all shares.
    """
    fold = settings(options)
    if not mergeable(fold):
        return None
    shares = plan_shares(files, jobs, SHARES_PER_WORKER)
    if shares is None or len(shares) < 2:
        return None
    if runner is None:
        runner = functools.partial(run_rounds, workers=jobs)
    declared = {k: v[0] for k, v in bk.keys.items()}
    _BK_CACHE.clear()
    _BK_CACHE[(tuple(_stamp(f) for f in bk_files), use_std)] = bk  # forked workers inherit it
    inferred: frozenset[str] = frozenset()
    for _attempt in range(2):
        given = tuple(sorted({**declared, **{k: 1 for k in inferred}}.items()))
        tasks = [ShareJob(s, i, tuple(bk_files), use_std, options, given) for i, s in enumerate(shares)]
        planned: list[MergePlan] = []

        def plan(reports: list) -> list[Request] | None:
            if any(isinstance(r, UnreadShare) for r in reports) or not _consistent([r.summary for r in reports]):
                return None
            union = inferred.union(*(r.summary.inferred for r in reports))
            if any(r.summary.inferred | inferred != union for r in reports):
                return None  # learned again with the union declared
            planned.append(plan_merge([r.part for r in reports], fold))
            return planned[0].requests

        reports, answers = runner(start_share, share_report, finish_share, tasks, plan)
        if answers is None:
            if any(isinstance(r, UnreadShare) for r in reports) or not _consistent([r.summary for r in reports]):
                return None
            inferred = inferred.union(*(r.summary.inferred for r in reports))
            continue
        runs = finish_merge(planned[0], [a.survivors for a in answers], bk.types)
        warnings = merged_warnings(planned[0], [r.failures for r in reports] + [a.failures for a in answers])
        union = inferred.union(*(r.summary.inferred for r in reports))
        return runs, warnings, tuple(sorted(union)), merged_census([r.summary for r in reports])
    return None
