"""Reading logged states and actions (docs/logs.md): files in, a :class:`Log` out.

Reading happens in two passes:

1. every file is read as UTF-8 and its facts are recorded by one
   :class:`~evolt_cli.logs.records.Reader` -- through the fast reader
   (:func:`~evolt_cli.logs.fastread.read_text`), which hands anything unusual
   to the Lark parser; each file starts in episode ``default`` (markers never
   leak into the next file, so file order cannot change the result);
2. once the whole input is known, :func:`build_log` decides the keys
   (:func:`~evolt_cli.logs.keys.decide_keys`) and checks what only the
   whole input can show: consistent entries, unique time stamps per episode,
   parameter types with a common supertype for every occurrence of an action.

Every problem is collected rather than raised at once, so ``evolt check``
reports them all; :func:`read_logs` raises them together as an
:class:`~evolt_cli.errors.ErrorList`.  The records are re-exported here for
the layers above.
"""

from __future__ import annotations

import os
from typing import Callable, Iterable, Mapping

from ..errors import DataError, ErrorList, EvoltError, Related
from ..syntax.parser import read_source
from ..syntax.printer import term_to_text
from ..syntax.terms import Num, Pos
from ..knowledge.types import TypeSystem
from . import fastread
from .keys import check_entries, decide_keys
from .records import (
    DEFAULT_EPISODE,
    ActionFact,
    Entry,
    FeatureCache,
    Log,
    Reader,
    Snapshot,
    episode_key,
    feature_base,
    features_of,
)

__all__ = [
    "DEFAULT_EPISODE", "ActionFact", "Entry", "FeatureCache", "Log", "Reader", "Snapshot", "build_log",
    "check_entries", "decide_keys", "episode_key", "feature_base", "features_of", "log_bytes", "read_file_into",
    "read_logs",
]  # fmt: skip


def read_file_into(reader: Reader, path: str, progress: Callable[[int], None] | None = None) -> None:
    """Read the log file at ``path`` into ``reader`` (an unreadable file is an error, not an exception).

    ``progress``, if given, is told the bytes read as reading goes, the
    file's size in all (characters while scanning, the rest at the end).
    """
    try:
        text = read_source(path)
    except EvoltError as err:
        reader.errors.append(err)
        return
    if progress is None:
        fastread.read_text(reader, text, path)
        return
    told = [0]

    def scanned(n: int) -> None:
        told[0] += n
        progress(n)

    fastread.read_text(reader, text, path, progress=scanned)
    try:
        size = os.path.getsize(path)
    except OSError:
        size = len(text)
    if size > told[0]:
        progress(size - told[0])




def _check_times(snapshots: list[Snapshot], fail) -> dict[str, list[Snapshot]]:
    by_episode: dict[str, list[Snapshot]] = {}
    for snap in snapshots:
        by_episode.setdefault(snap.episode, []).append(snap)
    for episode, snaps in by_episode.items():
        if not _rising(snaps):  # a log is almost always written in time order: then it is sorted already
            snaps.sort(key=lambda s: (s.time, _pos_key(s.pos)))
        for a, b in zip(snaps, snaps[1:]):
            if a.time == b.time:
                fail(
                    f"a second state at time {term_to_text(Num(b.time))} in episode {episode}",
                    b.pos,
                    "time stamps of states must be unique within an episode; mark episodes with episode(Id).",
                    [Related(a.pos, "the first one is here")] if a.pos else [],
                )
    return by_episode


