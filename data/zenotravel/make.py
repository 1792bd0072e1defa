"""Simulate random problems of domain.pddl (numeric Zenotravel) and write their trajectories.

    python data/zenotravel/make.py
    evolt import pddl data/zenotravel/domain.pddl data/zenotravel/problem*.trajectory --force -o data/zenotravel

Each problem draws its own distances (symmetric), burn rates, capacities and
starting places from one ``random.Random(seed)``, integers only, so the files
are the same on every machine; the plan is a random walk over the applicable
actions (fly and zoom between distinct cities).  The format is the one N-SAM
and SAM publish: ``(:init ...)``, then ``(operator: (name args))`` and
``(:state ...)`` alternately.
"""

from __future__ import annotations

import itertools
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent.parent))
from random_walk import write_all  # noqa: E402  (data/random_walk.py)

HERE = Path(__file__).parent
AIRCRAFT, CITIES, PEOPLE = ("plane1", "plane2"), ("c1", "c2", "c3"), ("ann", "bob", "cy")
PROBLEMS, STEPS = 6, 30


def problem(seed: int) -> dict:
    rng = random.Random(seed)
    num: dict[tuple[str, ...], int] = {("total-fuel-used",): 0}
    for a, b in itertools.combinations(CITIES, 2):
        num[("distance", a, b)] = num[("distance", b, a)] = rng.randint(2, 9)
    for c in CITIES:
        num[("distance", c, c)] = 0
    for p in AIRCRAFT:
        slow = rng.randint(1, 3)
        num[("slow-burn", p)], num[("fast-burn", p)] = slow, slow + rng.randint(1, 3)
        num[("capacity", p)] = rng.randint(60, 120)
        num[("fuel", p)] = rng.randint(20, num[("capacity", p)])
        num[("onboard", p)], num[("zoom-limit", p)] = 0, rng.randint(1, 3)
    facts = {("at", x, rng.choice(CITIES)) for x in AIRCRAFT + PEOPLE}
    return {"rng": rng, "num": num, "facts": facts}


def where(facts, x) -> str:
    return next(f[2] for f in facts if f[0] == "at" and f[1] == x)


def applicable(s: dict) -> list[tuple[str, ...]]:
    num, facts, out = s["num"], s["facts"], []
    for a in AIRCRAFT:
        here = where(facts, a)
        for c in CITIES:
            if c == here:
                continue
            if num[("fuel", a)] >= num[("distance", here, c)] * num[("slow-burn", a)]:
                out.append(("fly", a, here, c))
            if (num[("fuel", a)] >= num[("distance", here, c)] * num[("fast-burn", a)]
                    and num[("zoom-limit", a)] >= num[("onboard", a)]):
                out.append(("zoom", a, here, c))
        for p in PEOPLE:
            if ("at", p, here) in facts:
                out.append(("board", p, a, here))
            if ("in", p, a) in facts:
                out.append(("debark", p, a, here))
        if num[("capacity", a)] > num[("fuel", a)]:
            out.append(("refuel", a, here))
    return out


def apply(s: dict, op: tuple[str, ...]) -> None:
    num, facts = s["num"], s["facts"]
    if op[0] in ("fly", "zoom"):
        _, a, c1, c2 = op
        burn = num[("distance", c1, c2)] * num[("slow-burn" if op[0] == "fly" else "fast-burn", a)]
        facts -= {("at", a, c1)}
        facts |= {("at", a, c2)}
        num[("fuel", a)] -= burn
        num[("total-fuel-used",)] += burn
    elif op[0] == "board":
        _, p, a, c = op
        facts -= {("at", p, c)}
        facts |= {("in", p, a)}
        num[("onboard", a)] += 1
    elif op[0] == "debark":
        _, p, a, c = op
        facts -= {("in", p, a)}
        facts |= {("at", p, c)}
        num[("onboard", a)] -= 1
    else:
        num[("fuel", op[1])] = num[("capacity", op[1])]


def main() -> None:
    write_all(HERE, PROBLEMS, STEPS, "numeric Zenotravel", problem, applicable, apply)


if __name__ == "__main__":
    main()
