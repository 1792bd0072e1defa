"""The report of ``evolt diff``: the comparison of :mod:`evolt_cli.tasks.diff`
as styled lines, plain text and JSON.

Output
------
:func:`report_lines` gives the report as styled lines (text and a style name
per segment; the CLI turns them into coloured rich text, plain when piped);
:func:`to_text` is the same report as plain text.  Changed
actions come first (by name), then added and removed ones, then a summary::

    --- theory.pl
    +++ new.pl
    action move_forward
      r_pos:
        ~ travel_x([X1, Y]:pos, P1:dist, [X2, Y]:pos): C 2 -> 2.5
      observed: used 12 -> 14, seen 12 -> 14
    action turn_left
      r_orient:
        - rotated_by(A:angle, P1:angle, B:angle)
      observed: used 6 -> 7, seen 6 -> 7
      preserves: - r_pos
    + action wait
    3 actions differ (1 added, 0 removed, 2 changed).

Within an action: parameter changes, then features of ``relation_is`` (``+``
added, ``-`` removed, ``~`` changed constants), ``observed``, the four feature
lists, and ``effect_support`` as ``changed/used`` (``none`` when absent).

JSON schema (:func:`diff_to_json`, keys sorted, 2-space indent, newline at the
end; every key is always present)::

    {
      "format": "evolt-diff", "version": 1,
      "old": "theory.pl", "new": "new.pl",   # labels (file names)
      "atol": 1e-09, "rtol": 1e-09,          # the tolerance of the comparison
      "equal": false,
      "actions_added": ["wait"],             # names, sorted
      "actions_removed": [],
      "ignore_counts": false,                # --ignore-counts: used/seen/support numbers not compared
      "settings": [                          # header options that differ (never part of "equal")
        {"name": "refine", "old": "intersect", "new": "changed"}
      ],
      "actions": [                           # actions in both that differ, by name
        {
          "name": "move_forward",
          "params": null | {"old": ["dist"], "new": ["num"]},
          "used": null | {"old": 12, "new": 11},
          "seen": null | {"old": 12, "new": 13},
          "relations": [                     # features whose candidates differ
            {
              "feature": "r_pos",
              "added": ["<candidate text>"],    # as printed in the theory file
              "removed": ["<candidate text>"],
              "changed": [
                {"head": "travel_x(...)",
                 "old": "<candidate text>", "new": "<candidate text>",
                 "constants": [{"name": "C", "old": 2, "new": 3}]}  # beyond tolerance
              ]
            }
          ],
          "preserves": {"added": ["<feature>"], "removed": []},
          "changes":   {"added": [], "removed": []},
          "adds":      {"added": [], "removed": []},
          "deletes":   {"added": [], "removed": []},
          "requires":  {"added": ["<test>"], "removed": []},   # action_requires
          "when": [{"feature": "r_pos", "added": ["<test>"], "removed": []}],  # action_when
          "support": [                       # effect_support/4 that differ
            {"feature": "r_pos",
             "old": null | {"changed": 3, "used": 4},
             "new": null | {"changed": 4, "used": 4}}
          ]
        }
      ]
    }

All lists are sorted by their printed text; features print as in theory files.
"""

from __future__ import annotations

import json

from ..syntax.printer import format_number
from ..tasks.diff import JSON_VERSION, ActionDiff, FeatureDiff, SetDiff, TheoryDiff, Change

# --------------------------------------------------------------------------
# JSON
# --------------------------------------------------------------------------


def _change_json(change: Change | None) -> dict | None:
    if change is None:
        return None
    norm = (lambda v: list(v) if isinstance(v, tuple) else v)
    return {"old": norm(change.old), "new": norm(change.new)}


def _pair_json(pair: tuple[int, int] | None) -> dict | None:
    return None if pair is None else {"changed": pair[0], "used": pair[1]}


def _feature_json(d: FeatureDiff) -> dict:
    return {
        "feature": d.feature,
        "added": list(d.added),
        "removed": list(d.removed),
        "changed": [
            {
                "head": c.head,
                "old": c.old,
                "new": c.new,
                "constants": [{"name": k.name, "old": k.old, "new": k.new} for k in c.constants],
            }
            for c in d.changed
        ],
    }


def _action_json(d: ActionDiff) -> dict:
    out: dict = {
        "name": d.name,
        "params": _change_json(d.params),
        "used": _change_json(d.used),
        "seen": _change_json(d.seen),
        "relations": [_feature_json(f) for f in d.relations],
        "support": [{"feature": s.feature, "old": _pair_json(s.old), "new": _pair_json(s.new)} for s in d.support],
    }
    for key, sd in d.feature_lists().items():
        out[key] = {"added": list(sd.added), "removed": list(sd.removed)}
    out["when"] = [{"feature": w.feature, "added": list(w.added), "removed": list(w.removed)} for w in d.when]
    return out


