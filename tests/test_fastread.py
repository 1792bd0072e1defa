"""The fast log reader against the pure Lark path (issue 6).

``evolt_cli.logs.fastread.read_text`` must give exactly what
``read_text_lark`` (parse the whole file with Lark, read every clause) gives:
the same snapshots, actions and episodes in the same order, the same
positions of snapshots, entries and actions, and the same errors.  Data values
are compared strictly (``3`` is not ``3.0``).  Positions inside data values
are not compared: the fast path does not record them (see fastread's
docstring), and nothing reads them.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import prologish_text, strict

from evolt_cli.errors import EvoltError
from evolt_cli.logs import fastlex, fastread
from evolt_cli.knowledge.bk import load_bk
from evolt_cli.logs.read import Reader, read_logs
from evolt_cli.logs.records import entry_pos
from evolt_cli.syntax.parser import read_source

ROOT = Path(__file__).resolve().parent.parent
TYPES = load_bk([], True).types


def _value_key(v):
    return (strict(v.term), v.type)


def _key(reader: Reader):
    snaps = [
        (
            s.episode,
            type(s.time).__name__,
            s.time,
            s.pos,
            tuple((e.name, tuple(_value_key(c) for c in e.components), entry_pos(s, i)) for i, e in enumerate(s.entries)),
        )
        for s in reader.snapshots
    ]
    acts = [
        (a.name, a.episode, type(a.time).__name__, a.time, a.pos, tuple(_value_key(p) for p in a.params))
        for a in reader.actions
    ]
    errors = [
        (type(e).__name__, e.message, e.pos, e.hint, tuple((r.pos, r.message) for r in e.related))
        for e in reader.errors
    ]
    return snaps, acts, errors


def both(text: str, path: str = "log.pl"):
    fast, slow = Reader(TYPES), Reader(TYPES)
    fastread.read_text(fast, text, path)
    fastread.read_text_lark(slow, text, path)
    return fast, slow


def assert_same(text: str, path: str = "log.pl"):
    fast, slow = both(text, path)
    # plain equality (positions excluded) ...
    assert fast.snapshots == slow.snapshots
    assert fast.actions == slow.actions
    # ... and strict keys with the positions of snapshots, entries and actions
    kf, ks = _key(fast), _key(slow)
    assert kf[0] == ks[0]
    assert kf[1] == ks[1]
    assert kf[2] == ks[2]
    return fast


def lark_calls(monkeypatch):
    calls = []
    real = fastread.parse_text_collect

    def counting(text, file):
        calls.append(text)
        return real(text, file)

    monkeypatch.setattr(fastread, "parse_text_collect", counting)
    return calls


# -- hypothesis: whole log files ----------------------------------------------

_sp = st.sampled_from(["", "", "", " ", "  ", "\n    ", "\t", "\n"])
_int_text = st.integers(-300, 300).map(str)
_float_text = st.builds(
    lambda a, b, e: f"{a}.{b}{e}",
    st.integers(-99, 99).map(str),
    st.sampled_from(["0", "5", "25", "125", "75"]),
    st.sampled_from(["", "", "e3", "e-3", "E+2", "e0"]),
)
_exp_text = st.builds(lambda a, e: f"{a}{e}", st.integers(-9, 9).map(str), st.sampled_from(["e6", "E-2", "e+1"]))
_num_text = st.one_of(_int_text, _int_text, _float_text, _exp_text, st.sampled_from(["0", "1", "-0", "1.0", "0.0"]))
_atom_text = st.sampled_from(["none", "ball", "cup", "o1", "obst", "aB_9", "x"])
_odd_atom = st.sampled_from(["'Huey'", "'a b'", "is", "mod", "[]", "X", "_", "'none'"])
_type_text = st.sampled_from(
    ["num", "num", "dist", "angle", "pos", "obj", "obj", "bool", "angl", "truthVal", "dst", "arith", "'num'", "3"]
)


@st.composite
def _component(draw):
    kind = draw(st.integers(0, 13))
    s = draw(_sp)
    if kind <= 2:
        content = draw(_num_text)
    elif kind <= 4:
        content = draw(_atom_text)
    elif kind == 5:
        content = "[" + draw(_sp) + draw(_atom_text) + draw(_sp) + "]"
    elif kind <= 8:
        n = draw(st.integers(1, 3))
        items = [draw(st.one_of(_num_text, _num_text, _atom_text)) for _ in range(n)]
        content = "[" + draw(_sp) + (draw(st.sampled_from([",", ", ", " , "]))).join(items) + draw(_sp) + "]"
    elif kind == 9:
        content = draw(_odd_atom)
    elif kind == 10:
        content = draw(st.sampled_from(["- 3", "-(3)", "3+1", "f(1)", "[]", "[1|T]", "[[1]]", "num:5", "1.5e"]))
    else:
        content = draw(_num_text)
    if draw(st.integers(0, 4)) == 0:
        return content  # untyped
    typ = draw(_type_text)
    if kind in (0, 1, 2) and draw(st.booleans()):
        typ = draw(st.sampled_from(["num", "dist", "angle", "bool"]))
    if kind == 5:
        typ = draw(st.sampled_from(["obj", "obj", "pos", "num"]))
    if kind in (6, 7, 8) and draw(st.booleans()):
        typ = "pos"
    return content + s + ":" + draw(_sp) + typ


_comment_inside = st.sampled_from(["", "", "", "", "", "", " % note\n", " /* c */ ", "/**/"])


@st.composite
def _entry(draw):
    name = draw(st.one_of(_atom_text, _atom_text, _atom_text, st.sampled_from(["r_pos", "obj_pos", "'Q'", "is"])))
    comps = draw(st.lists(_component(), min_size=0 if draw(st.integers(0, 20)) == 0 else 1, max_size=3))
    parts = [name] + comps
    sep = draw(st.sampled_from([", ", ",", " , ", ",\n  "]))
    return "[" + draw(_sp) + sep.join(parts) + draw(_comment_inside) + draw(_sp) + "]"


_time = st.one_of(_int_text, _int_text, _float_text, st.sampled_from(["x", "T", "-1", "1e3"]))


@st.composite
def _state_spec(draw):
    entries = draw(st.lists(_entry(), max_size=4))
    sep = draw(st.sampled_from([", ", ",", ",\n    ", " ,\n"]))
    close = draw(st.sampled_from(["]).", "]).", "]).", "\n]).", "]) .", "] )."]))
    return (
        "state_spec(" + draw(_sp) + draw(_time) + draw(_sp) + "," + draw(_sp) + "[" + draw(_sp)
        + sep.join(entries) + close
    )


@st.composite
def _state_kv(draw):
    items = []
    for _ in range(draw(st.integers(0, 3))):
        name = draw(_atom_text)
        minus = draw(st.sampled_from(["-", " - ", "- ", "-"]))
        value = draw(st.one_of(_num_text, _atom_text, st.sampled_from(["[1, 2]", "[ball]", "- 5", "(3)"])))
        typ = "" if draw(st.integers(0, 3)) == 0 else ":" + draw(_type_text)
        items.append(name + minus + value + typ)
    return "state(" + draw(_time) + ", [" + draw(st.sampled_from([", ", ","])).join(items) + "])."


@st.composite
def _action(draw):
    name = draw(st.one_of(_atom_text, st.sampled_from(["move_forward", "grab", "'Go'", "X"])))
    params = draw(st.lists(_component(), max_size=3))
    return (
        "action(" + draw(_sp) + name + draw(_sp) + "," + draw(_sp) + draw(_time) + "," + draw(_sp)
        + "[" + draw(st.sampled_from([", ", ","])).join(params) + draw(_sp) + "])."
    )


_episode = st.one_of(
    _atom_text.map(lambda a: f"episode({a})."),
    st.sampled_from(["episode(e1).", "episode(e2).", "episode( e3 ).", "episode('Ep 2').", "episode(7).", "episode(is)."]),
)
_other = st.sampled_from(
    [
        "foo(1).",
        ":- discontiguous(state_spec/2).",
        "state_spec(1).",
        "key(a, 1).",
        "state_spec(1, foo).",
        "action(a, 1, x).",
        "state_spec(1, [[a, 1:num]|T]).",
        "p :- q.",
        "% state_spec(99, [[a, 1:num]]).",
        "/* state_spec(98, [[a, 1:num]]).\n */",
        "x('state_spec(97, []). ').",
    ]
)
_malformed = st.sampled_from(
    [
        "state_spec(1, [[a, 1:num]])",
        "state_spec(1, [[a, 1:num]).",
        "foo(1,",
        "action(a, 1, [3:dist]",
        "'unterminated",
        "/* open",
        "bar(",
        "state_spec(1, [[a, 1:num]]).x",
        '"str".',
    ]
)
_fact = st.one_of(
    _state_spec(), _state_spec(), _state_spec(), _state_kv(), _action(), _action(), _episode, _other
)
_filler = st.sampled_from(["\n", "\n", "\n", "\n\n", " % comment\n", "\n/* block\ncomment */\n", "  \n", "\n\t", " ", "\r\n"])


@st.composite
def log_files(draw):
    chunks = []
    for _ in range(draw(st.integers(0, 12))):
        if draw(st.integers(0, 25)) == 0:
            chunks.append(draw(_malformed))
        else:
            chunks.append(draw(st.sampled_from(["", "", "", "  ", "\t"])) + draw(_fact))
        chunks.append(draw(_filler))
    if chunks and draw(st.booleans()):
        chunks.pop()  # no layout after the last fact
    return "".join(chunks)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(log_files())
def test_fast_path_equals_lark_on_generated_logs(text):
    assert_same(text)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.one_of(_state_spec(), _action(), _episode, prologish_text), max_size=6))
def test_fast_path_equals_lark_on_fragments(pieces):
    assert_same("\n".join(pieces))


# -- hand-picked cases ---------------------------------------------------------

REGULAR = """\
% a header
episode(e1).
state_spec(1, [[r_pos, [9, 14]:pos], [r_orient, 90:angle], [obj_grab, [none]:obj, 0:bool], [n, 3]]).
action(move_forward, 2, [3:dist]).
action(wait, 4, []).
state_spec(3, [
    [r_pos, [15, -14.5]:pos],
    [obj_pos, [obst]:obj, [13,-3]:pos],
    [flag, 1.0:bool]
]).
episode(e2).
state(5, [x-5:num, y- -2.5e3:num, z-ball, w- -1]).
state_spec(-7, []).
"""


def fast_only(text, monkeypatch, path="log.pl"):
    """Lark's inputs while the fast reader reads ``text``."""
    calls = lark_calls(monkeypatch)
    fastread.read_text(Reader(TYPES), text, path)
    monkeypatch.undo()
    return calls


