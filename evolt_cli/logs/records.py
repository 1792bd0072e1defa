"""The log records and the reader that builds them (docs/logs.md).

Every way of reading a log -- the Lark parser, the fast regular-expression
reader (:mod:`~evolt_cli.logs.fastread`) and the chunked stream
(:mod:`~evolt_cli.logs.stream`) -- ends in the same records, built by one
:class:`Reader`:

* a :class:`Snapshot` per ``state_spec(T, Entries)`` (or the paper's
  key-value ``state(T, [x-V:num, ...])``), made of :class:`Entry` s of typed,
  validated :class:`~evolt_cli.knowledge.types.Value` s;
* an :class:`ActionFact` per ``action(Name, T, Params)``;
* ``episode(Id)`` markers, which set the episode of the facts that follow
  (every file starts in :data:`DEFAULT_EPISODE`).

:meth:`Reader.read_fact` checks one parsed clause and records it, or records
a located error: every problem is collected rather than raised, so ``evolt
check`` can report them all.  The fast reader builds the same records
directly and leaves anything unusual to ``read_fact``.

Two checks need more than one fact and are shared by the in-memory and the
streaming paths: :func:`~evolt_cli.logs.keys.decide_keys` (which names are keyed: ``key(Name, N)``
from background knowledge, else the first component of any name that repeats
within one snapshot) and :func:`~evolt_cli.logs.keys.check_entries` (consistent arity, no repeated
key in a snapshot), in :mod:`~evolt_cli.logs.keys`.  Keys turn entries into *features* (:func:`features_of`):
``r_pos``, ``obj_pos(obst)``, ``obj_grab/2``; a :class:`Log` holds the whole
input once keys are decided.
"""

from __future__ import annotations

import bisect
import re
from array import array
from dataclasses import dataclass, field
from typing import Callable, Iterable, Mapping

from ..errors import DataError, EvoltError
from ..syntax.printer import term_to_text
from ..syntax.terms import Atom, Num, Pos, Struct, Term, is_typed, list_items
from ..knowledge.types import TypeSystem, Value
from .features import FeatureCache, feature_base, features_of

__all__ = [
    "DEFAULT_EPISODE", "LOG_FACTS", "ActionFact", "Entry", "FeatureCache", "Layout", "Log", "OneALine", "Reader",
    "Snapshot", "entry_pos", "episode_key", "feature_base", "features_of", "misspelt_log_fact",
]  # fmt: skip


DEFAULT_EPISODE = "default"

LOG_FACTS = {"state_spec": 2, "state": 2, "action": 3, "episode": 1}
"""The facts a log holds, by name and arity."""


def misspelt_log_fact(name: str) -> str | None:
    """The log fact ``name`` is probably a misspelling of (``state_spce`` -> ``state_spec/2``), or None."""
    import difflib

    if name in LOG_FACTS:
        return None
    close = difflib.get_close_matches(name, list(LOG_FACTS), n=1, cutoff=0.8)
    return f"{close[0]}/{LOG_FACTS[close[0]]}" if close else None


_THEORY_FACTS = {
    "action_theory", "action_observed", "action_preserves", "action_changes",
    "action_adds", "action_deletes", "effect_support", "action_when", "action_requires",
}  # fmt: skip


def episode_key(episode: str) -> tuple:
    """Natural order of episode ids: ``run2`` before ``run10``.

    >>> sorted(["run10", "run2", "default"], key=episode_key)
    ['default', 'run2', 'run10']
    """
    parts = re.split(r"(\d+)", episode)
    return tuple((1, int(p), "") if i % 2 else (0, 0, p) for i, p in enumerate(parts)) + ((-1, 0, episode),)


@dataclass(frozen=True, slots=True)
class Entry:
    name: str
    components: tuple[Value, ...]
    pos: Pos | None = field(default=None, compare=False)


