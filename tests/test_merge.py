"""Shares folded apart and merged equal the sequential fold (issue 15, ``--jobs`` that scales).

Random logs -- several actions and episodes, float constants with noise
below and above the tolerance (so that a share solves constants of its own,
within the tolerance of another share's, or none), zero parameters (a
coefficient of zero leaves a constant free), a context-reading relation,
keyed entries and a feature that vanish and reappear, object parameters
(lifting), a relation that reads any feature of the pre-state, skipped actions -- are cut into shares at random episode
boundaries.  Each share is folded from an empty state, the parts are merged
(:mod:`evolt_cli.pipeline.merge`, with its second round), and the merged
state must equal the sequential fold's field by field, its theory byte for
byte, under every refinement mode that merges, with and without
``--conditions`` and lifting.  ``learn --jobs 2/3`` (forked workers reading
their own shares) is compared on fewer logs, warnings included.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from evolt_cli.tasks.learn import NothingLearned, episodes_of, learn, learn_log, sub_log, theory_of
from evolt_cli.pipeline.settings import LearnOptions, make_prover
from evolt_cli.pipeline.settings import settings as fold_settings
from evolt_cli.run.shares import fold_share, refold_share
from evolt_cli.pipeline.merge import FoldPart, finish_merge, mergeable, plan_merge
from evolt_cli.theory import to_prolog

from test_reference_fold import MENU

BK = "".join(MENU[n] for n in ("offset", "scaled_add", "two_ways", "by_k", "halved")) + """\
ratio(X:num, P:num, Y:num) :- Y =:= X * C * P.
kept_obj(O:obj, N:num, M:num) :- M =:= N + C.
positive(X:num) :- X > 0.
fresh_only(X:num, Y:num) :- var(C), C = 1, Y > X.
kind_c(X:num, Y:num) :- Y =:= X + C, \\+ mixed(C, X).
mixed(C, X) :- float(C), integer(X).
with_feature(X:num, Y:num) :- pre(F, V:num), Y =:= X + V.
when_on(X:num, Y:num) :- pre(flag, on), Y =:= X + C.
after_k(X:num, Y:num) :- post(k, K), Y =:= X + K * C.
by_first(X:num, Y:num) :- param(1, P:num), Y =:= X + P * C.
is_on(F:flag) :- F == on.
"""
TYPES = "type(num).\ntype(obj).\ntype(flag).\n"

NOISE = [0, 0, 0, 1e-12, 3e-11, 2e-10, 1e-6, 0.5]
PARAMS = [0, 1, 2, 0.5, 0.25, 3, 0.1, 1e6]


@st.composite
def logs(draw):
    lines = []
    vanish = draw(st.booleans())
    for e in range(draw(st.integers(2, 5))):
        lines.append(f"episode(e{e}).")
        with_snapshots = e == 0 or draw(st.integers(0, 5)) > 0
        x = draw(st.sampled_from([0, 1, 2.5, -3, 0.1, 1000]))
        y, k, flag = draw(st.sampled_from([1, 2, 4.0])), draw(st.sampled_from([1, 2])), "on"
        objs = {"a": draw(st.integers(0, 3)), "b": draw(st.integers(0, 3))}
        for n in range(draw(st.integers(1, 5))):
            t = 2 * n + 1
            if with_snapshots and draw(st.integers(0, 11)) > 0:
                entries = [f"[x, {x}:num]", f"[k, {k}:num]", f"[flag, {flag}:flag]"]
                if not (vanish and draw(st.booleans())):
                    entries.append(f"[y, {y}:num]")
                entries += [f"[obj, {o}:obj, {v}:num]" for o, v in objs.items() if not (vanish and draw(st.integers(0, 4)) == 0)]
                lines.append(f"state_spec({t}, [{', '.join(entries)}]).")
            kind = draw(st.integers(0, 9))
            p = draw(st.sampled_from(PARAMS))
            noise = draw(st.sampled_from(NOISE))
            if kind <= 4:
                lines.append(f"action(go, {t + 1}, [{p}:num]).")
                if flag == "on":
                    x = x + draw(st.sampled_from([2, 2, 3])) * p + noise
                    y = y * 2 if draw(st.booleans()) else y
            elif kind <= 6:
                o = draw(st.sampled_from(sorted(objs)))
                lines.append(f"action(push, {t + 1}, [{o}:obj]).")
                objs[o] += draw(st.sampled_from([1, 1, 1, 2]))
            elif kind == 7:
                lines.append(f"action(stop, {t + 1}, []).")
                flag = "off" if flag == "on" else "on"
                k = 3 - k
            elif kind == 8:  # two actions between the same snapshots: both skipped
                lines.append(f"action(stop, {t + 1}, []). action(go, {t + 1}, [1:num]).")
            else:
                x = x + noise  # no action: the next go's pre-state is this one
    return "\n".join(lines) + "\n"


MODES = [
    LearnOptions(),
    LearnOptions(refine="changed"),
    LearnOptions(conditions=True),
    LearnOptions(refine="changed", conditions=True),
    LearnOptions(lift=False),
    LearnOptions(refine="changed", lift=False, conditions=True),
    LearnOptions(atol=1e-6, rtol=0.0),
]


def _prepare(tmp: str, log: str):
    from evolt_cli.tasks.learn import prepare

    files = [str(Path(tmp, "log.pl"))]
    Path(files[0]).write_text(log)
    bk_files = [str(Path(tmp, "types.pl")), str(Path(tmp, "rel.pl"))]
    Path(bk_files[0]).write_text(TYPES)
    Path(bk_files[1]).write_text(BK)
    bk, parsed = prepare(files, bk_files, False)
    return files, bk_files, bk, parsed


def merged(parsed, bk, options, cuts):
    """Fold the shares apart (each from an empty state), merge, answer the second round."""
    fold = fold_settings(options)
    episodes = episodes_of(parsed)
    bounds = [0, *sorted({c % len(episodes) for c in cuts} - {0}), len(episodes)]
    logs_ = [sub_log(parsed, tuple(episodes[a:b])) for a, b in zip(bounds, bounds[1:])]
    parts = [fold_share(part, bk, options, k)[0] for k, part in enumerate(logs_)]
    plan = plan_merge(parts, fold)
    answers = [refold_share(part, bk, options, k, request)[0] for k, (part, request) in enumerate(zip(logs_, plan.requests))]
    return finish_merge(plan, answers), plan


STATS = {"asked": 0, "known": 0}

NOISY = """episode(a).
state_spec(1, [[x, 0:num], [k, 1:num], [flag, on:flag]]). action(go, 2, [0.1:num]).
state_spec(3, [[x, 0.2:num], [k, 1:num], [flag, on:flag]]).
episode(b).
state_spec(1, [[x, 0.1:num], [k, 1:num], [flag, on:flag]]). action(go, 2, [0.1:num]).
state_spec(3, [[x, 0.30000000000000004:num], [k, 1:num], [flag, on:flag]]).
episode(c).
state_spec(1, [[x, 1:num], [k, 1:num], [flag, on:flag]]). action(go, 2, [0:num]).
state_spec(3, [[x, 1.0000000000001:num], [k, 1:num], [flag, on:flag]]).
"""  # share b solves C = 2 with float noise; share c's zero parameter leaves C free


KINDS = """episode(a).
state_spec(1, [[x, 1.0:num], [k, 1:num], [flag, on:flag]]). action(go, 2, [1:num]).
state_spec(3, [[x, 3.0:num], [k, 1:num], [flag, on:flag]]).
episode(b).
state_spec(1, [[x, 1:num], [k, 1:num], [flag, on:flag]]). action(go, 2, [1:num]).
state_spec(3, [[x, 3:num], [k, 1:num], [flag, on:flag]]).
"""  # kind_c solves C = 2.0 in a and 2 in b, equal numbers that are different proofs; fresh_only holds only freely


READS = """episode(a).
state_spec(1, [[x, 0:num], [k, 1:num], [flag, on:flag]]). action(go, 2, [1:num]).
state_spec(3, [[x, 2:num], [k, 1:num], [flag, on:flag]]).
state_spec(5, [[x, 0:num], [k, 1:num], [flag, on:flag]]). action(go, 6, [1:num]).
state_spec(7, [[x, 2:num], [k, 1:num], [flag, on:flag]]).
episode(b).
state_spec(1, [[x, 0:num], [k, 2:num], [flag, off:flag]]). action(go, 2, [1:num]).
state_spec(3, [[x, 2:num], [k, 2:num], [flag, off:flag]]).
episode(c).
state_spec(1, [[x, 0:num], [k, 1:num], [flag, on:flag]]). action(go, 2, [2:num]).
state_spec(3, [[x, 2:num], [k, 1:num], [flag, on:flag]]).
"""  # the same pair (the very same values) proved from the pool twice in a, then with other k and flag in b and another parameter in c: after_k, when_on and by_first (C = 2) hold in a only


@example(log=READS, mode=0, cuts=[1])
@example(log=KINDS, mode=0, cuts=[1])
@example(log=KINDS, mode=1, cuts=[1])
@example(log=NOISY, mode=0, cuts=[1, 2])
@example(log=NOISY, mode=1, cuts=[1, 2])
@example(log=NOISY, mode=6, cuts=[2])
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(log=logs(), mode=st.integers(0, len(MODES) - 1), cuts=st.lists(st.integers(1, 4), min_size=1, max_size=3))
def test_merged_shares_equal_the_sequential_fold(log, mode, cuts):
    options = MODES[mode]
    assert mergeable(fold_settings(options))
    with tempfile.TemporaryDirectory() as tmp:
        files, _, bk, parsed = _prepare(tmp, log)
        sequential, _ = learn_log(parsed, bk, options)
        plain, _ = learn_log(parsed, bk, options, prover=make_prover(bk, options, memo=False))
        assert plain == sequential  # what the fold remembers (memo.Verdicts) changes nothing
        runs, plan = merged(parsed, bk, options, cuts)
        STATS["asked"] += sum(len(hs) for r in plan.requests for hs in r.values())
        STATS["known"] += len(plan.known)
        assert list(runs) == list(sequential)
        for name in runs:
            assert runs[name] == sequential[name], name
        assert to_prolog(theory_of(runs, bk, options, files)[0]) == to_prolog(theory_of(sequential, bk, options, files)[0])


def test_the_second_round_and_the_twins_were_both_exercised():
    """Both ways a share tells a candidate's fate occurred above (else the property proved little)."""
    if STATS["asked"] == 0 and STATS["known"] == 0:
        test_merged_shares_equal_the_sequential_fold()
    assert STATS["asked"] > 0 and STATS["known"] > 0, STATS