def test_regular_file_needs_no_lark(monkeypatch):
    assert fast_only(REGULAR, monkeypatch) == []
    fast = assert_same(REGULAR)
    assert len(fast.snapshots) == 4 and len(fast.actions) == 2
    assert [s.episode for s in fast.snapshots] == ["e1", "e1", "e2", "e2"]
    assert fast.snapshots[1].entries[2].components[0].term.value == 1  # bool normalised to int
    assert isinstance(fast.snapshots[1].entries[2].components[0].term.value, int)


def test_unusual_facts_are_read_by_lark_in_place(monkeypatch):
    text = (
        "state_spec(1, [[a, 1:num]]).\n"
        "state_spec(3, [[a, 'Q.q':obj]]).  % a quoted atom the fast reader leaves to Lark (a '.' in it)\n"
        "episode('Ep 2').\n"
        "state_spec(5, [[a, 2:num /* in a fact */]]).\n"
        "state_spec(7, [[a, 3:dst]]).\n"
        "action(go, 8, [X:num]).\n"
        "state_spec(9, [[a, 4:num]]).\n"
    )
    calls = fast_only(text, monkeypatch)
    fast = assert_same(text)
    assert len(calls) == 1  # one Lark pass over all the gaps
    gaps = calls[0]
    assert "state_spec(1," not in gaps and "state_spec(9," not in gaps and "'Q.q'" in gaps
    assert len(gaps) < len(text)  # the fast facts are blanked, the text after the last gap left out
    assert [s.episode for s in fast.snapshots] == ["default", "default", "'Ep 2'", "'Ep 2'"]
    assert [e.message for e in fast.errors] == ["unknown type 'dst'", "a num value must be a number: X:num"]
    assert [e.pos.line for e in fast.errors] == [5, 6]


