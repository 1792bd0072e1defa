"""`evolt learn --dask ADDRESS` gives the theory of `--jobs 1`, on a real local Dask cluster.

The cluster is a ``distributed.LocalCluster`` with two worker processes (one
thread each): the shares are read and learned by those processes, and the
client only merges.  Skipped when the optional ``distributed`` is missing
(``.ci/run`` installs the ``dask`` extra, so CI runs them).
"""

from __future__ import annotations

import builtins
import subprocess
import sys

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main

from golden import ROOT


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None, silence_logs=40
    ) as local:
        yield local.scheduler_address


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    out = tmp_path_factory.mktemp("dask")
    subprocess.run(
        [sys.executable, str(ROOT / "bench/gen.py"), "--snapshots", "1500", "--episodes", "5", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    return [str(out / "states.pl"), str(out / "actions.pl"), "--bk", str(out / "bk.pl")]


def _learn(args: list[str], *extra: str) -> str:
    result = CliRunner().invoke(main, ["learn", *args, "-q", *extra], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result.stdout


def _example(name: str) -> list[str]:
    d = ROOT / "data" / name
    options = (d / "options.txt").read_text().split() if (d / "options.txt").exists() else []
    options = [str(ROOT / o) if o.endswith(".pl") else o for o in options]
    return [str(d / "states.pl"), str(d / "actions.pl"), *options]


@pytest.fixture
def learned_on_workers(monkeypatch):
    """Every run of the shares path, and whether the workers learned it (not the whole-log fallback)."""
    from evolt_cli.tasks import learn as learn_module

    runs: list[bool] = []
    real = learn_module.learn_shares

    def spy(*args, **kwargs):
        done = real(*args, **kwargs)
        runs.append(done is not None)
        return done

    monkeypatch.setattr(learn_module, "learn_shares", spy)
    return runs


def test_dask_gives_the_theory_of_one_job_on_a_generated_log(cluster, generated, learned_on_workers):
    one = _learn(generated, "--jobs", "1")
    assert "action_theory(move_forward" in one
    assert _learn(generated, "--dask", cluster) == one
    assert learned_on_workers == [True]
    assert _learn(generated, "--dask", cluster, "--conditions") == _learn(generated, "--conditions")


@pytest.mark.parametrize("name", ["logistics", "robot"])
def test_dask_gives_the_theory_of_one_job_on_the_examples(cluster, name, learned_on_workers):
    args = _example(name)
    assert _learn(args, "--dask", cluster) == _learn(args, "--jobs", "1")
    # logistics has episodes, so its shares are learned on the workers; robot has one episode: learned locally
    assert learned_on_workers == [name == "logistics"]


def test_dask_address_from_the_environment(cluster, generated, monkeypatch):
    monkeypatch.setenv("EVOLT_DASK", cluster)
    assert _learn(generated) == _learn(generated, "--jobs", "1", "--dask", "")


def test_dask_workers_read_the_files_themselves(cluster, generated):
    """What travels is names and offsets: the tasks' arguments hold no log text."""
    import pickle

    from evolt_cli.tasks.learn import LearnOptions
    from evolt_cli.run.pool import plan_shares
    from evolt_cli.run.shares import ShareJob

    shares = plan_shares(generated[:2], 2)
    assert shares is not None and len(shares) == 2
    job = ShareJob(shares[1], 1, (generated[3],), True, LearnOptions(), ())
    sent = pickle.dumps(job)
    assert len(sent) < 2000 and b"state_spec" not in sent


def test_dask_without_distributed_is_exit_2_with_the_install_hint(generated, monkeypatch):
    real = builtins.__import__

    def no_distributed(name, *args, **kwargs):
        if name == "distributed" or name.startswith("distributed."):
            raise ImportError(name)
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_distributed)
    result = CliRunner().invoke(main, ["learn", *generated, "-q", "--dask", "tcp://127.0.0.1:1"])
    assert result.exit_code == 2
    assert "pip install 'evolt[dask]'" in result.output


def test_dask_runs_the_second_round_on_the_workers_that_hold_the_shares(cluster, tmp_path, monkeypatch):
    """Float noise: a later share solves other constants, so its worker is asked to fold its share again."""
    from evolt_cli.run import shares

    from test_merge import NOISY, TYPES, BK

    (tmp_path / "log.pl").write_text(NOISY)
    (tmp_path / "types.pl").write_text(TYPES)
    (tmp_path / "rel.pl").write_text(BK)
    args = [str(tmp_path / "log.pl"), "--no-std", "--bk", str(tmp_path / "types.pl"), "--bk", str(tmp_path / "rel.pl")]
    asked = []
    real = shares.plan_merge
    monkeypatch.setattr(shares, "plan_merge", lambda *a: asked.append(real(*a)) or asked[-1])
    for refine in ("intersect", "changed"):
        assert _learn(args, "--dask", cluster, "--refine", refine) == _learn(args, "--jobs", "1", "--refine", refine)
    assert asked and any(any(r) for plan in asked for r in plan.requests)
