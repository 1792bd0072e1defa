"""Planning logs for ``make bench`` (issue 26): driverlog- and satellite-like trajectories, both routes to a log.

The generator writes a PDDL domain and seeded random walks through it in the
trajectory format N-SAM and SAM publish (``(:init ...)``, then
``(operator: (name obj ...))`` and ``(:state ...)`` alternately), as
``evolt import pddl`` reads them.  A walk picks, at every step, one of the
applicable ground operators (seeded ``random.Random``, the same bytes every
run) and applies its effects.

Two routes to a log of the same trajectories are timed:

* **import**: ``evolt import pddl DOMAIN *.trajectory -o DIR``, then
  ``evolt learn DIR/states.pl DIR/actions.pl --bk DIR/domain.pl``;
* **converted**: the logs written here directly, by a plain converter, in
  the layout of docs/pddl.md (a predicate ``[p, o1:obj, .., 1:bool]`` while
  it holds and ``0:bool`` otherwise, over the atoms that hold somewhere in the
  episode; a function ``[f, o1:obj, .., v:num]``; ``key/2`` facts), learned
  with the same command.

For each domain kind the table gives transitions, the sizes of the logs, the
time of ``evolt import pddl`` (the best of ``--repeat`` runs; its MB/s of
trajectory text, and its CPU seconds, which a shared machine's load inflates
less than the wall time the target is checked on), and time and peak RSS of
``evolt learn`` on both routes, each the best of ``--repeat`` runs too (the
two routes' runs alternate; every run's wall and CPU seconds and peak RSS
are in results.json under ``runs``).
"""

from __future__ import annotations

import argparse
import random
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

RSS_MAX_MB = 400.0
ROUTE_RATIO_MAX = 1.3
IMPORT_MB_S_MIN = 5.0

State = tuple[frozenset, dict]  # (true atoms, fluent values), atoms and fluents as tuples of names


DRIVERLOG = """(define (domain driverlog-like)
  (:requirements :strips :typing :numeric-fluents)
  (:types location locatable - object truck driver package - locatable)
  (:predicates (at ?o - locatable ?l - location) (in ?p - package ?t - truck) (driving ?d - driver ?t - truck)
               (empty ?t - truck) (link ?a ?b - location) (path ?a ?b - location))
  (:functions (drive-time ?a ?b - location) (walk-time ?a ?b - location) (driven) (walked) (load ?t - truck))
  (:action load :parameters (?p - package ?t - truck ?l - location)
    :precondition (and (at ?t ?l) (at ?p ?l))
    :effect (and (not (at ?p ?l)) (in ?p ?t) (increase (load ?t) 1)))
  (:action unload :parameters (?p - package ?t - truck ?l - location)
    :precondition (and (at ?t ?l) (in ?p ?t))
    :effect (and (not (in ?p ?t)) (at ?p ?l) (decrease (load ?t) 1)))
  (:action board :parameters (?d - driver ?t - truck ?l - location)
    :precondition (and (at ?t ?l) (at ?d ?l) (empty ?t))
    :effect (and (not (at ?d ?l)) (driving ?d ?t) (not (empty ?t))))
  (:action disembark :parameters (?d - driver ?t - truck ?l - location)
    :precondition (and (at ?t ?l) (driving ?d ?t))
    :effect (and (not (driving ?d ?t)) (at ?d ?l) (empty ?t)))
  (:action drive :parameters (?t - truck ?a ?b - location ?d - driver)
    :precondition (and (at ?t ?a) (driving ?d ?t) (link ?a ?b))
    :effect (and (not (at ?t ?a)) (at ?t ?b) (increase (driven) (drive-time ?a ?b))))
  (:action walk :parameters (?d - driver ?a ?b - location)
    :precondition (and (at ?d ?a) (path ?a ?b))
    :effect (and (not (at ?d ?a)) (at ?d ?b) (increase (walked) (walk-time ?a ?b)))))
"""

