"""Which entries of the context a relation can read (``hypotheses.read_set``).

The fold remembers a verdict by the values of exactly these entries, so the
analysis must never miss a read: whatever could read another entry, or read
one chosen at run time, gives ``None`` (not remembered).  The differential
tests (``tests/test_merge.py``: the memo on and off) check the verdicts.
"""

from __future__ import annotations

import pytest

import os
import tempfile

from evolt_cli.knowledge.bk import load_bk
from evolt_cli.pipeline.hypotheses import read_set
from evolt_cli.syntax.terms import Atom, Num

HEAD = "type(num).\ntype(flag).\n"


def reads(body: str, helpers: str = ""):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "bk.pl")
        with open(path, "w") as fh:
            fh.write(HEAD + f"rel(X:num, Y:num) :- {body}.\n" + helpers)
        bk = load_bk([path], use_std=False)
    return read_set(("rel", 2), bk.predicates)


def test_a_relation_that_reads_nothing():
    assert reads("Y =:= X + C") == ()


def test_ground_reads_are_listed_through_helpers():
    helpers = "sign(1) :- pre(dir, east).\nsign(-1) :- \\+ post(dir, east), param(2, _).\n"
    assert reads("sign(S), Y =:= X + S * C", helpers) == (
        ("param", Num(2)), ("post", Atom("dir")), ("pre", Atom("dir")),
    )


@pytest.mark.parametrize(
    "body",
    [
        "pre(F, V:num), Y =:= X + V",  # enumerates the features
        "pre(weight(param(1)), V:num), Y =:= X + V",  # named by a parameter
        "G = pre(dir, east), call(G), Y =:= X",  # call/N builds any goal
        "G =.. [pre, dir, V], G, Y =:= X + V",  # a variable goal
        "atom(pre), Y =:= X",  # the name used as data could build a goal
        "param(I, V:num), Y =:= X + V",  # a position chosen at run time
        "findall(V, pre(_, V), L), Y =:= X",  # enumerates inside findall
    ],
)
def test_reads_that_are_not_fixed_by_the_text(body):
    assert reads(body) is None


def test_a_variable_goal_in_a_helper_is_not_fixed_either():
    assert reads("run(pre(dir, east)), Y =:= X", "run(G) :- G.\n") is None


UNIV = """episode(a).
state_spec(1, [[x, 0:num], [k, 1:num]]). action(go, 2, [1:num]).
state_spec(3, [[x, 2:num], [k, 1:num]]).
state_spec(5, [[x, 0:num], [k, 1:num]]). action(go, 6, [1:num]).
state_spec(7, [[x, 2:num], [k, 1:num]]).
episode(b).
state_spec(1, [[x, 0:num], [k, 2:num]]). action(go, 2, [1:num]).
state_spec(3, [[x, 2:num], [k, 2:num]]).
"""  # the same transition again, in b with another k


def test_a_goal_built_with_univ_is_not_taken_for_context_free(tmp_path):
    """A relation that reads ``pre/2`` through a goal built at run time is proved every time.

    Taken for context-free, its proof on the same transition would be
    remembered and the candidate would wrongly survive episode b.
    """
    from evolt_cli.tasks.learn import learn_log, prepare
    from evolt_cli.pipeline.settings import LearnOptions, make_prover

    (tmp_path / "log.pl").write_text(UNIV)
    (tmp_path / "bk.pl").write_text(HEAD + "via_univ(X:num, Y:num) :- G =.. [pre, k, K], G, Y =:= X + K * C.\n")
    bk, log = prepare([str(tmp_path / "log.pl")], [str(tmp_path / "bk.pl")], False)
    prover = make_prover(bk, LearnOptions())
    assert ("via_univ", 2) not in prover.context_free and prover.read_sets[("via_univ", 2)] is None
    remembered, _ = learn_log(log, bk, LearnOptions(), prover=prover)
    plain, _ = learn_log(log, bk, LearnOptions(), prover=make_prover(bk, LearnOptions(), memo=False))
    assert remembered == plain
    assert not remembered["go"].state.pool  # k = 2 in b refutes C = 2
