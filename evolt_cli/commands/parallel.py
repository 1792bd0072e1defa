"""``--jobs N``: learning episodes in parallel processes.

Pairing never crosses an episode, so the log splits cleanly by episode.  Each
worker learns its share of the episodes with the ordinary sequential learner;
the parent merges the per-action states in episode order with
:func:`~evolt_cli.pipeline.refinement.merge` (intersection of survivors, sums
of counts), which is what a sequential run over the same episodes computes.
The theory is therefore byte-identical for any number of jobs.

Workers are forked processes that get the parsed log as arguments (a fork
inherits it instead of pickling a copy); only the small per-action states
travel back, through a pipe.
"""

from __future__ import annotations

import multiprocessing
from dataclasses import replace

from ..knowledge.bk import BackgroundKnowledge
from ..logs.read import Log
from ..pipeline.refinement import merge


def _learn_part(log: Log, bk: BackgroundKnowledge, options, episodes: tuple[str, ...], conn) -> None:
    """Worker: learn a share of the episodes and send the states back."""
    from .learn import learn_log

    try:
        wanted = set(episodes)
        part = Log(
            {e: log.snapshots[e] for e in episodes},
            [a for a in log.actions if a.episode in wanted],
            log.keys,
            log.inferred_keys,
            log.files,
        )
        runs, engine = learn_log(part, bk, options)
        conn.send((runs, list(engine.warnings)))
    except BaseException as exc:  # reported by the parent
        conn.send(exc)
    finally:
        conn.close()


def _split(episodes: list[str], jobs: int) -> list[tuple[str, ...]]:
    """``jobs`` consecutive chunks of about equal size, keeping episode order."""
    n = min(len(episodes), jobs)
    size = -(-len(episodes) // n)
    return [tuple(episodes[i : i + size]) for i in range(0, len(episodes), size)]


def _run_workers(log: Log, bk: BackgroundKnowledge, options, chunks) -> list:
    ctx = multiprocessing.get_context("fork")
    workers = []
    for chunk in chunks:
        receive, send = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=_learn_part, args=(log, bk, options, chunk, send), daemon=True)
        proc.start()
        send.close()
        workers.append((proc, receive))
    parts = []
    for proc, receive in workers:
        result = receive.recv()
        proc.join()
        if isinstance(result, BaseException):
            raise result
        parts.append(result)
    return parts


def learn_parallel(log: Log, bk: BackgroundKnowledge, options, jobs: int):
    parts = _run_workers(log, bk, options, _split(list(log.snapshots), jobs))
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