SATELLITE = """(define (domain satellite-like)
  (:requirements :strips :typing :numeric-fluents)
  (:types satellite instrument direction mode - object)
  (:predicates (on_board ?i - instrument ?s - satellite) (supports ?i - instrument ?m - mode)
               (pointing ?s - satellite ?d - direction) (power_avail ?s - satellite) (power_on ?i - instrument)
               (calibrated ?i - instrument) (have_image ?d - direction ?m - mode)
               (calibration_target ?i - instrument ?d - direction))
  (:functions (data_capacity ?s - satellite) (data ?d - direction ?m - mode) (slew_time ?a ?b - direction)
              (data-stored) (fuel ?s - satellite) (fuel-used))
  (:action turn_to :parameters (?s - satellite ?to ?from - direction)
    :precondition (and (pointing ?s ?from) (>= (fuel ?s) (slew_time ?to ?from)))
    :effect (and (pointing ?s ?to) (not (pointing ?s ?from)) (decrease (fuel ?s) (slew_time ?to ?from))
                 (increase (fuel-used) (slew_time ?to ?from))))
  (:action switch_on :parameters (?i - instrument ?s - satellite)
    :precondition (and (on_board ?i ?s) (power_avail ?s))
    :effect (and (power_on ?i) (not (calibrated ?i)) (not (power_avail ?s))))
  (:action switch_off :parameters (?i - instrument ?s - satellite)
    :precondition (and (on_board ?i ?s) (power_on ?i))
    :effect (and (not (power_on ?i)) (power_avail ?s)))
  (:action calibrate :parameters (?s - satellite ?i - instrument ?d - direction)
    :precondition (and (on_board ?i ?s) (calibration_target ?i ?d) (pointing ?s ?d) (power_on ?i))
    :effect (calibrated ?i))
  (:action take_image :parameters (?s - satellite ?d - direction ?i - instrument ?m - mode)
    :precondition (and (calibrated ?i) (on_board ?i ?s) (supports ?i ?m) (power_on ?i) (pointing ?s ?d)
                       (>= (data_capacity ?s) (data ?d ?m)))
    :effect (and (decrease (data_capacity ?s) (data ?d ?m)) (have_image ?d ?m)
                 (increase (data-stored) (data ?d ?m)))))
"""


@dataclass(frozen=True)
class Kind:
    """A domain kind: its PDDL text, a seeded initial state, and its applicable ground operators."""

    name: str
    domain: str
    initial: Callable[[random.Random], State]
    operators: Callable[[State], list[tuple[tuple[str, ...], Callable[[State], State]]]]


def _apply(state: State, add=(), delete=(), change: dict | None = None) -> State:
    atoms, fluents = state
    atoms = (atoms - frozenset(delete)) | frozenset(add)
    if change:
        fluents = dict(fluents)
        for f, dv in change.items():
            fluents[f] = fluents[f] + dv
    return atoms, fluents


# -- driverlog-like ------------------------------------------------------------

def _driver_init(rng: random.Random) -> State:
    locs = [f"s{i}" for i in range(6)]
    paths = [f"p{i}" for i in range(3)]
    atoms = set()
    fluents: dict = {("driven",): 0, ("walked",): 0}
    for i, a in enumerate(locs):  # a ring of roads with chords, foot paths through p-points
        for b in (locs[(i + 1) % 6], locs[(i + 3) % 6]):
            atoms |= {("link", a, b), ("link", b, a)}
            fluents[("drive-time", a, b)] = fluents[("drive-time", b, a)] = rng.randint(5, 40)
        p = paths[i % 3]
        atoms |= {("path", a, p), ("path", p, a)}
        fluents[("walk-time", a, p)] = fluents[("walk-time", p, a)] = rng.randint(10, 60)
    for t in ("t1", "t2", "t3"):
        atoms |= {("at", t, rng.choice(locs)), ("empty", t)}
        fluents[("load", t)] = 0
    for d in ("d1", "d2", "d3"):
        atoms.add(("at", d, rng.choice(locs)))
    for k in range(8):
        atoms.add(("at", f"pk{k}", rng.choice(locs)))
    return frozenset(atoms), fluents


