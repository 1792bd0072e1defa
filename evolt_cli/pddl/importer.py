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
of their ids (natural order, ``walk2`` before ``walk10``: the order learn reads them in, so
a log too large for memory streams), whatever the order of the files.  State ``k`` (the init state is
state 0) is stamped ``2k + 1`` and operator ``i`` (from 1) ``2i``, so each
action lies between its pre- and post-state (the paper's layout, docs/logs.md#how-an-action-is-paired-with-its-states).

* a fluent ``(= (f o1 .. on) v)`` is the entry ``[f, o1, .., on, v:num]``
  and ``domain.pl`` declares ``key(f, n).`` (no key for ``n = 0``);
* a predicate is ``[p, o1, .., on, 1:bool]`` while it holds and
  ``0:bool`` while it does not, over the ground atoms that hold somewhere in
  the episode, so every snapshot of an episode lists the same atoms (a closed
  world per episode); ``domain.pl`` declares ``key(p, n).``;
* an operator ``(name o1 .. on)`` is ``action(name, T, [o1:T1, .., on:Tn])``
  (:func:`evolt_type`); a state entry's objects are its key, untyped (an id holds no types).

PDDL names are kept: a name that is not a plain Prolog atom (``fuel-used``)
is written quoted (``'fuel-used'``), and the exporter writes it back as it is.
Entries are sorted by their text and files end with one newline, so the same
inputs give the same bytes.
"""

from __future__ import annotations

import difflib
import math
import re
from fractions import Fraction
from pathlib import Path
from typing import Any, Iterable, Sequence

from ..collector import paused_gc
from ..errors import DataError, ParseError, Pos, Related
from ..logs.records import episode_key
from ..syntax.parser import read_source
from .fasttraj import regular
from .logtext import Imported, State, Step, Trajectory, action_table, write_logs
from .reading import Action, Domain, Problem, Signature, read_domain, read_problem
from .sexpr import SExpr, SList, Sym, number, parse_sexprs, read_plan, sexpr_text
from .sexpr import expected as _expected
from .sexpr import slist as _list
from .sexpr import sym as _sym
from .simulate import run_plan

__all__ = [
    "Action", "Domain", "Imported", "SList", "Signature", "Sym", "conjuncts", "effects_of", "episode_id",
    "import_pddl", "parse_sexprs", "read_domain", "read_trajectory", "sexpr_text",
]  # fmt: skip

def conjuncts(x: Any) -> list[SExpr]:
    """The parts of a (nested) ``(and ...)`` as s-expressions; nothing for None.

    ``x`` is an s-expression or a formula of the ``pddl`` package (read
    through its PDDL text).
    """
    if x is None:
        return []
    if not isinstance(x, (Sym, SList)):
        (x,) = parse_sexprs(str(x), "<formula>")
    out, todo = [], [x]
    while todo:
        item = todo.pop()
        if isinstance(item, SList) and item.head() == "and":
            todo.extend(reversed(item.items[1:]))
        else:
            out.append(item)
    return out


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


def _close(name: str, known: Iterable[str]) -> str:
    near = difflib.get_close_matches(name, sorted(known), n=1)
    return f"did you mean {near[0]}?" if near else "the domain declares: " + (", ".join(sorted(known)) or "none")


def _ground(x: SList, table: dict[str, Signature], what: str, domain: Domain) -> tuple[str, ...]:
    name = _sym(x.items[0] if x.items else None, f"a {what} name", x)
    if name.text not in table:
        hint = _close(name.text, table)
        raise DataError(f"{what} {name.text} is not declared in {domain.file}", name.pos, hint)
    args = tuple(_sym(a, "an object name", x).text for a in x.items[1:])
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


def _words(item: SExpr) -> tuple | None:
    """The words of ``(p o1 ...)`` or ``(= (f o1 ...) v)`` (a key for :func:`_state`'s memo); None for any other shape."""
    if type(item) is not SList:
        return None
    words = item.words()  # a list of words only: no nodes made
    if words is not None:
        return words
    parts = item.parts  # a word is its string here, a list its node
    if len(parts) == 3 and parts[0] == "=" and type(parts[1]) is SList and type(parts[2]) is str:
        inner = parts[1].words()
        return None if inner is None else ("=", inner, parts[2])
    return None


def _state(x: SList, domain: Domain, seen: dict[tuple, tuple] | None = None) -> State:
    """A state's atoms and fluents; ``seen`` remembers what each item's words gave (checked once, the first time)."""
    seen = {} if seen is None else seen
    atoms: set[tuple[str, ...]] = set()
    fluents: dict[tuple[str, ...], int | float] = {}
    parts = x.parts  # the items as the reader holds them: no nodes made for what was seen before
    for i in range(1, len(parts)):
        words = _words(parts[i])
        known = seen.get(words) if words is not None else None
        if known is not None:
            if known[0] is None:
                atoms.add(known[1])
            else:
                fluents[known[0]] = known[1]
            continue
        item = _list(x.items[i], "an atom (p o1 ...) or (= (f o1 ...) value)", x)
        if item.head() == "=":
            if len(item.items) != 3:
                raise _expected("(= (f o1 ...) value)", item, x.pos)
            fluent = _ground(_list(item.items[1], "(f o1 ...)", item), domain.functions, "function", domain)
            value = _sym(item.items[2], "a number", item)
            v = number(value.text)
            if v is None:
                raise DataError(f"the value of {fluent[0]} must be a number, not {value.text}", value.pos)
            if math.isinf(v):
                raise DataError(f"the value of {fluent[0]} is too large for a number: {value.text[:40]}", value.pos, "numbers must lie within about ±1.8e308")
            fluents[fluent] = v
            if words is not None:
                seen[words] = (fluent, v)
        else:
            atom = _ground(item, domain.predicates, "predicate", domain)
            atoms.add(atom)
            if words is not None:
                seen[words] = (None, atom)
    return State(frozenset(atoms), tuple(sorted(fluents.items())))


def episode_id(path: str) -> str:
    """The episode a trajectory file becomes: its stem, lower-cased, as a plain atom.

    >>> episode_id("runs/Pfile-10.trajectory"), episode_id("3.trajectory")
    ('pfile_10', 'e_3')
    """
    stem = re.sub(r"[^a-z0-9_]", "_", Path(path).stem.lower())
    return stem if re.match(r"[a-z]", stem) else "e_" + stem


def read_trajectory(path: str, domain: Domain, text: str | None = None, fast: bool = True) -> Trajectory:
    """One trajectory file (``text``: its text, when read already), checked against ``domain``.

    A text of the regular shape is read by :func:`~evolt_cli.pddl.fasttraj.regular`
    (unless ``fast`` is False: the plain path the tests compare with); any
    other, and every error, the plain way.
    """
    text = read_source(path) if text is None else text
    found = regular(text, domain, action_table(domain)) if fast else None
    if found is not None:
        return Trajectory(episode_id(path), path, found[0], found[1])
    exprs = parse_sexprs(text, path)
    hint = "a trajectory is ((:init ...) (operator: (name obj ...)) (:state ...) ...)"
    if len(exprs) != 1:
        raise _expected("one list holding the whole trajectory", exprs[1] if exprs else None, Pos(path, 1, 1), hint)
    whole = _list(exprs[0], "((:init ...) ...)", Pos(path, 1, 1), hint)
    init = _list(whole.items[0] if whole.items else None, "(:init ...)", whole, hint)
    if init.head() != ":init":
        raise _expected("(:init ...)", init, whole.pos, hint)
    steps = []
    seen: dict[tuple, tuple] = {}  # an item's words -> what they gave (for _state)
    rest = whole.items[1:]
    for i in range(0, len(rest), 2):
        call = _list(rest[i], "(operator: (name obj ...))", whole, hint)
        if call.head() != "operator:" or len(call.items) != 2:
            raise _expected("(operator: (name obj ...))", call, whole.pos, hint)
        op = _ground(_list(call.items[1], "(name obj ...)", call), action_table(domain), "operator", domain)
        after = _list(rest[i + 1] if i + 1 < len(rest) else None, "(:state ...) after the operator", call, hint)
        if after.head() != ":state":
            raise _expected("(:state ...)", after, call.pos, hint)
        steps.append(Step(op[0], op[1:], _state(after, domain, seen)))
    return Trajectory(episode_id(path), path, _state(init, domain, seen), tuple(steps))


_DEFINE = re.compile(r"(?:\s|;[^\n]*\n)*\(\s*define\s*\(\s*(\w+)", re.IGNORECASE)


def _is_problem(text: str) -> bool:
    m = _DEFINE.match(text[:4096])
    return bool(m) and m.group(1).lower() == "problem"


def _plain(v: Fraction, is_float: bool) -> int | float:
    """An exact value as the logs write it: an integer unless a float took part (``2.0``), else the nearest float."""
    if v.denominator == 1 and not is_float:
        return int(v)
    f = float(v)
    if not math.isfinite(f):
        raise OverflowError
    return f


def read_plan_run(problem_path: str, plan_path: str, domain: Domain) -> Trajectory:
    """A problem and its plan, simulated (module :mod:`~evolt_cli.pddl.simulate`), as a trajectory."""
    problem = read_problem(problem_path, domain)
    steps = read_plan(read_source(plan_path), plan_path)
    worlds = run_plan(domain, problem, steps, plan_path)

    def state(w, where: Pos) -> State:
        try:
            return State(w.atoms, tuple((k, _plain(v, k in w.floats)) for k, v in w.fluents))
        except OverflowError:
            raise DataError("a value grows beyond what a number can hold here", where, "numbers must lie within about ±1.8e308") from None

    init = state(worlds[0], Pos(problem_path, 1, 1))
    run = tuple(Step(s.name, s.args, state(w, s.pos)) for s, w in zip(steps, worlds[1:]))
    objects = tuple(sorted(problem.objects.items()))
    return Trajectory(episode_id(plan_path), plan_path, init, run, objects, problem.metric_functions, problem_path)


def _runs(domain: Domain, paths: Sequence[str]) -> list[Trajectory]:
    """Trajectories, and (PROBLEM PLAN) pairs simulated: a problem file is followed by its plan."""
    runs, i = [], 0
    while i < len(paths):
        text = read_source(paths[i])
        if _is_problem(text):
            if i + 1 >= len(paths):
                raise DataError(f"no plan follows the problem {paths[i]}", Pos(paths[i], 0, 0), "give PROBLEM PLAN pairs: each problem file followed by its plan")
            runs.append(read_plan_run(paths[i], paths[i + 1], domain))
            i += 2
        else:
            runs.append(read_trajectory(paths[i], domain, text))
            i += 1
    return runs


def import_pddl(domain_path: str, paths: Sequence[str]) -> Imported:
    """Read the domain, the trajectories and the (problem, plan) pairs; the texts of the three log files."""
    with paused_gc():  # a node per token, kept: see evolt_cli.collector
        return _import_pddl(domain_path, paths)


def _import_pddl(domain_path: str, paths: Sequence[str]) -> Imported:
    domain = read_domain(domain_path)
    trajectories = sorted(_runs(domain, paths), key=lambda t: (episode_key(t.episode), t.file))
    sources = [p for t in trajectories for p in ([t.problem, t.file] if t.problem else [t.file])]  # argument order does not matter
    seen: dict[str, Trajectory] = {}
    for t in trajectories:
        if t.episode in seen:
            raise DataError(
                f"{t.file} and {seen[t.episode].file} both become episode {t.episode}",
                Pos(t.file, 0, 0),
                "episodes are named after the trajectory (or plan) files: rename one",
            )
        seen[t.episode] = t
    return write_logs(domain, domain_path, sources, trajectories)
