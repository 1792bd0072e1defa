"""Where streamed action facts are: one scan of a log file finds their ``file:line:col``.

Streamed positions count lines from the start of a chunk, so ``evolt test``
locates the few failures it keeps again once the run is over
(:func:`~evolt_cli.tasks.tester.relocate`).  :func:`action_positions` scans
each file once, tracking ``episode/1`` markers, and finds the line of each
wanted fact by episode, quoted name and time (facts written on one line, as
loggers write them); a fact not found gets no position rather than a wrong one.
"""

from __future__ import annotations

import re

from ..errors import EvoltError, Pos
from ..logs.read import DEFAULT_EPISODE
from ..syntax.parser import parse_text
from ..syntax.printer import term_to_text

_ACTION_LINE = re.compile(r"(\s*)action\(\s*('(?:[^'\\]|\\.)*'|[^,\s]+)\s*,\s*([^,\s]+)\s*,")
_EPISODE_LINE = re.compile(r"\s*episode\(\s*(.*?)\s*\)\s*\.")


def _time_of(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _episode_id(line: str, written: str) -> str:
    """The episode id as the reader names it (the marker's argument, printed)."""
    try:
        return term_to_text(parse_text(line, "<episode>")[0].args[0])  # type: ignore[union-attr]
    except (EvoltError, IndexError, AttributeError):
        return written


def action_positions(wanted: set[tuple[str, str, str, float]]) -> dict[tuple, Pos]:
    """``(file, episode, quoted action name, time)`` -> the position of that action fact, for those found."""
    found: dict[tuple, Pos] = {}
    for path in sorted({w[0] for w in wanted}):
        episode = DEFAULT_EPISODE
        with open(path, encoding="utf-8") as fh:
            for number, line in enumerate(fh, start=1):
                if m := _EPISODE_LINE.match(line):
                    episode = _episode_id(line, m[1])
                elif m := _ACTION_LINE.match(line):
                    key = (path, episode, m[2], _time_of(m[3]))
                    if key in wanted and key not in found:
                        found[key] = Pos(path, number, len(m[1]) + 1)
    return found
