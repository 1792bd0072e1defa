"""Differential test: our engine and SWI-Prolog agree on the constant-free std relations.

``bk/std.pl`` is consulted by ``swipl`` and each relation is called with the
same typed arguments as ``Engine.prove`` receives.  The inputs are exact
(integers and floats whose arithmetic is exact), where SWI-Prolog's exact
``=:=`` and our tolerant one must give the same answer.  Skipped when
``swipl`` is not installed.
"""

from __future__ import annotations

import shutil
import subprocess

import pytest

from evolt_cli.knowledge.bk import load_bk, std_bk_path
from evolt_cli.knowledge.engine import Context, Engine
from evolt_cli.syntax.printer import term_to_text
from evolt_cli.syntax.terms import Atom, Struct
from evolt_cli.knowledge.types import Value
from values import ang, b, n, o, pos  # noqa: F401

SWIPL = shutil.which("swipl")
pytestmark = pytest.mark.skipif(SWIPL is None, reason="swipl is not installed")


NUMS = [0, 1, 2, 3, -4, 2.5, 0.5, 7]
ANGLES = [0, 90, 180, 270, 359.5, 45.25, 300]
POSITIONS = [pos(0, 0), pos(1, 0), pos(0, 1), pos(3, 2), pos(-1, 2.5)]
BOOLS = [b(0), b(1)]
OBJS = [o("none"), o("ball"), o("cup")]


def _triples(values):
    return [(x, y, z) for x in values for y in values for z in values]


def _pairs(values):
    return [(x, y) for x in values for y in values]


CASES = {
    "add_to": _triples([n(v) for v in NUMS[:6]]) + [(n(2), n(3), n(5)), (n(0.5), n(2), n(2.5))],
    "sub_from": _triples([n(v) for v in NUMS[:6]]),
    "mult_by": _triples([n(v) for v in NUMS[:6]]) + [(n(2.5), n(2), n(5))],
    "set_to": _triples([n(v) for v in NUMS[:5]]),
    "rotated_by": _triples([ang(v) for v in ANGLES]),
    "rotated_by_neg": _triples([ang(v) for v in ANGLES]),
    "obj_set_to": _triples(OBJS),
    "incremented": _pairs([n(v) for v in NUMS]),
    "decremented": _pairs([n(v) for v in NUMS]),
    "increased": _pairs([n(v) for v in NUMS]),
    "decreased": _pairs([n(v) for v in NUMS]),
    "moved_along_x": _pairs(POSITIONS),
    "moved_along_y": _pairs(POSITIONS),
    "left_of": _pairs(POSITIONS),
    "became_true": _pairs(BOOLS),
    "became_false": _pairs(BOOLS),
    "toggled": _pairs(BOOLS),
    "acquired": _pairs(OBJS),
    "released": _pairs(OBJS),
}


def _query(name: str, args: tuple[Value, ...], declared: tuple[str, ...]) -> str:
    typed = tuple(Struct(":", (v.term, Atom(t))) for v, t in zip(args, declared))
    return term_to_text(Struct(name, typed))


DRIVER = """
main :-
    forall(q(I, G),
           (   catch(G, E, (print_message(error, E), fail))
           ->  format("~w true~n", [I])
           ;   format("~w false~n", [I])
           )).
"""


def _swipl_answers(queries: list[str], tmp_path) -> list[str]:
    """Consult bk/std.pl in swipl and run every query there: "true" or "false" each."""
    program = tmp_path / "queries.pl"
    facts = "".join(f"q({i}, ({q})).\n" for i, q in enumerate(queries))
    program.write_text(facts + DRIVER, encoding="utf-8")
    proc = subprocess.run(
        [SWIPL, "-q", "-g", "style_check(-singleton)", "-g", f"consult({_quoted(std_bk_path())})",
         "-g", f"consult({_quoted(program)})", "-g", "main", "-t", "halt"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "Warning" not in proc.stderr and "ERROR" not in proc.stderr, proc.stderr
    results = dict(line.split() for line in proc.stdout.splitlines() if line.strip())
    return [results[str(i)] for i in range(len(queries))]


def _quoted(path) -> str:
    return "'" + str(path).replace("\\", "\\\\").replace("'", "\\'") + "'"


def test_constant_free_std_relations_agree_with_swipl(tmp_path):
    bk = load_bk([])
    engine = Engine(bk)
    queries, ours = [], []
    for name, cases in CASES.items():
        relation = next(r for (nm, _), r in bk.candidates.items() if nm == name)
        for args in cases:
            queries.append(_query(name, args, relation.head_types[0]))
            outcome = engine.prove(relation, args, Context())
            assert outcome.error is None
            ours.append("true" if outcome.solutions else "false")
    theirs = _swipl_answers(queries, tmp_path)
    mismatches = [(q, a, b) for q, a, b in zip(queries, ours, theirs) if a != b]
    assert not mismatches, mismatches[:10]
    assert "true" in ours and "false" in ours
    assert len(queries) > 1000
