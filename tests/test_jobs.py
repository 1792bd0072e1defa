"""`--jobs N` gives byte-identical theories to `--jobs 1`."""

from __future__ import annotations

import subprocess
import sys

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main
from evolt_cli.commands.parallel import run_parallel, split_evenly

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


def test_run_parallel_returns_results_in_order_and_raises():
    assert run_parallel(lambda share: sum(share), [(1, 2), (3,), (4, 5, 6)]) == [3, 3, 15]
    with pytest.raises(ZeroDivisionError):
        run_parallel(lambda share: 1 // share, [1, 0])


def test_jobs_with_few_recorded_proofs_give_the_same_theory(log_dir, monkeypatch):
    from evolt_cli.pipeline import hypotheses

    args = ["learn", str(log_dir / "states.pl"), str(log_dir / "actions.pl"), "--bk", str(log_dir / "bk.pl"), "-q"]
    one = CliRunner().invoke(main, [*args, "--jobs", "1"], catch_exceptions=False).stdout
    monkeypatch.setattr(hypotheses, "RECORD_LIMIT", 5)  # the parent proves nearly everything itself
    assert CliRunner().invoke(main, [*args, "--jobs", "3"], catch_exceptions=False).stdout == one