def diff_to_json(diff: TheoryDiff) -> str:
    """The diff as stable JSON (schema in the module docs)."""
    document = {
        "format": "evolt-diff",
        "version": JSON_VERSION,
        "old": diff.old,
        "new": diff.new,
        "atol": float(diff.tolerance.atol),
        "rtol": float(diff.tolerance.rtol),
        "equal": diff.equal,
        "actions_added": list(diff.actions_added),
        "actions_removed": list(diff.actions_removed),
        "actions": [_action_json(a) for a in diff.actions],
        "ignore_counts": diff.ignore_counts,
        "settings": [{"name": c.name, "old": c.old, "new": c.new} for c in diff.settings],
    }
    return json.dumps(document, sort_keys=True, indent=2, allow_nan=False) + "\n"


# --------------------------------------------------------------------------
# The text report
# --------------------------------------------------------------------------

Segment = tuple[str, str]  # (text, rich style; "" for none)
Line = tuple[Segment, ...]

ADDED, REMOVED, CHANGED, TITLE, DIM = "green", "red", "yellow", "bold", "dim"


def _num(value: object) -> str:
    return format_number(value) if isinstance(value, (int, float)) else str(value)


def _params_text(params: object) -> str:
    return "[" + ", ".join(f"P{i}:{t}" for i, t in enumerate(params, 1)) + "]"  # type: ignore[arg-type]


def _feature_lines(d: FeatureDiff) -> list[Line]:
    lines: list[Line] = [((f"  {d.feature}:", ""),)]
    lines += [((f"    + {text}", ADDED),) for text in d.added]
    lines += [((f"    - {text}", REMOVED),) for text in d.removed]
    for c in d.changed:
        moves = ", ".join(f"{k.name} {_num(k.old)} -> {_num(k.new)}" for k in c.constants)
        lines.append(((f"    ~ {c.head}: {moves}", CHANGED),))
    return lines


def _set_line(label: str, sd: SetDiff) -> list[Line]:
    if sd.equal:
        return []
    segments: list[Segment] = [(f"  {label}:", "")]
    segments += [(f" + {f}", ADDED) for f in sd.added]
    segments += [(f" - {f}", REMOVED) for f in sd.removed]
    return [tuple(segments)]


def _support_text(pair: tuple[int, int] | None) -> str:
    return "none" if pair is None else f"{pair[0]}/{pair[1]}"


def _observed_line(d: ActionDiff) -> list[Line]:
    parts = [f"{label} {_num(c.old)} -> {_num(c.new)}" for label, c in (("used", d.used), ("seen", d.seen)) if c]
    return [((f"  observed: {', '.join(parts)}", CHANGED),)] if parts else []


def _action_lines(d: ActionDiff) -> list[Line]:
    lines: list[Line] = [((f"action {d.name}", TITLE),)]
    if d.params:
        lines.append(((f"  params: {_params_text(d.params.old)} -> {_params_text(d.params.new)}", CHANGED),))
    for f in d.relations:
        lines += _feature_lines(f)
    lines += _observed_line(d)
    for label, sd in d.feature_lists().items():
        lines += _set_line(label, sd)
    for w in d.when:
        lines += _set_line(f"when {w.feature}", SetDiff(w.added, w.removed))
    for s in d.support:
        text = f"  effect_support {s.feature}: {_support_text(s.old)} -> {_support_text(s.new)} (changed/used)"
        lines.append(((text, CHANGED),))
    return lines


def _summary(diff: TheoryDiff) -> Line:
    tol = diff.tolerance
    if diff.equal:
        return ((f"The theories mean the same (atol {tol.atol!r}, rtol {tol.rtol!r}).", ""),)
    added, removed, changed = len(diff.actions_added), len(diff.actions_removed), len(diff.actions)
    total = added + removed + changed
    noun = "action differs" if total == 1 else "actions differ"
    return ((f"{total} {noun} ({added} added, {removed} removed, {changed} changed).", TITLE),)


def report_lines(diff: TheoryDiff) -> tuple[Line, ...]:
    """The report as styled lines: each a tuple of ``(text, rich style)`` segments."""
    lines: list[Line] = [((f"--- {diff.old}", REMOVED),), ((f"+++ {diff.new}", ADDED),)]
    for c in diff.settings:
        lines.append(((f"note: learned with other options: {c.name} {_num(c.old)} -> {_num(c.new)}", DIM),))
    for d in diff.actions:
        lines += _action_lines(d)
    lines += [((f"+ action {name}", ADDED),) for name in diff.actions_added]
    lines += [((f"- action {name}", REMOVED),) for name in diff.actions_removed]
    lines.append(_summary(diff))
    return tuple(lines)


def to_text(diff: TheoryDiff) -> str:
    """The report as plain text, one line per line, newline at the end."""
    return "".join("".join(text for text, _ in line) + "\n" for line in report_lines(diff))
