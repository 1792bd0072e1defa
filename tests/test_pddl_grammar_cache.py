"""The pddl package's grammars, kept built in the user's cache folder (evolt_cli/pddl/reading.py, ``_cached``).

A parser loaded from the cache must read every text as one built afresh
does: the same domains and problems, and the same located errors.  Each
test builds the parsers three ways in one process -- with no cache
(``EVOLT_NO_CACHE``), with an empty cache folder (built, then written) and
from the file that wrote (loaded: the grammar is then never compiled, which
the test makes sure of) -- and compares what they read.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from evolt_cli.errors import EvoltError
from evolt_cli.pddl import reading

ROOT = Path(__file__).resolve().parent.parent
DOMAINS = sorted([*ROOT.glob("data/*/domain.pddl"), *ROOT.glob("tests/plans-and-trajectories/*/domain.pddl"),
                  *(p for p in ROOT.glob("bench/planbench/domains/*.pddl"))])
PROBLEMS = sorted(p for p in ROOT.glob("tests/plans-and-trajectories/*/*.pddl") if p.name != "domain.pddl")
BAD = [
    "(define (domain d) (:predicates (p ?x) (p ?y)))",
    "(define (domain d) (:predicates (p ?x -)))",
    "(define (domain d)) x",
    "(define (domain d) (:predicates (p)) (:action a :parameters () :effect (q)))",
    "(define (domain d) (:predicates (either)))",
    "(define (domain d) (:durative-action a))",
    "(define (domain d) (:requirements :strips) (:predicates (p ?x)) (:action a :parameters (?x) :precondition (and (p ?x) :effect (p ?x)))",
]


def _model(domain: reading.Domain) -> tuple:
    actions = {n: (a.signature, str(a.precondition), str(a.effect)) for n, a in domain.actions.items()}
    return domain.name, domain.types, domain.constants, domain.predicates, domain.functions, actions


def _reads(tmp_path: Path) -> list:
    out: list = []
    for i, path in enumerate(DOMAINS):
        domain = reading.read_domain(str(path))
        out.append(_model(domain))
        for problem in PROBLEMS:
            if problem.parent == path.parent:
                p = reading.read_problem(str(problem), domain)
                out.append((p.name, p.objects, p.atoms, p.fluents, str(p.goal), p.metric_functions, p.floats))
    for i, text in enumerate(BAD):
        bad = tmp_path / f"bad{i}.pddl"
        bad.write_text(text)
        with pytest.raises(EvoltError) as caught:
            reading.read_domain(str(bad))
        out.append((type(caught.value).__name__, str(caught.value), caught.value.hint))
    return out


def test_a_cached_grammar_reads_what_a_fresh_one_does(tmp_path, monkeypatch):
    assert len(DOMAINS) >= 8 and PROBLEMS
    monkeypatch.setattr(reading, "_PARSERS", None)
    monkeypatch.setenv("EVOLT_NO_CACHE", "1")
    fresh = _reads(tmp_path)

    monkeypatch.delenv("EVOLT_NO_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(reading, "_PARSERS", None)
    written = _reads(tmp_path)
    kept = sorted(p.name for p in (tmp_path / "cache" / "evolt").iterdir())
    assert [n.split("-")[1] for n in kept] == ["domain", "problem"], kept

    import lark.lark

    def compiled(*args, **kwargs):
        raise AssertionError("the grammar was compiled, not loaded from the cache")

    monkeypatch.setattr(lark.lark, "load_grammar", compiled)
    monkeypatch.setattr(reading, "_PARSERS", None)
    loaded = _reads(tmp_path)
    assert fresh == written == loaded


def test_a_damaged_cache_file_is_built_again(tmp_path, monkeypatch):
    monkeypatch.delenv("EVOLT_NO_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(reading, "_PARSERS", None)
    first = _model(reading.read_domain(str(DOMAINS[0])))
    (cached,) = [p for p in (tmp_path / "cache" / "evolt").iterdir() if "-domain-" in p.name]
    cached.write_bytes(cached.read_bytes()[: cached.stat().st_size // 2])  # a run stopped while writing it
    monkeypatch.setattr(reading, "_PARSERS", None)
    assert _model(reading.read_domain(str(DOMAINS[0]))) == first
