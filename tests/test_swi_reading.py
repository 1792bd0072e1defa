"""Reading as SWI-Prolog reads (issue 25, item 7): the end of a clause, nested block comments, '[]'.

Every text is also given to SWI-Prolog itself (one ``swipl`` process for the
whole list, :mod:`swi`), so the expectations are SWI's, not ours; the fast
log reader must agree with the Lark reader on each of them.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from evolt_cli.knowledge.bk import load_bk
from evolt_cli.logs import fastread
from evolt_cli.logs.read import Reader
from evolt_cli.syntax.lexis import BLOCK_COMMENT
from evolt_cli.syntax.parser import parse_text, parse_text_collect
from evolt_cli.syntax.printer import term_to_text
from evolt_cli.syntax.terms import NIL, Atom

from swi import SWIPL, swi_reads

needs_swipl = pytest.mark.skipif(SWIPL is None, reason="SWI-Prolog is not installed")
GRAMMAR = Path(__file__).resolve().parent.parent / "grammar" / "evolt.lark"

REJECTED = [
    "a./*y*/\n",  # '.' then '/*' ends no clause
    "a./*y*/",
    "a :- b/*x/**/.\n",  # the inner /* opens a nested comment: the outer one never ends
    "a :- b /* x /* y */.\n",
    "x(1)./* c */\ny(2).\n",
    "a :- b /* /* /* */ */.\n",
]
ACCEPTED = [
    "a. /*y*/\n",
    "a.%c\n",
    "a.\n/* x /* y */ z */\nb.\n",
    "a :- b/* x /* y */ z */.\n",
    "a :- b /**/.\n",
    "a :- b /***/.\n",
    "a :- b /*/ a */.\n",
    "a :- b /* ** */.\n",
    "a :- b /* a /* b /* c */ d */ e */.\n",
    "x('[]').\n",
    "x([], '[]', '[]'(a)).\n",
]


def evolt_reads(text: str) -> bool:
    return not parse_text_collect(text, "t.pl")[1]


@pytest.mark.parametrize("text", REJECTED)
def test_evolt_rejects_what_swi_prolog_rejects(text):
    assert not evolt_reads(text)


@pytest.mark.parametrize("text", ACCEPTED)
def test_evolt_reads_what_swi_prolog_reads(text):
    assert evolt_reads(text)


@needs_swipl
def test_swi_prolog_agrees(tmp_path):
    assert swi_reads(REJECTED + ACCEPTED, tmp_path) == [False] * len(REJECTED) + [True] * len(ACCEPTED)


def test_a_dot_before_a_block_comment_is_located():
    _, errors = parse_text_collect("a./*y*/\n", "t.pl")
    assert (errors[0].pos.line, errors[0].pos.column) == (1, 2)
    assert "followed by whitespace" in errors[0].message


def test_the_block_comment_pattern_is_the_grammars():
    text = GRAMMAR.read_text()
    found = re.search(r"^BLOCK_COMMENT: /(.*)/$", text, re.M).group(1)
    assert found.replace("\\/", "/") == BLOCK_COMMENT


# -- the fast log reader agrees -------------------------------------------------------------

TYPES = load_bk([]).types
LOGS = [
    "state_spec(1, [[a, 1:num]])./* c */\nstate_spec(3, [[a, 2:num]]).\n",
    "/* a /* b */\nstate_spec(1, [[a, 1:num]]).\n*/\nstate_spec(3, [[a, 2:num]]).\n",
    "/* a /* b */ c */\nstate_spec(1, [[a, 1:num]]).\nstate_spec(3, [[a, 2:num]]).\n",
    "state_spec(1, [[a, 1:num]]).\n/* x /* y */\nstate_spec(3, [[a, 2:num]]).\n",
    "state(1, [a-'[]':obj]).\nstate(2, [a-[]:obj]).\n",
]


def _facts(reader: Reader):
    return ([(s.time, s.entries) for s in reader.snapshots], [(e.message, e.pos) for e in reader.errors])


@pytest.mark.parametrize("text", LOGS)
def test_the_fast_reader_agrees_with_lark(text):
    fast, slow = Reader(TYPES), Reader(TYPES)
    fastread.read_text(fast, text, "log.pl")
    fastread.read_text_lark(slow, text, "log.pl")
    assert _facts(fast) == _facts(slow)


def test_a_commented_out_fact_stays_out():
    reader = Reader(TYPES)
    fastread.read_text(reader, LOGS[1], "log.pl")
    assert [s.time for s in reader.snapshots] == [3] and not reader.errors


# -- '[]' is an atom, [] the empty list --------------------------------------------------------


def test_quoted_nil_is_an_atom_apart_from_the_empty_list():
    (quoted,) = parse_text("x('[]').", "t.pl")
    (empty,) = parse_text("x([]).", "t.pl")
    assert quoted.args[0] != empty.args[0] == NIL
    assert isinstance(quoted.args[0], Atom)
    assert term_to_text(quoted) == "x('[]')" and term_to_text(empty) == "x([])"
    assert parse_text(term_to_text(quoted) + ".", "t.pl") == (quoted,)


@needs_swipl
def test_swi_prolog_keeps_them_apart_too(tmp_path):
    prog = tmp_path / "p.pl"
    prog.write_text("x('[]').\n")
    out = subprocess.run([SWIPL, "-q", "-g", "x(A), (A == [] -> writeln(same) ; writeln(apart)), writeq(A), nl",
                          "-t", "halt", str(prog)], capture_output=True, text=True, timeout=60).stdout.split()
    assert out == ["apart", "'[]'"]


def test_nil_and_quoted_nil_are_two_objects(tmp_path):
    """``[]:obj`` was refused; ``[]`` and ``'[]'`` are objects, and not the same one (issue 25, item 8)."""
    from evolt_cli.logs.read import read_logs

    log = tmp_path / "log.pl"
    log.write_text("state(0, [held-[]:obj]).\naction(grab, 1, []).\nstate(2, [held-'[]':obj]).\n")
    read = read_logs([str(log)], TYPES, {})
    (episode,) = read.snapshots.values()
    values = [s.entries[0].components[0].term for s in episode]
    assert values[0] == NIL and values[1] != NIL and term_to_text(values[1]) == "'[]'"


# -- logs consult in SWI-Prolog together, losing nothing --------------------------------------

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted(p.parent for p in ROOT.glob("data/*/actions.pl") if (p.parent / "states.pl").is_file())


def _consult_counts(files: list[Path], tmp_path: Path) -> tuple[str, list[int]]:
    goal = ("aggregate_all(count, episode(_), E), aggregate_all(count, state_spec(_, _), S), "
            "aggregate_all(count, state(_, _), K), aggregate_all(count, action(_, _, _), A), writeln([E, S, K, A])")
    prog = tmp_path / "consult.pl"
    prog.write_text(":- dynamic episode/1, state_spec/2, state/2, action/3.\n")
    done = subprocess.run([SWIPL, "-q", "-g", goal, "-t", "halt", str(prog), *map(str, files)],
                          capture_output=True, text=True, timeout=120)
    return done.stderr, [int(n) for n in done.stdout.strip().strip("[]").split(",")]


@needs_swipl
@pytest.mark.parametrize("folder", EXAMPLES, ids=lambda p: p.name)
def test_shipped_logs_consult_together_cleanly(folder, tmp_path):
    from evolt_cli.logs.read import read_logs

    files = [folder / "states.pl", folder / "actions.pl"]
    warnings, (episodes, snaps, kv, actions) = _consult_counts(files, tmp_path)
    assert warnings == ""
    words = (folder / "options.txt").read_text().split() if (folder / "options.txt").is_file() else []
    bk = load_bk([str(ROOT / w) for i, w in enumerate(words[1:]) if words[i] == "--bk"])
    log = read_logs([str(f) for f in files], bk.types, {k: v[0] for k, v in bk.keys.items()})
    assert snaps + kv == sum(len(s) for s in log.snapshots.values())
    assert actions == len(log.actions)
    markers = sum(f.read_text().count("\nepisode(") for f in files)
    assert episodes == markers


@needs_swipl
def test_imported_logs_consult_together_cleanly(tmp_path):
    from click.testing import CliRunner

    from evolt_cli.cli import main

    out = tmp_path / "out"
    logistics = ROOT / "data" / "logistics"
    done = CliRunner().invoke(main, ["import", "pddl", str(logistics / "domain.pddl"),
                                     *map(str, sorted(logistics.glob("*.trajectory"))), "-o", str(out)])
    assert done.exit_code == 0, done.output
    warnings, (episodes, snaps, _, actions) = _consult_counts([out / "states.pl", out / "actions.pl"], tmp_path)
    assert warnings == "" and (episodes, snaps, actions) == (6, 20, 17)
