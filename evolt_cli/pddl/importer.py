"""PDDL in: a PDDL 2.1 domain and N-SAM/SAM trajectories become EVOLT logs.

``evolt import pddl DOMAIN TRAJECTORY... -o DIR`` turns planning data into the
three files ``evolt learn`` reads: ``states.pl``, ``actions.pl`` and the
background knowledge ``domain.pl``.  This module owns the whole way there, in
three steps.

**Reading s-expressions.**  PDDL is Lisp-like: :func:`parse_sexprs` splits the
text into tokens -- ``(``, ``)`` and maximal runs of anything else, with ``;``
comments to the end of the line -- and builds nested :class:`SList` /
:class:`Sym` nodes, each carrying its :class:`~evolt_cli.errors.Pos`, so that
every later complaint points into the PDDL file.  PDDL is case-insensitive:
symbols are lower-cased as they are read.  A ``)`` without its ``(`` and a
``(`` never closed are :class:`~evolt_cli.errors.ParseError`\\ s.

**The domain.**  :func:`read_domain` reads ``(define (domain N) ...)``: the
``:types`` (with their parents), the ``:predicates`` and ``:functions`` (name
and typed parameters, ``- number`` after a function allowed) and every
``:action`` with its ``:parameters``, ``:precondition`` and ``:effect`` (kept
as s-expressions; :func:`effects_of` lists an action's effects in a
parameter-independent form, which is what the tests compare).  Other sections
(``:requirements``, ``:constants``, ...) are skipped; a ``:durative-action``
is refused, since EVOLT pairs each action with the states around one instant.

**Trajectories.**  The format N-SAM and SAM publish: one list holding
``(:init ATOM...)``, then alternately ``(operator: (NAME OBJ...))`` and
``(:state ATOM...)``.  An atom is ``(p o1 .. on)`` for a predicate that holds
or ``(= (f o1 .. on) V)`` for a numeric fluent.  An operator the domain does
not declare, one with the wrong number of arguments, or a state naming an
undeclared predicate or function is a :class:`~evolt_cli.errors.DataError`
located at the offending symbol.

**The logs** (:func:`import_pddl`).  One ``episode(Id).`` per trajectory, ``Id``
its file name without extension, lower-cased, every character other than a
letter, digit or ``_`` replaced by ``_``; episodes are written in the order
of their ids, whatever the order of the files.  State ``k`` (the init state is
state 0) is stamped ``2k + 1`` and operator ``i`` (from 1) ``2i``, so each
action lies between its pre- and post-state (the paper's layout, docs/logs.md#how-an-action-is-paired-with-its-states).

* a fluent ``(= (f o1 .. on) v)`` is the entry ``[f, o1:obj, .., on:obj, v:num]``
  and ``domain.pl`` declares ``key(f, n).`` (no key for ``n = 0``);
* a predicate is ``[p, o1:obj, .., on:obj, 1:bool]`` while it holds and
  ``0:bool`` while it does not, over the ground atoms that hold somewhere in
  the episode, so every snapshot of an episode lists the same atoms (a closed
  world per episode); ``domain.pl`` declares ``key(p, n).``;
* an operator ``(name o1 .. on)`` is ``action(name, T, [o1:obj, .., on:obj])``.

PDDL names are kept: a name that is not a plain Prolog atom (``fuel-used``)
is written quoted (``'fuel-used'``), and the exporter writes it back as it is.
Entries are sorted by their text and files end with one newline, so the same
inputs give the same bytes.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

from ..errors import DataError, ParseError, Pos, Related
from ..syntax.parser import read_source
from ..syntax.printer import format_number, quote_atom

# --------------------------------------------------------------------------
# S-expressions with positions
# --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Sym:
    """One symbol or number token (lower-cased)."""

    text: str
    pos: Pos


@dataclass(frozen=True, slots=True)
class SList:
    """A parenthesised list; ``pos`` is where its ``(`` is."""

    items: tuple["SExpr", ...]
    pos: Pos

    def head(self) -> str | None:
        return self.items[0].text if self.items and isinstance(self.items[0], Sym) else None


SExpr = Sym | SList

_TOKEN = re.compile(r"\s+|;[^\n]*|\(|\)|[^\s();]+")


def parse_sexprs(text: str, file: str) -> list[SExpr]:
    """Every top-level s-expression of ``text``.

    >>> [str(x.pos) for x in parse_sexprs("(a (b 1)) c", "f.pddl")]
    ['f.pddl:1:1', 'f.pddl:1:11']
    >>> parse_sexprs("(a", "f.pddl")
    Traceback (most recent call last):
    evolt_cli.errors.ParseError: f.pddl:1:1: this '(' is never closed
    """
    stack: list[tuple[Pos, list[SExpr]]] = [(Pos(file, 1, 1), [])]
    line, line_start = 1, 0
    for match in _TOKEN.finditer(text):
        token, start = match.group(), match.start()
        pos = Pos(file, line, start - line_start + 1)
        if token[0].isspace() or token[0] == ";":
            newlines = token.count("\n")
            if newlines:
                line += newlines
                line_start = start + token.rindex("\n") + 1
        elif token == "(":
            stack.append((pos, []))
        elif token == ")":
            if len(stack) == 1:
                raise ParseError("unexpected ')': no '(' is open here", pos, "remove it, or add the missing '('")
            opened, items = stack.pop()
            stack[-1][1].append(SList(tuple(items), opened))
        else:
            stack[-1][1].append(Sym(token.lower(), pos))
    if len(stack) > 1:
        opened = stack[-1][0]
        raise ParseError("this '(' is never closed", opened, "add the missing ')' (parentheses must balance)")
    return stack[0][1]


def sexpr_text(x: SExpr) -> str:
    """The s-expression as PDDL text, on one line."""
    return x.text if isinstance(x, Sym) else "(" + " ".join(sexpr_text(i) for i in x.items) + ")"


def number(text: str) -> int | float | None:
    """A PDDL number literal as ``int`` or ``float``; ``None`` for a name."""
    if re.fullmatch(r"[-+]?\d+", text):
        return int(text)
    if re.fullmatch(r"[-+]?(\d+\.\d*|\.\d+|\d+)([eE][-+]?\d+)?", text):
        return float(text)
    return None


def _expected(what: str, got: SExpr | None, near: Pos, hint: str | None = None) -> ParseError:
    if got is None:
        return ParseError(f"expected {what}, found the end of the list", near, hint)
    return ParseError(f"expected {what}, found {sexpr_text(got)[:40]!r}", got.pos, hint)


def _list(x: SExpr | None, what: str, near: Pos, hint: str | None = None) -> SList:
    if not isinstance(x, SList):
        raise _expected(what, x, near, hint)
    return x


def _sym(x: SExpr | None, what: str, near: Pos, hint: str | None = None) -> Sym:
    if not isinstance(x, Sym):
        raise _expected(what, x, near, hint)
    return x


# --------------------------------------------------------------------------
# The domain
# --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Signature:
    """A predicate, function or action: its name and typed parameters."""

    name: str
    params: tuple[tuple[str, str], ...]  # (?var, type)
    pos: Pos


@dataclass(frozen=True, slots=True)
class Action:
    signature: Signature
    precondition: SExpr | None
    effect: SExpr | None


@dataclass
class Domain:
    name: str
    file: str
    types: dict[str, str] = field(default_factory=dict)  # type -> parent
    predicates: dict[str, Signature] = field(default_factory=dict)
    functions: dict[str, Signature] = field(default_factory=dict)
    actions: dict[str, Action] = field(default_factory=dict)


def _typed_list(items: Sequence[SExpr], near: Pos) -> list[tuple[Sym, str]]:
    """``a b - t c`` -> ``[(a, t), (b, t), (c, object)]``; ``(either t u)`` allowed.

    ``a b -t`` (no space after the dash, as some published domains write it)
    is read as ``a b - t``: a PDDL name never starts with ``-``.
    """
    out: list[tuple[Sym, str]] = []
    pending: list[Sym] = []
    i = 0
    while i < len(items):
        item = items[i]
        if isinstance(item, Sym) and len(item.text) > 1 and item.text[0] == "-" and number(item.text) is None:
            if not pending:
                raise ParseError("a '-' must stand between names and their type", item.pos, "write ?x ?y - type")
            out.extend((p, item.text[1:]) for p in pending)
            pending, i = [], i + 1
            continue
        if isinstance(item, Sym) and item.text == "-":
            if not pending or i + 1 >= len(items):
                raise ParseError("a '-' must stand between names and their type", item.pos, "write ?x ?y - type")
            kind = items[i + 1]
            type_name = kind.text if isinstance(kind, Sym) else sexpr_text(kind)
            out.extend((p, type_name) for p in pending)
            pending, i = [], i + 2
            continue
        pending.append(_sym(item, "a name", near))
        i += 1
    out.extend((p, "object") for p in pending)
    return out


def _signature(x: SExpr, what: str, near: Pos) -> Signature:
    decl = _list(x, f"a {what} declaration like (name ?x - type)", near)
    name = _sym(decl.items[0] if decl.items else None, f"the {what}'s name", decl.pos)
    params = _typed_list(decl.items[1:], decl.pos)
    return Signature(name.text, tuple((p.text, t) for p, t in params), name.pos)


def _declare(table: dict[str, Signature], sig: Signature, what: str) -> None:
    if sig.name in table:
        first = table[sig.name]
        raise DataError(f"{what} {sig.name} is declared twice", sig.pos, "declare it once", (Related(first.pos, "first declared here"),))
    table[sig.name] = sig


def _functions(items: Sequence[SExpr], domain: Domain, near: Pos) -> None:
    i = 0
    while i < len(items):
        _declare(domain.functions, _signature(items[i], "function", near), "function")
        i += 1
        if i < len(items) and isinstance(items[i], Sym) and items[i].text == "-":  # `- number`
            i += 2
        elif i < len(items) and isinstance(items[i], Sym) and items[i].text.startswith("-"):  # `-number`
            i += 1


def _action(section: SList, domain: Domain) -> None:
    name = _sym(section.items[1] if len(section.items) > 1 else None, "the action's name", section.pos)
    parts: dict[str, SExpr] = {}
    rest = section.items[2:]
    for key, value in zip(rest[::2], rest[1::2]):
        parts[_sym(key, "an action keyword (:parameters, :precondition, :effect)", section.pos).text] = value
    if len(rest) % 2:
        raise _expected("a value after the keyword", None, rest[-1].pos)
    params = parts.get(":parameters")
    typed = _typed_list(_list(params, "(?x - type ...)", name.pos).items, name.pos) if params is not None else []
    sig = Signature(name.text, tuple((p.text, t) for p, t in typed), name.pos)
    if sig.name in domain.actions:
        first = domain.actions[sig.name].signature
        raise DataError(f"action {sig.name} is defined twice", sig.pos, "define it once", (Related(first.pos, "first defined here"),))
    domain.actions[sig.name] = Action(sig, parts.get(":precondition"), parts.get(":effect"))


def read_domain(path: str) -> Domain:
    """The PDDL domain at ``path`` (errors located in it)."""
    text = read_source(path)
    exprs = parse_sexprs(text, path)
    start = Pos(path, 1, 1)
    hint = "a PDDL domain is one (define (domain NAME) ...) form"
    if len(exprs) != 1 or not isinstance(exprs[0], SList) or exprs[0].head() != "define":
        raise _expected("(define (domain NAME) ...)", exprs[0] if exprs else None, start, hint)
    define = exprs[0]
    header = _list(define.items[1] if len(define.items) > 1 else None, "(domain NAME)", define.pos, hint)
    if header.head() != "domain" or len(header.items) != 2:
        raise _expected("(domain NAME)", header, define.pos, "this looks like a problem file, not a domain" if header.head() == "problem" else hint)
    domain = Domain(_sym(header.items[1], "the domain's name", header.pos).text, path)
    for section in define.items[2:]:
        section = _list(section, "a domain section like (:predicates ...)", define.pos)
        key, items = section.head(), section.items[1:]
        if key == ":types":
            domain.types.update((s.text, t) for s, t in _typed_list(items, section.pos))
        elif key == ":predicates":
            for item in items:
                _declare(domain.predicates, _signature(item, "predicate", section.pos), "predicate")
        elif key == ":functions":
            _functions(items, domain, section.pos)
        elif key == ":action":
            _action(section, domain)
        elif key == ":durative-action":
            raise DataError("durative actions are not read", section.items[0].pos, "EVOLT reads instantaneous :action definitions")
        elif key is None:
            raise _expected("a section keyword like :predicates", section.items[0] if section.items else None, section.pos)
    for name in domain.predicates.keys() & domain.functions.keys():
        sig = domain.functions[name]
        raise DataError(f"{name} is both a predicate and a function", sig.pos, "rename one of them")
    return domain


def conjuncts(x: SExpr | None) -> list[SExpr]:
    """The parts of a (nested) ``(and ...)``; nothing for None, the thing itself otherwise."""
    if x is None:
        return []
    if isinstance(x, SList) and x.head() == "and":
        return [c for item in x.items[1:] for c in conjuncts(item)]
    return [x]


def _renamed(x: SExpr, names: dict[str, str]) -> str:
    if isinstance(x, Sym):
        return names.get(x.text, x.text)
    items = [_renamed(i, names) for i in x.items]
    if len(items) == 3 and items[0] in ("*", "+"):  # commutative: one order
        items[1:] = sorted(items[1:])
    return "(" + " ".join(items) + ")"


def effects_of(action: Action) -> list[str]:
    """The action's effects as sorted texts, parameters renamed ``?1``, ``?2``, ...

    So two domains that name parameters differently (``?t`` or ``?p1``), or
    write a product or a sum the other way round, but mean the same effects
    give the same list.
    """
    names = {var: f"?{i}" for i, (var, _) in enumerate(action.signature.params, 1)}
    return sorted(_renamed(e, names) for e in conjuncts(action.effect))


# --------------------------------------------------------------------------
# Trajectories
# --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Step:
    """One operator call and the state after it."""

    operator: str
    args: tuple[str, ...]
    state: "State"


@dataclass(frozen=True, slots=True)
class State:
    atoms: frozenset[tuple[str, ...]]  # (p, o1, .., on)
    fluents: tuple[tuple[tuple[str, ...], int | float], ...]  # ((f, o1, ..), v), sorted


@dataclass(frozen=True, slots=True)
class Trajectory:
    episode: str
    file: str
    init: State
    steps: tuple[Step, ...]


def _close(name: str, known: Iterable[str]) -> str:
    near = difflib.get_close_matches(name, sorted(known), n=1)
    return f"did you mean {near[0]}?" if near else "the domain declares: " + (", ".join(sorted(known)) or "none")


def _ground(x: SList, table: dict[str, Signature], what: str, domain: Domain) -> tuple[str, ...]:
    name = _sym(x.items[0] if x.items else None, f"a {what} name", x.pos)
    if name.text not in table:
        hint = _close(name.text, table)
        raise DataError(f"{what} {name.text} is not declared in {domain.file}", name.pos, hint)
    args = tuple(_sym(a, "an object name", x.pos).text for a in x.items[1:])
    sig = table[name.text]
    if len(args) != len(sig.params):
        usage = " ".join([sig.name, *(v for v, _ in sig.params)])
        raise DataError(
            f"{what} {sig.name} takes {len(sig.params)} argument(s), not {len(args)}",
            name.pos,
            f"write ({usage})",
            (Related(sig.pos, "declared here"),),
        )
    return (name.text, *args)


def _state(x: SList, domain: Domain) -> State:
    atoms: set[tuple[str, ...]] = set()
    fluents: dict[tuple[str, ...], int | float] = {}
    for item in x.items[1:]:
        item = _list(item, "an atom (p o1 ...) or (= (f o1 ...) value)", x.pos)
        if item.head() == "=":
            if len(item.items) != 3:
                raise _expected("(= (f o1 ...) value)", item, x.pos)
            fluent = _ground(_list(item.items[1], "(f o1 ...)", item.pos), domain.functions, "function", domain)
            value = _sym(item.items[2], "a number", item.pos)
            v = number(value.text)
            if v is None:
                raise DataError(f"the value of {fluent[0]} must be a number, not {value.text}", value.pos)
            fluents[fluent] = v
        else:
            atoms.add(_ground(item, domain.predicates, "predicate", domain))
    return State(frozenset(atoms), tuple(sorted(fluents.items())))


def episode_id(path: str) -> str:
    """The episode a trajectory file becomes: its stem, lower-cased, as a plain atom.

    >>> episode_id("runs/Pfile-10.trajectory"), episode_id("3.trajectory")
    ('pfile_10', 'e_3')
    """
    stem = re.sub(r"[^a-z0-9_]", "_", Path(path).stem.lower())
    return stem if re.match(r"[a-z]", stem) else "e_" + stem


def read_trajectory(path: str, domain: Domain) -> Trajectory:
    """One trajectory file, checked against ``domain``."""
    exprs = parse_sexprs(read_source(path), path)
    hint = "a trajectory is ((:init ...) (operator: (name obj ...)) (:state ...) ...)"
    if len(exprs) != 1:
        raise _expected("one list holding the whole trajectory", exprs[1] if exprs else None, Pos(path, 1, 1), hint)
    whole = _list(exprs[0], "((:init ...) ...)", Pos(path, 1, 1), hint)
    init = _list(whole.items[0] if whole.items else None, "(:init ...)", whole.pos, hint)
    if init.head() != ":init":
        raise _expected("(:init ...)", init, whole.pos, hint)
    steps = []
    rest = whole.items[1:]
    for i in range(0, len(rest), 2):
        call = _list(rest[i], "(operator: (name obj ...))", whole.pos, hint)
        if call.head() != "operator:" or len(call.items) != 2:
            raise _expected("(operator: (name obj ...))", call, whole.pos, hint)
        op = _ground(_list(call.items[1], "(name obj ...)", call.pos), _action_table(domain), "operator", domain)
        after = _list(rest[i + 1] if i + 1 < len(rest) else None, "(:state ...) after the operator", call.pos, hint)
        if after.head() != ":state":
            raise _expected("(:state ...)", after, call.pos, hint)
        steps.append(Step(op[0], op[1:], _state(after, domain)))
    return Trajectory(episode_id(path), path, _state(init, domain), tuple(steps))


def _action_table(domain: Domain) -> dict[str, Signature]:
    return {name: a.signature for name, a in domain.actions.items()}


# --------------------------------------------------------------------------
# Writing the logs
# --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Imported:
    """The three files' texts and what they hold."""

    states: str
    actions: str
    domain: str
    episodes: int
    snapshots: int
    steps: int


def _obj(name: str) -> str:
    return f"{quote_atom(name)}:obj"


def _entries(state: State, atoms: Sequence[tuple[str, ...]]) -> list[str]:
    out = []
    for (name, *objs), value in state.fluents:
        out.append(((name, *objs), [quote_atom(name), *map(_obj, objs), f"{format_number(value)}:num"]))
    for atom in atoms:
        name, *objs = atom
        holds = "1" if atom in state.atoms else "0"
        out.append((atom, [quote_atom(name), *map(_obj, objs), f"{holds}:bool"]))
    return ["[" + ", ".join(parts) + "]" for _, parts in sorted(out)]


def _snapshot(time: int, entries: list[str]) -> str:
    if not entries:
        return f"state_spec({time}, []).\n"
    return f"state_spec({time}, [\n" + ",\n".join("    " + e for e in entries) + "\n]).\n"


def _header(domain_path: str, trajectories: Sequence[str], what: str) -> str:
    sources = " ".join([domain_path, *trajectories])
    return (
        f"% {what}\n% Generated by `evolt import pddl` from: {sources}\n"
        "% Regenerate with that command; do not edit.\n"
    )


def import_pddl(domain_path: str, trajectory_paths: Sequence[str]) -> Imported:
    """Read the domain and the trajectories; the texts of the three log files."""
    domain = read_domain(domain_path)
    trajectories = sorted((read_trajectory(p, domain) for p in trajectory_paths), key=lambda t: (t.episode, t.file))
    trajectory_paths = [t.file for t in trajectories]  # the order of the arguments does not matter
    seen: dict[str, Trajectory] = {}
    for t in trajectories:
        if t.episode in seen:
            raise DataError(
                f"{t.file} and {seen[t.episode].file} both become episode {t.episode}",
                Pos(t.file, 0, 0),
                "episodes are named after the trajectory files: rename one",
            )
        seen[t.episode] = t
    states = [_header(domain_path, trajectory_paths, "PDDL states: [p, o1:obj, .., 1:bool] while p holds, 0:bool while not; [f, o1:obj, .., v:num].")]
    actions = [_header(domain_path, trajectory_paths, "PDDL operators: action(name, T, [o1:obj, ...]), between states T-1 and T+1.")]
    snapshots = steps = 0
    for t in trajectories:
        run = [t.init, *(s.state for s in t.steps)]
        atoms = sorted(set().union(*(s.atoms for s in run)))
        states.append(f"episode({t.episode}).\n")
        actions.append(f"episode({t.episode}).\n")
        for k, state in enumerate(run):
            states.append(_snapshot(2 * k + 1, _entries(state, atoms)))
        for i, step in enumerate(t.steps, 1):
            args = ", ".join(map(_obj, step.args))
            actions.append(f"action({quote_atom(step.operator)}, {2 * i}, [{args}]).\n")
        snapshots += len(run)
        steps += len(t.steps)
    keys = sorted((name, len(sig.params)) for name, sig in {**domain.predicates, **domain.functions}.items())
    bk = [_header(domain_path, trajectory_paths, f"Background knowledge for PDDL domain {domain.name}: objects are obj, predicates bool, functions num.")]
    bk.extend(f"key({quote_atom(name)}, {n}).\n" for name, n in keys if n > 0)
    return Imported("".join(states), "".join(actions), "".join(bk), len(trajectories), snapshots, steps)
