"""Faults around a run: a closed stderr, a killed parent, a killed worker (issue 25, items 4 and 5).

Each test runs ``evolt`` as a real process (``python -m evolt_cli``), since
what is tested -- pipes, signals, forked workers -- does not exist in click's
test runner.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from golden import ROOT

EVOLT = [sys.executable, "-m", "evolt_cli"]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def _warning_log(tmp_path: Path) -> list[str]:
    """A log whose learning warns (pos changes in one of two occurrences)."""
    (tmp_path / "s.pl").write_text("state(0, [pos-1:num]).\nstate(1, [pos-2:num]).\nstate(2, [pos-2:num]).\n")
    (tmp_path / "a.pl").write_text("action(inc, 0, []).\naction(inc, 1, []).\n")
    return ["learn", "s.pl", "a.pl"]


def _closed_pipe() -> int:
    """The writing end of a pipe whose reader is gone (``| head`` that has exited)."""
    read, write = os.pipe()
    os.close(read)
    return write


def test_a_closed_stderr_does_not_cost_the_theory(tmp_path):
    """``learn -o theory.pl 2>&1 | head -2``: the warning hits the closed pipe, the theory is still written."""
    args = _warning_log(tmp_path)
    warned = subprocess.run(EVOLT + args, cwd=tmp_path, env=ENV, capture_output=True, text=True)
    assert "warning: action inc: pos changed in 1 of 2" in warned.stderr
    pipe = _closed_pipe()
    try:
        done = subprocess.run(EVOLT + args + ["-o", "theory.pl"], cwd=tmp_path, env=ENV, stdout=pipe, stderr=pipe)
    finally:
        os.close(pipe)
    assert done.returncode == 0
    assert (tmp_path / "theory.pl").read_text() == warned.stdout


def test_a_closed_stderr_keeps_the_exit_code_of_an_error(tmp_path):
    (tmp_path / "s.pl").write_text("state(0, [pos = 1]).\n")
    pipe = _closed_pipe()
    try:
        done = subprocess.run(EVOLT + ["check", "s.pl"], cwd=tmp_path, env=ENV, stdout=pipe, stderr=pipe)
    finally:
        os.close(pipe)
    assert done.returncode == 2


# -- --jobs workers and their parent -------------------------------------------------------


@pytest.fixture
def slow_log(tmp_path):
    """Two episodes whose every proof takes thousands of steps: a --jobs 2 run lasts seconds."""
    states, actions = [], []
    for e in range(2):
        states.append(f"episode(e{e}).")
        actions.append(f"episode(e{e}).")
        for t in range(300):
            states.append(f"state({2 * t}, [x-{t}:num]).")
            actions.append(f"action(step, {2 * t + 1}, []).")
        states.append("state(600, [x-300:num]).")
    (tmp_path / "states.pl").write_text("\n".join(states) + "\n")
    (tmp_path / "actions.pl").write_text("\n".join(actions) + "\n")
    (tmp_path / "bk.pl").write_text(
        "spin(0).\nspin(N) :- N > 0, M is N - 1, spin(M).\nslow_step(X:num, Y:num) :- spin(3000), Y =:= X + 1.\n"
    )
    return tmp_path


def _children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry))
    return out


def _running(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


MERGED, SEQUENTIAL = (), ("--refine", "changed", "--min-support", "0.5")  # run_rounds; run_parallel (P < 1)


def _start_jobs(slow_log, extra: tuple[str, ...] = MERGED) -> tuple[subprocess.Popen, list[int]]:
    proc = subprocess.Popen(
        EVOLT + ["learn", "states.pl", "actions.pl", "--bk", "bk.pl", "--jobs", "2", "-q", "-o", "theory.pl", *extra],
        cwd=slow_log, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 60
    workers: list[int] = []
    while time.monotonic() < deadline and len(workers) < 2:
        assert proc.poll() is None, proc.communicate()
        workers = _children(proc.pid)
        time.sleep(0.02)
    assert len(workers) == 2, "the workers never started"
    time.sleep(0.3)  # at work
    assert proc.poll() is None, "the run ended before it could be killed: make the log slower"
    return proc, workers


def _pipes_close_within(proc: subprocess.Popen, seconds: float) -> tuple[bytes, bytes]:
    try:
        return proc.communicate(timeout=seconds)  # reads both pipes to their end
    except subprocess.TimeoutExpired:
        proc.kill()
        raise AssertionError(f"the caller's pipes were still open {seconds} s after the kill") from None


def _kill_all(pids) -> None:
    """Leave no process of a test behind, whatever it asserted."""
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc to find the workers")
@pytest.mark.parametrize("sig, extra", [(signal.SIGKILL, MERGED), (signal.SIGTERM, MERGED), (signal.SIGKILL, SEQUENTIAL)])
def test_workers_die_with_their_parent(slow_log, sig, extra):
    proc, workers = _start_jobs(slow_log, extra)
    try:
        os.kill(proc.pid, sig)
        _pipes_close_within(proc, 5)
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and any(map(_running, workers)):
            time.sleep(0.05)
        assert not [w for w in workers if _running(w)], "a worker outlived its parent"
        assert not (slow_log / "theory.pl").exists()
    finally:
        _kill_all([proc.pid, *workers])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc to find the workers")
@pytest.mark.parametrize("extra", [MERGED, SEQUENTIAL])
def test_a_killed_worker_is_named(slow_log, extra):
    proc, workers = _start_jobs(slow_log, extra)
    try:
        os.kill(workers[0], signal.SIGKILL)
        _, err = _pipes_close_within(proc, 30)
        text = err.decode()
        assert proc.returncode == 2, text
        assert f"error: worker 1 of 2 (pid {workers[0]}) was killed by SIGKILL" in text
        assert "interrupted" not in text and "Traceback" not in text
        assert not (slow_log / "theory.pl").exists()
        assert not [w for w in workers if _running(w)]
    finally:
        _kill_all([proc.pid, *workers])


_WATCHDOG = """
import sys, time
from evolt_cli.run import lifeline, pool
lifeline.set_parent_death_signal = lambda: False  # as where prctl does not exist
def start(share):
    time.sleep(600)
pool.run_rounds(start, lambda kept: kept, lambda kept, request: None, [1, 2], lambda reports: None)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc to find the workers")
def test_without_prctl_the_pipe_watchdog_ends_the_workers(tmp_path):
    proc = subprocess.Popen([sys.executable, "-c", _WATCHDOG], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and len(workers) < 2:
            workers = _children(proc.pid)
            time.sleep(0.02)
        assert len(workers) == 2
        time.sleep(0.2)
        proc.kill()
        _pipes_close_within(proc, 5)
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and any(map(_running, workers)):
            time.sleep(0.05)
        assert not [w for w in workers if _running(w)], "the watchdog did not end the workers"
    finally:
        _kill_all([proc.pid, *workers])
