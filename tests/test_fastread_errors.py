"""The fast reader on logs with syntax errors (issue 26): what Lark reading the whole file reports.

A log with a syntax error used to be read by Lark whole.  Now the gaps
between fast facts are parsed with a sentinel clause in place of the fact
after each gap (``gaperrors.whole_text_errors``); these tests hold it to the
whole-file Lark path: the same facts, the same errors with the same
positions, hints *and source lines*, on generated logs full of malformed
pieces, and on the cases where a scanner could be fooled.
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_fastread import TYPES, _fact, _filler, _key, _malformed, lark_calls

from evolt_cli.logs import fastread
from evolt_cli.logs.read import Reader

_tricky = st.sampled_from(
    [
        "foo('abc).",  # an unterminated quote on the gap's last line: recovery looks for the next clause start
        "p :- X =.. ",  # '=..' ends in '.': a scanner that did not know symbol runs would call the gap closed
        "p :- X =.. [a].",
        "q(1 2).",
        "q(1) r(2).",
        "  indented(1).",
        "foo(1,\n2).",
        "/* open",
        "a :- .",
        "f(]).",
        "g([).",
        "h(1)).",
        "k(1) % no end\n",
        "'a' 'b'.",
        "x(0).",  # looks like the sentinel itself
        "1 + .",
    ]
)


@st.composite
def broken_logs(draw):
    chunks = []
    for _ in range(draw(st.integers(1, 14))):
        k = draw(st.integers(0, 7))
        if k == 0:
            chunks.append(draw(_malformed))
        elif k == 1:
            chunks.append(draw(_tricky))
        else:
            chunks.append(draw(st.sampled_from(["", "", "", "  ", "\t"])) + draw(_fact))
        chunks.append(draw(st.sampled_from(["\n", "\n", " ", "\n\n", " % c\n", "\n/* b\n */\n", ""])) if k <= 1 else draw(_filler))
    return "".join(chunks)


def _errors_with_lines(reader: Reader):
    return [(e.message, e.pos, e.hint, e.source_line) for e in reader.errors]


def assert_same_errors(text: str) -> Reader:
    fast, slow = Reader(TYPES), Reader(TYPES)
    fastread.read_text(fast, text, "log.pl")
    fastread.read_text_lark(slow, text, "log.pl")
    assert fast.snapshots == slow.snapshots and fast.actions == slow.actions
    assert _key(fast) == _key(slow)
    assert _errors_with_lines(fast) == _errors_with_lines(slow)
    return fast


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(broken_logs())
def test_errors_equal_whole_file_lark_on_generated_logs(text):
    assert_same_errors(text)


REGULAR = "".join(f"state_spec({t}, [[a, {t}:num], [b, [o{t % 3}]:obj, 1:num]]).\naction(go, {t + 1}, [1:num]).\n" for t in range(0, 400, 2))


def _lark_inputs(text, monkeypatch):
    calls = lark_calls(monkeypatch)
    reader = Reader(TYPES)
    fastread.read_text(reader, text, "log.pl")
    monkeypatch.undo()
    return reader, calls


def test_one_bad_last_line_is_found_without_reading_the_file_with_lark(monkeypatch):
    text = REGULAR + "state_spec(999, [[a, 1:num]])\n"
    reader, calls = _lark_inputs(text, monkeypatch)
    assert len(reader.snapshots) == 200 and len(reader.actions) == 200
    assert [(e.message, e.pos.line, e.source_line) for e in reader.errors] == [
        ("missing '.' at the end of the last clause", 401, "state_spec(999, [[a, 1:num]])")
    ]
    assert calls and all(len(c.strip()) < 100 for c in calls)  # the gaps, never the whole text
    assert_same_errors(text)


def test_an_error_between_facts_keeps_the_facts_and_shows_the_real_line(monkeypatch):
    lines = REGULAR.splitlines(keepends=True)
    text = "".join(lines[:100]) + "state_spec(1000, [[a, 1:num]]). oops(1 2).\n" + "".join(lines[100:])
    reader, calls = _lark_inputs(text, monkeypatch)
    assert all(len(c.strip()) < 100 for c in calls)
    assert reader.errors and reader.errors[0].source_line == "state_spec(1000, [[a, 1:num]]). oops(1 2)."
    assert_same_errors(text)


def test_an_unclosed_comment_that_swallows_facts_is_left_to_lark(monkeypatch):
    # '/* open' is no comment to the gap scanner (it never closes), so the facts after it look
    # fast; to Lark they are inside the comment.  The sentinel after the gap is swallowed too,
    # which shows it, and the whole text goes to Lark
    text = "/* open\n" + REGULAR
    reader, calls = _lark_inputs(text, monkeypatch)
    assert any(len(c) == len(text) for c in calls)
    assert reader.snapshots == [] and [e.message for e in reader.errors] == ["unterminated block comment"]
    assert_same_errors(text)


PDDL_NAMES = (
    "episode('walk-1').\n"
    "state_spec(1, [['drive-time', s0:obj, 'loc-1':obj, 5:num], [at, 'truck-1':obj, s0:obj, 1:bool],\n"
    "    ['is', x:obj, 1:bool], [n, 'a-b':obj, 0:bool]]).\n"
    "action('walk-to', 2, ['truck-1':obj, 'is':obj]).\n"
    "state(3, ['fuel-used'-4:num, x-'a-b']).\n"
)


def test_pddl_names_in_quotes_need_no_lark(monkeypatch):
    # evolt import pddl quotes every name with a '-' in it: such logs went to Lark whole (issue 26)
    reader, calls = _lark_inputs(PDDL_NAMES, monkeypatch)
    assert calls == [] and not reader.errors
    assert [e.name for e in reader.snapshots[0].entries] == ["drive-time", "at", "is", "n"]
    assert reader.actions[0].name == "walk-to" and reader.snapshots[0].episode == "'walk-1'"
    assert_same_errors(PDDL_NAMES)


_quoted = st.sampled_from(["'a-b'", "'pkg-at'", "'x'", "'Big'", "'1-2'", "'is'", "'a b'", "'a.b'", "'[]'", "'-'", "'_'"])


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(_quoted, _quoted, _quoted, st.sampled_from(["obj", "num", "bool"])), min_size=1, max_size=4))
def test_quoted_names_read_as_lark_reads_them(rows):
    text = "".join(
        f"state_spec({2 * i + 1}, [[{a}, {b}:obj, [{c}, 1]:obj, 1:{t}]]).\naction({a}, {2 * i + 2}, [{b}:obj]).\nepisode({c}).\n"
        for i, (a, b, c, t) in enumerate(rows)
    )
    assert_same_errors(text)


def test_a_symbol_run_ending_in_a_dot_before_a_line_break_ends_no_clause():
    """`X =..` then a line break: `=..` is one symbol atom, so the fact on the next line is its argument
    (hypothesis found it: the gap scanner took the last `.` of `=..` for the end of the clause)."""
    text = "p :- X =.. \nstate_spec(0,[]).\nepisode(none).\nepisode(none).\nepisode('Ep 2').\n"
    fast = assert_same_errors(text)
    assert fast.snapshots == []
    assert_same_errors("p :- X =. \nstate_spec(0,[]).\nepisode(none).\n")
    assert_same_errors("p :- X = a .. \nstate_spec(0,[]).\n")
