"""EVOLT reads Prolog text as SWI-Prolog does, or refuses it with a located error (issue 11).

Each case is checked against EVOLT's two readers (the Lark grammar and, for
log facts, the fast reader) and, where ``swipl`` is installed, against
SWI-Prolog itself in one batch process (tests/swi.py).
"""

from __future__ import annotations

import re
import time

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.errors import ParseError
from evolt_cli.knowledge.bk import load_bk
from evolt_cli.logs import fastlex, fastread
from evolt_cli.logs.read import Reader, read_logs
from evolt_cli.syntax.parser import MAX_DIGITS, parse_text, parse_text_collect, read_source
from evolt_cli.syntax.printer import term_to_text
from evolt_cli.syntax.terms import Atom, Num, Struct, Term

from swi import SWIPL, swi_atom_codes, swi_reads

TYPES = load_bk([]).types
needs_swipl = pytest.mark.skipif(SWIPL is None, reason="SWI-Prolog is not installed")


def accepts(text: str) -> bool:
    return not parse_text_collect(text, "t.pl")[1]


# -- escapes -----------------------------------------------------------------

ESCAPES = [
    (r"x('\r').", "\r"),
    (r"x('\a').", "\a"),
    (r"x('\b').", "\b"),
    (r"x('\f').", "\f"),
    (r"x('\v').", "\v"),
    (r"x('\e').", "\x1b"),
    (r"x('\s').", " "),
    (r"x('\t\n').", "\t\n"),
    (r"x('\\').", "\\"),
    (r"x('\'').", "'"),
    (r"x('''').", "'"),
    (r"x('\"\`').", '"`'),
    (r"x('\0\').", "\0"),
    (r"x('\0').", "\0"),
    (r"x('\101\').", "A"),
    (r"x('\101').", "A"),
    (r"x('\x41\').", "A"),
    (r"x('\x41').", "A"),
    (r"x('\u00e9').", "é"),
    (r"x('\U0001F600').", "\U0001f600"),
    ("x('a\\\nb').", "ab"),  # a backslash before a newline continues the atom
    (r"x('\q').", None),
    (r"x('\z').", None),
    (r"x('\8').", None),
    (r"x('\x110000\').", None),
    (r"x('\uD800').", None),
    (r"x('\x41\\').", None),  # \x41\ takes the backslash, then \' leaves the atom open
]


@pytest.mark.parametrize("text, name", ESCAPES, ids=[t for t, _ in ESCAPES])
def test_escapes_read_as_in_swi_prolog(text, name):
    if name is None:
        with pytest.raises(ParseError) as err:
            parse_text(text, "t.pl")
        assert err.value.pos is not None and err.value.pos.line >= 1 and err.value.pos.column >= 1
    else:
        assert parse_text(text, "t.pl")[0] == Struct("x", (Atom(name),))


@needs_swipl
def test_swi_prolog_reads_the_same_escapes(tmp_path):
    codes = swi_atom_codes([t for t, _ in ESCAPES], tmp_path)
    for (text, name), got in zip(ESCAPES, codes):
        assert got == (None if name is None else [ord(c) for c in name]), text


def test_unknown_escape_points_at_the_backslash():
    with pytest.raises(ParseError) as err:
        parse_text("x('ab\\qc').", "t.pl")
    assert (err.value.pos.line, err.value.pos.column) == (1, 6)
    assert "\\q" in err.value.message


def test_control_characters_print_escaped_and_read_back():
    term = Atom("a\x07b\x1bc\rd")
    text = term_to_text(term)
    assert "\x07" not in text and "\x1b" not in text and "\r" not in text
    assert parse_text(f"x({text}).")[0] == Struct("x", (term,))


# -- a name directly followed by '(' is a functor ---------------------------


def canonical_text(term: Term) -> str:
    """SWI-Prolog's write_canonical/1 for the small terms below."""
    if isinstance(term, Num):
        return str(term.value)
    if isinstance(term, Atom):
        return "','" if term.name == "," else term.name
    return f"{canonical_text(Atom(term.name))}(" + ",".join(canonical_text(a) for a in term.args) + ")"


