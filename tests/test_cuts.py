"""An episode cut into time windows learns what the whole episode learns (``--jobs`` on few episodes).

Generated logs (those of ``test_merge``, one fact per line, in one or two
episodes, some actions at the very time of a snapshot) are learned with
``--jobs 2, 3, 4``: the workers read windows of an episode, cut at snapshot
times, and the theory and warnings must be those of ``--jobs 1``.  A log out
of time order where it is cut must be caught by the workers and read whole.
"""

from __future__ import annotations

import re
import tempfile

from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from evolt_cli.run.cuts import Window, clean, first_at, probe, snapshot_time_near
from evolt_cli.tasks.learn import learn
from evolt_cli.run.pool import plan_shares
from evolt_cli.theory import to_prolog

from test_merge import MODES, _prepare, assert_jobs_like_one_job, logs

STATS = {"windows": 0, "logs": 0}


@st.composite
def cut_logs(draw):
    text = draw(logs()).replace("). action(", ").\naction(")  # one fact per line
    if draw(st.booleans()):  # one episode: the later markers go, and their times follow on
        out, shift = [], 0
        for line in text.splitlines(keepends=True):
            if re.match(r"episode\(e[1-9]\)\.", line):
                shift += 1000
                continue
            out.append(re.sub(r"^(state_spec\(|action\(\w+, )(\d+)", lambda m: f"{m[1]}{int(m[2]) + shift}", line))
        text = "".join(out)
    if draw(st.booleans()):  # actions at the time of the snapshot before them
        text = re.sub(r"action\((\w+), (\d+),", lambda m: f"action({m[1]}, {int(m[2]) - 1},", text)
    return text


def _windows(files, jobs):
    shares = plan_shares(files, jobs) or []
    return sum(1 for s in shares for p in s.pieces if p[5] is not None)


ONE = "".join(
    f"state_spec({t}, [[x, {t * 2}:num], [k, 1:num], [flag, on:flag]]).\naction(go, {t + 1}, [1:num]).\n" for t in range(1, 40, 2)
) + "state_spec(41, [[x, 82:num], [k, 1:num], [flag, on:flag]]).\n"


@example(log=ONE, mode=0)
@example(log=ONE.replace("action(go, 21,", "action(go, 20,"), mode=1)
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(log=cut_logs(), mode=st.integers(0, len(MODES) - 1))
def test_windows_learn_what_the_whole_episode_learns(log, mode):
    with tempfile.TemporaryDirectory() as tmp:
        files, bk_files, _, _ = _prepare(tmp, log)

        def count(jobs):
            STATS["windows"] += _windows(files, jobs)

        assert_jobs_like_one_job(files, bk_files, MODES[mode], (2, 3, 4), count)
        STATS["logs"] += 1


def test_windows_were_cut_above():
    if STATS["logs"] == 0:
        test_windows_learn_what_the_whole_episode_learns()
    assert STATS["windows"] > 0, STATS


def test_a_long_episode_is_cut_at_snapshots_and_each_window_holds_its_own(tmp_path):
    files, bk_files, bk, _ = _prepare(str(tmp_path), ONE)
    shares = plan_shares(files, 3)
    assert len(shares) == 3 and all(s.episodes == ("default",) for s in shares)
    from evolt_cli.run.pool import read_share

    parts = [read_share(s, bk.types) for s in shares]
    assert not any(r.errors for r in parts)
    times = [[s.time for s in r.snapshots] for r in parts]
    assert [t[-1] for t in times[:-1]] == [t[0] for t in times[1:]]  # the snapshot at a cut is in both windows
    acts = [a.time for r in parts for a in r.actions]
    assert acts == sorted(acts) and len(acts) == 20  # every action once
    for t, r in zip(times, parts):
        assert all(t[0] <= a.time < t[-1] for a in r.actions)


def test_a_log_out_of_order_where_it_is_cut_is_read_whole(tmp_path, shares_learned):
    done = shares_learned
    lines = ONE.splitlines(keepends=True)
    moved = lines[:4] + lines[30:32] + lines[4:30] + lines[32:]  # snapshot 31 and its action among the early ones
    files, bk_files, _, _ = _prepare(str(tmp_path), "".join(moved))
    assert _windows(files, 2)  # the probe, which assumes order, still cuts
    one = learn(files, bk_files, use_std=False, jobs=1, stream=False)
    two = learn(files, bk_files, use_std=False, jobs=2)
    assert to_prolog(two.theory) == to_prolog(one.theory)
    assert done == [None]  # a worker found a fact outside its window: the whole log was read


def test_no_cut_where_two_facts_share_a_line(tmp_path):
    text = ONE.replace(").\naction(", "). action(").rstrip("\n") + " % and a comment\n"
    files, bk_files, _, _ = _prepare(str(tmp_path), text)
    assert _windows(files, 2) == 0
    one = learn(files, bk_files, use_std=False, jobs=1, stream=False)
    assert to_prolog(learn(files, bk_files, use_std=False, jobs=2).theory) == to_prolog(one.theory)


def test_probes_find_times_and_clean_cuts():
    data = b"% head\nstate_spec(1, [x]).\n\naction('a b', 2, []).\nstate(3.5, [y]).\nfoo.\n"
    p = probe(data, 0, len(data))
    assert (p.start, p.time, p.snapshot, clean(data, p)) == (7, 1, True, True)
    assert probe(data, 8, len(data)).time == 2 and probe(data, 30, len(data)).time == 3.5
    assert probe(data, data.index(b"foo"), len(data)) is None
    assert snapshot_time_near(data, 27, len(data)) == 3.5
    assert first_at(data, 0, len(data), 2, False) == data.index(b"action")
    assert first_at(data, 0, len(data), 2, True) == data.index(b"state(3.5")
    assert first_at(data, 0, len(data), 9, False) == len(data)
    assert Window(1, 3).admits(1) and not Window(1, 3).admits(3) and Window(None, 3, tail=True).admits(3)
    assert not Window(None, 3, tail=True).admits(2) and Window(2, None).admits(10**9)


def test_a_file_in_reverse_order_beside_one_in_order_learns_the_same(tmp_path):
    """States in order, actions in reverse: the cuts the probes find cannot partition the actions; nothing is lost."""
    states = "".join(f"state_spec({t}, [[x, {t * 2}:num], [k, 1:num], [flag, on:flag]]).\n" for t in range(1, 80, 2))
    actions = "".join(f"action(go, {t + 1}, [1:num]).\n" for t in reversed(range(1, 78, 2)))
    files, bk_files, _, _ = _prepare(str(tmp_path), states)
    (tmp_path / "acts.pl").write_text(actions)
    files = [*files, str(tmp_path / "acts.pl")]
    one = assert_jobs_like_one_job(files, bk_files, jobs=(2, 3, 4))
    assert "go" in to_prolog(one.theory)


_times = st.one_of(st.integers(-50, 50), st.floats(-50, 50, allow_nan=False))


@given(
    lo=st.none() | _times, hi=st.none() | _times, tail=st.booleans(), times=st.lists(_times, max_size=8),
)
def test_a_window_admits_all_times_exactly_when_it_admits_each(lo, hi, tail, times):
    window = Window(lo, hi, tail)
    assert window.admits_all(times) == all(window.admits(t) for t in times)