WARNS = """episode(e0).
state_spec(3, [[x, 0:num], [k, 2:num], [flag, off:flag], [y, 1:num]]). action(go, 4, [0:num]).
state_spec(5, [[x, 0:num], [k, 2:num], [flag, off:flag], [y, 1:num]]).
episode(e1).
action(stop, 2, []).
episode(e2).
state_spec(5, [[x, 1e-12:num], [k, 1:num], [flag, on:flag], [y, 1:num]]). action(go, 6, [0:num]).
state_spec(7, [[x, 1.000001e-06:num], [k, 1:num], [flag, on:flag], [y, 1:num]]).
"""  # halved/2 fails with a type error on the floats of e2, proved freely there in its own share only


@example(log=WARNS, mode=0)
@example(log=WARNS, mode=1)
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(log=logs(), mode=st.integers(0, len(MODES) - 1))
def test_jobs_equal_one_job_warnings_included(log, mode):
    with tempfile.TemporaryDirectory() as tmp:
        files, bk_files, _, _ = _prepare(tmp, log)
        assert_jobs_like_one_job(files, bk_files, MODES[mode], (2, 3))


def assert_jobs_like_one_job(files, bk_files, options=LearnOptions(), jobs=(2, 3), each=None):
    """``learn --jobs N`` gives, for every N, the theory, warnings and notes of ``--jobs 1``; returns that one.

    A log that learns nothing (no action has a used occurrence) is the same error for every N.
    """
    try:
        one = learn(files, bk_files, use_std=False, options=options, jobs=1, stream=False)
    except NothingLearned as err:
        for n in jobs:
            with pytest.raises(NothingLearned) as again:
                learn(files, bk_files, use_std=False, options=options, jobs=n)
            assert str(again.value) == str(err), n
        return None
    for n in jobs:
        if each is not None:
            each(n)
        many = learn(files, bk_files, use_std=False, options=options, jobs=n)
        assert to_prolog(many.theory) == to_prolog(one.theory), n
        assert [str(w) for w in many.warnings] == [str(w) for w in one.warnings], n
        assert many.notes == one.notes, n
    return one


