"""Loading background knowledge (docs/background-knowledge.md#types, docs/background-knowledge.md#candidate-relations-what-explains-a-change and docs/commands.md).

Background knowledge is a sequence of files: ``bk/std.pl`` first (unless
``--no-std``), then every ``--bk`` file in the order given.  Each file is
parsed and its clauses are sorted into three piles:

* **declarations** -- ``type/1``, ``type/2``, ``alias/2``, ``class/2`` facts go
  to the :class:`~evolt_cli.knowledge.types.TypeSystem`; ``key(Name, N)`` facts to
  :attr:`BackgroundKnowledge.keys`.  Declarations add up across files;
* **predicates** -- every other clause, grouped by name and arity in file
  order.  A predicate defined again in a *later* file replaces the earlier
  file's clauses (with a note), so a user's ``--bk`` can swap the standard
  ``travel_x/3`` for a domain-specific one;
* and, once every file is read (so that a type may be declared after its
  first use), the **candidate relations**: predicates of arity 2 or 3 whose
  every clause has a typed argument ``Arg:type`` in every head position.
  Their declared types must be known types or classes; each one is resolved
  through the aliases once, here, so that matching a value against a head is a
  dictionary lookup later.

Errors do not stop the loading: every file is read to the end and all the
errors found are raised together (an :class:`~evolt_cli.errors.ErrorList`),
as ``evolt check`` promises.  Only *causes* are reported: when a file has a
syntax error, the clause it spoils is lost, and if that clause declared a
type (its text reads ``type(pos3, ...`` or ``alias(pos3, ...``), an "unknown
type 'pos3'" found in a later head is only a consequence and is not reported.

A file of nothing but logged facts (``state_spec/2``, ``action/3``) given as
background knowledge is a mix-up of the command line, and said so.

>>> from evolt_cli.syntax.parser import parse_text
>>> bk = knowledge_from_terms(parse_text('''
...     key(obj_pos, 1).
...     inc(X:num, Y:num) :- Y =:= X + 1.
...     helper(X) :- X > 0.
... ''', "doc.pl"))
>>> sorted(bk.candidates), sorted(bk.predicates)
([('inc', 2)], [('helper', 1), ('inc', 2)])
>>> bk.candidates[('inc', 2)].head_types
(('num', 'num'),)
>>> bk.keys['obj_pos'][0]
1
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

from ..sld.builtins import BUILTIN_PREDICATES
from ..resources import resource_path
from ..errors import BKError, ErrorList, EvoltError, Related
from ..syntax.parsecache import parse_known
from ..syntax.parser import read_source
from ..syntax.terms import Atom, Num, Pos, Struct, Term, is_typed
from .types import TypeSystem

STD_NAME = "bk/std.pl"
"""How the standard background knowledge is named in messages and theories."""

_DECLARATIONS = {("type", 1), ("type", 2), ("alias", 2), ("class", 2)}


@dataclass(frozen=True, slots=True)
class Clause:
    """One clause: its head, its body (``true`` for a fact), where it starts."""

    head: Term
    body: Term
    pos: Pos | None


@dataclass(frozen=True, slots=True)
class Relation:
    """A candidate relation (docs/background-knowledge.md#candidate-relations-what-explains-a-change)."""

    name: str
    arity: int
    clauses: tuple[Clause, ...]
    head_types: tuple[tuple[str, ...], ...]  # per clause, resolved declared types


@dataclass
class BackgroundKnowledge:
    types: TypeSystem
    keys: dict[str, tuple[int, Pos | None]] = field(default_factory=dict)
    predicates: dict[tuple[str, int], tuple[Clause, ...]] = field(default_factory=dict)
    candidates: dict[tuple[str, int], Relation] = field(default_factory=dict)
    files: tuple[str, ...] = ()
    notes: list[str] = field(default_factory=list)


def std_bk_path() -> Path:
    """``bk/std.pl``: package data in a wheel, the top-level ``bk/`` in a checkout."""
    return resource_path("bk", "std.pl")


def load_bk(files: Sequence[str], use_std: bool = True) -> BackgroundKnowledge:
    """Read the standard BK (unless ``use_std`` is false) and then ``files``."""
    loader = _Loader(TypeSystem())
    if use_std:
        loader.add_text(std_bk_path().read_text(encoding="utf-8"), STD_NAME)
    for name in files:
        try:
            text = read_source(name)
        except EvoltError as err:
            loader.errors.append(err)
            continue
        loader.add_text(text, str(name))
    return loader.finish()


def knowledge_from_terms(
    terms: Iterable[Term], file: str = "<terms>", types: TypeSystem | None = None
) -> BackgroundKnowledge:
    """Background knowledge from clauses already parsed (tests, doctests, tools).

    Without ``types`` the paper's type table is assumed
    (:meth:`TypeSystem.standard_core`), so a snippet need not declare it.
    """
    loader = _Loader(types if types is not None else TypeSystem.standard_core())
    loader.add_terms(tuple(terms), file)
    return loader.finish()


class _Loader:
    """Accumulates files; :meth:`finish` classifies and raises collected errors."""

    def __init__(self, types: TypeSystem) -> None:
        self.types = types
        self.keys: dict[str, tuple[int, Pos | None]] = {}
        self.clauses: dict[tuple[str, int], list[Clause]] = {}
        self.owner: dict[tuple[str, int], str] = {}
        self.files: list[str] = []
        self.notes: list[str] = []
        self.errors: list[EvoltError] = []
        self.spoiled: list[str] = []  # the text of every file with a syntax error

    def add_text(self, text: str, file: str) -> None:
        terms, errors = parse_known(text, file)
        self.errors.extend(errors)
        if errors:
            self.spoiled.append(text)
        self.add_terms(terms, file)

    def add_terms(self, terms: tuple[Term, ...], file: str) -> None:
        self.files.append(file)
        facts = [t for t in terms if not _is_directive(t)]  # an imported log declares multifile/discontiguous
        if any(_is_logged_fact(t) for t in facts) and all(_is_logged_fact(t) or _is_marker(t) for t in facts):
            what = "states" if any(t.name in ("state_spec", "state") for t in facts) else "actions"  # type: ignore[union-attr]
            terms = tuple(facts)
            self.errors.append(
                BKError(
                    f"this file holds logged {what}, not background knowledge: give it as a log, not after --bk",
                    terms[0].pos,
                    hint="evolt learn STATES ACTIONS --bk BK: the logs come first, without --bk",
                )
            )
            return
        for term in terms:
            try:
                self.add_clause(term, file)
            except EvoltError as err:
                self.errors.append(err)

    def add_clause(self, term: Term, file: str) -> None:
        pos = term.pos
        if isinstance(term, Struct) and term.name == ":-" and len(term.args) == 1:
            self.notes.append(f"{pos}: directive ignored (EVOLT does not run directives)")
            return
        head, body = _split(term)
        if not isinstance(head, (Atom, Struct)):
            raise BKError("a clause head must be an atom or a compound term", pos)
        key = (head.name, len(head.args) if isinstance(head, Struct) else 0)
        if key in _DECLARATIONS or key == ("key", 2):
            self.declare(head, body, key, pos)
            return
        if key in BUILTIN_PREDICATES:
            raise BKError(
                f"{key[0]}/{key[1]} is a built-in predicate and cannot be redefined",
                pos,
                hint="rename the predicate",
            )
        self.define(key, Clause(head, body, pos), file)

    def declare(self, head: Term, body: Term, key: tuple[str, int], pos: Pos | None) -> None:
        if not (isinstance(body, Atom) and body.name == "true"):
            raise BKError(f"a {key[0]}/{key[1]} declaration must be a fact", pos)
        if key == ("key", 2):
            self.declare_key(head, pos)  # type: ignore[arg-type]
            return
        try:
            self.types.add_declaration(head, pos)
        except ValueError as err:
            raise BKError(str(err), pos) from None

    def declare_key(self, head: Struct, pos: Pos | None) -> None:
        name, count = head.args
        if not isinstance(name, Atom) or not (
            isinstance(count, Num) and isinstance(count.value, int) and count.value >= 0
        ):
            raise BKError("key/2 takes an entry name and a number of components: key(obj_pos, 1).", pos)
        old = self.keys.get(name.name)
        if old is not None and old[0] != count.value:
            related = (Related(old[1], "first declared here"),) if old[1] else ()
            raise BKError(
                f"conflicting key declarations for '{name.name}': {old[0]} and {count.value}", pos, related=related
            )
        self.keys.setdefault(name.name, (count.value, pos))

    def define(self, key: tuple[str, int], clause: Clause, file: str) -> None:
        owner = self.owner.get(key)
        if owner is not None and owner != file:
            self.notes.append(f"{key[0]}/{key[1]} from {file} replaces the definition from {owner}")
            self.clauses[key] = []
        self.owner[key] = file
        self.clauses.setdefault(key, []).append(clause)

    # -- classification -------------------------------------------------------
    def finish(self) -> BackgroundKnowledge:
        predicates = {key: tuple(cs) for key, cs in self.clauses.items()}
        candidates = {}
        for key, clauses in predicates.items():
            relation = self.candidate(key, clauses)
            if relation is not None:
                candidates[key] = relation
        if self.errors:
            raise self.errors[0] if len(self.errors) == 1 else ErrorList(self.errors)
        return BackgroundKnowledge(
            types=self.types,
            keys=dict(self.keys),
            predicates=predicates,
            candidates=candidates,
            files=tuple(self.files),
            notes=list(self.notes),
        )

    def candidate(self, key: tuple[str, int], clauses: tuple[Clause, ...]) -> Relation | None:
        name, arity = key
        if arity not in (2, 3):
            return None
        typed = [all(is_typed(a) for a in c.head.args) for c in clauses]  # type: ignore[union-attr]
        if not all(typed):
            if any(typed):
                bad = clauses[typed.index(False)]
                self.notes.append(
                    f"{name}/{arity} is not a candidate relation: the clause at {bad.pos} has an untyped argument"
                )
            return None
        rows = [self.head_types(c, key) for c in clauses]
        if any(row is None for row in rows):
            return None
        return Relation(name, arity, clauses, tuple(rows))  # type: ignore[arg-type]

    def head_types(self, clause: Clause, key: tuple[str, int]) -> tuple[str, ...] | None:
        row: list[str] = []
        for i, arg in enumerate(clause.head.args, start=1):  # type: ignore[union-attr]
            declared = arg.args[1]
            where = declared.pos or arg.pos or clause.pos
            if not isinstance(declared, Atom):
                self.errors.append(
                    BKError(f"argument {i} of {key[0]}/{key[1]} must be typed with a type name (X:num)", where)
                )
                return None
            resolved = self.types.resolve(declared.name)
            if resolved is None and self.lost_declaration(declared.name):
                return None  # declared by a clause a syntax error spoiled: report the cause only
            if resolved is None:
                self.errors.append(
                    BKError(
                        f"unknown type '{declared.name}' in the head of {key[0]}/{key[1]}",
                        where,
                        hint=self.unknown_hint(declared.name),
                    )
                )
                return None
            row.append(resolved)
        return tuple(row)

    def lost_declaration(self, name: str) -> bool:
        pattern = re.compile(r"\b(?:type|alias)\s*\(\s*" + re.escape(name) + r"\b")
        return any(pattern.search(text) for text in self.spoiled)

    def unknown_hint(self, name: str) -> str:
        guess = self.types.closest(name)
        known = ", ".join(self.types.known_types())
        if guess:
            return f"did you mean '{guess}'? known types: {known}"
        return f"known types: {known}; declare new ones with type/1 or type/2"


_LOGGED = {("state_spec", 2), ("state", 2), ("action", 3)}


def _is_logged_fact(term: Term) -> bool:
    return isinstance(term, Struct) and (term.name, len(term.args)) in _LOGGED


def _is_marker(term: Term) -> bool:
    """``episode(Id).``: a log's marker (alone, it could be knowledge)."""
    return isinstance(term, Struct) and term.name == "episode" and len(term.args) == 1


def _is_directive(term: Term) -> bool:
    return isinstance(term, Struct) and term.name == ":-" and len(term.args) == 1


def _split(term: Term) -> tuple[Term, Term]:
    if isinstance(term, Struct) and term.name == ":-" and len(term.args) == 2:
        return term.args[0], term.args[1]
    return term, Atom("true")
