"""The texts of an import: ``states.pl``, ``actions.pl`` and ``domain.pl`` (:func:`write_logs`), and what they are made from.

:class:`Trajectory` is what :mod:`~evolt_cli.pddl.importer` reads a
trajectory file, or a problem and its plan, into: the initial
:class:`State` and one :class:`Step` (operator, objects, state after it) per
operator.  The layout written is the importer's (module docstring there):
one ``episode(Id).`` per trajectory, state ``k`` at ``2k + 1``, operator
``i`` at ``2i``; an entry ``[p, o1, .., 1:bool]`` / ``0:bool`` per ground
atom that holds somewhere in the episode, ``[f, o1, .., v:num]`` per fluent,
sorted by their key (a name is a predicate or a function, never both, so
keys are distinct); an action's objects with their PDDL type
(:func:`object_types`, :func:`evolt_type`).  An entry's text is made once
per trajectory (a state repeats most of the one before).
"""

from __future__ import annotations

from dataclasses import dataclass
from operator import itemgetter
from typing import Iterable, Sequence

from ..syntax.printer import format_number, quote_atom
from .reading import OBJECT, Domain, Signature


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


def object_types(t: Trajectory, domain: Domain) -> dict[str, str]:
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
    actions = action_table(domain)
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



def domain_bk(domain: Domain, runs: Sequence[Trajectory]) -> list[str]:
    """``domain.pl`` after its header: types, keys, closed-world predicates, the signature (actions too), metrics."""
    out = []
    for t, parent in sorted(domain.types.items()):
        if t != OBJECT:
            out.append(f"type({quote_atom(evolt_type(t))}, {quote_atom(evolt_type(parent))}).\n")
    keys = sorted((name, len(sig.params)) for name, sig in {**domain.predicates, **domain.functions}.items())
    out.extend(f"key({quote_atom(name)}, {n}).\n" for name, n in keys if n > 0)
    out.extend(f"closed_world({quote_atom(name)}, {len(sig.params)}).\n" for name, sig in sorted(domain.predicates.items()))
    actions = action_table(domain)
    for what, table in (("pddl_predicate", domain.predicates), ("pddl_function", domain.functions), ("pddl_action", actions)):
        for name, sig in sorted(table.items()):
            args = ", ".join(quote_atom(evolt_type(t)) for _, t in sig.params)
            out.append(f"{what}({quote_atom(name)}, [{args}]).\n")
    for name in sorted(set().union(*(t.metric for t in runs))):
        out.append(f"metric_function({quote_atom(name)}).\n")
    return out



def action_table(domain: Domain) -> dict[str, Signature]:
    """Each action's name and signature."""
    return {name: a.signature for name, a in domain.actions.items()}


def write_logs(domain: Domain, domain_path: str, sources: Sequence[str], trajectories: Sequence[Trajectory]) -> Imported:
    """The three files' texts for ``trajectories`` (in the order given) read against ``domain``."""
    states = [_header(domain_path, sources, "PDDL states: [p, o1, .., 1:bool] while p holds, 0:bool while not; [f, o1, .., v:num]."),
              _log_directives("state_spec/2")]
    actions = [_header(domain_path, sources, "PDDL operators: action(name, T, [o1:T1, ...]), between states T-1 and T+1."),
               _log_directives("action/3")]
    snapshots = steps = 0
    for t in trajectories:
        run = [t.init, *(s.state for s in t.steps)]
        atoms = sorted(set().union(*(s.atoms for s in run)))
        types = object_types(t, domain)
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
    bk = [_header(domain_path, sources, what), *domain_bk(domain, trajectories)]
    return Imported("".join(states), "".join(actions), "".join(bk), len(trajectories), snapshots, steps)
