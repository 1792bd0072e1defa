"""``evolt learn --dask ADDRESS``: the shares of a log learned on a Dask cluster.

The same two functions as ``--jobs``
(:func:`~evolt_cli.commands.shares.start_share` and
:func:`~evolt_cli.commands.shares.resume_share`) run as tasks of a
``dask.distributed`` scheduler: one ``start_share`` task per share (the worker
reads the share's stretches of the files itself and folds or proves them),
then a chain of ``resume_share`` tasks, each taking the fold of the one
before, in the order of the shares.  What a share's ``start_share`` keeps
(its log and recorded proofs) stays on the worker that made it, as a task
result; only file names, offsets, options, the fold's state and summaries
cross the network, never the logs.  The client gathers the last fold only.

The workers must see the log and BK files under the same paths as the client
(a shared file system).  ``distributed`` is an optional dependency
(``pip install 'evolt[dask]'``); without it :func:`dask_runner` raises a
:class:`DaskUnavailable` (exit 2) with the install hint.
"""

from __future__ import annotations

import os
from typing import Callable, Sequence

from ..errors import UsageError
from .shares import ShareFailed, ShareFold, ShareJob

DASK_ENV = "EVOLT_DASK"
"""The environment variable that gives the scheduler address when ``--dask`` is not given."""


class DaskUnavailable(UsageError):
    """``--dask`` without the optional ``distributed`` package, or a scheduler that cannot be reached."""


def dask_address(given: str | None) -> str | None:
    """The scheduler address: ``--dask``, else ``$EVOLT_DASK``, else None (learn locally)."""
    return given or os.environ.get(DASK_ENV) or None


def dask_workers(address: str) -> int:
    """How many workers the scheduler at ``address`` has (at least 1)."""
    client = _client(address)
    try:
        return max(1, len(client.scheduler_info().get("workers", {})))
    finally:
        client.close()


def _client(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise DaskUnavailable(
            "--dask needs the optional package 'distributed'",
            hint="install it with: pip install 'evolt[dask]'",
        ) from None
    try:
        return Client(address, timeout=30)
    except (OSError, TimeoutError) as exc:
        raise DaskUnavailable(
            f"cannot reach the Dask scheduler at {address}: {exc}",
            hint="start one with `dask scheduler` and workers with `dask worker ADDRESS`",
        ) from None


def dask_runner(address: str) -> Callable[[Callable, Callable, Sequence[ShareJob]], ShareFold | ShareFailed]:
    """A share runner (:data:`~evolt_cli.commands.shares.ShareRunner`) on the scheduler at ``address``."""
    _client(address).close()  # fail early, before anything is read

    def run(start: Callable, resume: Callable, jobs: Sequence[ShareJob]) -> ShareFold | ShareFailed:
        from distributed import wait

        client = _client(address)
        try:
            kept = [client.submit(start, job, key=f"evolt-start-{i}-{os.getpid()}-{id(job)}", pure=False)
                    for i, job in enumerate(jobs)]
            acc = None
            for i, k in enumerate(kept):
                # a share's log stays where it was read: its resume runs on that worker
                wait([k])
                where = list(client.who_has([k]).get(k.key, ()))
                acc = client.submit(resume, k, acc, key=f"evolt-resume-{i}-{os.getpid()}-{id(k)}", pure=False,
                                    workers=where or None, allow_other_workers=not where)
            return acc.result()  # type: ignore[union-attr]
        finally:
            client.close()

    return run
