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


def object_types(t: Trajectory, domain: Domain, atoms: Iterable[tuple[str, ...]] | None = None,
                 fluents: Iterable[tuple[str, ...]] | None = None) -> dict[str, str]:
    """Each object's PDDL type: declared by the problem, else the most specific type its uses imply.

    In a trajectory an object's type shows in the argument types of the
    predicates, functions and actions it is used with; its type is the most
    specific of these when they form a chain (``locatable``, ``person``), else
    their common supertype.  ``atoms`` and ``fluents``: the distinct atoms and
    fluents of the trajectory's states, when known already.
    """
    if t.problem:
        return dict(t.objects)
    seen: dict[str, set[str]] = {}
    states = (t.init, *(s.state for s in t.steps))
    actions = action_table(domain)
    # each distinct atom, fluent and call once (a state repeats most of the one before)
    atoms = dict.fromkeys(a for state in states for a in state.atoms) if atoms is None else atoms
    fluents = dict.fromkeys(f for state in states for f, _ in state.fluents) if fluents is None else fluents
    uses: list[tuple[tuple[str, ...], dict[str, Signature]]] = [
        *((a, domain.predicates) for a in atoms),
        *((f, domain.functions) for f in fluents),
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


def _entry(key: tuple[str, ...], value: str) -> str:
    """One entry's text, indented as in the file: ``    [p, o1, .., 1:bool]``."""
    return "    [" + ", ".join([*map(quote_atom, key), value]) + "]"


def snapshot_text(time: int, state: State, atoms: Sequence[tuple[str, ...]]) -> str:
    """The snapshot of ``state`` at ``time``, every entry made here (the plain way :func:`episode_snapshots` is tested against)."""
    entries = [(key, f"{format_number(v)}:num") for key, v in state.fluents]
    entries += [(atom, "1:bool" if atom in state.atoms else "0:bool") for atom in atoms]
    entries.sort(key=itemgetter(0))  # keys are distinct: a name is a predicate or a function, never both
    if not entries:
        return f"state_spec({time}, []).\n"
    return f"state_spec({time}, [\n" + ",\n".join(_entry(k, v) for k, v in entries) + "\n]).\n"


def episode_snapshots(run: Sequence[State], atoms: Sequence[tuple[str, ...]],
                      fluent_keys: Sequence[tuple[str, ...]] | None = None) -> list[str]:
    """:func:`snapshot_text` of each state of ``run``, states ``1, 3, 5, ...``, each entry's text made once.

    The keys of the episode (its fluents' and ``atoms``) are sorted once;
    a snapshot starts as the list of every atom's false entry, in that order,
    and has the few that hold and its fluents' entries put in their places.
    """
    if fluent_keys is None:  # the fluents of the states, sorted
        fluent_keys = sorted({key for state in run for key, _ in state.fluents})
    order = sorted([*fluent_keys, *atoms])
    at = {key: i for i, key in enumerate(order)}
    fluent_places = frozenset(at[key] for key in fluent_keys)
    base: list[str | None] = [None if i in fluent_places else _entry(key, "0:bool") for i, key in enumerate(order)]
    true = {atom: _entry(atom, "1:bool") for atom in atoms}
    values: dict[tuple, str] = {}  # (key, type, value) -> its entry: 1 and 1.0 are written apart
    out = []
    for k, state in enumerate(run):
        entries = base.copy()
        for atom in state.atoms:
            entries[at[atom]] = true[atom]
        for key, value in state.fluents:
            text = values.get((key, type(value), value))
            if text is None:
                text = values[(key, type(value), value)] = _entry(key, f"{format_number(value)}:num")
            entries[at[key]] = text
        if len(state.fluents) != len(fluent_keys):  # a fluent this state lacks
            entries = [e for e in entries if e is not None]
        out.append(f"state_spec({2 * k + 1}, [\n" + ",\n".join(entries) + "\n]).\n" if entries else f"state_spec({2 * k + 1}, []).\n")
    return out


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
        fluent_keys = sorted({key for state in run for key, _ in state.fluents})
        types = object_types(t, domain, atoms, fluent_keys)
        states.append(f"episode({t.episode}).\n")
        actions.append(f"episode({t.episode}).\n")
        states.extend(episode_snapshots(run, atoms, fluent_keys))
        for i, step in enumerate(t.steps, 1):
            args = ", ".join(_obj(a, types) for a in step.args)
            actions.append(f"action({quote_atom(step.operator)}, {2 * i}, [{args}]).\n")
        snapshots += len(run)
        steps += len(t.steps)
    what = f"Background knowledge for PDDL domain {domain.name}: its object types under obj, predicates bool (closed world), functions num."
    bk = [_header(domain_path, sources, what), *domain_bk(domain, trajectories)]
    return Imported("".join(states), "".join(actions), "".join(bk), len(trajectories), snapshots, steps)
