"""The robot's golden theories, derived by hand from the data (issue 10).

``data/robot/expected*.pl`` are written by the code itself, so a change to the
code could rewrite them silently.  This test derives the same theories by an
independent route: plain Python reads ``data/robot/*.pl`` line by line, pairs
each action with the states around it, and checks hand-written versions of
the relations of ``bk/std.pl`` and ``bk/robot.pl`` (their meaning as in the
README's table, their heads as printed) -- no parser, no engine, no pipeline.
The goldens must say the same, feature by feature and candidate by candidate.

Lifting (the default, ``--lift``) is done by hand too: in an occurrence whose
parameter ``i`` is the object ``o``, ``obj_pos(o)`` -- the robot's only keyed
feature -- is named ``obj_pos(param(i))``.
"""

from __future__ import annotations

import re
from collections import Counter

import pytest

from evolt_cli.theory import candidate_text, feature_text, read_theory

from golden import ROOT

ATOL = RTOL = 1e-9


def close(a, b) -> bool:
    return abs(a - b) <= ATOL + RTOL * abs(b)


# -- reading the data ---------------------------------------------------------------


def value(text: str):
    text = text.strip()
    if text.startswith("["):
        items = [value(t) for t in text[1:-1].split(",")]
        return items[0] if len(items) == 1 and isinstance(items[0], str) else tuple(items)
    try:
        return int(text)
    except ValueError:
        try:
            return float(text)
        except ValueError:
            return text


def component(text: str):
    v, _, t = text.strip().rpartition(":")
    return value(v), t


def split_top(text: str) -> list[str]:
    parts, depth, cur = [], 0, ""
    for ch in text:
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        depth += ch == "["
        depth -= ch == "]"
        cur += ch
    return parts + [cur]


def read_states():
    states, current = {}, None
    for line in (ROOT / "data/robot/states.pl").read_text().splitlines():
        line = line.strip()
        if m := re.match(r"state_spec\((\d+), \[$", line):
            current = states.setdefault(int(m.group(1)), {})
        elif line.startswith("[") and current is not None:
            name, *comps = split_top(line.rstrip(",")[1:-1])
            comps = [component(c) for c in comps]
            if name == "obj_pos":  # key(obj_pos, 1) in bk/robot.pl
                current[f"obj_pos({comps[0][0]})"] = comps[1]
            elif len(comps) == 1:
                current[name] = comps[0]
            else:
                for i, c in enumerate(comps, 1):
                    current[f"{name}/{i}"] = c
    return states


def read_actions():
    out = []
    for line in (ROOT / "data/robot/actions.pl").read_text().splitlines():
        if m := re.match(r"action\((\w+), (\d+), \[(.*)\]\)\.$", line):
            params = [component(c) for c in split_top(m.group(3))] if m.group(3) else []
            out.append((m.group(1), int(m.group(2)), params))
    return out


# -- the relations, by hand: (types, printed head with {P}, solutions(args, pre)) ----------
# A solution is a tuple of (name, value) constants; constants=None: solve them, else check them.

NUM = {"num", "dist", "angle"}
SUB = {"num": NUM, "dist": {"dist"}, "angle": {"angle"}, "pos": {"pos"}, "obj": {"obj"}, "bool": {"bool"}}


def eq(cond):
    return [()] if cond else []


def solved(name, value, constants):
    if value is None:
        return []
    if constants is None:
        return [((name, value),)]
    return [constants] if close(value, dict(constants)[name]) else []


def linear(name, lhs_at, coef, constants):
    """``lhs_at(C) = lhs_at(0) - coef * C = 0``: solve for C, or check the C given."""
    if constants is not None:
        return [constants] if close(lhs_at(dict(constants)[name]), 0) else []
    if coef == 0:
        return eq(close(lhs_at(0), 0))
    return [((name, lhs_at(0) / coef),)]


