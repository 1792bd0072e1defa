"""Problems of the planbench domains: one seeded generator per domain.

A generator takes a seed and returns a `Problem`: typed objects, the atoms
and numeric fluents of the initial state, and the goal as PDDL text.  Each
uses its own ``random.Random(seed)`` and integers only, so a seed gives the
same problem on every machine.  The generators build problems that are
solvable in principle (connected maps, tanks and batteries large enough for
the longest step); the planner says whether it finds a plan.

`Problem.pddl` writes the problem for the true domain, or for a learned one:
the learned domain may declare no types (objects are then written untyped),
may declare some objects as constants (they are then not objects of the
problem) and may not know every symbol of the true domain (initial facts over
an unknown symbol are then left out; a goal over one is left as it is, and the
planner rejects it).  The runner counts these adaptations.
"""

from __future__ import annotations

import itertools
import random
from dataclasses import dataclass, field
from typing import Callable


@dataclass
class Problem:
    """One planning problem: typed objects, the initial state, the goal."""

    name: str
    domain: str
    objects: list[tuple[str, str]]
    atoms: list[tuple[str, ...]]
    numbers: dict[tuple[str, ...], int] = field(default_factory=dict)
    goal: str = "(and)"
    metric: str | None = None  # a 0-ary function to minimise

    def pddl(
        self,
        domain: str | None = None,
        typed: bool = True,
        constants: frozenset[str] = frozenset(),
        known: Callable[[str], bool] | None = None,
    ) -> str:
        """The problem as PDDL text, for the true domain or (arguments given) a learned one."""
        keep = known or (lambda name: True)
        objects = [(o, t) for o, t in self.objects if o not in constants]
        if typed:
            by_type: dict[str, list[str]] = {}
            for o, t in objects:
                by_type.setdefault(t, []).append(o)
            decl = " ".join(f"{' '.join(os)} - {t}" for t, os in by_type.items())
        else:
            decl = " ".join(o for o, _ in objects)
        init = [f"({' '.join(a)})" for a in self.atoms if keep(a[0])]
        init += [f"(= ({' '.join(k)}) {v})" for k, v in self.numbers.items() if keep(k[0])]
        lines = [f"(define (problem {self.name}) (:domain {domain or self.domain})", f"  (:objects {decl})", "  (:init"]
        lines += [f"    {x}" for x in init]
        lines += ["  )", f"  (:goal {self.goal})"]
        if self.metric is not None and keep(self.metric):
            lines.append(f"  (:metric minimize ({self.metric}))")
        lines[-1] += ")"
        return "\n".join(lines) + "\n"

    def dropped(self, known: Callable[[str], bool]) -> int:
        """How many initial facts `pddl(known=known)` leaves out."""
        return sum(1 for a in self.atoms if not known(a[0])) + sum(1 for k in self.numbers if not known(k[0]))


def connected_roads(rng: random.Random, places: list[str], extra: float) -> set[tuple[str, str]]:
    """Both directions of a random spanning tree of `places`, plus each other pair with probability `extra`."""
    roads: set[tuple[str, str]] = set()
    for i, p in enumerate(places[1:], 1):
        q = places[rng.randrange(i)]
        roads |= {(p, q), (q, p)}
    for a, b in itertools.combinations(places, 2):
        if (a, b) not in roads and rng.random() < extra:
            roads |= {(a, b), (b, a)}
    return roads


# The truck models of the fleet: (burn per distance unit, tank size, load limit).  A truck's numbers are those of
# its model, as in a real fleet; with every number drawn from its own range instead, the learned region (the
# convex hull of what training showed, over a truck's burn, tank, load limit, fuel and payload together) would
# need far more plans to hold the states of new problems (see README.md, "Training size").
TRUCK_MODELS = {"van": (1, 16, 8), "lorry": (2, 30, 12)}


