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
