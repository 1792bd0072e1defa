"""Fuzzing the readers with mutated shipped logs and background knowledge (issue 11).

Every mutant of a shipped file (``data/*/*.pl``, ``bk/*.pl``) -- characters
deleted, inserted, swapped or repeated, pieces duplicated -- must

* go through ``evolt check`` with exit status 0 or 2 only, never a traceback,
  in bounded time;
* read the same through the fast reader and the Lark path (same records, same
  errors at the same places);
* and, where ``swipl`` is installed, be accepted by SWI-Prolog whenever EVOLT
  accepts it (EVOLT reads a subset of Prolog; everything it reads, SWI-Prolog
  reads too).  That corpus is consulted in one batch process.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from evolt_cli.cli import main
from evolt_cli.syntax.parser import parse_text_collect

from golden import ROOT
from swi import SWIPL, swi_reads
from test_fastread import assert_same

LOGS = sorted(p for p in (ROOT / "data").glob("*/*.pl") if not p.name.startswith("expected"))
BKS = sorted((ROOT / "bk").glob("*.pl"))


def _lines(path: Path) -> list[str]:
    return path.read_text(encoding="utf-8").splitlines(keepends=True)


_LOG_LINES = {p: _lines(p) for p in LOGS}
_BK_LINES = {p: _lines(p) for p in BKS}

# Characters that matter to the lexer: brackets, quotes, operators, layout, digits, escapes.
_ALPHABET = list("()[],.'\"%/*\\ -+=<>:;|_!^`0159eEAXax\n\t") + ["\\\n", ". ", "/*", "*/", "0'", "1.0e309", "\ufeff"]


@st.composite
def excerpts(draw, sources: dict[Path, list[str]]) -> str:
    """A few consecutive lines of one shipped file."""
    lines = sources[draw(st.sampled_from(sorted(sources)))]
    start = draw(st.integers(0, max(0, len(lines) - 1)))
    return "".join(lines[start : start + draw(st.integers(1, 12))])


@st.composite
def mutants(draw, sources: dict[Path, list[str]]) -> str:
    text = draw(excerpts(sources))
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(text)))
        kind = draw(st.integers(0, 4))
        if kind == 0:  # delete
            text = text[:i] + text[i + 1 :]
        elif kind == 1:  # insert
            text = text[:i] + draw(st.sampled_from(_ALPHABET)) + text[i:]
        elif kind == 2:  # swap
            text = text[: max(i - 1, 0)] + text[i : i + 1] + text[max(i - 1, 0) : i] + text[i + 1 :]
        elif kind == 3:  # repeat a character
            text = text[:i] + text[i : i + 1] * draw(st.integers(2, 40)) + text[i:]
        else:  # duplicate a piece
            j = draw(st.integers(i, min(len(text), i + 80)))
            text = text[:j] + text[i:j] + text[j:]
    return text


_FUZZ = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def _check(args: list[str]) -> None:
    start = time.perf_counter()
    result = CliRunner().invoke(main, ["check", *args], catch_exceptions=False)
    assert result.exit_code in (0, 2), result.output
    assert "Traceback" not in result.output
    assert time.perf_counter() - start < 20, "one small input must not take this long"


@_FUZZ
@given(mutants(_LOG_LINES))
def test_mutated_logs_check_cleanly_and_both_readers_agree(tmp_path, text):
    path = tmp_path / "log.pl"
    path.write_text(text, encoding="utf-8")
    _check([str(path)])
    assert_same(text, str(path))


@_FUZZ
@given(mutants(_BK_LINES))
def test_mutated_background_knowledge_checks_cleanly(tmp_path, text):
    path = tmp_path / "bk.pl"
    path.write_text(text, encoding="utf-8")
    _check([str(ROOT / "data/robot/states.pl"), "--bk", str(path)])


@pytest.mark.skipif(SWIPL is None, reason="SWI-Prolog is not installed")
@settings(
    max_examples=2,
    deadline=None,
    phases=[Phase.explicit, Phase.reuse, Phase.generate],
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture, HealthCheck.data_too_large],
)
@given(st.lists(st.one_of(mutants(_LOG_LINES), mutants(_BK_LINES)), min_size=120, max_size=120))
def test_what_evolt_reads_swi_prolog_reads(tmp_path, corpus):
    ours = [not parse_text_collect(text, "m.pl")[1] for text in corpus]
    theirs = swi_reads(corpus, tmp_path)
    disagree = [text for text, a, b in zip(corpus, ours, theirs) if a and not b]
    assert disagree == []  # (no shrinking: the texts are all listed here)
