"""Loading background knowledge: declarations, candidates, replacement, errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from evolt_cli.knowledge.bk import STD_NAME, BackgroundKnowledge, load_bk, std_bk_path
from evolt_cli.errors import BKError, ErrorList, EvoltError, flatten


def write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_std_is_found_and_named():
    assert std_bk_path().is_file()
    bk = load_bk([])
    assert bk.files == (STD_NAME,) == ("bk/std.pl",)
    assert bk.types.is_type("pos") and bk.types.matches("dist", "num")
    assert ("add_to", 3) in bk.candidates and ("std_angle_norm", 2) not in bk.candidates
    assert ("std_angle_norm", 2) in bk.predicates


def test_no_std(tmp_path):
    f = write(tmp_path, "a.pl", "type(num).\ninc(X:num, Y:num) :- Y =:= X + 1.\n")
    bk = load_bk([f], use_std=False)
    assert bk.files == (f,)
    assert set(bk.candidates) == {("inc", 2)}


def test_declarations_keys_and_candidates(tmp_path):
    f = write(
        tmp_path,
        "a.pl",
        """
        type(pos3, [num, num, num]).
        alias(position, pos).
        key(obj_pos, 1).
        lift([X, Y, Z1]:pos3, [X, Y, Z2]:pos3) :- Z2 > Z1.
        at(P:position, D:dist, Q:position) :- P = Q, D > 0.
        helper(X) :- X > 0.
        three(A:num, B:num, C:num, D:num) :- A < B, C < D.
        """,
    )
    bk = load_bk([f])
    assert isinstance(bk, BackgroundKnowledge)
    assert bk.keys["obj_pos"][0] == 1 and bk.keys["obj_pos"][1].line == 4
    assert bk.candidates[("lift", 2)].head_types == (("pos3", "pos3"),)
    assert bk.candidates[("at", 3)].head_types == (("pos", "dist", "pos"),)
    assert ("helper", 1) not in bk.candidates and ("three", 4) not in bk.candidates
    assert ("three", 4) in bk.predicates


def test_clauses_keep_file_order_and_positions(tmp_path):
    f = write(tmp_path, "a.pl", "p(1).\nq(x).\np(2).\n")
    bk = load_bk([f], use_std=False)
    clauses = bk.predicates[("p", 1)]
    assert [c.head.args[0].value for c in clauses] == [1, 2]
    assert [c.pos.line for c in clauses] == [1, 3]
    assert clauses[0].body.name == "true"


def test_later_file_replaces_predicate_with_note(tmp_path):
    a = write(tmp_path, "a.pl", "foo(X, Y) :- X = Y.\nfoo(1, 2).\nbar(a).\n")
    b = write(tmp_path, "b.pl", "foo(X, X).\n")
    bk = load_bk([a, b], use_std=False)
    assert len(bk.predicates[("foo", 2)]) == 1
    assert bk.predicates[("foo", 2)][0].pos.file == b
    assert ("bar", 1) in bk.predicates
    assert f"foo/2 from {b} replaces the definition from {a}" in bk.notes


def test_user_bk_replaces_std_relation(tmp_path):
    robot = str(Path(__file__).resolve().parent.parent / "bk" / "robot.pl")
    bk = load_bk([robot])
    assert bk.candidates[("travel_x", 3)].head_types == (("pos", "dist", "pos"),)
    assert any("travel_x/3" in n and "bk/std.pl" in n for n in bk.notes)


def test_partially_typed_predicate_is_a_helper_with_a_note(tmp_path):
    f = write(tmp_path, "a.pl", "r(X:num, Y:num) :- Y > X.\nr(X, Y) :- Y < X.\n")
    bk = load_bk([f])
    assert ("r", 2) not in bk.candidates
    assert any("r/2 is not a candidate" in n for n in bk.notes)


def test_unknown_head_type_is_an_error_with_a_hint(tmp_path):
    f = write(tmp_path, "a.pl", "good(X:num, Y:num) :- Y > X.\nbad(X:dst, Y:num) :- Y > X.\n")
    with pytest.raises(BKError) as info:
        load_bk([f])
    err = info.value
    assert "unknown type 'dst'" in err.message
    assert err.pos.file == f and err.pos.line == 2
    assert "dist" in err.hint


def test_all_errors_of_all_files_are_collected(tmp_path):
    a = write(tmp_path, "a.pl", "bad1(X:nmu, Y:num) :- true.\nfoo( :- .\nkey(x, y).\n")
    b = write(tmp_path, "b.pl", "bad2(X:num, Y:angel) :- true.\ntype(3).\n")
    with pytest.raises(ErrorList) as info:
        load_bk([a, b])
    errors = flatten(info.value)
    places = sorted((Path(e.pos.file).name, e.pos.line) for e in errors)
    assert places == [("a.pl", 1), ("a.pl", 2), ("a.pl", 3), ("b.pl", 1), ("b.pl", 2)]


def test_missing_file_is_an_error(tmp_path):
    with pytest.raises(EvoltError, match="no such file"):
        load_bk([str(tmp_path / "nope.pl")])


def test_builtins_cannot_be_redefined(tmp_path):
    f = write(tmp_path, "a.pl", "member(X, [X|_]).\n")
    with pytest.raises(BKError, match="built-in"):
        load_bk([f])


def test_conflicting_keys(tmp_path):
    a = write(tmp_path, "a.pl", "key(obj_pos, 1).\n")
    b = write(tmp_path, "b.pl", "key(obj_pos, 1).\nkey(obj_pos, 2).\n")
    with pytest.raises(BKError, match="conflicting key"):
        load_bk([a, b])


def test_declarations_must_be_facts(tmp_path):
    f = write(tmp_path, "a.pl", "type(foo) :- true, true.\n")
    with pytest.raises(BKError, match="must be a fact"):
        load_bk([f])


def test_directives_are_ignored_with_a_note(tmp_path):
    f = write(tmp_path, "a.pl", ":- dynamic(foo/1).\np(1).\n")
    bk = load_bk([f], use_std=False)
    assert ("p", 1) in bk.predicates
    assert any("directive" in n for n in bk.notes)


def test_types_declared_after_use_and_in_later_files(tmp_path):
    a = write(tmp_path, "a.pl", "lift(A:height, B:height) :- B > A.\n")
    b = write(tmp_path, "b.pl", "type(height, num).\n")
    bk = load_bk([a, b])
    assert bk.candidates[("lift", 2)].head_types == (("height", "height"),)
