"""Python's cycle collector paused for a block of work.

Learning and reading make many young objects that hold no cycles (terms,
nodes, records) and keep them, so every pass of the collector walks a
growing heap and finds nothing: with it on, learning and ``import pddl``
take two to three times as long.  :func:`paused_gc` turns it off for the
block and back on after, as it was (blocks nest: only the outermost turns it
back on).
"""

from __future__ import annotations

import contextlib
import gc
from typing import Iterator

__all__ = ["paused_gc"]


@contextlib.contextmanager
def paused_gc() -> Iterator[None]:
    """No cyclic garbage collection inside (restored after, also when it was already off)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()
