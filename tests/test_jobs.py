"""`--jobs N` gives byte-identical theories to `--jobs 1`."""

from __future__ import annotations

import subprocess
import sys

import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st

from evolt_cli.cli import main
from evolt_cli.run.pool import plan_shares, run_parallel, split_evenly, split_weighted

from golden import ROOT


@pytest.fixture(scope="module")
def log_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("jobs")
    subprocess.run(
        [sys.executable, str(ROOT / "bench/gen.py"), "--snapshots", "1200", "--episodes", "5", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    return out


@pytest.mark.parametrize("refine", ["intersect", "changed"])
def test_jobs_do_not_change_the_theory(log_dir, refine):
    def learn(jobs: int) -> str:
        args = ["learn", str(log_dir / "states.pl"), str(log_dir / "actions.pl"), "--bk", str(log_dir / "bk.pl")]
        result = CliRunner().invoke(main, [*args, "--refine", refine, "--jobs", str(jobs), "-q"], catch_exceptions=False)
        assert result.exit_code == 0, result.output
        return result.stdout

    one = learn(1)
    assert "action_theory(move_forward" in one
    assert learn(2) == one
    assert learn(3) == one


def test_split_keeps_order_and_covers_everything():
    items = list("abcdefg")
    for jobs in (1, 2, 3, 10):
        chunks = split_evenly(items, jobs)
        assert len(chunks) <= jobs and [x for c in chunks for x in c] == items
    assert split_evenly([], 3) == []


def test_weighted_split_balances_bytes_and_keeps_order():
    items = list("abcde")
    assert split_weighted(items, [1, 100, 100, 100, 100], 4) == [("a", "b"), ("c",), ("d",), ("e",)]
    assert split_weighted(items, [1, 100, 100, 100, 100], 2) == [("a", "b", "c"), ("d", "e")]
    assert split_weighted(items, [400, 1, 1, 1, 1], 2) == [("a",), ("b", "c", "d", "e")]
    assert split_weighted(["a"], [3], 4) == [("a",)] and split_weighted([], [], 2) == []
    for jobs in (1, 2, 3, 7):
        for weights in ([0] * 5, [5, 0, 0, 0, 5], [1, 2, 3, 4, 5]):
            chunks = split_weighted(items, weights, jobs)
            assert 1 <= len(chunks) <= jobs and all(chunks) and [x for c in chunks for x in c] == items


def _nearest_cuts(items, weights, jobs):
    """split_weighted by brute force: each cut at the running weight nearest its goal (the first on ties)."""
    if not items:
        return []
    running = [sum(weights[:i]) for i in range(len(items) + 1)]
    total, cuts = sum(weights) or 1, []
    for k in range(1, min(jobs, len(items))):
        i = min(range(1, len(items)), key=lambda i: (abs(running[i] - k * total / jobs), i))
        if not cuts or i > cuts[-1]:
            cuts.append(i)
    bounds = [0, *cuts, len(items)]
    return [tuple(items[a:b]) for a, b in zip(bounds, bounds[1:])]


@given(st.lists(st.one_of(st.sampled_from([0, 1, 2, 100]), st.integers(0, 10**6)), max_size=14), st.integers(1, 9))
def test_weighted_split_cuts_nearest_the_goals(weights, jobs):
    items = list(range(len(weights)))
    assert split_weighted(items, weights, jobs) == _nearest_cuts(items, weights, jobs)


def test_shares_of_a_log_with_a_header_are_balanced(tmp_path):
    """A comment before the first marker is an episode of its own, but a light one: four episodes, two jobs, 2 + 2."""
    args = _write_log(tmp_path, episodes=("e1", "e2", "e3", "e4"))
    path = tmp_path / "log.pl"
    path.write_text("% a header\n" + path.read_text())
    shares = plan_shares(args, 4)
    assert [s.episodes for s in shares] == [("default", "e1"), ("e2",), ("e3",), ("e4",)]
    assert [s.episodes for s in plan_shares(args, 2)] == [("default", "e1", "e2"), ("e3", "e4")]


def test_jobs_read_utf8_text_as_one_job_does(tmp_path, shares_learned):
    """Shares are cut at byte offsets: a character of several bytes before a cut moves nothing."""
    done = shares_learned
    args = _write_log(tmp_path, "state_spec(99, [[name, 'Zoë ☃':obj]]).", episodes=("e1", "e2", "e3"))
    one, two = _cli([*args, "--jobs", "1"]), _cli([*args, "--jobs", "2"])
    assert one.exit_code == two.exit_code == 0 and "go" in one.stdout
    assert two.output == one.output
    assert done and done[-1] is not None  # learned by the workers, not by reading the whole log


def test_jobs_report_bytes_that_are_not_utf8_as_one_job_does(tmp_path):
    args = _write_log(tmp_path, "% cafe")
    path = tmp_path / "log.pl"
    path.write_bytes(path.read_bytes().replace(b"% cafe", b"% caf\xe9"))  # Latin-1, in the second episode
    one, two = _cli([*args, "--jobs", "1"]), _cli([*args, "--jobs", "2"])
    assert one.exit_code == two.exit_code == 2
    assert "not valid UTF-8 (byte 0xe9)" in one.output and two.output == one.output


def test_run_parallel_returns_results_in_order_and_raises():
    assert run_parallel(lambda share: sum(share), [(1, 2), (3,), (4, 5, 6)]) == [3, 3, 15]
    with pytest.raises(ZeroDivisionError):
        run_parallel(lambda share: 1 // share, [1, 0])


def test_jobs_with_few_recorded_proofs_give_the_same_theory(log_dir, monkeypatch):
    """--min-support below 1 does not merge: the parent folds in order with the workers' recorded proofs."""
    from evolt_cli.pipeline import hypotheses

    args = ["learn", str(log_dir / "states.pl"), str(log_dir / "actions.pl"), "--bk", str(log_dir / "bk.pl"), "-q",
            "--refine", "changed", "--min-support", "0.8"]
    one = CliRunner().invoke(main, [*args, "--jobs", "1"], catch_exceptions=False).stdout
    monkeypatch.setattr(hypotheses, "RECORD_LIMIT", 5)  # the parent proves nearly everything itself
    assert CliRunner().invoke(main, [*args, "--jobs", "3"], catch_exceptions=False).stdout == one


def _write_log(tmp_path, second_episode_extra: str = "", episodes=("e1", "e2")) -> list[str]:
    """Episodes; ``o`` repeats within a snapshot only in the second, so only it infers the key."""
    lines = []
    for ep, objs in ((e, ["a", "b"] if e == "e2" else ["a"]) for e in episodes):
        lines.append(f"episode({ep}).")
        for t in range(0, 12, 2):
            items = ", ".join(f"[o, {o}:obj, {t + i}:num]" for i, o in enumerate(objs))
            lines.append(f"state_spec({t}, [[x, {t}:num], {items}]).")
            lines.append(f"action(go, {t + 1}, [2:num]).")
        lines.append(second_episode_extra if ep == "e2" else "")
    path = tmp_path / "log.pl"
    path.write_text("\n".join(lines) + "\n")
    return [str(path)]


def _cli(args: list[str]):
    return CliRunner().invoke(main, ["learn", *args, "-q"], catch_exceptions=False)


def test_jobs_infer_a_key_seen_in_one_share_only(tmp_path, shares_learned):
    done = shares_learned
    args = _write_log(tmp_path)
    one = _cli([*args, "--jobs", "1"])
    assert one.exit_code == 0 and "o(" in one.stdout
    two = _cli([*args, "--jobs", "2"])
    assert two.stdout == one.stdout
    assert done and done[-1] is not None and done[-1][2] == ("o",)  # learned by the workers, key inferred


def test_jobs_report_an_error_in_a_later_share_as_one_job_does(tmp_path):
    args = _write_log(tmp_path, "state_spec(99, [[x, oops:angle]]).")
    one, two = _cli([*args, "--jobs", "1"]), _cli([*args, "--jobs", "2"])
    assert one.exit_code == two.exit_code == 2
    assert two.output == one.output and "log.pl:" in one.output


def test_run_rounds_keeps_each_share_for_the_second_round_and_raises():
    from evolt_cli.run.pool import run_rounds

    seen = []

    def plan(reports):
        seen.append(reports)
        return [f"q{r}" for r in reports]

    reports, answers = run_rounds(lambda s: s * 10, lambda kept: kept + 1, lambda kept, q: (kept, q), [3, 1, 2], plan)
    assert reports == seen[0] == [31, 11, 21]
    assert answers == [(30, "q31"), (10, "q11"), (20, "q21")]
    assert run_rounds(lambda s: s, lambda k: k, lambda k, q: 1 // 0, [1, 2], lambda r: None) == ([1, 2], None)
    with pytest.raises(ZeroDivisionError):
        run_rounds(lambda s: 1 // s, lambda k: k, lambda k, q: k, [1, 0, 2], lambda r: r)
    with pytest.raises(ZeroDivisionError):
        run_rounds(lambda s: s, lambda k: k, lambda k, q: 1 // q, [1, 2], lambda r: [1, 0])


def test_run_rounds_with_fewer_workers_than_shares():
    """Workers take the next share when free; each share's second round is answered by the worker that holds it."""
    import os

    from evolt_cli.run.pool import run_rounds

    def start(s):
        return (s, os.getpid())

    def finish(kept, q):
        return (kept[0], q, kept[1] == os.getpid())  # answered where it was kept

    shares = list(range(7))
    for workers in (1, 2, 3, 7, 20):
        reports, answers = run_rounds(start, lambda k: k[0] * 2, finish, shares, lambda r: [-x for x in r], workers)
        assert reports == [2 * s for s in shares]
        assert answers == [(s, -2 * s, True) for s in shares]
    big = run_rounds(lambda s: s, lambda k: bytes([k]) * 300_000, lambda k, q: len(q), shares, lambda r: r, 2)
    assert big[1] == [300_000] * 7  # reports larger than a pipe holds: read from whichever worker sent them
    pids = {p for _, p in run_rounds(start, lambda k: k, lambda k, q: k, shares, lambda r: r, 2)[1]}
    assert 1 <= len(pids) <= 2 and os.getpid() not in pids

    def failing(s):
        if s in (2, 5):
            raise ValueError(s)
        return s

    with pytest.raises(ValueError) as first:
        run_rounds(failing, lambda k: k, lambda k, q: k, shares, lambda r: r, 2)
    assert first.value.args == (2,)  # the first share's in order, whichever worker met which first
