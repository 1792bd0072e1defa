"""The fast s-expression reader (evolt_cli/pddl/sexpr.py) against the plain one it replaced.

The reference below is the reader as it was before token numbers and the
string split (issue 26): a regular-expression scan with a position per token.
On any text the two give the same tree, the same position for every node and
the same error, located the same; neither crashes with anything but a
ParseError.
"""

from __future__ import annotations

import gc
import re

import pytest
from hypothesis import given, settings, strategies as st

from evolt_cli.errors import ParseError, Pos
from evolt_cli.pddl.sexpr import SList, Sym, parse_sexprs

_REF_TOKEN = re.compile(r"\s+|;[^\n]*|\(|\)|[^\s();]+")


def reference(text: str, file: str):
    """The plain reader: nested ("list", pos, items) / ("sym", pos, text)."""
    stack = [(Pos(file, 1, 1), [])]
    line, line_start = 1, 0
    for match in _REF_TOKEN.finditer(text):
        token, start = match.group(), match.start()
        pos = Pos(file, line, start - line_start + 1)
        if token[0].isspace() or token[0] == ";":
            newlines = token.count("\n")
            if newlines:
                line += newlines
                line_start = start + token.rindex("\n") + 1
        elif token == "(":
            stack.append((pos, []))
        elif token == ")":
            if len(stack) == 1:
                raise ParseError("unexpected ')': no '(' is open here", pos, "remove it, or add the missing '('")
            opened, items = stack.pop()
            stack[-1][1].append(("list", opened, tuple(items)))
        else:
            stack[-1][1].append(("sym", pos, token.lower()))
    if len(stack) > 1:
        raise ParseError("this '(' is never closed", stack[-1][0], "add the missing ')' (parentheses must balance)")
    return stack[0][1]


def plain(x):
    """A node of the fast reader in the reference's shape (positions asked for every node)."""
    if isinstance(x, Sym):
        return ("sym", x.pos, x.text)
    assert isinstance(x, SList)
    return ("list", x.pos, tuple(plain(i) for i in x.items))


def outcome(read, text: str):
    try:
        got = read(text, "f.pddl")
    except ParseError as e:
        return ("error", str(e), e.hint)
    return ("ok", [plain(x) for x in got] if read is parse_sexprs else got)


def same(text: str) -> None:
    assert outcome(parse_sexprs, text) == outcome(reference, text)


# texts made of the characters that matter to the reader, and anything else
_PIECES = st.sampled_from(["(", ")", " ", "\n", "\t", ";", "; c\n", "a", "B", "1.5", "-", ":init", "\r", "\u2028",
                           "\x1c", "\u00c9", "\u0130", "()", "(= (f a) 2)"])
texts = st.one_of(st.text(max_size=200), st.lists(_PIECES, max_size=80).map("".join))


@settings(max_examples=400, deadline=None)
@given(texts)
def test_the_fast_reader_reads_every_text_as_the_plain_one(text):
    same(text)


@pytest.mark.parametrize("text", [
    "", "(a", "a)", "(a))", "((a) (b", "; only a comment", "(a ; c ) \n b)", "x\n\n  (y\n)\n)",
    "(A\u0130 b)", "(\u2028a\x1cb)", "((:init (= (f o1) 3)) (operator: (go o1)) (:state (= (f o1) 4)))",
])
def test_the_fast_reader_reads_these_as_the_plain_one(text):
    same(text)


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=300))
def test_arbitrary_bytes_read_or_fail_located(data):
    text = data.decode("utf-8", errors="surrogateescape")
    same(text)


def test_the_collector_is_on_again_after_reading_and_after_an_error():
    assert gc.isenabled()
    parse_sexprs("(a (b))", "f")
    assert gc.isenabled()
    with pytest.raises(ParseError):
        parse_sexprs("(a (b)", "f")
    assert gc.isenabled()


def test_equal_symbols_share_one_string():
    (x,) = parse_sexprs("((at a b) (AT a c))", "f")
    first, second = x.items
    assert first.items[0].text is second.items[0].text and first.items[1].text is second.items[1].text


def test_words_of_a_list_without_nodes():
    (x,) = parse_sexprs("((at T1 l1) (= (fuel t1) 5) ())", "f")
    atom, fluent, empty = x.items
    assert atom.words() == ("at", "t1", "l1") == tuple(s.text for s in atom.items)
    assert fluent.words() is None and fluent.items[1].words() == ("fuel", "t1")
    assert empty.words() == () and x.words() is None
    assert atom.head() == "at" and fluent.head() == "=" and empty.head() is None and x.head() is None


# -- the importer remembers what an item's words gave: errors stay where they were --------------

_DOMAIN = "data/logistics/domain.pddl"
_INIT = "((:init (at t1 l1) (road l1 l2) (= (fuel t1) 5) (= (distance l1 l2) 3))\n"


@pytest.mark.parametrize("state, where, message", [
    ("(at t1 l1) (road l1 l2) (at t1 l1 l2)", "3:34", "predicate at takes 2 argument(s), not 3"),
    ("(= (fuel t1) 5) (= (fuel t1) five)", "3:38", "the value of fuel must be a number, not five"),
    ("(= (fuel t1) 5) (= (fuel t1))", "3:25", "expected (= (f o1 ...) value)"),
    ("(road l1 l2) (road l1 (l2))", "3:31", "expected an object name, found '(l2)'"),
    ("(at t1 l1) at", "3:20", "expected an atom (p o1 ...) or (= (f o1 ...) value), found 'at'"),
])
def test_an_error_after_the_same_items_read_before_is_located(tmp_path, state, where, message):
    from evolt_cli.errors import DataError
    from evolt_cli.pddl.importer import import_pddl

    traj = tmp_path / "t.trajectory"
    traj.write_text(_INIT + "(operator: (drive t1 l1 l2))\n(:state " + state + "))")
    with pytest.raises((DataError, ParseError)) as e:
        import_pddl(_DOMAIN, [str(traj)])
    assert str(e.value).startswith(f"{traj}:{where}: ") and message in str(e.value), str(e.value)
