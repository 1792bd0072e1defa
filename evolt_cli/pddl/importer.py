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
from dataclasses import dataclass
from fractions import Fraction
from operator import itemgetter
from pathlib import Path
from typing import Any, Iterable, Sequence

from ..collector import paused_gc
from ..errors import DataError, ParseError, Pos, Related
from ..syntax.parser import read_source
from ..syntax.printer import format_number, quote_atom
from .reading import OBJECT, Action, Domain, Problem, Signature, read_domain, read_problem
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
    objects: tuple[tuple[str, str], ...] = ()  # (object, PDDL type), declared by a problem
    metric: frozenset[str] = frozenset()  # functions a problem's :metric names
    problem: str = ""  # the problem file, for a simulated plan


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


def read_trajectory(path: str, domain: Domain) -> Trajectory:
    """One trajectory file, checked against ``domain``."""
    exprs = parse_sexprs(read_source(path), path)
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
        op = _ground(_list(call.items[1], "(name obj ...)", call), _action_table(domain), "operator", domain)
        after = _list(rest[i + 1] if i + 1 < len(rest) else None, "(:state ...) after the operator", call, hint)
        if after.head() != ":state":
            raise _expected("(:state ...)", after, call.pos, hint)
        steps.append(Step(op[0], op[1:], _state(after, domain, seen)))
    return Trajectory(episode_id(path), path, _state(init, domain, seen), tuple(steps))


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


# EVOLT's own type names (bk/std.pl): a PDDL type so named is renamed pddl_NAME
_EVOLT_TYPES = frozenset("num dist angle angl pos bool truthVal obj arith comp spatial logic".split())


def evolt_type(pddl_type: str) -> str:
    """The EVOLT type of objects of a PDDL type: ``object`` is ``obj`` (section 3)."""
    if pddl_type == OBJECT or pddl_type.startswith("(either"):
        return "obj"
    return "pddl_" + pddl_type if pddl_type in _EVOLT_TYPES else pddl_type


def _depth(domain: Domain, t: str) -> list[str]:
    chain = [t]
    while chain[-1] in domain.types and chain[-1] != OBJECT and len(chain) < 64:
        chain.append(domain.types[chain[-1]])
    return chain


def common_type(domain: Domain, types: Iterable[str]) -> str:
    """The most specific type of which every one of ``types`` is (``object`` at worst)."""
    chains = [_depth(domain, t) for t in types]
    if not chains:
        return OBJECT
    for t in chains[0]:
        if all(t in c for c in chains[1:]):
            return t
    return OBJECT


def _object_types(t: Trajectory, domain: Domain) -> dict[str, str]:
    """Each object's PDDL type: declared by the problem, else the most specific type its uses imply.

    In a trajectory an object's type shows in the argument types of the
    predicates, functions and actions it is used with; its type is the most
    specific of these when they form a chain (``locatable``, ``person``), else
    their common supertype.
    """
    if t.problem:
        return dict(t.objects)
    seen: dict[str, set[str]] = {}
    states = (t.init, *(s.state for s in t.steps))
    actions = _action_table(domain)
    # each distinct atom, fluent and call once (a state repeats most of the one before)
    uses: list[tuple[tuple[str, ...], dict[str, Signature]]] = [
        *((a, domain.predicates) for a in dict.fromkeys(a for state in states for a in state.atoms)),
        *((f, domain.functions) for f in dict.fromkeys(f for state in states for f, _ in state.fluents)),
        *((c, actions) for c in dict.fromkeys((s.operator, *s.args) for s in t.steps)),
    ]
    for (name, *args), table in uses:
        for obj, (_, declared) in zip(args, table[name].params):
            if not declared.startswith("(either"):
                seen.setdefault(obj, set()).add(declared)
    out = dict(domain.constants)
    for obj, types in seen.items():
        if obj in out:
            continue
        deepest = max(types, key=lambda x: (len(_depth(domain, x)), x))
        chain = _depth(domain, deepest)
        out[obj] = deepest if all(x in chain for x in types) else common_type(domain, types)
    return out


def _obj(name: str, types: dict[str, str]) -> str:
    return f"{quote_atom(name)}:{quote_atom(evolt_type(types.get(name, OBJECT)))}"


def _entries(state: State, atoms: Sequence[tuple[str, ...]], texts: dict[tuple, str] | None = None) -> list[str]:
    """The state's entries in key order; ``texts`` remembers each entry's text for the trajectory."""
    texts = {} if texts is None else texts
    out = []
    for key, value in state.fluents:
        memo = (key, type(value), value)  # 1 and 1.0 are written apart
        text = texts.get(memo)
        if text is None:
            name, *objs = key
            text = texts[memo] = "[" + ", ".join([quote_atom(name), *map(quote_atom, objs), f"{format_number(value)}:num"]) + "]"
        out.append((key, text))
    for atom in atoms:
        memo = (atom, atom in state.atoms)
        text = texts.get(memo)
        if text is None:
            name, *objs = atom
            text = texts[memo] = "[" + ", ".join([quote_atom(name), *map(quote_atom, objs), f"{'1' if memo[1] else '0'}:bool"]) + "]"
        out.append((atom, text))
    out.sort(key=itemgetter(0))  # keys are distinct: a name is a predicate or a function, never both
    return [text for _, text in out]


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


