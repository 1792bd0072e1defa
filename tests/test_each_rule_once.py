"""Each rule once (issue 23): one ``param(I)`` rule, one definition of a condition relation.

* ``param(I)`` names a parameter only when ``I`` is an integer from 1; every
  layer that asks (the SLD machinery, lifting, the conditions step, the
  claims of ``evolt test``, the PDDL export) asks the same function, and
  ``param(1.0)``, ``param(a)``, ``param(0)`` are plain terms for all of them;
* a condition relation is what :func:`evolt_cli.pipeline.conditions.condition_relations`
  says (arity 1, every head typed): learning, testing and ``evolt bk`` agree,
  and a head type that is not known is the same located error for each.
"""

from __future__ import annotations

import pytest

import evolt_cli as evolt
from evolt_cli.knowledge.types import Value
from evolt_cli.pddl import exporter
from evolt_cli.pipeline import conditions, lifting, truth
from evolt_cli.sld.termops import ground_params, param_index
from evolt_cli.sld.tolerance import Tolerance
from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.terms import Atom, Num, Struct
from evolt_cli.tasks import claims

OTHERS = ["param(1.0)", "param(a)", "param(0)", "param(-1)", "param(1, 2)", "param('1')", "param(X)", "param"]


def _term(text: str):
    return parse_text(text + ".")[0]


def test_one_param_rule_tells_an_int_position_from_anything_else():
    assert [param_index(_term(f"param({i})")) for i in (1, 2, 17)] == [1, 2, 17]
    for text in OTHERS:
        assert param_index(_term(text)) is None, text
        assert not lifting.is_param(_term(text)), text
    assert lifting.is_param(_term("param(3)"))
    assert claims.is_param is lifting.is_param and conditions.is_param is lifting.is_param
    assert all(truth.is_param_subject(_term(t)) == lifting.is_param(_term(t)) for t in [*OTHERS, "param(2)"])
    assert exporter._param_index is param_index


def test_every_layer_leaves_a_param_that_is_not_a_position_alone():
    params = (Value(Atom("ball"), "obj"), Value(Num(3), "num"))
    feature = _term("obj_pos(param(1), param(1.0), param(a), param(0))")
    assert ground_params(feature, params) == _term("obj_pos(ball, param(1.0), param(a), param(0))")
    checker = claims.Checker(evolt.load_bk(), Tolerance(), 1000, True)
    pre = {_term("param(1.0)"): Value(Num(7), "num")}
    assert checker.subject(_term("param(1)"), pre, params) == params[0]
    assert checker.subject(_term("param(1.0)"), pre, params) == Value(Num(7), "num")  # a feature, not parameter 1
    assert checker.subject(_term("param(0)"), pre, params) is None
    assert lifting.is_lifted(_term("obj_pos(param(1))")) and not lifting.is_lifted(_term("obj_pos(param(1.0))"))


CONDITION_BK = """
clear(X:num) :- X > 0.
ready(_:bool).
two(X:num, Y:num) :- Y is X + 2.
untyped(X) :- X > 1.
mixed(X:num) :- X > 1.
mixed(X) :- X < 0.
"""


def test_learning_testing_and_listing_agree_on_the_condition_relations(tmp_path):
    bk_file = tmp_path / "c.pl"
    bk_file.write_text(CONDITION_BK, encoding="utf-8")
    bk = evolt.load_bk([str(bk_file)])
    found = {name for name, _ in conditions.condition_relations(bk)}
    assert {"clear", "ready"} <= found and not found & {"two", "untyped", "mixed"}
    assert set(claims.condition_relations(bk)) == found
    listing = evolt.list_bk(bk)
    assert {r.name for r in listing.group("condition")} == found
    assert "two" in {r.name for r in listing.group("candidate")}
    assert {"untyped", "mixed"} <= {r.name for r in listing.group("helper")}


def test_an_unknown_head_type_is_the_same_error_everywhere(tmp_path):
    bk_file = tmp_path / "bad.pl"
    bk_file.write_text("clear(X:nosuchtype) :- X > 0.\n", encoding="utf-8")
    bk = evolt.load_bk([str(bk_file)])
    messages = []
    for ask in (conditions.condition_relations, claims.condition_relations, evolt.list_bk,
                lambda b: claims.Checker(b, Tolerance(), 1000, True)):
        with pytest.raises(evolt.BKError) as caught:
            ask(bk)
        messages.append((caught.value.message, caught.value.line))
    assert len(set(messages)) == 1, messages
    assert "unknown type 'nosuchtype'" in messages[0][0]
