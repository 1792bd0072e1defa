"""Simulate random problems of domain.pddl and write their trajectories.

    python data/trucks/make.py            # writes data/trucks/problem*.trajectory
    evolt import pddl data/trucks/domain.pddl data/trucks/problem*.trajectory --force -o data/trucks

Each problem has its own distances, burn rates, weights and starting places
(one ``random.Random(seed)`` per problem, integers only, so the files are the
same on every machine); the plan is a random walk over the applicable
actions.  The trajectory format is the one N-SAM and SAM publish: ``(:init
...)``, then ``(operator: (name args))`` and ``(:state ...)`` alternately.
"""

from __future__ import annotations

import itertools
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent.parent))
from random_walk import write_all  # noqa: E402  (data/random_walk.py)

HERE = Path(__file__).parent
TRUCKS, LOCATIONS, PACKAGES = ("t1", "t2"), ("l1", "l2", "l3", "l4"), ("p1", "p2", "p3")
PROBLEMS, STEPS = 6, 24


def problem(seed: int) -> dict:
    rng = random.Random(seed)
    roads = {(a, b) for a, b in itertools.permutations(LOCATIONS, 2) if rng.random() < 0.6}
    roads |= {(b, a) for a, b in roads}
    for a, b in zip(LOCATIONS, LOCATIONS[1:]):  # a path through every location
        roads |= {(a, b), (b, a)}
    num: dict[tuple[str, ...], int] = {("fuel-used",): 0}
    for a, b in sorted(roads):
        if a < b:
            num[("distance", a, b)] = num[("distance", b, a)] = rng.randint(1, 9)
    for t in TRUCKS:
        num[("fuel", t)], num[("slow_burn", t)], num[("current_load", t)] = rng.randint(40, 90), rng.randint(1, 4), 0
    for p in PACKAGES:
        num[("weight", p)] = rng.randint(1, 9)
    facts = {("road", a, b) for a, b in roads}
    facts |= {("at", t, rng.choice(LOCATIONS)) for t in TRUCKS}
    facts |= {("pkg-at", p, rng.choice(LOCATIONS)) for p in PACKAGES}
    return {"rng": rng, "num": num, "facts": facts}


def applicable(s: dict) -> list[tuple[str, ...]]:
    num, facts, out = s["num"], s["facts"], []
    for t in TRUCKS:
        here = next(l for (k, tt, l) in (f for f in facts if f[0] == "at") if tt == t)
        for (k, a, b) in sorted(f for f in facts if f[0] == "road"):
            if a == here and num[("fuel", t)] >= num[("distance", a, b)] * num[("slow_burn", t)]:
                out.append(("drive", t, a, b))
        for p in PACKAGES:
            if ("pkg-at", p, here) in facts:
                out.append(("load", p, t, here))
            if ("in", p, t) in facts:
                out.append(("unload", p, t, here))
        out.append(("refuel", t, here))
    return out


def apply(s: dict, op: tuple[str, ...]) -> None:
    num, facts = s["num"], s["facts"]
    if op[0] == "drive":
        _, t, a, b = op
        facts -= {("at", t, a)}
        facts |= {("at", t, b)}
        num[("fuel", t)] -= num[("distance", a, b)] * num[("slow_burn", t)]
        num[("fuel-used",)] += num[("distance", a, b)]
    elif op[0] == "load":
        _, p, t, l = op
        facts -= {("pkg-at", p, l)}
        facts |= {("in", p, t)}
        num[("current_load", t)] += num[("weight", p)]
    elif op[0] == "unload":
        _, p, t, l = op
        facts -= {("in", p, t)}
        facts |= {("pkg-at", p, l)}
        num[("current_load", t)] -= num[("weight", p)]
    else:
        num[("fuel", op[1])] += 10


def main() -> None:
    write_all(HERE, PROBLEMS, STEPS, "domain trucks", problem, applicable, apply)


if __name__ == "__main__":
    main()
