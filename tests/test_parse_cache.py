"""The parse cache gives exactly what parsing gives, positions included, and reading needs no Lark on a hit."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from evolt_cli.syntax import parsecache
from evolt_cli.syntax.parser import parse_text_collect
from evolt_cli.syntax.printer import term_to_text

from golden import ROOT
from strategies import prologish_text, terms

SHIPPED = sorted((ROOT / "bk").glob("*.pl")) + sorted((ROOT / "data").glob("*/bk.pl"))


def exact(term):
    """A term as nested tuples, every field included (positions take no part in a term's equality)."""
    if isinstance(term, tuple):
        return tuple(exact(t) for t in term)
    if dataclasses.is_dataclass(term):
        return (type(term).__name__, *(exact(getattr(term, f.name)) for f in dataclasses.fields(term)))
    return term


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.delenv("EVOLT_NO_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    return tmp_path / "evolt"


def _parsed(cache):
    return sorted(p for p in cache.iterdir() if p.name.startswith("parsed-")) if cache.exists() else []


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(ROOT)))
def test_a_hit_gives_what_parsing_gives(cache, path):
    text, name = path.read_text(encoding="utf-8"), str(path.relative_to(ROOT))
    parsed, errors = parse_text_collect(text, name)
    assert not errors and parsed
    first = parsecache.parse_known(text, name)
    assert len(_parsed(cache)) == 1  # kept
    second = parsecache.parse_known(text, name)
    assert exact(first[0]) == exact(second[0]) == exact(parsed) and first[1] == second[1] == []


@settings(deadline=None, max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.one_of(prologish_text, st.lists(terms, max_size=6).map(lambda ts: "".join(term_to_text(t) + ".\n" for t in ts))))
def test_any_text_parses_as_it_would_without_the_cache(cache, text):
    """Miss, then hit: the clauses and errors are those of parsing, positions included."""
    plain = parse_text_collect(text, "gen.pl")
    for _ in range(2):
        terms, errors = parsecache.parse_known(text, "gen.pl")
        assert exact(terms) == exact(plain[0]) and [str(e) for e in errors] == [str(e) for e in plain[1]]


def test_the_key_holds_the_text_and_the_file_name(cache):
    parsecache.parse_known("p(1).", "a.pl")
    parsecache.parse_known("p(1).", "b.pl")  # positions name the file
    parsecache.parse_known("p(2).", "a.pl")
    assert len(_parsed(cache)) == 3
    terms, _ = parsecache.parse_known("p(1).", "b.pl")
    assert terms[0].pos.file == "b.pl" and len(_parsed(cache)) == 3


def test_a_text_with_errors_is_never_kept(cache):
    terms, errors = parsecache.parse_known("p(1).\nq(.\nr(2).", "bad.pl")
    again = parsecache.parse_known("p(1).\nq(.\nr(2).", "bad.pl")
    assert len(errors) == 1 and [str(e) for e in again[1]] == [str(e) for e in errors]
    assert len(terms) == 2 and _parsed(cache) == []


@pytest.mark.parametrize("damage", [b"", b"evolt-parsed-1\n", b"evolt-parsed-1\nnot a pickle", b"something else"])
def test_a_damaged_file_is_a_miss_and_is_written_again(cache, damage):
    parsecache.parse_known("p(X) :- q(X).", "a.pl")
    (kept,) = _parsed(cache)
    kept.write_bytes(damage)
    terms, errors = parsecache.parse_known("p(X) :- q(X).", "a.pl")
    assert not errors and exact(terms) == exact(parse_text_collect("p(X) :- q(X).", "a.pl")[0])
    assert kept.read_bytes().startswith(b"evolt-parsed-1\n") and len(kept.read_bytes()) > 20


def test_a_pickle_of_something_else_is_a_miss(cache):
    import pickle

    parsecache.parse_known("p.", "a.pl")
    (kept,) = _parsed(cache)
    kept.write_bytes(b"evolt-parsed-1\n" + pickle.dumps(("not", "terms")))
    assert exact(parsecache.parse_known("p.", "a.pl")[0]) == exact(parse_text_collect("p.", "a.pl")[0])


def test_no_more_than_keep_files_are_kept(cache, monkeypatch):
    monkeypatch.setattr(parsecache, "KEEP", 3)
    order = []
    for i in range(6):
        before = set(_parsed(cache))
        parsecache.parse_known(f"p({i}).", "a.pl")
        (new,) = set(_parsed(cache)) - before
        os.utime(new, ns=(10**9 * (i + 1), 10**9 * (i + 1)))  # the i-th written is the i-th oldest
        order.append(new)
    parsecache.parse_known("p(6).", "a.pl")  # one more: the oldest go
    assert set(order[4:]) < set(_parsed(cache)) and len(_parsed(cache)) == 3


def test_without_a_cache_nothing_is_written(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv("EVOLT_NO_CACHE", "1")
    terms, errors = parsecache.parse_known("p.", "a.pl")
    assert terms and not errors and not (tmp_path / "evolt").exists()


def test_a_warm_run_reads_its_background_knowledge_without_lark(tmp_path):
    code = (
        "import sys\n"
        "from evolt_cli.cli import main\n"
        "try:\n"
        "    main(['learn', 'data/robot/states.pl', 'data/robot/actions.pl', '--bk', 'bk/robot.pl', '-q',\n"
        "          '-o', sys.argv[1]])\n"
        "except SystemExit as done:\n"
        "    assert not done.code, done.code\n"
        "print('lark' in sys.modules)\n"
    )
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "c")}
    env.pop("EVOLT_NO_CACHE", None)
    runs = [subprocess.run([sys.executable, "-c", code, str(tmp_path / f"t{i}.pl")], cwd=ROOT, env=env,
                           capture_output=True, text=True) for i in range(2)]  # fmt: skip
    assert [r.stdout.strip() for r in runs] == ["True", "False"], [r.stderr for r in runs]
    assert (tmp_path / "t0.pl").read_text() == (tmp_path / "t1.pl").read_text()
