"""The JSON form of a theory (``--format json``).

:func:`to_json` writes the same content (keys sorted, 2-space indent, a
trailing newline)::

    {
      "actions": [
        {
          "adds": ["obj_pos(ball)"],          # feature ids as Prolog text
          "changes": ["r_pos"],
          "deletes": [],
          "name": "move_forward",
          "params": ["dist"],                 # types of P1..Pk
          "preserves": ["obj_num", "r_orient"],
          "relations": [
            {"candidates": [
               {"bindings": {},               # feature ids bound by pre/2 (as text)
                "constants": {"C": 2},        # numbers, canonical as above
                "head": "travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos)"}],
             "feature": "r_pos"}
          ],
          "seen": 12,
          "support": [{"changed": 11, "feature": "r_pos", "used": 12}],
          "used": 12
        }
      ],
      "atol": 1e-09, "bk": ["bk/std.pl"], "format": "evolt-theory",
      "inputs": ["data/robot/states.pl"], "lift": true, "max_steps": 100000,
      "max_tests": null, "min_support": 1.0,
      "refine": "intersect", "rtol": 1e-09, "version": 1
    }

and, in every action, ``"when": [{"feature": "r_pos", "tests": ["front \\= wall"]}]``
and ``"requires": ["battery >= 20"]`` (tests as Prolog text).  Every key is
always present (empty lists included), in the same canonical order as the
Prolog file.

Reading
-------
:func:`from_json` reads such a document back into the same model: every
Prolog text in it (features, heads, tests) is parsed by the one parser, and
the result is sorted exactly as :func:`~evolt_cli.theory.reader.read_theory`
sorts, so ``from_json(to_json(t)) == read_theory(to_prolog(t)) ==
canonical(t)``.  A document that is not valid JSON, or not of this shape, is
a :class:`~evolt_cli.errors.DataError` at the line and column of the
offending value (the first place its text occurs in the file).
"""

from __future__ import annotations

import json
import re
from typing import Any

from ..errors import DataError, EvoltError
from ..sld.constants import is_binding
from ..syntax.parser import MAX_DEPTH, parse_text
from ..syntax.printer import term_to_text
from ..syntax.terms import Atom, Pos, Struct, Term, is_ground
from .model import (
    DEFAULT_MAX_STEPS,
    JSON_VERSION,
    REFINE_MODES,
    ActionTheory,
    Candidate,
    Theory,
    canonical,
    feature_text,
    sorted_theory,
    test_text,
)

FORMAT = "evolt-theory"

# --------------------------------------------------------------------------
# Writing JSON
# --------------------------------------------------------------------------


def _candidate_json(candidate: Candidate) -> dict:
    numbers = {n: v for n, v in candidate.constants if not is_binding(v)}
    bindings = {n: feature_text(v) for n, v in candidate.constants if is_binding(v)}
    return {"head": term_to_text(candidate.head, 999), "constants": numbers, "bindings": bindings}


def _action_json(action: ActionTheory) -> dict:
    return {
        "name": action.name,
        "params": list(action.params),
        "relations": [
            {"feature": feature_text(f), "candidates": [_candidate_json(c) for c in cands]}
            for f, cands in action.relations
        ],
        "used": action.used,
        "seen": action.seen,
        "preserves": [feature_text(f) for f in action.preserves],
        "changes": [feature_text(f) for f in action.changes],
        "adds": [feature_text(f) for f in action.adds],
        "deletes": [feature_text(f) for f in action.deletes],
        "support": [{"feature": feature_text(f), "changed": c, "used": u} for f, c, u in action.support],
        "when": [{"feature": feature_text(f), "tests": [test_text(t) for t in tests]} for f, tests in action.when],
        "requires": [test_text(t) for t in action.requires],
    }


def to_json(theory: Theory) -> str:
    """The theory as JSON (schema in the module docs)."""
    theory = canonical(theory)
    document = {
        "format": FORMAT,
        "version": JSON_VERSION,
        "inputs": list(theory.inputs),
        "bk": list(theory.bk),
        "refine": theory.refine,
        "atol": float(theory.atol),
        "rtol": float(theory.rtol),
        "min_support": float(theory.min_support),
        "max_steps": theory.max_steps,
        "max_tests": theory.max_tests,
        "lift": theory.lift,
        "actions": [_action_json(a) for a in theory.actions],
    }
    if theory.precondition_degree is not None:
        document["precondition_degree"] = theory.precondition_degree
    return json.dumps(document, sort_keys=True, indent=2, allow_nan=False) + "\n"


