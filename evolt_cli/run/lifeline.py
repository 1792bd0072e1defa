"""Forked workers that die with their parent, and a parent that names a lost worker.

A worker of ``--jobs`` must never outlive the process that forked it: killed
with SIGTERM or SIGKILL, a parent runs no clean-up code, and workers left
running would hold the caller's stdout and stderr open (a CI step piping
``evolt`` would wait for ever).  So every worker, first thing after the fork
(:meth:`Lifeline.join`):

* asks Linux to send it SIGKILL when its parent dies (``prctl(2)``
  ``PR_SET_PDEATHSIG``, through :mod:`ctypes`), and exits at once if the
  parent died before that;
* watches a pipe of which only the parent holds the writing end: a daemon
  thread blocks reading it, and the end of file that comes when the parent
  is gone, however it went, makes the worker exit -- the portable fallback
  where ``prctl`` does not exist;
* points its standard input, output and error at ``/dev/null``: a worker
  prints nothing (its results and errors travel through its pipe), and
  the caller's pipes close when the parent's do.

The other way round, a worker that dies (killed, out of memory) closes its
pipe: :func:`lost` turns that into a :class:`WorkerLost` error that names
the worker, its process id and how it ended, instead of the ``EOFError``
that click would report as "interrupted".
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from multiprocessing.process import BaseProcess

from ..errors import EvoltError

PR_SET_PDEATHSIG = 1  # linux/prctl.h


class WorkerLost(EvoltError):
    """A worker process ended before it sent its answer."""


class Lifeline:
    """A pipe whose writing end only the parent holds; workers watch the other end."""

    def __init__(self) -> None:
        self.parent = os.getpid()
        self._read, self._write = os.pipe()

    def join(self) -> None:
        """In a freshly forked worker: die with the parent, print nothing."""
        os.close(self._write)
        set_parent_death_signal()
        if os.getppid() != self.parent:  # the parent is already gone
            os._exit(1)
        threading.Thread(target=_watch, args=(self._read,), daemon=True, name="evolt-lifeline").start()
        devnull = os.open(os.devnull, os.O_RDWR)
        for fd in (0, 1, 2):
            try:
                os.dup2(devnull, fd)
            except OSError:  # pragma: no cover - no such descriptor
                pass
        os.close(devnull)

    def close(self) -> None:
        """In the parent, when the workers are done."""
        for fd in (self._read, self._write):
            try:
                os.close(fd)
            except OSError:
                pass


def _watch(fd: int) -> None:
    try:
        while os.read(fd, 1):
            pass
    except OSError:
        pass
    os._exit(1)  # the parent is gone: so is its work


def set_parent_death_signal() -> bool:
    """Ask the kernel for SIGKILL when the parent dies; False where it cannot (not Linux)."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):  # pragma: no cover - a libc without prctl
        return False


def lost(proc: BaseProcess, number: int, count: int) -> WorkerLost:
    """The error for worker ``number`` (1-based, of ``count``) whose pipe closed before it answered."""
    proc.join(timeout=2)
    code = proc.exitcode
    if code is None:
        how = "closed its pipe"
    elif code < 0:
        try:
            how = f"was killed by {signal.Signals(-code).name}"
        except ValueError:
            how = f"was killed by signal {-code}"
    else:
        how = f"exited with status {code}"
    return WorkerLost(
        f"worker {number} of {count} (pid {proc.pid}) {how} before it sent its results; the run is incomplete",
        hint="nothing was written; if the system ran out of memory, try fewer --jobs (or --jobs 1)",
    )