@dataclass(frozen=True, slots=True)
class Snapshot:
    """One state snapshot.

    ``shape`` (optional, never compared) is a token shared by snapshots whose
    entries have equal names and components -- the fast reader gives every
    snapshot with the same entries text the same one.  What depends on the
    entries alone (feature maps, the checks of :func:`~evolt_cli.logs.keys.check_entries` and
    :func:`~evolt_cli.logs.keys.decide_keys`) is then worked out once per shape.

    The fast reader also shares the entries themselves: every snapshot of the
    same entries text holds the very same tuple of entries, which carry no
    position.  ``at`` is then ``(file, line, column)`` of that text's start, and
    ``shape`` says where each entry lies from there; :func:`entry_pos` works an
    entry's position out when a message needs it.
    """

    episode: str
    time: int | float
    entries: tuple[Entry, ...]
    pos: Pos | None = field(default=None, compare=False)
    shape: object = field(default=None, compare=False, repr=False)
    at: tuple[str, int, int] | None = field(default=None, compare=False, repr=False)


class Layout:
    """Where the entries of one entries text lie (a snapshot's ``shape`` from the fast reader), in two int arrays.

    Entry ``i``'s '[' is ``lines[i]`` lines below the text's start, at
    column ``cols[i]`` of its line, or, on the first line, ``cols[i]``
    columns after the start.  ``layout[i]`` gives ``(None, None, lines[i],
    cols[i])``.  Two arrays of machine ints instead of a tuple per entry: a
    planning log, whose every snapshot is a new text of hundreds of entries,
    keeps one layout per snapshot (issue 26).
    """

    __slots__ = ("lines", "cols")

    def __init__(self, lines: "array[int]", cols: "array[int]") -> None:
        self.lines = lines
        self.cols = cols

    def __len__(self) -> int:
        return len(self.cols)

    def __getitem__(self, i: int) -> tuple[None, None, int, int]:
        return (None, None, self.lines[i], self.cols[i])


class OneALine(Layout):
    """The layout of ``n`` entries one a line, on lines 1, 2, ... below the text's start, all at column ``col``.

    What :class:`Layout` says for such a text, in two ints: a planning log's
    snapshot (a new entries text of hundreds of entries each) would
    otherwise keep two arrays of them.
    """

    __slots__ = ("n", "col")

    def __init__(self, n: int, col: int) -> None:
        self.n = n
        self.col = col
        self.lines = range(1, n + 1)
        self.cols = _Repeat(col, n)

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i: int) -> tuple[None, None, int, int]:
        return (None, None, self.lines[i], self.col)


class _Repeat:
    """``col``, ``n`` times, as a read-only sequence (:class:`OneALine`'s ``cols``)."""

    __slots__ = ("col", "n")

    def __init__(self, col: int, n: int) -> None:
        self.col, self.n = col, n

    def __len__(self) -> int:
        return self.n

    def __getitem__(self, i: int) -> int:
        range(self.n)[i]  # an IndexError as a sequence gives it
        return self.col


def entry_pos(snapshot: Snapshot, i: int) -> Pos | None:
    """Where entry ``i`` of ``snapshot`` is written (its '[' or, for ``state/2``, its name)."""
    pos = snapshot.entries[i].pos
    if pos is not None or snapshot.at is None:
        return pos
    file, line, column = snapshot.at
    _, _, lines_down, k = snapshot.shape[i]  # type: ignore[index]  # the fast reader's layout
    return Pos(file, line + lines_down, k if lines_down else column + k)


@dataclass(frozen=True, slots=True)
class ActionFact:
    name: str
    episode: str
    time: int | float
    params: tuple[Value, ...]
    pos: Pos | None = field(default=None, compare=False)


@dataclass
class Log:
    """Everything read from the data files, keys decided."""

    snapshots: dict[str, list[Snapshot]]  # per episode, sorted by time
    actions: list[ActionFact]  # sorted by (episode, time, name, position)
    keys: dict[str, int]
    inferred_keys: tuple[str, ...]
    files: tuple[str, ...]
    _times: dict[str, list[int | float]] = field(default_factory=dict, repr=False)
    _cache: "FeatureCache | None" = field(default=None, repr=False)

    def times(self, episode: str) -> list[int | float]:
        if episode not in self._times:
            self._times[episode] = [s.time for s in self.snapshots.get(episode, [])]
        return self._times[episode]

    @property
    def features(self) -> "FeatureCache":
        """``log.features(snapshot)``: the feature map of a snapshot (a :class:`~evolt_cli.logs.features.FeatureCache`).

        The cache itself, so that the fold's call per occurrence is one call.
        """
        if self._cache is None:
            self._cache = FeatureCache(self.keys)
        return self._cache

    def around(self, episode: str, time: int | float) -> tuple[int | None, int | None]:
        """Indices of the pre-state (latest <= time) and post-state (earliest > time)."""
        times = self.times(episode)
        i = bisect.bisect_right(times, time)
        return (i - 1 if i > 0 else None), (i if i < len(times) else None)