# --------------------------------------------------------------------------
# Reading JSON
# --------------------------------------------------------------------------

_HINT = "write it with `evolt learn --format json`"


class _Doc:
    """The document's text, for locating errors at the value that caused them."""

    def __init__(self, text: str, file: str) -> None:
        self.text = text
        self.file = file

    def pos(self, value: Any) -> Pos:
        needle = json.dumps(value) if isinstance(value, (str, int, float)) and not isinstance(value, bool) else None
        offset = self.text.find(needle) if needle else -1
        if offset < 0:
            offset = len(self.text) - len(self.text.lstrip())
        line = self.text.count("\n", 0, offset) + 1
        return Pos(self.file, line, offset - (self.text.rfind("\n", 0, offset) + 1) + 1)

    def fail(self, message: str, value: Any) -> DataError:
        return DataError(message, self.pos(value), _HINT)

    def get(self, obj: dict, key: str, kind: type | tuple[type, ...], where: str) -> Any:
        if not isinstance(obj, dict) or key not in obj:
            raise self.fail(f"{where} has no {key!r}", next(iter(obj.values()), None) if isinstance(obj, dict) else obj)
        value = obj[key]
        if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
            raise self.fail(f"{where}: {key!r} has the wrong type", value)
        return value

    def term(self, text: str, what: str) -> Term:
        try:
            clauses = parse_text(text + " .", "<json>")
        except EvoltError as err:
            raise self.fail(f"{what} {text!r} does not read as a Prolog term: {err.message}", text) from None
        if len(clauses) != 1:
            raise self.fail(f"{what} {text!r} is not one term", text)
        return clauses[0]

    def feature(self, text: Any) -> Term:
        if not isinstance(text, str):
            raise self.fail("a feature id must be a string", text)
        term = self.term(text, "the feature")
        if not isinstance(term, (Atom, Struct)) or not is_ground(term):
            raise self.fail(f"the feature {text!r} must be a ground atom or compound term", text)
        return term

    def test(self, text: Any) -> Term:
        if not isinstance(text, str):
            raise self.fail("a test must be a string", text)
        term = self.term(text, "the test")
        if not isinstance(term, (Atom, Struct)):
            raise self.fail(f"the test {text!r} must be a goal", text)
        return term


def _count(doc: _Doc, obj: dict, key: str, where: str) -> int:
    value = doc.get(obj, key, int, where)
    if value < 0:
        raise doc.fail(f"{where}: {key!r} must be >= 0", value)
    return value


def _number(doc: _Doc, obj: dict, key: str) -> float:
    value = doc.get(obj, key, (int, float), "the theory")
    if value < 0:
        raise doc.fail(f"{key!r} must be >= 0", value)
    return float(value)


def _candidate(doc: _Doc, obj: Any) -> Candidate:
    head_text = doc.get(obj, "head", str, "a candidate")
    head = doc.term(head_text, "the head")
    if not isinstance(head, Struct):
        raise doc.fail(f"the head {head_text!r} must be a relation's head", head_text)
    constants = doc.get(obj, "constants", dict, "a candidate")
    for name, value in constants.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise doc.fail(f"the constant {name!r} must be a number", name)
    bindings = doc.get(obj, "bindings", dict, "a candidate") if "bindings" in obj else {}
    for name in bindings:
        if name in constants:
            raise doc.fail(f"{name!r} is both a constant and a binding", name)
    bound = tuple((name, doc.feature(text)) for name, text in bindings.items())
    return Candidate(head, tuple(sorted((*constants.items(), *bound), key=lambda c: c[0])))