def _driver_ops(state: State):
    atoms, fl = state
    at = {a[1]: a[2] for a in atoms if a[0] == "at"}
    driving = {a[2]: a[1] for a in atoms if a[0] == "driving"}
    out = []
    trucks = [o for o in at if o.startswith("t")]
    for o, l in at.items():
        if o.startswith("pk"):
            for t in trucks:
                if at[t] == l:
                    out.append((("load", o, t, l), lambda s, o=o, t=t, l=l: _apply(s, [("in", o, t)], [("at", o, l)], {("load", t): 1})))
        if o.startswith("d"):
            for t in trucks:
                if at[t] == l and ("empty", t) in atoms:
                    out.append((("board", o, t, l), lambda s, o=o, t=t, l=l: _apply(s, [("driving", o, t)], [("at", o, l), ("empty", t)])))
            for a in atoms:
                if a[0] == "path" and a[1] == l:
                    b = a[2]
                    out.append((("walk", o, l, b), lambda s, o=o, l=l, b=b: _apply(s, [("at", o, b)], [("at", o, l)], {("walked",): fl[("walk-time", l, b)]})))
    for a in atoms:
        if a[0] == "in":
            p, t = a[1], a[2]
            out.append((("unload", p, t, at[t]), lambda s, p=p, t=t, l=at[t]: _apply(s, [("at", p, l)], [("in", p, t)], {("load", t): -1})))
    for t, d in driving.items():
        l = at[t]
        out.append((("disembark", d, t, l), lambda s, d=d, t=t, l=l: _apply(s, [("at", d, l), ("empty", t)], [("driving", d, t)])))
        for a in atoms:
            if a[0] == "link" and a[1] == l:
                b = a[2]
                out.append((("drive", t, l, b, d), lambda s, t=t, l=l, b=b: _apply(s, [("at", t, b)], [("at", t, l)], {("driven",): fl[("drive-time", l, b)]})))
    return sorted(out, key=lambda op: op[0])


# -- satellite-like ------------------------------------------------------------

def _sat_init(rng: random.Random) -> State:
    dirs = [f"dir{i}" for i in range(5)]
    modes = ["thermal", "spectrograph", "infrared"]
    atoms = set()
    fluents: dict = {("data-stored",): 0, ("fuel-used",): 0}
    for a in dirs:
        for b in dirs:
            if a != b:
                fluents[("slew_time", a, b)] = rng.randint(3, 90)
        for m in modes:
            fluents[("data", a, m)] = rng.randint(1, 20)
    for s in ("sat1", "sat2", "sat3"):
        atoms |= {("pointing", s, rng.choice(dirs)), ("power_avail", s)}
        fluents[("data_capacity", s)] = 100_000
        fluents[("fuel", s)] = 1_000_000
    for k in range(6):
        i, s = f"ins{k}", f"sat{k % 3 + 1}"
        atoms |= {("on_board", i, s), ("calibration_target", i, rng.choice(dirs))}
        for m in rng.sample(modes, 2):
            atoms.add(("supports", i, m))
    return frozenset(atoms), fluents


def _sat_ops(state: State):
    atoms, fl = state
    out = []
    pointing = {a[1]: a[2] for a in atoms if a[0] == "pointing"}
    board = [(a[1], a[2]) for a in atoms if a[0] == "on_board"]
    dirs = sorted({k[1] for k in fl if k[0] == "slew_time"})
    for s, d in pointing.items():
        for to in dirs:
            if to != d:
                out.append((("turn_to", s, to, d), lambda st, s=s, to=to, d=d: _apply(
                    st, [("pointing", s, to)], [("pointing", s, d)],
                    {("fuel", s): -fl[("slew_time", to, d)], ("fuel-used",): fl[("slew_time", to, d)]})))
    for i, s in board:
        if ("power_avail", s) in atoms:
            out.append((("switch_on", i, s), lambda st, i=i, s=s: _apply(st, [("power_on", i)], [("calibrated", i), ("power_avail", s)])))
        if ("power_on", i) in atoms:
            out.append((("switch_off", i, s), lambda st, i=i, s=s: _apply(st, [("power_avail", s)], [("power_on", i)])))
            d = pointing[s]
            if ("calibration_target", i, d) in atoms:
                out.append((("calibrate", s, i, d), lambda st, i=i: _apply(st, [("calibrated", i)])))
            if ("calibrated", i) in atoms:
                for a in atoms:
                    if a[0] == "supports" and a[1] == i:
                        m = a[2]
                        out.append((("take_image", s, d, i, m), lambda st, s=s, d=d, m=m: _apply(
                            st, [("have_image", d, m)], [],
                            {("data_capacity", s): -fl[("data", d, m)], ("data-stored",): fl[("data", d, m)]})))
    return sorted(out, key=lambda op: op[0])


