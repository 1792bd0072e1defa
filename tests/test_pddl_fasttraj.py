"""The fast path of the trajectory reader (evolt_cli/pddl/fasttraj.py) against the plain one.

``read_trajectory(..., fast=False)`` reads with the s-expression reader and
its located checks; the fast path matches the regular shape with regular
expressions and gives up (``None``) on anything else.  On generated texts --
the regular shape with random blanks, line breaks and case, and mutations of
it (undeclared names, wrong arity, bad or huge numbers, nested terms, stray
words, empty lists, comments anywhere, missing or extra parentheses) -- both read the
same trajectory or both fail with the same located error; and the fast path
takes (is not None on) every text of the regular shape.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from evolt_cli.errors import EvoltError
from evolt_cli.pddl.fasttraj import regular
from evolt_cli.pddl.importer import read_domain, read_trajectory
from evolt_cli.pddl.logtext import action_table

from golden import ROOT

DOMAIN = read_domain(str(ROOT / "data/logistics/domain.pddl"))
ACTIONS = action_table(DOMAIN)

blank = st.sampled_from([" ", "  ", "\n", "\t", " \n  ", "\r\n", " ; a comment (at t1 l1)\n", ";\r\n"])
gap = st.one_of(st.just(""), blank)  # where a parenthesis already separates


@st.composite
def word(draw, text: str) -> str:
    return "".join(c.upper() if draw(st.booleans()) and draw(st.booleans()) else c for c in text)


def _list(draw, words: list[str]) -> str:
    inner = draw(blank).join(words)
    return "(" + draw(gap) + inner + draw(gap) + ")"


objects = st.sampled_from(["t1", "t2", "l1", "l2", "p1"])
regular_atoms = st.one_of(
    st.tuples(st.just("at"), objects, objects), st.tuples(st.just("road"), objects, objects),
    st.tuples(st.just("in"), objects, objects), st.tuples(st.just("pkg-at"), objects, objects),
)
regular_fluents = st.one_of(
    st.tuples(st.just("fuel"), objects), st.tuples(st.just("distance"), objects, objects), st.tuples(st.just("fuel-used")),
)
numbers = st.sampled_from(["0", "3", "-2", "2.5", "0.0", "1e3", "007", "+4", ".5"])
bad_atoms = st.sampled_from([("parked", "t1"), ("at", "t1"), ("at", "t1", "l1", "l2"), (), ("=", "t1", "l1")])
bad_numbers = st.sampled_from(["lots", "1e999999", "9" * 400, "1.2.3", "-"])


@st.composite
def items(draw, mutate: bool) -> str:
    kind = draw(st.integers(0, 9 if mutate else 1))
    if kind == 0:
        return _list(draw, [draw(word(w)) for w in draw(regular_atoms)])
    if kind == 1:
        inner = _list(draw, [draw(word(w)) for w in draw(regular_fluents)])
        return "(" + draw(gap) + "=" + draw(gap) + inner + draw(gap) + draw(numbers) + draw(gap) + ")"
    if kind == 2:
        return _list(draw, list(draw(bad_atoms)))
    if kind == 3:
        inner = _list(draw, list(draw(regular_fluents)))
        return "(= " + inner + " " + draw(bad_numbers) + ")"
    if kind == 4:
        return "(at (t1) l1)"
    if kind == 5:
        return draw(st.sampled_from(["foo", "3", ")", "("]))
    if kind == 6:
        return draw(st.sampled_from(["(= (fuel t1))", "(= fuel 3)", "(= (fuel t1) 3 4)", "(= (fuel (t1)) 3)", "(==(fuel t1) 3)"]))
    if kind == 7:
        return draw(st.sampled_from(["; a comment\n", ";(at t1 l1)\n"]))
    if kind == 8:
        return "(= (parked t1) 2)"
    return "(= (fuel t1 l1) 2)"


@st.composite
def trajectories(draw, mutate: bool) -> str:
    def state(head: str) -> str:
        body = "".join(draw(blank) + draw(items(mutate)) for _ in range(draw(st.integers(0, 4))))
        return "(" + draw(gap) + draw(word(head)) + body + draw(gap) + ")"

    parts = [state(":init")]
    for _ in range(draw(st.integers(0, 3))):
        call = _list(draw, [draw(word(w)) for w in draw(st.sampled_from([
            ("drive", "t1", "l1", "l2"), ("load", "p1", "t1", "l1"), ("unload", "p1", "t2", "l2"),
            *([("drvie", "t1", "l1", "l2"), ("drive", "t1"), ()] if mutate else []),
        ]))])
        parts.append("(" + draw(gap) + draw(word("operator:")) + draw(blank) + call + draw(gap) + ")")
        if not mutate or draw(st.integers(0, 9)):
            parts.append(state(":state"))
    text = draw(gap) + "(" + draw(gap) + draw(gap).join(parts) + draw(gap) + ")" + draw(gap)
    if mutate and not draw(st.integers(0, 4)):
        at = draw(st.integers(0, len(text)))
        text = text[:at] + draw(st.sampled_from(["(", ")", " x ", "(:state)", "\n; c\n"])) + text[at:]
    return text


def outcome(text: str, fast: bool):
    try:
        return "ok", read_trajectory("t.trajectory", DOMAIN, text, fast=fast)
    except EvoltError as err:
        return "error", type(err).__name__, str(err), err.hint


@settings(max_examples=500, deadline=None)
@given(st.one_of(trajectories(mutate=False), trajectories(mutate=True)))
def test_the_fast_path_reads_every_text_as_the_plain_one(text):
    assert outcome(text, fast=True) == outcome(text, fast=False)


@settings(max_examples=300, deadline=None)
@given(trajectories(mutate=False))
def test_the_fast_path_takes_every_text_of_the_regular_shape(text):
    assert regular(text, DOMAIN, ACTIONS) is not None
    assert outcome(text, fast=False)[0] == "ok"


@pytest.mark.parametrize("text", [
    "((:init (at t1 l1) (= (fuel t1) 3))\n(operator: (drive t1 l1 l2))\n(:state (at t1 l2) (= (fuel t1) 1)))",
    "((:init)(operator:(drive t1 l1 l2))(:state))",
    "((:INIT (AT T1 L1)) (OPERATOR: (Drive t1 l1 l2)) (:STATE (at t1 l2)))\n",
    "( (:init (= (fuel t1) 1e3) (= (fuel-used) 007)) )",
    "; a header\n((:init (at t1 l1)) ; drive\n(operator: (drive t1 l1 l2)) (:state (at t1 l2)));end",
])
def test_texts_the_fast_path_takes(text):
    assert regular(text, DOMAIN, ACTIONS) is not None
    assert outcome(text, fast=True) == outcome(text, fast=False)


@pytest.mark.parametrize("text", [
    "((:init (at t1 l1)) (operator: (drive t1 l1 l2)))",
    "((:init (at t1 l1))) x",
    "((:init (at t1 l1)) (operator: (drive t1 l1 l2)) (:state (at t1 (l2))))",
    "((:initial (at t1 l1)))",
    "((:init (= (fuel t1) 1e999999)))",
    "((:init (at t1 l1)) (operator: (drive t1 l1 l2)) (:state (at t1 l2))",
])
def test_texts_the_fast_path_leaves_to_the_plain_one(text):
    assert regular(text, DOMAIN, ACTIONS) is None
    assert outcome(text, fast=True) == outcome(text, fast=False)
