"""The grammar cache lives in the user's own cache directory, never in a shared one."""

from __future__ import annotations

import os

import pytest

from evolt_cli import resources


def test_the_cache_is_a_private_folder_under_xdg_cache_home(tmp_path, monkeypatch):
    monkeypatch.delenv("EVOLT_NO_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    path = resources.cache_file("grammar.cache")
    assert path == str(tmp_path / "evolt" / "grammar.cache")
    assert (tmp_path / "evolt").stat().st_mode & 0o777 == 0o700


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX permissions")
def test_a_folder_others_may_write_to_is_not_used(tmp_path, monkeypatch):
    monkeypatch.delenv("EVOLT_NO_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    (tmp_path / "evolt").mkdir(mode=0o700)
    os.chmod(tmp_path / "evolt", 0o777)  # as /tmp is
    assert resources.cache_file("grammar.cache") is None
    os.chmod(tmp_path / "evolt", 0o700)
    assert resources.cache_file("grammar.cache") is not None


def test_a_symlink_or_a_file_in_its_place_is_not_followed(tmp_path, monkeypatch):
    monkeypatch.delenv("EVOLT_NO_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    (tmp_path / "elsewhere").mkdir(mode=0o700)
    (tmp_path / "evolt").symlink_to(tmp_path / "elsewhere")
    assert resources.cache_file("grammar.cache") is None


def test_caching_can_be_turned_off(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv("EVOLT_NO_CACHE", "1")
    assert resources.cache_file("grammar.cache") is None
    assert not (tmp_path / "evolt").exists()


def test_a_run_without_a_cache_learns_the_same(tmp_path):
    import subprocess
    import sys

    from golden import ROOT

    def run(env):
        out = tmp_path / f"t{len(env)}.pl"
        args = [sys.executable, "-m", "evolt_cli", "learn", "data/robot/states.pl", "data/robot/actions.pl",
                "--bk", "bk/robot.pl", "-q", "-o", str(out)]  # fmt: skip
        assert subprocess.run(args, cwd=ROOT, env={**os.environ, **env}, capture_output=True).returncode == 0
        return out.read_text()

    cached = {"XDG_CACHE_HOME": str(tmp_path / "c")}
    assert run({"EVOLT_NO_CACHE": "1"}) == run(cached) == run({**cached, "PATH": os.environ.get("PATH", "")})
    assert list((tmp_path / "c" / "evolt").iterdir())