def fleet(seed: int) -> Problem:
    """Trucks of two models, cargo with weights, depots and cities joined by roads with distances."""
    rng = random.Random(seed)
    depots = [f"depot{i}" for i in range(1, rng.randint(1, 2) + 1)]
    cities = [f"city{i}" for i in range(1, rng.randint(2, 3) + 1)]
    places = depots + cities
    rng.shuffle(places)
    trucks = [f"truck{i}" for i in range(1, rng.randint(1, 2) + 1)]
    cargo = [f"crate{i}" for i in range(1, rng.randint(2, 3) + 1)]
    roads = connected_roads(rng, places, 0.3)
    numbers: dict[tuple[str, ...], int] = {("fuel-used",): 0}
    for a, b in sorted(roads):
        if a < b:
            numbers[("distance", a, b)] = numbers[("distance", b, a)] = rng.randint(1, 4)
    atoms: list[tuple[str, ...]] = [("road", a, b) for a, b in sorted(roads)]
    weights = {c: rng.randint(1, 4) for c in cargo}
    for t in trucks:
        burn, tank, limit = TRUCK_MODELS[rng.choice(sorted(TRUCK_MODELS))]
        numbers[("burn", t)], numbers[("tank", t)], numbers[("payload-limit", t)] = burn, tank, limit
        numbers[("fuel", t)] = tank // 2  # half full: longer plans refuel
        numbers[("payload", t)] = 0
        atoms.append(("at", t, rng.choice(depots)))
    for c in cargo:
        numbers[("weight", c)] = weights[c]
        atoms.append(("cargo-at", c, rng.choice(places)))
    goals = [f"(cargo-at {c} {rng.choice(places)})" for c in cargo]
    objects = [(p, "depot" if p.startswith("depot") else "city") for p in sorted(places)]
    objects += [(t, "truck") for t in trucks] + [(c, "cargo") for c in cargo]
    return Problem(f"fleet-{seed}", "fleet", objects, atoms, numbers, f"(and {' '.join(goals)})", "fuel-used")


def gridbot(seed: int) -> Problem:
    """One or two robots on a grid with walls and chargers; each must reach a target cell."""
    rng = random.Random(seed)
    w, h = rng.randint(3, 4), rng.randint(3, 4)
    cells = {(x, y): f"c{x}{y}" for x in range(w) for y in range(h)}
    while True:  # walls that leave the open cells connected
        walls = set(rng.sample(sorted(cells), rng.randint(0, 2)))
        open_cells = [c for c in sorted(cells) if c not in walls]
        seen, todo = {open_cells[0]}, [open_cells[0]]
        while todo:
            x, y = todo.pop()
            for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                if n in cells and n not in walls and n not in seen:
                    seen.add(n)
                    todo.append(n)
        if len(seen) == len(open_cells):
            break
    atoms: list[tuple[str, ...]] = []
    for (x, y), name in sorted(cells.items()):
        for n in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if n in cells:
                atoms.append(("adjacent", name, cells[n]))
    robots = [f"robot{i}" for i in range(1, rng.randint(1, 2) + 1)]
    starts = rng.sample(open_cells, len(robots))
    chargers = rng.sample(open_cells, rng.randint(1, 2))
    atoms += [("charger", cells[c]) for c in chargers]
    atoms += [("free", cells[c]) for c in open_cells if c not in starts]
    numbers: dict[tuple[str, ...], int] = {}
    goals = []
    for r, s in zip(robots, starts):
        atoms.append(("at", r, cells[s]))
        capacity = rng.randint(w + h, 2 * (w + h))
        numbers[("capacity", r)] = capacity
        numbers[("battery", r)] = rng.randint(2, capacity)
    targets = rng.sample(open_cells, len(robots))
    goals = [f"(at {r} {cells[t]})" for r, t in zip(robots, targets)]
    objects = [(name, "cell") for _, name in sorted(cells.items())] + [(r, "robot") for r in robots]
    return Problem(f"gridbot-{seed}", "gridbot", objects, atoms, numbers, f"(and {' '.join(goals)})")


