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
               {"constants": {"C": 2},        # numbers, canonical as above
                "head": "travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos)"}],
             "feature": "r_pos"}
          ],
          "seen": 12,
          "support": [{"changed": 11, "feature": "r_pos", "used": 12}],
          "used": 12
        }
      ],
      "atol": 1e-09, "bk": ["bk/std.pl"], "format": "evolt-theory",
      "inputs": ["data/robot/states.pl"], "min_support": 1.0,
      "refine": "intersect", "rtol": 1e-09, "version": 1
    }

Every key is always present (empty lists included), in the same canonical
order as the Prolog file.
"""

from __future__ import annotations

import json

from ..syntax.printer import term_to_text
from .core import JSON_VERSION, ActionTheory, Candidate, Theory, canonical, feature_text

# --------------------------------------------------------------------------
# Writing JSON
# --------------------------------------------------------------------------


def _candidate_json(candidate: Candidate) -> dict:
    return {"head": term_to_text(candidate.head, 999), "constants": dict(candidate.constants)}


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
    }


def to_json(theory: Theory) -> str:
    """The theory as JSON (schema in the module docs)."""
    theory = canonical(theory)
    document = {
        "format": "evolt-theory",
        "version": JSON_VERSION,
        "inputs": list(theory.inputs),
        "bk": list(theory.bk),
        "refine": theory.refine,
        "atol": float(theory.atol),
        "rtol": float(theory.rtol),
        "min_support": float(theory.min_support),
        "actions": [_action_json(a) for a in theory.actions],
    }
    return json.dumps(document, sort_keys=True, indent=2, allow_nan=False) + "\n"

