"""The report pages the tests look at: one per shipped example, the held-out robot logs, a bench log.

Each :class:`Page` names a theory, its logs and background knowledge (the
``--bk`` options of the example's ``options.txt``; the learner's other options
are in the theory's header, which ``evolt report`` reads).
"""

from __future__ import annotations

import json
import re
import shlex
from dataclasses import dataclass
from html.parser import HTMLParser
from pathlib import Path

from golden import DATA, domains


@dataclass(frozen=True)
class Page:
    id: str
    theory: str
    files: tuple[str, ...]
    bk: tuple[str, ...]
    trained: bool  # the theory was learned from these very logs

    def args(self) -> list[str]:
        return [self.theory, *self.files, *(a for b in self.bk for a in ("--bk", b))]


def _bk_of(domain: str) -> tuple[str, ...]:
    options = DATA / domain / "options.txt"
    words = shlex.split(options.read_text()) if options.exists() else []
    return tuple(words[i + 1] for i, w in enumerate(words) if w == "--bk")


def examples() -> list[Page]:
    pages = [
        Page(d, f"data/{d}/expected.pl", (f"data/{d}/states.pl", f"data/{d}/actions.pl"), _bk_of(d), True)
        for d in domains()
    ]
    pages.append(Page("robot-heldout", "data/robot/expected.pl",
                      ("data/robot-heldout/new-states.pl", "data/robot-heldout/new-actions.pl"), ("bk/robot.pl",), False))
    return pages


class _Scan(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.numbers: list[tuple[str, str]] = []
        self.island = ""
        self._src: str | None = None
        self._in_island = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "data-src" in a:
            self._src = a["data-src"]
            self.numbers.append((self._src, ""))
        if tag == "script" and a.get("id") == "evolt-data":
            self._in_island = True

    def handle_endtag(self, tag):
        if tag == "script":
            self._in_island = False
        self._src = None

    def handle_data(self, data):
        if self._in_island:
            self.island += data
        elif self._src is not None:
            src, text = self.numbers[-1]
            self.numbers[-1] = (src, text + data)


def parse(html_text: str) -> tuple[dict, list[tuple[str, str]]]:
    """The page's JSON island and its number cells as (data-src, text)."""
    scan = _Scan()
    scan.feed(html_text)
    return json.loads(scan.island), scan.numbers


def resolve(document: dict, path: str):
    """A data-src path (a JSON list) into the island: keys, or names in lists; '#' is a list's length."""
    node = document
    for step in json.loads(path):
        if step == "#":
            return len(node)
        if isinstance(node, list):
            node = next(x for x in node if step in (x.get("name"), x.get("feature")))
        else:
            node = node[step]
    return node


def svg_count(html_text: str) -> int:
    return len(re.findall(r"<svg ", html_text))


ROOT = Path(__file__).resolve().parent.parent