KINDS = {
    "driverlog": Kind("driverlog", DRIVERLOG, _driver_init, _driver_ops),
    "satellite": Kind("satellite", SATELLITE, _sat_init, _sat_ops),
}


def walk(kind: Kind, seed: int, steps: int) -> tuple[State, list[tuple[tuple[str, ...], State]]]:
    """A seeded random walk of ``steps`` applicable operators from a seeded initial state."""
    rng = random.Random(seed)
    state = first = kind.initial(rng)
    run = []
    for _ in range(steps):
        ops = kind.operators(state)
        if not ops:
            break
        name, apply = ops[rng.randrange(len(ops))]
        state = apply(state)
        run.append((name, state))
    return first, run


def _state_pddl(state: State) -> str:
    atoms, fluents = state
    parts = [f"(= ({' '.join(f)}) {v})" for f, v in sorted(fluents.items())]
    parts += [f"({' '.join(a)})" for a in sorted(atoms)]
    return " ".join(parts)


def write_trajectory(path: Path, first: State, run: list) -> None:
    with open(path, "w") as out:
        out.write(f"((:init {_state_pddl(first)})\n")
        for name, state in run:
            out.write(f"(operator: ({' '.join(name)}))\n(:state {_state_pddl(state)})\n")
        out.write(")\n")


def _obj(name: str) -> str:
    return name if name.replace("_", "a").isalnum() and name[0].islower() else "'" + name + "'"


def write_converted(out_dir: Path, walks: list[tuple[str, State, list]]) -> None:
    """The plain converter: states.pl, actions.pl and domain.pl in the documented layout."""
    out_dir.mkdir(parents=True, exist_ok=True)
    keys: dict[str, int] = {}
    with open(out_dir / "states.pl", "w") as st, open(out_dir / "actions.pl", "w") as ac:
        for episode, first, run in walks:
            st.write(f"episode({episode}).\n")
            ac.write(f"episode({episode}).\n")
            states = [first] + [s for _, s in run]
            somewhere = sorted(set().union(*(s[0] for s in states)))
            for k, (atoms, fluents) in enumerate(states):
                entries = []
                for f, v in sorted(fluents.items()):
                    keys[f[0]] = len(f) - 1
                    entries.append("[" + ", ".join([_obj(f[0])] + [f"{o}:obj" for o in f[1:]] + [f"{v}:num"]) + "]")
                for a in somewhere:
                    keys[a[0]] = len(a) - 1
                    entries.append("[" + ", ".join([_obj(a[0])] + [f"{o}:obj" for o in a[1:]]
                                                   + ["1:bool" if a in atoms else "0:bool"]) + "]")
                st.write(f"state_spec({2 * k + 1}, [{', '.join(entries)}]).\n")
                if k < len(run):
                    name = run[k][0]
                    ac.write(f"action({name[0]}, {2 * k + 2}, [{', '.join(o + ':obj' for o in name[1:])}]).\n")
    (out_dir / "domain.pl").write_text("".join(f"key({_obj(n)}, {k}).\n" for n, k in sorted(keys.items()) if k))