def test_syntax_error_falls_back_to_whole_file():
    text = "state_spec(1, [[a, 1:num]]).\nfoo(1,\nstate_spec(3, [[a, 2:num]]).\n2).\nstate_spec(5, [[a, 2:num]]).\n"
    fast = assert_same(text)
    assert fast.errors


@pytest.mark.parametrize(
    "text",
    [
        "/* old:\nstate_spec(1, [[a, 1:num]]).\n*/\nstate_spec(3, [[a, 2:num]]).\n",
        "% state_spec(1, [[a, 1:num]]).\nstate_spec(3, [[a, 2:num]]).\n",
        "x('a\nstate_spec(1, [[a, 1:num]]).\n').\n",
        "state_spec(1, [[a, 1:num]]).state_spec(3, [[a, 2:num]]).\n",
        "state_spec(1, [[a, 1:num]]). state_spec(3, [[a, 2:num]]).\n",
        "state_spec(1, [[a, 1:num]]).% c\nstate_spec(3, [[a, 2:num]]).",
        "state_spec(1, [[a, 1:num]])./* c */\n",
        "state_spec(1, [[a, 1:num], [a, 2:num]]).\nstate_spec(1, [[a, 1:num]]).\n",
        "action(a, 1, [3:dist]).\naction(a, 2, [b:obj]).\n",
        "state_spec(1, [[a, 1:num]]).\n" * 3 + "p :-\n    q.\n" + "state_spec(2, [[a, 1:num]]).\n",
        "state_spec(1, [[a, 1e999:num]]).\n",
        "\ufeffstate_spec(1, [[a, 1:num]]).\n",
        "state_spec(1, [[a, ٣:num]]).\n",
        "  state_spec(1, [[a, 1:num]]).\n\tstate_spec(2, [[a, 1:num]]).\n",
        "episode(e1).\nstate_spec(1, []).\nepisode(e1).\nstate_spec(1, []).\n",
    ],
)
def test_tricky_layouts(text):
    assert_same(text)