def angle_norm(x):
    return x - 360 * (x // 360)


TERNARY = {
    "add_to": (("num", "num", "num"), "add_to(X:num, {P}, Z:num)", lambda x, y, z, pre, c: eq(close(z, x + y))),
    "sub_from": (("num", "num", "num"), "sub_from(X:num, {P}, Z:num)", lambda x, y, z, pre, c: eq(close(z, x - y))),
    "mult_by": (("num", "num", "num"), "mult_by(X:num, {P}, Z:num)", lambda x, y, z, pre, c: eq(close(z, x * y))),
    "set_to": (("num", "num", "num"), "set_to(_:num, {P}, Z:num)", lambda x, y, z, pre, c: eq(close(z, y))),
    "scaled_add": (
        ("num", "num", "num"), "scaled_add(X:num, {P}, Z:num)",
        lambda x, y, z, pre, c: linear("C", lambda k: z - (x + k * y), y, c),
    ),
    "rotated_by": (
        ("angle", "angle", "angle"), "rotated_by(A:angle, {P}, B:angle)",
        lambda a, g, b, pre, c: eq(angle_norm(b - (a + g)) in (0, 360)),
    ),
    "rotated_by_neg": (
        ("angle", "angle", "angle"), "rotated_by_neg(A:angle, {P}, B:angle)",
        lambda a, g, b, pre, c: eq(angle_norm(b - (a - g)) in (0, 360)),
    ),
    "travel_x": (  # bk/robot.pl's, which replaces the standard one
        ("pos", "dist", "pos"), "travel_x([X1, Y]:pos, {P}, [X2, Y]:pos)",
        lambda p, d, q, pre, c: [
            s
            for z in ({0: 1, 180: -1}.get(pre["r_orient"][0]),)
            if z is not None and close(p[1], q[1])
            for s in linear("C", lambda k: q[0] - (p[0] + z * k * d), z * d, c)
        ],
    ),
    "travel_y": (
        ("pos", "num", "pos"), "travel_y([X, Y1]:pos, {P}, [X, Y2]:pos)",
        lambda p, d, q, pre, c: linear("C", lambda k: q[1] - (p[1] + k * d), d, c) if close(p[0], q[0]) else [],
    ),
    "obj_set_to": (("obj", "obj", "obj"), "obj_set_to(_:obj, {P}, O:obj)", lambda a, o, b, pre, c: eq(o == b)),
}

BINARY = {
    "rotated": (("angle", "angle"), "rotated(A:angle, B:angle)", lambda a, b, pre, c: solved("C", angle_norm(b - a), c)),
    "incremented": (("num", "num"), "incremented(X:num, Y:num)", lambda x, y, pre, c: eq(close(y, x + 1))),
    "decremented": (("num", "num"), "decremented(X:num, Y:num)", lambda x, y, pre, c: eq(close(y, x - 1))),
    "offset": (("num", "num"), "offset(X:num, Y:num)", lambda x, y, pre, c: linear("C", lambda k: y - (x + k), 1, c)),
    "scaled": (("num", "num"), "scaled(X:num, Y:num)", lambda x, y, pre, c: linear("C", lambda k: y - k * x, x, c)),
    "set_to_constant": (("num", "num"), "set_to_constant(_:num, Y:num)", lambda x, y, pre, c: linear("C", lambda k: y - k, 1, c)),
    "increased": (("num", "num"), "increased(X:num, Y:num)", lambda x, y, pre, c: eq(y > x)),
    "decreased": (("num", "num"), "decreased(X:num, Y:num)", lambda x, y, pre, c: eq(y < x)),
    "shifted": (
        ("pos", "pos"), "shifted([X1, Y1]:pos, [X2, Y2]:pos)",
        lambda p, q, pre, c: [((("CX", q[0] - p[0]), ("CY", q[1] - p[1])))]
        if c is None
        else eq(close(q[0], p[0] + dict(c)["CX"]) and close(q[1], p[1] + dict(c)["CY"])),
    ),
    "moved_along_x": (("pos", "pos"), "moved_along_x([X1, Y]:pos, [X2, Y]:pos)", lambda p, q, pre, c: eq(close(p[1], q[1]) and not close(p[0], q[0]))),
    "moved_along_y": (("pos", "pos"), "moved_along_y([X, Y1]:pos, [X, Y2]:pos)", lambda p, q, pre, c: eq(close(p[0], q[0]) and not close(p[1], q[1]))),
    "left_of": (("pos", "pos"), "left_of([X1, _]:pos, [X2, _]:pos)", lambda p, q, pre, c: eq(p[0] < q[0])),
    "became_true": (("bool", "bool"), "became_true(0:bool, 1:bool)", lambda x, y, pre, c: eq((x, y) == (0, 1))),
    "became_false": (("bool", "bool"), "became_false(1:bool, 0:bool)", lambda x, y, pre, c: eq((x, y) == (1, 0))),
    "toggled": (("bool", "bool"), "toggled(X:bool, Y:bool)", lambda x, y, pre, c: eq(y == 1 - x)),
    "acquired": (("obj", "obj"), "acquired(none:obj, O:obj)", lambda x, y, pre, c: eq(x == "none" and y != "none")),
    "released": (("obj", "obj"), "released(O:obj, none:obj)", lambda x, y, pre, c: eq(y == "none" and x != "none")),
}


# The relations that read another numeric feature F (F1, F2): a binding, by hand.  ``own`` is the
# feature being explained (a binding to it is dropped); ``c`` as above, the bindings among the constants.


def numeric(pre, own):
    return [(f, v) for f, (v, t) in pre.items() if t in SUB["num"] and f != own]


def read_one(op):
    def holds(x, y, pre, own, c):
        if c is not None:
            f = dict(c)["F"]
            return [c] if f in dict(numeric(pre, own)) and close(y, op(x, dict(numeric(pre, own))[f])) else []
        return [(("F", f),) for f, v in numeric(pre, own) if close(y, op(x, v))]

    return holds


def read_two(op):
    def holds(x, y, pre, own, c):
        values = dict(numeric(pre, own))
        if c is not None:
            f1, f2 = dict(c)["F1"], dict(c)["F2"]
            return [c] if f1 in values and f2 in values and close(y, op(x, values[f1] * values[f2])) else []
        return [(("F1", f1), ("F2", f2)) for f1, v1 in values.items() for f2, v2 in values.items() if close(y, op(x, v1 * v2))]

    return holds


def scaled_feature(x, y, pre, own, c):
    values = dict(numeric(pre, own))
    if c is not None:
        c = dict(c)
        if c["F"] not in values:
            return []
        v = values[c["F"]]
        if "C" not in c:  # the constant stayed open: solved here it would be a different hypothesis
            return [(("F", c["F"]),)] if v == 0 and close(y, x) else []
        return [(("C", c["C"]), ("F", c["F"]))] if close(y, x + c["C"] * v) else []
    out = []
    for f, v in values.items():
        for sol in linear("C", lambda k: y - (x + k * v), v, None):
            if not any(close(dict(sol)["C"], one) for one in (1, -1)):  # those are plus/minus_feature
                out.append(tuple(sorted(sol + (("F", f),))))
    return out


BOUND = {
    "plus_feature": ("plus_feature(X:num, Y:num)", read_one(lambda x, v: x + v)),
    "minus_feature": ("minus_feature(X:num, Y:num)", read_one(lambda x, v: x - v)),
    "set_to_feature": ("set_to_feature(_:num, Y:num)", read_one(lambda x, v: v)),
    "scaled_feature": ("scaled_feature(X:num, Y:num)", scaled_feature),
    "plus_product": ("plus_product(X:num, Y:num)", read_two(lambda x, p: x + p)),
    "minus_product": ("minus_product(X:num, Y:num)", read_two(lambda x, p: x - p)),
}


def fits(types, declared) -> bool:
    return all(t in SUB[d] for t, d in zip(types, declared))


def constant_text(v) -> str:
    if isinstance(v, str):  # a binding: the feature's id
        return v
    if close(round(v), v):
        return str(int(round(v)))
    return f"{v:.9f}".rstrip("0")


def printed(head: str, constants) -> str:
    if not constants:
        return head
    return f"where({head}, [{', '.join(f'{chr(39)}{n}{chr(39)} = {constant_text(v)}' for n, v in constants)}])"


def occurrence_candidates(pre, post, params, feature, constants_of=None):
    """(printed candidate, constants) proved for one changed feature; ``constants_of``: check those."""
    (x, tx), (y, ty) = pre[feature], post[feature]
    found = set()
    for name, (types, head, holds) in BINARY.items():
        if fits((tx, ty), types):
            for sols in [holds(x, y, pre, None)]:
                found.update((name, 0, s) for s in sols)
    if fits((tx, ty), ("num", "num")):
        for name, (head, holds) in BOUND.items():
            found.update((name, 0, s) for s in holds(x, y, pre, feature, None))
    for i, (p, tp) in enumerate(params, 1):
        for name, (types, head, holds) in TERNARY.items():
            if fits((tx, tp, ty), types):
                found.update((name, i, s) for s in holds(x, p, y, pre, None))
    return found


def still_holds(cand, pre, post, params, feature) -> bool:
    name, i, consts = cand
    (x, tx), (y, ty) = pre[feature], post[feature]
    if name in BOUND:
        return fits((tx, ty), ("num", "num")) and bool(BOUND[name][1](x, y, pre, feature, consts))
    if i == 0:
        types, _, holds = BINARY[name]
        return fits((tx, ty), types) and bool(holds(x, y, pre, consts or None) if consts else holds(x, y, pre, None))
    p, tp = params[i - 1]
    types, _, holds = TERNARY[name]
    return fits((tx, tp, ty), types) and bool(holds(x, p, y, pre, consts) if consts else holds(x, p, y, pre, None))


def text_of(cand, params) -> str:
    name, i, consts = cand
    if name in BOUND:
        return printed(BOUND[name][0], consts)
    if i == 0:
        head = BINARY[name][1]
        for j in range(1, len(params) + 1):
            assert f"P{j}" not in head
        return printed(head, consts)
    return printed(TERNARY[name][1].format(P=f"P{i}:{params[i - 1][1]}"), consts)


def lifted(state: dict, params) -> dict:
    """``obj_pos(o)`` renamed ``obj_pos(param(i))`` for every obj parameter ``i`` that is ``o``."""
    out = {}
    for f, v in state.items():
        m = re.fullmatch(r"obj_pos\((\w+)\)", f)
        at = [i for i, (p, t) in enumerate(params, 1) if t == "obj" and m and p == m.group(1)]
        for i in at:
            out[f"obj_pos(param({i}))"] = v
        if not at:
            out[f] = v
    return out


def by_hand(mode: str):
    states, actions = read_states(), read_actions()
    times = sorted(states)
    theories = {}
    for name in sorted({a[0] for a in actions}):
        occs = []
        for act, t, params in actions:
            if act != name:
                continue
            before = [s for s in times if s <= t]
            after = [s for s in times if s > t]
            pre, post = states[before[-1]], states[after[0]]
            occs.append((lifted(pre, params), lifted(post, params), params))  # every robot action is used
        changed, every_pre, appeared, disappeared = Counter(), None, Counter(), Counter()
        survivors: dict[str, set] = {}
        for n, (pre, post, params) in enumerate(occs, 1):
            every_pre = set(pre) if every_pre is None else every_pre & set(pre)
            appeared.update(f for f in post if f not in pre)
            disappeared.update(f for f in pre if f not in post)
            moved = {f for f in pre if f in post and pre[f] != post[f]}
            changed.update(moved)
            features = set(survivors) | moved if mode == "intersect" else moved
            for f in features:
                if mode == "intersect" and n > 1 or mode == "changed" and f in survivors:
                    survivors[f] = {
                        c for c in survivors.get(f, set()) if f in moved and still_holds(c, pre, post, params, f)
                    }
                elif f in moved:
                    survivors[f] = occurrence_candidates(pre, post, params, f)
        params = occs[0][2]
        used = len(occs)
        at_least = 1 if mode == "changed" else used  # adds/deletes: in every occurrence, or at least once
        support = changed + appeared + disappeared if mode == "changed" else Counter()
        theories[name] = {
            "adds": sorted(f for f, k in appeared.items() if k >= at_least),
            "deletes": sorted(f for f, k in disappeared.items() if k >= at_least),
            "support": sorted((f, k, used) for f, k in support.items() if k),
            "relations": {f: sorted(text_of(c, params) for c in cs) for f, cs in survivors.items() if cs},
            "changes": sorted(f for f, k in changed.items() if k == len(occs)),
            "preserves": sorted(every_pre - set(changed) - set(appeared) - {f for o in occs for f in o[0] if f not in o[1]}),
            "observed": (len(occs), len(occs)),
        }
    return theories


@pytest.mark.parametrize("mode, golden", [("intersect", "expected.pl"), ("changed", "expected-changed.pl")])
def test_the_robot_golden_is_what_the_data_say(mode, golden):
    expected = by_hand(mode)
    theory = read_theory((ROOT / "data/robot" / golden).read_text())
    assert sorted(a.name for a in theory.actions) == sorted(expected)
    for action in theory.actions:
        want = expected[action.name]
        got = {feature_text(f): sorted(candidate_text(c) for c in cs) for f, cs in action.relations}
        assert got == want["relations"], action.name
        assert sorted(feature_text(f) for f in action.changes) == want["changes"], action.name
        assert sorted(feature_text(f) for f in action.preserves) == want["preserves"], action.name
        assert (action.used, action.seen) == want["observed"], action.name
        assert sorted(feature_text(f) for f in action.adds) == want["adds"], action.name
        assert sorted(feature_text(f) for f in action.deletes) == want["deletes"], action.name
        assert sorted((feature_text(f), c, u) for f, c, u in action.support) == want["support"], action.name


@pytest.mark.parametrize("mode", ["intersect", "changed"])
def test_grab_deletes_and_drop_adds_the_position_of_the_object_passed(mode):
    """What lifting is for, written out by hand: grab(O) makes O's position vanish, drop(O) brings it back."""
    theories = by_hand(mode)
    assert theories["grab"]["deletes"] == ["obj_pos(param(1))"] and theories["grab"]["adds"] == []
    assert theories["drop"]["adds"] == ["obj_pos(param(1))"] and theories["drop"]["deletes"] == []
    for name in ("grab", "drop"):  # the other objects' positions are kept, under their own names
        assert {"obj_pos(cup)", "obj_pos(obst)"} <= set(theories[name]["preserves"])
        assert not any("ball" in f for f in theories[name]["preserves"])
    assert "obj_pos(ball)" in theories["wait"]["preserves"]  # no parameter: nothing to lift