def generate(kind: Kind, transitions: int, episodes: int, out: Path) -> dict[str, Any]:
    """The domain, ``episodes`` trajectories of ``transitions`` steps in all, and the converted logs."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "domain.pddl").write_text(kind.domain)
    walks = []
    for e in range(episodes):
        first, run = walk(kind, 1000 * e + 7, transitions // episodes)
        write_trajectory(out / f"walk{e + 1}.trajectory", first, run)
        walks.append((f"walk{e + 1}", first, run))
    write_converted(out / "converted", walks)
    return {"transitions": sum(len(r) for _, _, r in walks),
            "trajectory_mb": sum(p.stat().st_size for p in out.glob("*.trajectory")) / 1e6}


def bench_planning(out: Path, base: Sequence[str], env, run_measured: Callable, timeout: float, say,
                   transitions: int = 11_000, episodes: int = 10, kinds: Sequence[str] = tuple(KINDS),
                   repeat: int = 1, memory: Callable[[Path], dict] | None = None) -> list[dict]:
    """A row per domain kind: import pddl, and learn on the imported and on the converted logs (each the best of ``repeat`` runs).

    ``memory(folder)`` (``bench/memphases.measure``) also says where each route's memory goes, as ``memory``.
    """
    rows = []
    for name in kinds:
        data = out / "data" / f"plan-{name}-{transitions}-{episodes}"
        info = generate(KINDS[name], transitions, episodes, data)
        row: dict[str, Any] = {"kind": name, **info}
        imp = None
        for _ in range(max(1, repeat)):
            got = run_measured([*base, "import", "pddl", str(data / "domain.pddl"),
                                *sorted(str(p) for p in data.glob("*.trajectory")), "-o", str(data / "imported"), "--force"],
                               timeout, env=env)
            if imp is None or got.returncode != 0 or (imp.returncode == 0 and got.seconds < imp.seconds):
                imp = got
            if got.returncode != 0:
                break
        row["import"] = {"seconds": proc_seconds(imp), "cpu_seconds": imp.cpu_seconds if imp.returncode == 0 else None,
                         "peak_rss_mb": imp.peak_rss_mb, "error": _error(imp)}
        routes = (("imported", data / "imported"), ("converted", data / "converted"))
        best: dict[str, Any] = {}
        runs: dict[str, list] = {route: [] for route, _ in routes}
        for _ in range(max(1, repeat)):  # the routes alternate, so a change of load falls on both
            for route, folder in routes:
                if best.get(route) is not None and best[route].returncode != 0:
                    continue
                cmd = [*base, "learn", str(folder / "states.pl"), str(folder / "actions.pl"), "--bk",
                       str(folder / "domain.pl"), "-o", str(data / f"theory-{route}.pl"), "--quiet"]
                got = run_measured(cmd, timeout, env=env)
                runs[route].append({"seconds": got.seconds, "cpu_seconds": got.cpu_seconds, "peak_rss_mb": got.peak_rss_mb})
                if route not in best or got.returncode != 0 or got.seconds < best[route].seconds:
                    best[route] = got
        for route, folder in routes:
            got = best[route]
            row[route] = {"seconds": proc_seconds(got), "cpu_seconds": got.cpu_seconds if got.returncode == 0 else None,
                          "peak_rss_mb": got.peak_rss_mb, "error": _error(got), "runs": runs[route],
                          "states_mb": (folder / "states.pl").stat().st_size / 1e6 if (folder / "states.pl").exists() else None}
            if memory is not None and got.returncode == 0:
                row[route]["memory"] = memory(folder)
        say(f"  {name}: {row['transitions']:,} transitions; import {_fmt(row['import']['seconds'])} s; learn imported "
            f"{_fmt(row['imported']['seconds'])} s ({_fmt(row['imported']['cpu_seconds'])} s CPU) / "
            f"{row['imported']['peak_rss_mb']:.0f} MB, converted {_fmt(row['converted']['seconds'])} s "
            f"({_fmt(row['converted']['cpu_seconds'])} s CPU) / {row['converted']['peak_rss_mb']:.0f} MB")
        rows.append(row)
    return rows


def proc_seconds(proc) -> float | None:
    return None if proc.returncode != 0 else proc.seconds


def _error(proc) -> str | None:
    if proc.returncode == 0:
        return None
    return ("timed out" if proc.timed_out else f"exit {proc.returncode}") + ": " + (proc.stderr or "")[-300:]


def _fmt(v: float | None) -> str:
    return "-" if v is None else f"{v:.1f}"


def planning_table(rows: list[dict]):
    from rich.table import Table

    table = Table(title="Planning logs: evolt import pddl, and learn on imported vs converted logs")
    for col in ("domain kind", "transitions", "trajectories MB", "import s", "import MB/s", "import CPU s", "imported states MB",
                "learn imported s", "RSS MB", "converted states MB", "learn converted s", "RSS MB", "time ratio", "RSS ratio"):
        table.add_column(col, justify="right")
    for r in rows:
        imp, a, b = r["import"], r["imported"], r["converted"]
        tr = a["seconds"] / b["seconds"] if a["seconds"] and b["seconds"] else None
        mr = a["peak_rss_mb"] / b["peak_rss_mb"] if a["seconds"] and b["seconds"] else None
        table.add_row(r["kind"], f"{r['transitions']:,}", f"{r['trajectory_mb']:.1f}", _fmt(imp["seconds"]),
                      _fmt(r["trajectory_mb"] / imp["seconds"]) if imp["seconds"] else "-", _fmt(imp.get("cpu_seconds")),
                      _fmt(a["states_mb"]), _fmt(a["seconds"]), f"{a['peak_rss_mb']:.0f}", _fmt(b["states_mb"]),
                      _fmt(b["seconds"]), f"{b['peak_rss_mb']:.0f}", "-" if tr is None else f"{tr:.2f}",
                      "-" if mr is None else f"{mr:.2f}")
    return table


def memory_lines(rows: list[dict] | None) -> list[str]:
    """Where the memory goes, a line per domain kind and route (``bench/memphases.py``), when measured."""
    import memphases

    return [memphases.memory_line(f"{r['kind']}, {route}", r[route]["memory"])
            for r in rows or () for route in ("imported", "converted") if "memory" in r[route]]


def planning_targets(rows: list[dict] | None, check: Callable) -> list:
    out = []
    for r in rows or ():
        a, b, imp = r["imported"], r["converted"], r["import"]
        ok = a["seconds"] and b["seconds"]
        out.append(check(f"{r['kind']}: learn peak RSS MB (imported)", a["peak_rss_mb"] if a["seconds"] else None,
                         f"<= {RSS_MAX_MB:.0f}", lambda v: v <= RSS_MAX_MB))
        out.append(check(f"{r['kind']}: imported / converted learn time", a["seconds"] / b["seconds"] if ok else None,
                         f"<= {ROUTE_RATIO_MAX}", lambda v: v <= ROUTE_RATIO_MAX))
        out.append(check(f"{r['kind']}: imported / converted peak RSS", a["peak_rss_mb"] / b["peak_rss_mb"] if ok else None,
                         f"<= {ROUTE_RATIO_MAX}", lambda v: v <= ROUTE_RATIO_MAX))
        out.append(check(f"{r['kind']}: import pddl MB/s", r["trajectory_mb"] / imp["seconds"] if imp["seconds"] else None,
                         f">= {IMPORT_MB_S_MIN}", lambda v: v >= IMPORT_MB_S_MIN))
    return out


def main(argv: Sequence[str] | None = None) -> int:
    import run  # noqa: E402  (bench/run.py: the subprocess helpers)
    from rich.console import Console

    parser = argparse.ArgumentParser(prog="bench/planlogs.py", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out")
    parser.add_argument("--transitions", type=int, default=11_000)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--kinds", default=",".join(KINDS))
    parser.add_argument("--timeout", type=float, default=900.0)
    parser.add_argument("--generate-only", action="store_true")
    parser.add_argument("--repeat", type=int, default=1, help="runs of evolt import pddl and of each learn (the best counts)")
    args = parser.parse_args(argv)
    console = Console(width=200)
    kinds = [k for k in args.kinds.split(",") if k]
    if args.generate_only:
        for k in kinds:
            print(k, generate(KINDS[k], args.transitions, args.episodes, args.out / "data" / f"plan-{k}-{args.transitions}-{args.episodes}"))
        return 0
    base, _ = run.evolt_command()
    import memphases

    env = run.child_env()
    rows = bench_planning(args.out, base, env, run.run_measured, args.timeout, console.print,
                          args.transitions, args.episodes, kinds, args.repeat, lambda d: memphases.measure(d, env))
    console.print(planning_table(rows))
    for line in memory_lines(rows):
        console.print(line)
    for t in planning_targets(rows, run.check):
        console.print(f"{t.name}: {run.fmt(t.value, '.2f')} ({t.limit}): {'n/a' if t.passed is None else 'PASS' if t.passed else 'FAIL'}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    sys.exit(main())
