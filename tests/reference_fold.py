"""The reference fold: docs/logs.md#how-an-action-is-paired-with-its-states and docs/refinement.md#the-steps-of-learning written as plainly as possible.

No memo, no compiled clauses, no streaming, no pruning, no shared code with
``evolt_cli.pipeline``: pairing by a linear scan, effects and transitions
spelled out, every relation proved freely at every occurrence (with the
interpreter), every hypothesis known so far proved again at
every occurrence with its constants bound, clause by clause, in every clause
that has a variable of each of its constant names, and the
refinement rules of docs/refinement.md applied to those results:

* ``intersect``: ``T = T_1``, then ``T = {h in T : h holds at o_j}``;
* ``changed``: per feature, over the occurrences in which it changed, a pool
  of hypotheses in order of first proof (a new one joins unless one of the
  same relation, position and constant names has constants within the
  tolerance); each counts the occurrences at which it holds; it survives
  with at least ``P`` times their number.

The result is an :class:`~evolt_cli.theory.ActionTheory` per action,
printed by the theory writer (printing is not the fold).
"""

from __future__ import annotations

from collections import Counter

from evolt_cli.tasks.learn import LearnOptions, candidates_of
from evolt_cli.knowledge.bk import BackgroundKnowledge, Relation
from evolt_cli.knowledge.engine import Context, Engine
from evolt_cli.logs.read import Log
from evolt_cli.syntax.terms import variable_names
from evolt_cli.theory import ActionTheory


def pairs(log: Log):
    """(action, pre, post) or (action, None, None) for a skipped one, docs/logs.md#how-an-action-is-paired-with-its-states."""
    out = []
    for act in log.actions:
        states = log.snapshots.get(act.episode, [])
        pre = [s for s in states if s.time <= act.time]
        post = [s for s in states if s.time > act.time]
        pre_s, post_s = (pre[-1] if pre else None), (post[0] if post else None)
        if pre_s is None or post_s is None:
            out.append((act, None, None))
            continue
        shared = [
            a for a in log.actions
            if a is not act and a.episode == act.episode and pre_s.time <= a.time < post_s.time
        ]
        out.append((act, None, None) if shared else (act, pre_s, post_s))
    return out


def differ(a, b, tol) -> bool:
    return not (a.type == b.type and tol.terms_eq(a.term, b.term))


def prove(engine: Engine, bk: BackgroundKnowledge, key, clause: int, args, ctx, constants=None):
    """Constants of every solution of one clause, or [] (failure, error, step limit)."""
    rel = bk.candidates[key]
    if not all(bk.types.matches(v.type, d) for v, d in zip(args, rel.head_types[clause])):
        return []
    single = Relation(rel.name, rel.arity, rel.clauses[clause : clause + 1], rel.head_types[clause : clause + 1])
    outcome = engine.prove(single, args, ctx, constants)
    if outcome.step_limited or outcome.error is not None:
        return []
    return [s.constants for s in outcome.solutions]


def close(a, b, tol) -> bool:
    return len(a) == len(b) and all(na == nb and tol.eq(float(va), float(vb)) for (na, va), (nb, vb) in zip(a, b))


def reference_theories(log: Log, bk: BackgroundKnowledge, options: LearnOptions) -> list[ActionTheory]:
    tol = options.tol
    engine = Engine(bk, tol, options.max_steps, compile=False)
    per_action: dict[str, list] = {}
    for act, pre_s, post_s in pairs(log):
        per_action.setdefault(act.name, []).append((act, pre_s, post_s))
    theories = []
    for name in sorted(per_action):
        items = per_action[name]
        params = tuple(p.type for p in items[0][0].params)
        used = [(a, log.features(p), log.features(q)) for a, p, q in items if p is not None]
        changed, appeared, disappeared = Counter(), Counter(), Counter()
        every_pre = None
        pool: dict = {}  # feature -> list of [hypothesis, hits]; intersect: feature -> list
        for n, (act, pre, post) in enumerate(used, start=1):
            every_pre = set(pre) if every_pre is None else every_pre & set(pre)
            ch = {f for f in pre if f in post and differ(pre[f], post[f], tol)}
            changed.update(ch)
            appeared.update(f for f in post if f not in pre)
            disappeared.update(f for f in pre if f not in post)
            ctx = Context(pre, post, act.params)
            slots = {}
            for f in ch:
                slots[(f, 0)] = (pre[f], post[f])
                for i, v in enumerate(act.params, start=1):
                    slots[(f, i)] = (pre[f], v, post[f])
            free = []
            for (f, i), args in slots.items():
                for key in bk.candidates:
                    if key[1] != len(args):
                        continue
                    outcome = engine.prove(bk.candidates[key], args, ctx)  # a BK error fails the whole proof
                    if not (outcome.step_limited or outcome.error is not None):
                        free.extend((f, key, i, s.constants) for s in outcome.solutions)

            def holds(h) -> bool:
                f, key, i, consts = h
                args = slots.get((f, i))
                if args is None:
                    return False
                names = {n for n, _ in consts}
                return any(
                    close(s, consts, tol)
                    for c, clause in enumerate(bk.candidates[key].clauses)
                    if names <= variable_names(clause.head, clause.body)
                    for s in prove(engine, bk, key, c, args, ctx, dict(consts))
                )

            if options.refine == "intersect":
                if n == 1:
                    pool = {h: 1 for h in sorted(set(free), key=repr)}
                else:
                    pool = {h: k for h, k in pool.items() if holds(h)}
                continue
            for f in ch:
                entries = pool.setdefault(f, [])
                for entry in entries:
                    if holds(entry[0]):
                        entry[1] += 1
                for h in sorted({h for h in free if h[0] == f}, key=repr):
                    same = [
                        e for e in entries
                        if e[0][1:3] == h[1:3] and [k for k, _ in e[0][3]] == [k for k, _ in h[3]] and close(e[0][3], h[3], tol)
                    ]
                    if not same:
                        entries.append([h, 1])
        if options.refine == "intersect":
            survivors = list(pool)
        else:
            p = options.min_support
            survivors = [e[0] for f, es in pool.items() for e in es if e[1] >= p * changed[f] - 1e-12]
        from evolt_cli.pipeline.hypotheses import Hypothesis  # the record only, to print with the writer

        hyps = [Hypothesis(f, key, i, consts) for f, key, i, consts in survivors]
        relations = candidates_of(hyps, bk, params, tol)
        k = len(used)
        ever = set(changed) | set(appeared) | set(disappeared)
        if options.refine == "intersect":
            adds = tuple(f for f, m in appeared.items() if m == k)
            deletes = tuple(f for f, m in disappeared.items() if m == k)
            support = ()
        else:
            adds, deletes = tuple(appeared), tuple(disappeared)
            total = changed + appeared + disappeared
            support = tuple((f, m, k) for f, m in total.items() if m > 0)
        theories.append(
            ActionTheory(
                name=name,
                params=params,
                relations=tuple((f, tuple(c)) for f, c in relations.items()),
                used=k,
                seen=len(items),
                preserves=tuple((every_pre or set()) - ever),
                changes=tuple(f for f, m in changed.items() if k and m == k),
                adds=adds,
                deletes=deletes,
                support=support,
            )
        )
    return theories