FUNCTORS = [
    ("x(-(1)^2).", "x(^(-(1),2))"),
    ("x(-(1)**2).", "x(**(-(1),2))"),
    ("x(-(1, 2)).", "x(-(1,2))"),
    ("x(\\+(a, b)).", "x(\\+(a,b))"),
    ("x(- (1)^2).", "x(-(^(1,2)))"),
    ("x(-(-(1))).", "x(-(-(1)))"),
    ("x(-(1)).", "x(-(1))"),
    ("x(- 1).", "x(-(1))"),
    ("x(-1).", "x(-1)"),
    ("x(a-(1)).", "x(-(a,1))"),
    ("x(=(a, b)).", "x(=(a,b))"),
    ("x(- (mod)).", "x(-(mod))"),
    ("x(a- -1).", "x(-(a,-1))"),
]


@pytest.mark.parametrize("text, canon", FUNCTORS, ids=[t for t, _ in FUNCTORS])
def test_functional_notation(text, canon):
    assert canonical_text(parse_text(text, "t.pl")[0]) == canon


@needs_swipl
def test_swi_prolog_agrees_on_functional_notation(tmp_path):
    prog = tmp_path / "canon.pl"
    prog.write_text(
        "main :- current_prolog_flag(argv, Fs), forall(member(F, Fs), "
        "(setup_call_cleanup(open(F, read, S), read_term(S, T, []), close(S)), write_canonical(T), nl)).\n"
    )
    files = []
    for i, (text, _) in enumerate(FUNCTORS):
        (tmp_path / f"f{i}.pl").write_text(text)
        files.append(str(tmp_path / f"f{i}.pl"))
    import subprocess

    out = subprocess.run([SWIPL, "-q", "-g", "main", "-t", "halt", str(prog), "--", *files],
                         capture_output=True, text=True, timeout=60).stdout.splitlines()  # fmt: skip
    assert out == [canon for _, canon in FUNCTORS]


# -- a run of symbol characters is one token --------------------------------

REJECTED = [
    "x(a=-1).", "x(2*-1).", "x(a<-1).", "x(1+-1).", "x(1--1).", "x(obj_grab/-1).", "x(- mod).",
    "x(- is).", "x(1.0e309).", "x(-1.0e309).", "x(1e309).", "x(2**-1).", "x(a=\\+b).",
]  # fmt: skip
# EVOLT refuses, SWI-Prolog reads something (a 1200 operator inside an argument): harmless
STRICTER = ["x(a:-1).", "x(a :- 1)."]
ACCEPTED = [
    "x(a = -1).", "x(2 * -1).", "x(a < -1).", "x(1 + -1).", "x(1 - -1).", "x(obj_grab/ -1).", "x(- (mod)).",
    "x(a: -1).", "x(2** -1).", "x(1.0e308).", "x(1.5e-400).", "p :- q.", ":- discontiguous((a/1, b/2)).",
    "x(a- -1).", "x([a|b]).", "x(5:num, [1, 2]:pos).", "x(\\+ a).", "x(- - 1).",
]  # fmt: skip


@pytest.mark.parametrize("text", REJECTED + STRICTER)
def test_symbol_runs_overflow_and_operator_operands_are_located_errors(text):
    clauses, errors = parse_text_collect(text, "t.pl")
    assert clauses == () and len(errors) == 1
    assert errors[0].pos.file == "t.pl" and errors[0].pos.line == 1 and errors[0].pos.column > 1


@pytest.mark.parametrize("text", ACCEPTED)
def test_spaced_operators_still_read(text):
    assert accepts(text)


@needs_swipl
def test_swi_prolog_accepts_and_rejects_the_same(tmp_path):
    got = swi_reads(REJECTED + ACCEPTED, tmp_path)
    assert got == [False] * len(REJECTED) + [True] * len(ACCEPTED)


def test_fast_reader_refuses_glued_operators_too():
    text = "state(1, [x--1]).\nstate(2, [x- -1]).\n"
    reader = Reader(TYPES)
    fastread.read_text(reader, text, "log.pl")
    assert [e.pos.line for e in reader.errors] == [1]
    assert [s.entries[0].components[0].term for s in reader.snapshots] == [Num(-1)]


def test_float_overflow_is_an_error_in_both_readers():
    text = "state_spec(1, [[x, 1.0e309]]).\nstate_spec(2, [[x, 1.0e309]]) .\n"
    reader = Reader(TYPES)
    fastread.read_text(reader, text, "log.pl")
    assert [(e.pos.line, "overflow" in e.message) for e in reader.errors] == [(1, True), (2, True)]


# -- one digit limit for both readers ---------------------------------------


