"""Simulate random problems of domain.pddl and write their trajectories.

    python data/trucks/make.py            # writes data/trucks/problem*.trajectory
    evolt import pddl data/trucks/domain.pddl data/trucks/problem*.trajectory -o data/trucks

Each problem has its own distances, burn rates, weights and starting places
(one ``random.Random(seed)`` per problem, integers only, so the files are the
same on every machine); the plan is a random walk over the applicable
actions.  The trajectory format is the one N-SAM and SAM publish: ``(:init
...)``, then ``(operator: (name args))`` and ``(:state ...)`` alternately.
"""

from __future__ import annotations

import itertools
import random
from pathlib import Path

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


def state_text(s: dict) -> str:
    parts = [f"(= ({' '.join(k)}) {v}.0)" for k, v in sorted(s["num"].items())]
    parts += [f"({' '.join(f)})" for f in sorted(s["facts"])]
    return " ".join(parts)


def trajectory(seed: int) -> str:
    s = problem(seed)
    lines = [
        f"; Problem {seed} of domain trucks, simulated by make.py (a random walk of {STEPS} actions).",
        f"((:init {state_text(s)})",
    ]
    for _ in range(STEPS):
        op = s["rng"].choice(applicable(s))
        apply(s, op)
        lines.append(f"(operator: ({' '.join(op)}))")
        lines.append(f"(:state {state_text(s)})")
    lines[-1] += ")"
    return "\n".join(lines) + "\n"


def main() -> None:
    for seed in range(1, PROBLEMS + 1):
        (HERE / f"problem{seed}.trajectory").write_text(trajectory(seed), encoding="utf-8", newline="\n")


if __name__ == "__main__":
    main()
