"""``--jobs N``: running one function on shares of the work in parallel processes.

This module knows nothing of learning: :func:`run_parallel` forks one worker
per share, calls ``work(share)`` in each and returns the results in the order
of the shares.  ``learn`` gives it the shares (consecutive runs of episodes,
:func:`split_evenly`) and a function that folds them, and decides itself how
the results are used -- so the driver calls the runner, never the reverse.

Workers are forked processes: they inherit the parsed log and the background
knowledge instead of pickling copies; only the results travel back, through a
pipe.  An exception in a worker is raised again in the parent.
"""

from __future__ import annotations

import multiprocessing
from typing import Any, Callable, Sequence, TypeVar

T = TypeVar("T")


def split_evenly(items: Sequence[T], jobs: int) -> list[tuple[T, ...]]:
    """At most ``jobs`` consecutive chunks of about equal size, keeping the order."""
    if not items:
        return []
    n = min(len(items), max(1, jobs))
    size = -(-len(items) // n)
    return [tuple(items[i : i + size]) for i in range(0, len(items), size)]


def _worker(work: Callable[[Any], Any], share: Any, conn) -> None:
    try:
        conn.send(work(share))
    except BaseException as exc:  # reported by the parent
        conn.send(exc)
    finally:
        conn.close()


def run_parallel(work: Callable[[Any], T], shares: Sequence[Any]) -> list[T]:
    """``[work(s) for s in shares]``, each call in its own forked process."""
    ctx = multiprocessing.get_context("fork")
    workers = []
    for share in shares:
        receive, send = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=_worker, args=(work, share, send), daemon=True)
        proc.start()
        send.close()
        workers.append((proc, receive))
    results = []
    for proc, receive in workers:
        result = receive.recv()
        proc.join()
        if isinstance(result, BaseException):
            raise result
        results.append(result)
    return results