def test_one_digit_limit_for_both_readers():
    big = "7" * (MAX_DIGITS + 100)
    ok = "7" * MAX_DIGITS
    for end in (").", ") ."):
        reader = Reader(TYPES)
        fastread.read_text(reader, f"state_spec(1, [[x, {big}]]{end}\nstate_spec(2, [[x, {ok}]]{end}\n", "log.pl")
        assert [e.pos.line for e in reader.errors] == [1], end
        assert "digits" in reader.errors[0].message
        assert [s.time for s in reader.snapshots] == [2]


def test_fast_number_shares_the_limit():
    with pytest.raises(ValueError):
        fastlex.number("1" * (MAX_DIGITS + 1))
    assert fastlex.number("-" + "1" * MAX_DIGITS).value < 0


# -- a byte-order mark -------------------------------------------------------


def test_byte_order_mark_is_skipped(tmp_path):
    path = tmp_path / "bom.pl"
    path.write_bytes(b"\xef\xbb\xbfstate_spec(1, [[x, 1]]).\nstate_spec(2, [[x, 2]]).\naction(a, 1, []).\n")
    assert read_source(path).startswith("state_spec(")
    log = read_logs([str(path)], TYPES, {})
    assert len(log.snapshots["default"]) == 2 and log.snapshots["default"][0].pos.column == 1
    if SWIPL is not None:
        assert swi_reads([path.read_bytes().decode("utf-8")], tmp_path) == [True]


# -- no quadratic paths ------------------------------------------------------


def test_facts_ending_in_space_dot_cost_linear_work(monkeypatch):
    """The fast reader used to search for "])." past such a fact: every fact then
    examined (and cached) the rest of the file."""
    seen = []
    real = fastlex.Recogniser.body

    def counting(self, body):
        seen.append(len(body))
        return real(self, body)

    monkeypatch.setattr(fastlex.Recogniser, "body", counting)
    n = 3000
    text = "".join(f"state_spec({i}, [[x, {i}]]) .\n" for i in range(n))
    reader = Reader(TYPES)
    fastread.read_text(reader, text, "log.pl")
    assert len(reader.snapshots) == n and not reader.errors
    assert sum(seen) <= len(text)


def test_error_scan_over_long_digit_runs_is_linear():
    text = "x(" + "1" * 300_000 + " .\n"
    start = time.perf_counter()
    _, errors = parse_text_collect(text, "t.pl")
    assert len(errors) == 1
    assert time.perf_counter() - start < 10  # quadratic: minutes


# -- deep terms print without recursion -------------------------------------


def test_deep_term_error_message_through_the_cli(tmp_path):
    depth = 249
    path = tmp_path / "deep.pl"
    path.write_text("state_spec(1, [[x, " + "f(" * depth + "1" + ")" * depth + "]]).\n")
    result = CliRunner().invoke(main, ["check", str(path)], catch_exceptions=False)
    assert result.exit_code == 2
    assert "has no type" in result.output and "Traceback" not in result.output


def test_printer_handles_any_depth():
    term: Term = Num(1)
    for _ in range(50_000):
        term = Struct("-", (term,))
    text = term_to_text(term)
    assert text.count("-") == 50_000 and re.fullmatch(r"(- ?)+1", text)


def test_glued_operators_are_named_in_the_message():
    _, errors = parse_text_collect("x(a=-1).", "t.pl")
    assert "'=-' is one symbol token" in errors[0].message and errors[0].pos.column == 4


def test_the_quoted_atom_pattern_is_the_grammars():
    """fastread's gap scanner and the error scanner use parser.QUOTED: it must be QATOM."""
    from evolt_cli import resources
    from evolt_cli.syntax.parser import QUOTED

    grammar = resources.resource_path("grammar", "evolt.lark").read_text()
    qatom = re.search(r"^QATOM: /(.*)/$", grammar, re.M).group(1)
    assert qatom == QUOTED


def test_the_grammars_symbol_characters_are_lexis_symbol_chars():
    from evolt_cli import resources
    from evolt_cli.syntax.lexis import SYMBOL_CHARS

    grammar = resources.resource_path("grammar", "evolt.lark").read_text()
    classes = set(re.findall(r"\(\?!\[([^\]]*)\]\)", grammar)) | set(re.findall(r"^SYMFNAME\.3: /\[([^\]]*)\]", grammar, re.M))
    assert classes, "the grammar's operator lookaheads"
    for cls in classes - {"A-Za-z0-9_"}:  # (word operators end at a non-word character)
        assert set(re.sub(r"\\(.)", r"\1", cls)) == set(SYMBOL_CHARS), cls