def test_huge_integer_literal_is_a_located_error_on_both_paths():
    # Python refuses to convert integers beyond 4300 digits; the parser turns
    # that into an ordinary located error, and the fast path hands such a
    # literal to Lark, so both paths report it the same way.
    text = "state_spec(1, [[a, " + "9" * 5000 + ":num]]).\n"
    assert_same(text)
    reader = Reader(TYPES)
    fastread.read_text(reader, text, "log.pl")
    assert [str(e) for e in reader.errors] == ["log.pl:1:20: integer with 5000 digits: more than EVOLT reads (4000)"]


def test_many_errors_stop_identically():
    bad = "".join(f"state_spec({i}, [[a, 1:num]]).\nfoo({i},\n" for i in range(60))
    assert_same(bad)


# -- real files ---------------------------------------------------------------


@pytest.mark.parametrize("path", sorted(str(p.relative_to(ROOT)) for p in (ROOT / "data").glob("*/*.pl")))
def test_example_data_files(path, monkeypatch):
    text = read_source(ROOT / path)
    assert_same(text, path)


def test_robot_states_need_no_lark(monkeypatch):
    calls = lark_calls(monkeypatch)
    for name in ("states.pl", "actions.pl"):
        path = ROOT / "data" / "robot" / name
        fast = Reader(TYPES)
        fastread.read_text(fast, read_source(path), str(path))
        assert fast.snapshots or fast.actions
    assert calls == []


