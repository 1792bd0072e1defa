"""Trajectories of random plans, in the format N-SAM and SAM publish.

Shared by ``data/trucks/make.py`` and ``data/zenotravel/make.py``: a domain
script gives a problem (a dict with ``rng``, the numeric fluents ``num`` and
the atoms ``facts``), the applicable operators and their effect; this module
walks at random and writes ``(:init ...)``, then ``(operator: (name args))``
and ``(:state ...)`` alternately, one ``problemN.trajectory`` per seed.
Integers only and one ``random.Random`` per problem, so the files are the
same on every machine.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable


def state_text(s: dict) -> str:
    parts = [f"(= ({' '.join(k)}) {v}.0)" for k, v in sorted(s["num"].items())]
    parts += [f"({' '.join(f)})" for f in sorted(s["facts"])]
    return " ".join(parts)


def trajectory(s: dict, steps: int, title: str, applicable: Callable, apply: Callable) -> str:
    lines = [f"; {title}", f"((:init {state_text(s)})"]
    for _ in range(steps):
        op = s["rng"].choice(applicable(s))
        apply(s, op)
        lines.append(f"(operator: ({' '.join(op)}))")
        lines.append(f"(:state {state_text(s)})")
    lines[-1] += ")"
    return "\n".join(lines) + "\n"


def write_all(here: Path, problems: int, steps: int, name: str, problem: Callable, applicable: Callable, apply: Callable) -> None:
    for seed in range(1, problems + 1):
        title = f"Problem {seed} of {name}, simulated by make.py (a random walk of {steps} actions)."
        text = trajectory(problem(seed), steps, title, applicable, apply)
        (here / f"problem{seed}.trajectory").write_text(text, encoding="utf-8", newline="\n")
