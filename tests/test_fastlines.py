"""The fast reader's line path (``fastread._LINE``, issue 26) against its general path and Lark.

A fact written in the layout of log writers (``\\n`` right after the last
fast fact, one fact a line, ``state_spec(T, [...]).`` or ``action(N, T,
[...]).``) is read by one regular-expression match.  Reading with the line
path (``fastread.LINES``) must give exactly what the general path alone gives
-- snapshots, actions, episodes, the positions of snapshots, entries and
actions, and errors -- and what Lark gives.  The generated lines are mostly
in that layout, with the near misses that must leave it: a '.' followed by
layout inside the entries, 19-digit and negative times, operator names,
quoted names, comments after a fact, CRLF line ends, two blanks after a
comma, multi-line facts between one-line ones.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_fastread import TYPES, _action, _component, _entry, _key, _other, assert_same

from evolt_cli.logs import fastread
from evolt_cli.logs.records import Reader

_time = st.one_of(
    st.integers(0, 10**6).map(str),
    st.sampled_from(["007", "1" * 18, "1" * 19, "-3", "2.5", "1e3", "x"]),
)
_comma = st.sampled_from([", ", ", ", ", ", ",", ",  ", " ,", ",\n"])
_name = st.sampled_from(["move_forward", "grab", "'pkg-at'", "'truck-1'", "is", "'is'", "'a b'", "X", "go"])
_odd_body = st.sampled_from(
    [
        "[a, 'x. y':obj]",  # an END inside a quoted atom: the fact ends there for the general path
        "[a, 1:num]]). state_spec(9, [[a, 2:num]",  # two facts on a line
        "[a, 1:num]]).% c\nstate_spec(8, [[a, 3:num]",
        "[a, 1.:num]",
        "[a, 1:num] % c",
        "[a, [1, 2]:pos], [b, ball:obj]",
        "[at, 'truck-1':obj, 'p0':obj, 1:bool]",
        "",
        " ",
        "[a, 1:num],[a, 1:num]",
    ]
)


_good_component = st.sampled_from(
    ["1:num", "-2.5:num", "[1, 2]:pos", "[0,-7]:pos", "ball:obj", "'truck-1':obj", "0.75:dist", "1:bool", "90:angle", "3"]
)
_good_entry = st.builds(
    lambda name, comps: "[" + ", ".join([name] + comps) + "]",
    st.sampled_from(["r_pos", "at", "'pkg-at'", "obj_pos", "n"]),
    st.lists(_good_component, min_size=1, max_size=3),
)


@st.composite
def _state_line(draw):
    kind = draw(st.integers(0, 5))
    if kind == 0:
        body = draw(_odd_body)
    elif kind == 1:
        body = draw(_comma).join(draw(st.lists(_entry(), max_size=4)))
    else:
        body = ", ".join(draw(st.lists(_good_entry, max_size=4)))
    return "state_spec(" + draw(_time) + draw(_comma) + "[" + body + "])."


@st.composite
def _action_line(draw):
    if draw(st.booleans()):
        params = draw(_comma).join(draw(st.lists(_component(), max_size=3)))
        return "action(" + draw(_name) + draw(_comma) + draw(_time) + draw(_comma) + "[" + params + "])."
    params = ", ".join(draw(st.lists(_good_component, max_size=3)))
    return "action(" + draw(_name) + ", " + draw(_time) + ", [" + params + "])."


_line = st.one_of(
    _state_line(), _state_line(), _state_line(), _action_line(), _action_line(), _action(),
    st.sampled_from(["episode(e1).", "episode('Ep 2').", "", "% note", "/* c */", "  ", "foo(1,", "2)."]),
    _other,
)
_end = st.sampled_from(["\n"] * 12 + ["\r\n", " % c\n", " \n", "  "])


@st.composite
def _log(draw):
    parts = []
    for line in draw(st.lists(_line, max_size=14)):
        parts.append(line + draw(_end))
    if parts and draw(st.booleans()):
        parts[-1] = parts[-1].rstrip("\n")
    return "".join(parts)


def _read(text: str, lines: bool) -> Reader:
    was, fastread.LINES = fastread.LINES, lines
    try:
        reader = Reader(TYPES)
        fastread.read_text(reader, text, "log.pl")
    finally:
        fastread.LINES = was
    return reader


def _same_as_general(text: str) -> Reader:
    fast, general = _read(text, True), _read(text, False)
    assert fast.snapshots == general.snapshots and fast.actions == general.actions
    assert _key(fast) == _key(general)
    assert [(s.at, len(s.shape) if s.shape is not None else None) for s in fast.snapshots] == [
        (s.at, len(s.shape) if s.shape is not None else None) for s in general.snapshots
    ]
    return fast


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_log())
def test_the_line_path_reads_what_the_general_path_reads(text):
    _same_as_general(text)
    assert_same(text)  # and both are what Lark reads


class _Counting:
    """``fastread._LINE`` that counts its matches (a match the scan then refuses counts too)."""

    def __init__(self, real):
        self.real, self.hits = real, 0

    def match(self, text, pos):
        m = self.real.match(text, pos)
        self.hits += m is not None
        return m


@pytest.mark.parametrize(
    "text, hits",
    [
        ("episode(e1).\nstate_spec(1, [[a, 1:num]]).\naction(go, 2, [3:dist]).\nstate_spec(3, [[a, 1:num]]).\n", 3),
        # line 2 matches, and is refused (an END inside it): the general path leaves it to Lark, reads line 3
        ("state_spec(1, [[a, 1:num]]).\nstate_spec(2, [[a, 'x. y':obj]]).\nstate_spec(3, [[a, 1:num]]).\n", 1),
        # line 2 matches and is refused (an operator as a name), line 4 is read by the line path after line 3
        ("action(go, 1, []).\naction(is, 2, []).\naction('pkg-at', 3, ['truck-1':obj]).\naction(go, 4, []).\n", 2),
        # a 19-digit time: line 2 is the general path's, line 3 the line path's again
        ("state_spec(1, []).\nstate_spec(1234567890123456789, []).\nstate_spec(3, []).\n", 1),
    ],
)
def test_the_line_path_reads_writers_layout_and_leaves_the_rest(text, hits, monkeypatch):
    counting = _Counting(fastread._LINE)
    monkeypatch.setattr(fastread, "_LINE", counting)
    reader = Reader(TYPES)
    fastread.read_text(reader, text, "log.pl")
    monkeypatch.undo()
    assert counting.hits == hits
    _same_as_general(text)
    assert_same(text)