@pytest.fixture(scope="module")
def bench_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    subprocess.run(
        [sys.executable, str(ROOT / "bench" / "gen.py"), "--snapshots", "2000", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    return out


@pytest.mark.parametrize("name", ["states.pl", "actions.pl"])
def test_bench_output(bench_dir, name, monkeypatch):
    path = str(bench_dir / name)
    calls = lark_calls(monkeypatch)
    fast = Reader(TYPES)
    fastread.read_text(fast, read_source(path), path)
    assert calls == []  # the benchmark's shape is read entirely by the fast path
    monkeypatch.undo()
    assert_same(read_source(path), path)


def test_read_logs_uses_fast_path_and_agrees(bench_dir, monkeypatch):
    files = [str(bench_dir / "states.pl"), str(bench_dir / "actions.pl")]
    keys = {"obj_pos": 1}
    fast_log = read_logs(files, TYPES, keys)
    monkeypatch.setattr(fastread, "read_text", fastread.read_text_lark)
    slow_log = read_logs(files, TYPES, keys)
    assert fast_log.snapshots == slow_log.snapshots
    assert fast_log.actions == slow_log.actions
    assert fast_log.keys == slow_log.keys and fast_log.inferred_keys == slow_log.inferred_keys
    assert [a.pos for a in fast_log.actions] == [a.pos for a in slow_log.actions]


def _log_errors(path: str, keys: dict) -> list:
    try:
        read_logs([path], TYPES, keys)
    except EvoltError as err:
        found = getattr(err, "errors", None) or [err]
        return [(e.message, e.pos, e.hint, tuple((r.pos, r.message) for r in e.related)) for e in found]
    return []


_keyed_entry = st.builds(
    lambda name, key, value, nl: f"[{name}, {key}:obj,{nl}{value}:num]",
    st.sampled_from(["at", "at", "holds"]), st.sampled_from(["a", "b"]), st.integers(0, 3),
    st.sampled_from(["", " ", "\n   "]),
)
_plain_entry = st.builds(
    lambda name, value, nl: f"[{name},{nl}{value}:num]", st.sampled_from(["x", "x", "at"]), st.integers(0, 3),
    st.sampled_from(["", "\n  "]),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.lists(st.one_of(_keyed_entry, _plain_entry), max_size=4), min_size=1, max_size=6),
    st.sampled_from([", ", ",\n    ", ",\n"]),
    st.sampled_from([{}, {"at": 1}]),
)
def test_entry_errors_have_the_same_positions_on_both_paths(tmp_path_factory, snapshots, sep, keys):
    """Entries the fast reader shares (without positions) are located in messages exactly as Lark's."""
    text = "".join(f"state_spec({t},\n  [{sep.join(entries)}]).\n" for t, entries in enumerate(snapshots * 2))
    path = str(tmp_path_factory.mktemp("errs") / "log.pl")
    with open(path, "w") as fh:
        fh.write(text)
    fast = _log_errors(path, keys)
    real = fastread.read_text
    fastread.read_text = fastread.read_text_lark
    try:
        slow = _log_errors(path, keys)
    finally:
        fastread.read_text = real
    assert fast == slow


def test_the_fast_reader_places_lists_where_lark_does():
    """fastlex states where a list's position is (so reading a log needs no Lark); Lark must agree."""
    from evolt_cli.syntax.parser import parse_text

    for text, column in (("[a].", 1), ("  [b, c].", 3), ("p([x], [[y]]).", 3)):
        term = parse_text(text, "t.pl")[0]
        lst = term if term.name == "[|]" else term.args[0]
        assert lst.pos.column == column
        assert (lst.pos.column == column) is fastlex.LIST_POS_AT_BRACKET