def _action(doc: _Doc, obj: Any) -> ActionTheory:
    name = doc.get(obj, "name", str, "an action")
    where = f"action {name}"
    params = doc.get(obj, "params", list, where)
    if not all(isinstance(p, str) for p in params):
        raise doc.fail(f"{where}: every parameter type must be a string", name)
    relations = tuple(
        (doc.feature(doc.get(r, "feature", str, where)), tuple(_candidate(doc, c) for c in doc.get(r, "candidates", list, where)))
        for r in doc.get(obj, "relations", list, where)
    )
    lists = {key: tuple(doc.feature(f) for f in doc.get(obj, key, list, where)) for key in ("preserves", "changes", "adds", "deletes")}
    support = tuple(
        (doc.feature(doc.get(s, "feature", str, where)), _count(doc, s, "changed", where), _count(doc, s, "used", where))
        for s in doc.get(obj, "support", list, where)
    )
    when = tuple(
        (doc.feature(doc.get(w, "feature", str, where)), tuple(doc.test(t) for t in doc.get(w, "tests", list, where)))
        for w in obj.get("when", [])
    )
    requires = tuple(doc.test(t) for t in obj.get("requires", []))
    return ActionTheory(
        name, tuple(params), relations, _count(doc, obj, "used", where), _count(doc, obj, "seen", where),
        support=support, when=when, requires=requires, **lists,
    )  # fmt: skip


_NESTING = re.compile(r'"(?:[^"\\]|\\.)*"?|[\[\]{}]')


def _too_deep(text: str) -> int | None:
    """The offset of the first ``[`` or ``{`` nested more than :data:`MAX_DEPTH` deep (strings skipped), or None.

    Checked before :func:`json.loads`, which would raise RecursionError.
    """
    depth = 0
    for m in _NESTING.finditer(text):
        c = m.group()
        if c in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                return m.start()
        elif c in "]}":
            depth -= 1
    return None


def from_json(text: str, file: str = "<string>") -> Theory:
    """Read a JSON theory (the ``--format json`` output) back into the model (module docs)."""
    doc = _Doc(text, file)
    deep = _too_deep(text)
    if deep is not None:
        line = text.count("\n", 0, deep) + 1
        raise DataError(f"JSON nested more than {MAX_DEPTH} levels deep", Pos(file, line, deep - text.rfind("\n", 0, deep)),
                        "EVOLT refuses absurdly deep values; " + _HINT)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataError(f"not valid JSON: {exc.msg}", Pos(file, exc.lineno, exc.colno), _HINT) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise doc.fail(f'not an EVOLT theory: a JSON theory has "format": "{FORMAT}"', data.get("format") if isinstance(data, dict) else None)
    if data.get("version") != JSON_VERSION:
        raise doc.fail(f"unknown version {data.get('version')!r} of the JSON theory format (this EVOLT reads {JSON_VERSION})", data.get("version"))
    refine = doc.get(data, "refine", str, "the theory")
    if refine not in REFINE_MODES:
        raise doc.fail(f"unknown refine mode {refine!r}", refine)
    max_tests = data.get("max_tests")
    if max_tests is not None and (isinstance(max_tests, bool) or not isinstance(max_tests, int) or max_tests < 0):
        raise doc.fail("'max_tests' must be null or an integer >= 0", max_tests)
    degree = data.get("precondition_degree")
    if degree is not None and (isinstance(degree, bool) or not isinstance(degree, int) or degree < 1):
        raise doc.fail("'precondition_degree' must be null or an integer >= 1", degree)
    lift = data.get("lift", True)  # absent (written before the field existed): the default, as in the Prolog header
    if not isinstance(lift, bool):
        raise doc.fail("'lift' must be true or false", lift)
    actions = tuple(_action(doc, a) for a in doc.get(data, "actions", list, "the theory"))
    names = [a.name for a in actions]
    for i, name in enumerate(names):
        if name in names[:i]:
            raise doc.fail(f"action {name} is listed twice", name)
    for key in ("inputs", "bk"):
        if not all(isinstance(p, str) for p in doc.get(data, key, list, "the theory")):
            raise doc.fail(f"every path in {key!r} must be a string", key)
    theory = Theory(
        actions=actions,
        inputs=tuple(data["inputs"]),
        bk=tuple(data["bk"]),
        refine=refine,
        atol=_number(doc, data, "atol"),
        rtol=_number(doc, data, "rtol"),
        min_support=_number(doc, data, "min_support"),
        max_steps=_count(doc, data, "max_steps", "the theory") if "max_steps" in data else DEFAULT_MAX_STEPS,
        max_tests=max_tests,
        precondition_degree=degree,
        lift=lift,
    )
    return sorted_theory(theory, lambda cs: tuple(sorted(cs)))