def _log_directives(facts: str) -> str:
    """For SWI-Prolog: both logs define episode/1 (multifile, else the second file replaces the first's),
    and the markers interleave with the facts (discontiguous); EVOLT ignores directives."""
    return f":- multifile(episode/1).\n:- discontiguous((episode/1, {facts})).\n"


_DEFINE = re.compile(r"(?:\s|;[^\n]*\n)*\(\s*define\s*\(\s*(\w+)", re.IGNORECASE)


def _is_problem(path: str) -> bool:
    m = _DEFINE.match(read_source(path)[:4096])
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
        if _is_problem(paths[i]):
            if i + 1 >= len(paths):
                raise DataError(f"no plan follows the problem {paths[i]}", Pos(paths[i], 0, 0), "give PROBLEM PLAN pairs: each problem file followed by its plan")
            runs.append(read_plan_run(paths[i], paths[i + 1], domain))
            i += 2
        else:
            runs.append(read_trajectory(paths[i], domain))
            i += 1
    return runs


def _domain_bk(domain: Domain, runs: Sequence[Trajectory]) -> list[str]:
    """``domain.pl`` after its header: types, keys, closed-world predicates, the signature (actions too), metrics."""
    out = []
    for t, parent in sorted(domain.types.items()):
        if t != OBJECT:
            out.append(f"type({quote_atom(evolt_type(t))}, {quote_atom(evolt_type(parent))}).\n")
    keys = sorted((name, len(sig.params)) for name, sig in {**domain.predicates, **domain.functions}.items())
    out.extend(f"key({quote_atom(name)}, {n}).\n" for name, n in keys if n > 0)
    out.extend(f"closed_world({quote_atom(name)}, {len(sig.params)}).\n" for name, sig in sorted(domain.predicates.items()))
    actions = _action_table(domain)
    for what, table in (("pddl_predicate", domain.predicates), ("pddl_function", domain.functions), ("pddl_action", actions)):
        for name, sig in sorted(table.items()):
            args = ", ".join(quote_atom(evolt_type(t)) for _, t in sig.params)
            out.append(f"{what}({quote_atom(name)}, [{args}]).\n")
    for name in sorted(set().union(*(t.metric for t in runs))):
        out.append(f"metric_function({quote_atom(name)}).\n")
    return out


def import_pddl(domain_path: str, paths: Sequence[str]) -> Imported:
    """Read the domain, the trajectories and the (problem, plan) pairs; the texts of the three log files."""
    with paused_gc():  # a node per token, kept: see evolt_cli.collector
        return _import_pddl(domain_path, paths)


def _import_pddl(domain_path: str, paths: Sequence[str]) -> Imported:
    domain = read_domain(domain_path)
    trajectories = sorted(_runs(domain, paths), key=lambda t: (t.episode, t.file))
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
    states = [_header(domain_path, sources, "PDDL states: [p, o1, .., 1:bool] while p holds, 0:bool while not; [f, o1, .., v:num]."),
              _log_directives("state_spec/2")]
    actions = [_header(domain_path, sources, "PDDL operators: action(name, T, [o1:T1, ...]), between states T-1 and T+1."),
               _log_directives("action/3")]
    snapshots = steps = 0
    for t in trajectories:
        run = [t.init, *(s.state for s in t.steps)]
        atoms = sorted(set().union(*(s.atoms for s in run)))
        types = _object_types(t, domain)
        texts: dict[tuple, str] = {}
        states.append(f"episode({t.episode}).\n")
        actions.append(f"episode({t.episode}).\n")
        for k, state in enumerate(run):
            states.append(_snapshot(2 * k + 1, _entries(state, atoms, texts)))
        for i, step in enumerate(t.steps, 1):
            args = ", ".join(_obj(a, types) for a in step.args)
            actions.append(f"action({quote_atom(step.operator)}, {2 * i}, [{args}]).\n")
        snapshots += len(run)
        steps += len(t.steps)
    what = f"Background knowledge for PDDL domain {domain.name}: its object types under obj, predicates bool (closed world), functions num."
    bk = [_header(domain_path, sources, what), *_domain_bk(domain, trajectories)]
    return Imported("".join(states), "".join(actions), "".join(bk), len(trajectories), snapshots, steps)
