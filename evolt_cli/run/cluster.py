"""``evolt learn --dask ADDRESS``: the shares of a log learned on a Dask cluster.

The same functions as ``--jobs``
(:func:`~evolt_cli.run.shares.start_share`,
:func:`~evolt_cli.run.shares.share_report` and
:func:`~evolt_cli.run.shares.finish_share`) run as tasks of a
``dask.distributed`` scheduler: one ``start_share`` task per share (the worker
reads the share's stretches of the files itself and folds them), whose
result -- the share's log and partial fold -- stays on that worker; the
client gathers only the reports (the partial folds), merges them, and sends
each share's request to a ``finish_share`` task on the worker that holds the
share.  Only file names, offsets, options, partial folds, requests and
summaries cross the network, never the logs.

The workers must see the log and BK files under the same paths as the client
(a shared file system).  ``distributed`` is an optional dependency
(``pip install 'evolt[dask]'``); without it :func:`dask_runner` raises a
:class:`DaskUnavailable` (exit 2) with the install hint.
"""

from __future__ import annotations

import os
from typing import Any, Callable, Sequence

from ..errors import UsageError
from .shares import ShareJob

class DaskUnavailable(UsageError):
    """``--dask`` without the optional ``distributed`` package, or a scheduler that cannot be reached."""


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


def dask_runner(address: str) -> Callable[..., tuple[list, "list | None"]]:
    """A share runner (:data:`~evolt_cli.run.shares.ShareRunner`) on the scheduler at ``address``."""
    _client(address).close()  # fail early, before anything is read

    def run(start: Callable, report: Callable, finish: Callable, jobs: Sequence[ShareJob],
            plan: Callable[[list], Sequence[Any] | None]) -> tuple[list, list | None]:
        client = _client(address)
        tag = f"{os.getpid()}-{id(jobs)}"
        try:
            kept = [client.submit(start, job, key=f"evolt-start-{i}-{tag}", pure=False) for i, job in enumerate(jobs)]
            reports = client.gather([client.submit(report, k, key=f"evolt-report-{i}-{tag}", pure=False)
                                     for i, k in enumerate(kept)])
            requests = plan(reports)
            if requests is None:
                return reports, None
            answers = []
            for i, (k, request) in enumerate(zip(kept, requests)):
                # a share's log stays where it was read: its second round runs on that worker
                where = list(client.who_has([k]).get(k.key, ()))
                answers.append(client.submit(finish, k, request, key=f"evolt-finish-{i}-{tag}", pure=False,
                                             workers=where or None, allow_other_workers=not where))
            return reports, client.gather(answers)
        finally:
            client.close()

    return run