def _check_params(actions: list[ActionFact], fail, types: TypeSystem | None = None) -> None:
    """Every occurrence of an action has as many parameters, and at each position types with a
    common supertype (``truck`` and ``plane`` under ``vehicle``: the action's parameter type is
    the most specific one, docs/planning.md); without ``types``, the very same types."""
    first: dict[str, ActionFact] = {}
    common: dict[str, list[str]] = {}
    for act in actions:
        seen = first.setdefault(act.name, act)
        if seen.params is act.params:  # the fast reader shares the parameters of one text
            continue
        mine = [p.type for p in act.params]
        so_far = common.setdefault(act.name, [p.type for p in seen.params])
        if so_far == mine:
            continue
        joined = None
        if types is not None and len(so_far) == len(mine):
            joined = [types.common_supertype(a, b) for a, b in zip(so_far, mine)]
        if joined is None or None in joined:
            want = ", ".join(p.type for p in seen.params) or "none"
            got = ", ".join(mine) or "none"
            fail(
                f"{act.name} takes parameters ({got}) here but ({want}) elsewhere",
                act.pos,
                "an action must have the same number of parameters every time, and types with a common supertype"
                if types is not None
                else "an action must have the same number and types of parameters every time",
                [Related(seen.pos, "first seen here")] if seen.pos else [],
            )
            continue
        common[act.name] = joined  # type: ignore[assignment]


def _rising(facts: list) -> bool:
    """Are the times strictly increasing (so that sorting by time, then position, changes nothing)?"""
    return all(a.time < b.time for a, b in zip(facts, facts[1:]))


def _actions_in_order(actions: list[ActionFact]) -> bool:
    """Is ``actions`` already sorted by (episode, time), with no time repeated within an episode?"""
    for a, b in zip(actions, actions[1:]):
        if a.episode == b.episode:
            if not a.time < b.time:
                return False
        elif not episode_key(a.episode) < episode_key(b.episode):
            return False
    return True


def _pos_key(pos: Pos | None) -> tuple:
    return (pos.file, pos.line, pos.column) if pos else ("", 0, 0)


def build_log(
    snapshots: list[Snapshot],
    actions: list[ActionFact],
    declared_keys: Mapping[str, int],
    files: tuple[str, ...],
    errors: list[EvoltError],
    types: TypeSystem | None = None,
) -> Log:
    """Pass 2: decide keys and check consistency; raise every error found."""

    def fail(message, pos, hint=None, related=()):
        errors.append(DataError(message, pos, hint, tuple(related)))

    keys, inferred = decide_keys(snapshots, declared_keys)
    check_entries(snapshots, keys, declared_keys, fail)
    by_episode = _check_times(snapshots, fail)
    if not _actions_in_order(actions):
        actions = sorted(actions, key=lambda a: (episode_key(a.episode), a.time, a.name, _pos_key(a.pos)))
    _check_params(actions, fail, types)
    if errors:
        raise errors[0] if len(errors) == 1 else ErrorList(errors)
    return Log(dict(sorted(by_episode.items(), key=lambda kv: episode_key(kv[0]))), actions, keys, inferred, files)


def log_bytes(files: Iterable[str]) -> int:
    """The size of the log files in bytes (a file that cannot be seen counts 0): what ``progress`` will be told."""
    total = 0
    for f in files:
        try:
            total += os.path.getsize(f)
        except OSError:
            pass
    return total


def read_logs(
    files: Iterable[str],
    types: TypeSystem,
    declared_keys: Mapping[str, int],
    progress: Callable[[int], None] | None = None,
) -> Log:
    """Read every log file; raise an :class:`ErrorList` of every problem found.

    ``progress`` (if given) is told the bytes read as reading goes, in all
    :func:`log_bytes` of ``files``.
    """
    reader = Reader(types)
    names = tuple(str(f) for f in files)
    seen: dict[str, int] = {}
    for i, path in enumerate(names):
        first = seen.setdefault(os.path.realpath(path), i)
        if first != i:
            # one error, not one "second state at time T" per snapshot
            same = names[first]
            also = "" if same == path else f" (as {same} and {path})"
            reader.fail(f"{os.path.basename(path)} is given twice{also}", Pos(path, 0, 0), "give each log file once")
            continue
        read_file_into(reader, path, progress)
    return build_log(reader.snapshots, reader.actions, declared_keys, names, reader.errors, types)
