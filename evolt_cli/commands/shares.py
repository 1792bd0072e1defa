"""Shares of a log read and learned by workers: ``--jobs N`` and ``--dask``.

A log is cut at its episode markers into consecutive runs of whole episodes
(:func:`~evolt_cli.commands.parallel.plan_shares`: file names and character
offsets, no parsing), and each share is read by the worker that learns it.
The first worker's fold *is* the sequential fold over the first share.
Every other worker at the same time folds its share from an empty state only
to prove -- it records every proof -- and then continues the fold it is
handed over its share, looking proofs up before making them
(:func:`resume_share`, the merge).  A proof is a function of its occurrence,
relation, clause and bound constants, so the result is the sequential one
whatever the split.  The fold passes from share to share in order; only it
and the summaries travel, never the log.

What only the whole input decides is checked afterwards from each share's
:class:`ShareSummary`: a key inferred in one share must be a key in all (else
everything runs once more with it declared); entry arities and parameter
types must agree.  A share with any error, a file that cannot be cut safely,
or a disagreement sends the caller back to reading the whole log, which
reports the problem with its full context.

The same two functions, :func:`start_share` and :func:`resume_share`, run in
forked processes (:func:`~evolt_cli.commands.parallel.run_chain`) and on Dask
workers (:mod:`~evolt_cli.commands.distributed`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Callable, Sequence

from ..errors import EvoltError
from ..knowledge.bk import BackgroundKnowledge, load_bk
from ..logs.read import Log, build_log
from ..pipeline.fold import ActionFold, fold_items
from ..pipeline.occurrences import pair_actions
from .parallel import Share, plan_shares, read_share, run_chain
from .setup import LearnOptions, make_condition_prover, make_prover, paused_gc, settings


@dataclass(frozen=True)
class ShareJob:
    """One worker's task, picklable: which share, the BK files and the options."""

    share: Share
    index: int  # 0: the first share, folded; every other one first only proves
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


@dataclass(frozen=True)
class ShareFailed:
    """A share that did not read cleanly: the whole log is read by the caller, which reports why."""

    reason: str


@dataclass
class ShareKept:
    """What a worker keeps between proving its share and continuing the fold over it."""

    job: ShareJob
    summary: ShareSummary
    log: Log | None
    found: object  # the first share: (runs, warnings); the others: the recorded proofs


@dataclass
class ShareFold:
    """The fold so far, passed along the shares: the state, warnings and every share's summary."""

    runs: dict[str, ActionFold]
    warnings: list
    summaries: list[ShareSummary]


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


def _summary(log: Log) -> ShareSummary:
    arity: dict[str, int] = {}
    for snaps in log.snapshots.values():
        for snap in snaps:
            for entry in snap.entries:
                arity.setdefault(entry.name, len(entry.components))
    params: dict[str, tuple[str, ...]] = {}
    for act in log.actions:
        params.setdefault(act.name, tuple(p.type for p in act.params))
    return ShareSummary(frozenset(log.inferred_keys), tuple(sorted(arity.items())), tuple(sorted(params.items())))


def start_share(job: ShareJob) -> ShareKept | ShareFailed:
    """In a worker: read the share; fold it if it is the first, else fold it only to record proofs."""
    with paused_gc():
        return _start_share(job)


def _start_share(job: ShareJob) -> ShareKept | ShareFailed:
    bk = share_bk(job)
    reader = read_share(job.share, bk.types)
    if reader.errors:
        return ShareFailed(str(reader.errors[0]))
    try:
        log = build_log(reader.snapshots, reader.actions, dict(job.declared), job.share.files, reader.errors)
    except EvoltError as err:
        return ShareFailed(str(err))
    options = job.options
    prover = make_prover(bk, options)
    fold = settings(options)
    if job.index == 0:
        cond = make_condition_prover(bk, prover, options)
        runs = fold_items(pair_actions(log), log.features, prover, fold, None, conditions=cond)
        return ShareKept(job, _summary(log), None, (runs, list(prover.engine.warnings)))
    prover.record = {}
    fold_items(pair_actions(log), log.features, prover, fold, None)
    return ShareKept(job, _summary(log), log, prover.record)


def resume_share(kept: ShareKept | ShareFailed, acc: ShareFold | ShareFailed | None) -> ShareFold | ShareFailed:
    """In a worker: continue the fold ``acc`` over this share, its recorded proofs at hand (the merge)."""
    with paused_gc():
        return _resume_share(kept, acc)


def _resume_share(kept: ShareKept | ShareFailed, acc: ShareFold | ShareFailed | None) -> ShareFold | ShareFailed:
    if isinstance(kept, ShareFailed):
        return kept
    if isinstance(acc, ShareFailed):
        return acc
    if kept.job.index == 0:
        runs, warnings = kept.found  # type: ignore[misc]
        return ShareFold(runs, warnings, [kept.summary])
    assert acc is not None and kept.log is not None
    bk = share_bk(kept.job)
    options = kept.job.options
    prover = make_prover(bk, options)
    prover.table = kept.found  # type: ignore[assignment]
    cond = make_condition_prover(bk, prover, options)
    log = kept.log
    fold_items(pair_actions(log), log.features, prover, settings(options), None, None, None, acc.runs, cond)
    seen = {str(w) for w in acc.warnings}
    warnings = acc.warnings + [w for w in prover.engine.warnings if str(w) not in seen]
    return ShareFold(acc.runs, warnings, acc.summaries + [kept.summary])


ShareRunner = Callable[[Callable, Callable, Sequence[ShareJob]], "ShareFold | ShareFailed"]
"""Runs ``start_share`` on every job and chains ``resume_share`` over them in order (forks or Dask)."""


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
    runner: ShareRunner = run_chain,
):
    """``--jobs`` / ``--dask``: workers read and learn shares of the episodes; None: learn the whole log instead.

    The files are cut at episode markers (:func:`~evolt_cli.commands.parallel.plan_shares`).
    The first worker folds its share; every other one reads and proves its
    share at the same time, then continues the fold it is handed over that
    share (:func:`resume_share`), so the theory is the
    sequential one.  What only the whole input decides is checked afterwards:
    keys inferred in some share are the keys of all (else once more, with them
    declared), entry arities and parameter types agree across shares.  Any
    doubt -- a file that cannot be cut, an error in a share -- returns None.
    """
    if settings(options).needs_totals:
        return None
    shares = plan_shares(files, jobs)
    if shares is None or len(shares) < 2:
        return None
    declared = {k: v[0] for k, v in bk.keys.items()}
    _BK_CACHE.clear()
    _BK_CACHE[(tuple(_stamp(f) for f in bk_files), use_std)] = bk  # forked workers inherit it
    inferred: frozenset[str] = frozenset()
    for _attempt in range(2):
        given = tuple(sorted({**declared, **{k: 1 for k in inferred}}.items()))
        tasks = [ShareJob(s, i, tuple(bk_files), use_std, options, given) for i, s in enumerate(shares)]
        done = runner(start_share, resume_share, tasks)
        if isinstance(done, ShareFailed) or not _consistent(done.summaries):
            return None
        union = inferred.union(*(s.inferred for s in done.summaries))
        if all(s.inferred | inferred == union for s in done.summaries):
            return done.runs, done.warnings, tuple(sorted(union))
        inferred = union
    return None