def counters(seed: int) -> Problem:
    """Counters with small start values; the goal orders them, so the last one comes near the bound."""
    rng = random.Random(seed)
    n = rng.randint(3, 5)
    names = [f"c{i}" for i in range(1, n + 1)]
    max_int = n - 1 + rng.randint(0, 2)  # the last counter must reach n - 1 at least
    numbers: dict[tuple[str, ...], int] = {("max_int",): max_int}
    for c in names:
        numbers[("value", c)] = rng.randint(0, 2)
    goals = [f"(<= (+ (value {a}) 1) (value {b}))" for a, b in zip(names, names[1:])]
    return Problem(f"counters-{seed}", "counters", [(c, "counter") for c in names], [], numbers, f"(and {' '.join(goals)})")


def rover(seed: int) -> Problem:
    """One rover, waypoints joined by paths that cost energy, sunny places, rocks to sample."""
    rng = random.Random(seed)
    points = [f"wp{i}" for i in range(1, rng.randint(4, 6) + 1)]
    paths = connected_roads(rng, points, 0.25)
    numbers: dict[tuple[str, ...], int] = {}
    for a, b in sorted(paths):
        if a < b:
            numbers[("energy", a, b)] = numbers[("energy", b, a)] = rng.randint(1, 4)
    atoms: list[tuple[str, ...]] = [("path", a, b) for a, b in sorted(paths)]
    start = rng.choice(points)
    atoms += [("at", "rover1", start), ("sunny", start)]
    atoms += [("sunny", p) for p in points if p != start and rng.random() < 0.3]
    rocks = rng.sample(points, rng.randint(1, 3))
    atoms += [("rock", p) for p in rocks]
    numbers[("battery", "rover1")] = rng.randint(3, 9)
    goals = [f"(sampled rover1 {p})" for p in rocks]
    objects = [(p, "waypoint") for p in points] + [("rover1", "rover")]
    return Problem(f"rover-{seed}", "rover", objects, atoms, numbers, f"(and {' '.join(goals)})")


def visits(seed: int) -> Problem:
    """A robot in a grid of rooms with some doors missing; visit some rooms, end in one."""
    rng = random.Random(seed)
    w, h = rng.randint(2, 4), rng.randint(2, 3)
    rooms = {(x, y): f"r{x}{y}" for x in range(w) for y in range(h)}
    names = sorted(rooms)
    links = {(a, b) for a in names for b in names if abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1}
    # every grid neighbour is linked, less a few doors whose loss keeps the rooms connected
    for door in sorted({tuple(sorted(p)) for p in links}):
        if rng.random() < 0.2:
            trial = links - {door, door[::-1]}
            seen, todo = {names[0]}, [names[0]]
            while todo:
                a = todo.pop()
                for x, b in trial:
                    if x == a and b not in seen:
                        seen.add(b)
                        todo.append(b)
            if len(seen) == len(names):
                links = trial
    atoms: list[tuple[str, ...]] = []
    for (a, b) in sorted(links):
        direction = {(0, 1): "north", (1, 0): "east", (0, -1): "south", (-1, 0): "west"}[(b[0] - a[0], b[1] - a[1])]
        atoms.append((direction, rooms[a], rooms[b]))
    start = rng.choice(names)
    atoms += [("at", "robot1", rooms[start]), ("visited", rooms[start])]
    goal_rooms = rng.sample([r for r in names if r != start], min(len(names) - 1, rng.randint(2, 3)))
    end = rng.choice(names)
    goals = [f"(visited {rooms[r]})" for r in goal_rooms] + [f"(at robot1 {rooms[end]})"]
    numbers = {("heading", "robot1"): rng.choice([0, 90, 180, 270])}
    objects = [(rooms[r], "room") for r in names] + [("robot1", "robot")]
    return Problem(f"visits-{seed}", "visits", objects, atoms, numbers, f"(and {' '.join(goals)})")


GENERATORS: dict[str, Callable[[int], Problem]] = {
    "fleet": fleet,
    "gridbot": gridbot,
    "counters": counters,
    "rover": rover,
    "visits": visits,
}