def test_a_twin_that_fails_its_bound_proof_at_its_admission_dies():
    """A share's own free proof found the candidate's constants, but bound they fail there: the fold drops it."""
    from evolt_cli.pipeline.fold import ActionFold
    from evolt_cli.pipeline.hypotheses import Hypothesis
    from evolt_cli.pipeline.refinement import slot
    from evolt_cli.syntax.terms import Atom

    h = Hypothesis(Atom("x"), ("offset", 2), 0, (("C", 2.0),))

    def part(self_check: bool) -> FoldPart:
        run = ActionFold(())
        run.state.used = run.seen = 1
        run.state.changed[Atom("x")] = 1
        run.state.pool = {Atom("x"): {slot(h): {h: 1}}}
        return FoldPart({"go": run}, {"go": {h: self_check}})

    fold = fold_settings(LearnOptions())
    for check in (True, False):
        plan = plan_merge([part(True), part(check)], fold)
        assert plan.requests == [{}, {}]  # the twin tells the fate: nothing to ask
        pool = finish_merge(plan, [{}, {}])["go"].state.pool
        assert pool == ({Atom("x"): {slot(h): {h: 2}}} if check else {})


def test_jobs_on_a_log_that_cannot_be_cut_merge_the_whole_logs_shares(shares_learned):
    """A character code (0'c) stops the cutting of files: the log is read whole, its shares merged alike."""
    done = shares_learned
    log = NOISY + WARNS.replace("episode(e", "episode(w") + "% 0'a is a character code\n"
    for options in (LearnOptions(), LearnOptions(refine="changed"), LearnOptions(refine="changed", min_support=0.5)):
        with tempfile.TemporaryDirectory() as tmp:
            files, bk_files, _, _ = _prepare(tmp, log)
            one = learn(files, bk_files, use_std=False, options=options, jobs=1, stream=False)
            for jobs in (2, 3):
                many = learn(files, bk_files, use_std=False, options=options, jobs=jobs)
                assert to_prolog(many.theory) == to_prolog(one.theory)
                assert [str(w) for w in many.warnings] == [str(w) for w in one.warnings]
    assert done and all(d is None for d in done)


@example(log=READS, mode=0, limit=1)
@example(log=KINDS, mode=1, limit=3)
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(log=logs(), mode=st.integers(0, len(MODES) - 1), limit=st.integers(1, 12))
def test_the_memo_forgetting_by_size_changes_nothing(log, mode, limit):
    # memo.Verdicts forgets what it remembered once its maps hold ANALYSED_ENTRIES_LIMIT feature
    # entries (issue 26: planning states); a tiny limit forgets all the time, the result stays the plain fold's
    from evolt_cli.pipeline import memo

    options = MODES[mode]
    with tempfile.TemporaryDirectory() as tmp:
        files, _, bk, parsed = _prepare(tmp, log)
        plain, _ = learn_log(parsed, bk, options, prover=make_prover(bk, options, memo=False))
        saved = memo.ANALYSED_ENTRIES_LIMIT
        memo.ANALYSED_ENTRIES_LIMIT = limit
        try:
            forgetting, _ = learn_log(parsed, bk, options)
        finally:
            memo.ANALYSED_ENTRIES_LIMIT = saved
        assert forgetting == plain