# -- pass 1: facts -------------------------------------------------------------


@dataclass
class Reader:
    """Checks parsed facts and collects the records and errors of a whole input."""

    types: TypeSystem
    errors: list[EvoltError] = field(default_factory=list)
    snapshots: list[Snapshot] = field(default_factory=list)
    actions: list[ActionFact] = field(default_factory=list)
    _validators: dict[str, Callable[[Term], Term]] = field(default_factory=dict)
    _unexpected_seen: dict[tuple[str, str], list] = field(default_factory=dict)

    def fail(self, message: str, pos: Pos | None, hint: str | None = None, related=()) -> None:
        self.errors.append(DataError(message, pos, hint, tuple(related)))

    def read_clauses(self, clauses: Iterable[Term], episode: str = DEFAULT_EPISODE) -> str:
        """Read clauses in order, starting in ``episode``; return the episode in force after them."""
        for clause in clauses:
            episode = self.read_fact(clause, episode)
        return episode

    def read_fact(self, clause: Term, episode: str) -> str:
        """Read one fact; returns the episode that the next fact belongs to."""
        name = clause.name if isinstance(clause, (Atom, Struct)) else None
        arity = len(clause.args) if isinstance(clause, Struct) else 0
        if name == "state_spec" and arity == 2:
            self._state(clause, episode, self._entry_spec)  # type: ignore[arg-type]
        elif name == "state" and arity == 2:
            self._state(clause, episode, self._entry_key_value)  # type: ignore[arg-type]
        elif name == "action" and arity == 3:
            self._action(clause, episode)  # type: ignore[arg-type]
        elif name == "episode" and arity == 1:
            return term_to_text(clause.args[0])  # type: ignore[union-attr]
        elif name == ":-" and arity == 1:
            pass  # a directive (e.g. discontiguous/1) is for Prolog, not for us
        else:
            self._unexpected(clause, name, arity)
        return episode

    def _unexpected(self, clause: Term, name: str | None, arity: int) -> None:
        """One error per kind of unexpected fact and file, counting the rest."""
        shown = term_to_text(clause) if name is None else f"{name}/{arity}"
        file = clause.pos.file if clause.pos else ""
        theory = name in _THEORY_FACTS
        kind = "a theory fact" if theory else f"fact {shown}"
        first = self._unexpected_seen.get((file, kind))
        if first is not None:
            first[1] += 1
            first[0].message = f"{first[2]} ({first[1]} such facts in this file)"
            return
        if theory:
            message = "this looks like a theory file, not a log"
            hint = "theories are written by `evolt learn`; compare two with `evolt diff`"
        else:
            message = f"unexpected fact {shown} in a log file"
            hint = (
                "log files hold state_spec/2, state/2, action/3 and episode/1 facts; "
                "background knowledge goes into a --bk file"
            )
            meant = misspelt_log_fact(name) if name is not None else None
            if meant is not None:
                hint = f"did you mean {meant}? " + hint
        error = DataError(message, clause.pos, hint)
        self.errors.append(error)
        self._unexpected_seen[(file, kind)] = [error, 1, message]

    # -- values ------------------------------------------------------------
    def value(self, term: Term, where: str) -> Value | None:
        """A typed (or literal) component as a validated Value."""
        if is_typed(term):
            content, type_term = term.args  # type: ignore[union-attr]
            if isinstance(type_term, Num):
                self.fail(
                    f"the type comes after the value: {term_to_text(term)}",
                    term.pos,
                    f"write {term_to_text(type_term)}:{term_to_text(content)}",
                )
                return None
            if not isinstance(type_term, Atom):
                self.fail(f"a type must be an atom, not {term_to_text(type_term)}", type_term.pos or term.pos)
                return None
            type_name = type_term.name
        elif isinstance(term, Num):
            content, type_name = term, "num"
        elif isinstance(term, Atom) and term.name != "[]":
            content, type_name = term, "obj"
        else:
            self.fail(
                f"{where} {term_to_text(term)} has no type",
                term.pos,
                "write it typed, for example [9, 14]:pos",
            )
            return None
        resolved = self.types.resolve(type_name)
        if self.types.is_class(type_name):
            members = ", ".join(sorted(self.types.classes[resolved]))  # type: ignore[index]
            self.fail(
                f"'{type_name}' is a class of types, not a type",
                (type_term.pos if is_typed(term) else None) or term.pos,  # type: ignore[union-attr]
                f"give the value one of its types: {members}",
            )
            return None
        if resolved is None or not self.types.is_type(type_name):
            self.fail(
                f"unknown type '{type_name}'",
                (type_term.pos if is_typed(term) else None) or term.pos,  # type: ignore[union-attr]
                self.types.unknown_type_hint(type_name),
            )
            return None
        try:
            normal = self._validator(resolved)(content)
        except ValueError as exc:
            self.fail(f"{exc}: {term_to_text(term)}", term.pos)
            return None
        return Value(normal, resolved)

    def _validator(self, type_name: str) -> Callable[[Term], Term]:
        found = self._validators.get(type_name)
        if found is None:
            types = self.types

            def found(term: Term, _t: str = type_name) -> Term:
                return types.validate(term, _t)

            self._validators[type_name] = found
        return found

    def time(self, term: Term, what: str) -> int | float | None:
        if isinstance(term, Num):
            return term.value
        self.fail(f"the time stamp of {what} must be a number, not {term_to_text(term)}", term.pos)
        return None

    # -- facts -------------------------------------------------------------
    def _state(self, clause: Struct, episode: str, read_entry) -> None:
        t_term, entries_term = clause.args
        time = self.time(t_term, "a state")
        items = list_items(entries_term)
        if items is None:
            self.fail("the entries of a state must be a list", entries_term.pos or clause.pos)
            return
        entries = []
        for item in items:
            entry = read_entry(item)
            if entry is not None:
                entries.append(entry)
        if time is not None and len(entries) == len(items):
            self.snapshots.append(Snapshot(episode, time, tuple(entries), clause.pos))

    def _entry_spec(self, item: Term) -> Entry | None:
        parts = list_items(item)
        if not parts or len(parts) < 2 or not isinstance(parts[0], Atom):
            self.fail(
                f"a state entry is [Name, Value:type, ...], not {term_to_text(item)}",
                item.pos,
                "for example [r_pos, [9, 14]:pos]",
            )
            return None
        values = [self.value(c, "the component") for c in parts[1:]]
        if any(v is None for v in values):
            return None
        return Entry(parts[0].name, tuple(values), item.pos or parts[0].pos)  # type: ignore[arg-type]

    def _entry_key_value(self, item: Term) -> Entry | None:
        typed = is_typed(item)
        pair = item.args[0] if typed else item  # type: ignore[union-attr]
        if not (isinstance(pair, Struct) and pair.name == "-" and len(pair.args) == 2 and isinstance(pair.args[0], Atom)):
            self.fail(
                f"a state/2 entry is Name-Value:type, not {term_to_text(item)}",
                item.pos,
                "for example x-5:num",
            )
            return None
        name, content = pair.args
        component = Struct(":", (content, item.args[1]), content.pos) if typed else content  # type: ignore[union-attr]
        value = self.value(component, "the value")
        if value is None:
            return None
        return Entry(name.name, (value,), item.pos)  # type: ignore[union-attr]

    def _action(self, clause: Struct, episode: str) -> None:
        name, t_term, params_term = clause.args
        if not isinstance(name, Atom):
            self.fail(f"an action name must be an atom, not {term_to_text(name)}", name.pos or clause.pos)
            return
        time = self.time(t_term, "an action")
        items = list_items(params_term)
        if items is None:
            self.fail("the parameters of an action must be a list", params_term.pos or clause.pos, "write [] for none")
            return
        params = [self.value(p, "the parameter") for p in items]
        if time is None or any(p is None for p in params):
            return
        self.actions.append(ActionFact(name.name, episode, time, tuple(params), clause.pos))  # type: ignore[arg-type]
