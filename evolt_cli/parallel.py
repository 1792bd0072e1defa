"""``--jobs N``: learning episodes in parallel processes.

Pairing never crosses an episode, so the log splits cleanly by episode.  Each
worker learns its share of the episodes with the ordinary sequential learner;
the parent merges the per-action states in episode order with
:func:`~evolt_cli.pipeline.refinement.merge` (intersection of survivors, sums
of counts), which is what a sequential run over the same episodes computes.
The theory is therefore byte-identical for any number of jobs.

Workers are forked, so they inherit the parsed log instead of receiving a
pickled copy; only the small per-action states travel back.
"""

from __future__ import annotations

import multiprocessing
from dataclasses import replace

from .bk import BackgroundKnowledge
from .data import Log
from .pipeline.refinement import merge

_SHARED: dict[str, object] = {}  # set once in each forked worker by _init


def _init(log: Log, bk: BackgroundKnowledge, options) -> None:
    _SHARED.update(log=log, bk=bk, options=options)


def _learn_part(episodes: tuple[str, ...]):
    from .learn import learn_log

    log: Log = _SHARED["log"]  # type: ignore[assignment]
    part = Log(
        {e: log.snapshots[e] for e in episodes},
        [a for a in log.actions if a.episode in set(episodes)],
        log.keys,
        log.inferred_keys,
        log.files,
    )
    runs, engine = learn_log(part, _SHARED["bk"], _SHARED["options"])  # type: ignore[arg-type]
    return runs, list(engine.warnings)


def _split(episodes: list[str], jobs: int) -> list[tuple[str, ...]]:
    """Consecutive chunks, one or more per job, keeping episode order."""
    n = min(len(episodes), jobs * 4)
    size = -(-len(episodes) // n)
    return [tuple(episodes[i : i + size]) for i in range(0, len(episodes), size)]


def learn_parallel(log: Log, bk: BackgroundKnowledge, options, jobs: int):
    episodes = list(log.snapshots)
    chunks = _split(episodes, jobs)
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(min(jobs, len(chunks)), initializer=_init, initargs=(log, bk, options)) as pool:
        parts = pool.map(_learn_part, chunks)
    runs: dict = {}
    warnings: list = []
    seen_warnings: set[str] = set()
    for part_runs, part_warnings in parts:
        for w in part_warnings:
            if str(w) not in seen_warnings:
                seen_warnings.add(str(w))
                warnings.append(w)
        for name, run in part_runs.items():
            if name not in runs:
                runs[name] = run
                continue
            old = runs[name]
            runs[name] = replace(
                old,
                seen=old.seen + run.seen,
                skipped=old.skipped + run.skipped,
                state=merge(old.state, run.state, options.refine, options.tol),
            )
    return runs, warnings
