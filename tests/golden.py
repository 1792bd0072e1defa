"""The example tasks in data/: where they are and how each expected theory is made.

A task folder ``data/<domain>/`` holds ``states.pl``, ``actions.pl``, an
``options.txt`` with the extra ``evolt learn`` arguments (``--bk ...``), and
one expected theory per refinement mode: ``expected.pl`` for the default
(``intersect``) and ``expected-<mode>.pl`` for ``--refine <mode>``.
"""

from __future__ import annotations

import shlex
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "data"
MODES = ("intersect", "changed")


@dataclass(frozen=True)
class Golden:
    domain: str
    mode: str

    @property
    def folder(self) -> Path:
        return DATA / self.domain

    @property
    def expected(self) -> Path:
        suffix = "" if self.mode == "intersect" else f"-{self.mode}"
        return self.folder / f"expected{suffix}.pl"

    @property
    def id(self) -> str:
        return self.domain if self.mode == "intersect" else f"{self.domain}-{self.mode}"

    def inputs(self) -> list[str]:
        return [f"data/{self.domain}/states.pl", f"data/{self.domain}/actions.pl"]

    def args(self) -> list[str]:
        options = self.folder / "options.txt"
        extra = shlex.split(options.read_text()) if options.exists() else []
        if self.mode != "intersect":
            extra += ["--refine", self.mode]
        return extra


def domains() -> list[str]:
    return sorted(p.name for p in DATA.iterdir() if (p / "states.pl").exists())


def goldens() -> list[Golden]:
    return [Golden(d, m) for d in domains() for m in MODES]
