"""Tests of the benchmark generator (bench/gen.py) and the harness CLI (bench/run.py).

The generated logs are read back with regular expressions (not with EVOLT's
parser, which these tests must not depend on) and checked for determinism,
size, line shape and consistent physics: every action's post-state is exactly
what the action should do to its pre-state, and idle gaps change nothing.
When ``swipl`` is installed it must read every clause of the files.
"""

from __future__ import annotations

import importlib.util
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
GEN_PATH = REPO / "bench" / "gen.py"
RUN_PATH = REPO / "bench" / "run.py"

NUM = r"-?\d+(?:\.\d+)?"
STATE_RE = re.compile(
    r"^state_spec\((?P<t>\d+), \[\[r_pos, \[(?P<x>-?\d+\.\d\d), (?P<y>-?\d+)\]:pos\], "
    r"\[r_orient, (?P<a>0|180):angle\], \[obj_num, (?P<k>\d+):num\], "
    r"\[obj_grab, (?P<g>none|o\d+):obj\]"
    r"(?P<objs>(?:, \[obj_pos, \[o\d+\]:obj, \[-?\d+,-?\d+\]:pos\])+)\]\)\.$"
)
OBJ_RE = re.compile(r"\[obj_pos, \[(o\d+)\]:obj, \[(-?\d+),(-?\d+)\]:pos\]")
ACTION_RE = re.compile(
    r"^action\((?P<name>move_forward|turn|grab|drop), (?P<t>\d+), "
    r"\[(?P<value>-?\d+\.\d\d|180|o\d+):(?P<type>dist|angle|obj)\]\)\.$"
)
EPISODE_RE = re.compile(r"^episode\((e\d+)\)\.$")
COMMENT_RE = re.compile(r"^% .*$")


def load_gen():
    spec = importlib.util.spec_from_file_location("bench_gen", GEN_PATH)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # dataclasses look the module up
    spec.loader.exec_module(module)
    return module


gen = load_gen()


def make(tmp_path: Path, name: str, **kwargs):
    out = tmp_path / name
    summary = gen.generate(gen.GenConfig(**kwargs), out)
    return out, summary


def read_lines(path: Path) -> list[str]:
    return path.read_text(encoding="utf-8").splitlines()


def by_episode(lines: list[str], regex: re.Pattern) -> dict[str, dict[int, re.Match]]:
    """``{episode: {time: match}}``; every line must be a comment, marker or match."""
    episodes: dict[str, dict[int, re.Match]] = {}
    current = None
    for line in lines:
        if COMMENT_RE.match(line):
            continue
        marker = EPISODE_RE.match(line)
        if marker:
            current = episodes.setdefault(marker.group(1), {})
            continue
        match = regex.match(line)
        assert match, f"unexpected line: {line!r}"
        assert current is not None, "fact before the first episode marker"
        t = int(match.group("t"))
        assert t not in current
        current[t] = match
    return episodes


def world(match: re.Match) -> dict:
    return {
        "x": round(float(match.group("x")) * 100),
        "y": int(match.group("y")),
        "a": int(match.group("a")),
        "k": int(match.group("k")),
        "g": match.group("g"),
        "objs": OBJ_RE.findall(match.group("objs")),
    }


def expected_post(pre: dict, action: re.Match) -> dict:
    name, value = action.group("name"), action.group("value")
    post = dict(pre)
    if name == "move_forward":
        assert action.group("type") == "dist"
        step = 2 * round(float(value) * 100)
        post["x"] = pre["x"] + (step if pre["a"] == 0 else -step)
    elif name == "turn":
        assert action.group("type") == "angle" and value == "180"
        post["a"] = (pre["a"] + 180) % 360
    elif name == "grab":
        assert pre["g"] == "none" and value in {o[0] for o in pre["objs"]}
        post["g"], post["k"] = value, pre["k"] - 1
    else:
        assert pre["g"] == value
        post["g"], post["k"] = "none", pre["k"] + 1
    return post


# ---------------------------------------------------------------- tests

def test_same_seed_gives_identical_bytes(tmp_path):
    a, _ = make(tmp_path, "a", snapshots=500, episodes=3, seed=7)
    b, _ = make(tmp_path, "b", snapshots=500, episodes=3, seed=7)
    for name in ("states.pl", "actions.pl", "bk.pl"):
        assert (a / name).read_bytes() == (b / name).read_bytes()


def test_other_seed_gives_other_logs(tmp_path):
    a, _ = make(tmp_path, "a", snapshots=500, seed=1)
    b, _ = make(tmp_path, "b", snapshots=500, seed=2)
    assert (a / "states.pl").read_bytes() != (b / "states.pl").read_bytes()


@pytest.mark.parametrize("snapshots, episodes, every", [(1, 1, 2), (10, 3, 2), (1001, 4, 2), (300, 2, 1)])
def test_sizes_are_as_asked(tmp_path, snapshots, episodes, every):
    out, summary = make(tmp_path, "g", snapshots=snapshots, episodes=episodes, action_every=every)
    states = by_episode(read_lines(out / "states.pl"), STATE_RE)
    actions = by_episode(read_lines(out / "actions.pl"), ACTION_RE)
    assert sum(map(len, states.values())) == snapshots == summary.snapshots
    assert sum(map(len, actions.values())) == summary.actions
    assert len(states) == summary.episodes
    assert set(actions) <= set(states)
    sizes = gen.episode_sizes(snapshots, episodes)
    assert summary.actions == sum(-(-(n - 1) // every) for n in sizes)
    assert summary.states_bytes == (out / "states.pl").stat().st_size


def test_about_half_as_many_actions_as_snapshots(tmp_path):
    _, summary = make(tmp_path, "g", snapshots=2000, episodes=4)
    assert abs(summary.actions - 1000) <= 4
    assert 130 <= summary.states_bytes / summary.snapshots <= 200


def test_times_and_physics_are_consistent(tmp_path):
    out, _ = make(tmp_path, "g", snapshots=3000, episodes=3, objects=3)
    states = by_episode(read_lines(out / "states.pl"), STATE_RE)
    actions = by_episode(read_lines(out / "actions.pl"), ACTION_RE)
    seen = set()
    for episode, snaps in states.items():
        assert sorted(snaps) == list(range(1, 2 * len(snaps), 2))
        acts = actions.get(episode, {})
        for t in range(1, 2 * len(snaps) - 1, 2):
            pre, post = world(snaps[t]), world(snaps[t + 2])
            assert pre["objs"] == post["objs"] and len(pre["objs"]) == 3
            assert pre["k"] == 3 - (pre["g"] != "none")
            assert abs(pre["x"]) <= gen.X_LIMIT_CENTS
            action = acts.get(t + 1)
            if action is None:
                assert pre == post, f"idle gap changed the world at {episode}/{t}"
            else:
                assert expected_post(pre, action) == post, f"{episode}/{t + 1}"
                seen.add((action.group("name"), pre["a"]))
    assert {("move_forward", 0), ("move_forward", 180), ("turn", 0), ("turn", 180)} <= seen
    assert {name for name, _ in seen} == {"move_forward", "turn", "grab", "drop"}


def test_bk_declares_key_and_heading_aware_travel_x(tmp_path):
    out, _ = make(tmp_path, "g", snapshots=10)
    bk = (out / "bk.pl").read_text()
    assert "key(obj_pos, 1)." in bk
    assert "travel_x([X1, Y]:pos, D:dist, [X2, Y]:pos) :-" in bk
    assert "orientation_we(-1) :- pre(r_orient, 180)." in bk


def test_gen_cli_writes_files(tmp_path):
    out = tmp_path / "cli"
    proc = subprocess.run(
        [sys.executable, str(GEN_PATH), "--snapshots", "40", "--out", str(out),
         "--episodes", "2", "--seed", "3"],
        capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "40 snapshots" in proc.stderr
    ref, _ = make(tmp_path, "ref", snapshots=40, episodes=2, seed=3)
    assert (out / "states.pl").read_bytes() == (ref / "states.pl").read_bytes()


def test_gen_cli_rejects_bad_size(tmp_path):
    proc = subprocess.run([sys.executable, str(GEN_PATH), "--snapshots", "0", "--out", str(tmp_path)],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 2 and "error" in proc.stderr


def test_run_help_works():
    proc = subprocess.run([sys.executable, str(RUN_PATH), "--help"],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    for option in ("--sizes", "--out", "--jobs", "--strict"):
        assert option in proc.stdout


@pytest.mark.skipif(shutil.which("swipl") is None, reason="swipl not installed")
def test_swipl_reads_every_clause(tmp_path):
    out, summary = make(tmp_path, "g", snapshots=200, episodes=2)
    goal = ("forall(member(F, ['{s}', '{a}', '{b}']), "
            "(open(F, read, S), repeat, read_term(S, T, []), T == end_of_file, !, close(S))), "
            "open('{s}', read, S2), "
            "findall(x, (repeat, read_term(S2, T2, []), (T2 == end_of_file -> !, fail ; "
            "T2 = state_spec(_, _))), L), length(L, N), write(N)").format(
        s=out / "states.pl", a=out / "actions.pl", b=out / "bk.pl")
    proc = subprocess.run(["swipl", "-q", "-g", goal, "-t", "halt"],
                          capture_output=True, text=True, check=False, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == str(summary.snapshots)


def test_run_smoke_reports_instead_of_crashing(tmp_path):
    """A tiny run: whatever state the CLI is in, the harness writes its results."""
    out = tmp_path / "bench"
    proc = subprocess.run(
        [sys.executable, str(RUN_PATH), "--sizes", "20", "--out", str(out),
         "--no-parse", "--no-swipl", "--timeout", "120"],
        capture_output=True, text=True, check=False, timeout=300)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads((out / "results.json").read_text())
    (result,) = doc["results"]
    assert result["snapshots"] == 20 and result["actions"] == 8
    learn = result["learn"]
    assert learn["ok"] or learn["error"]
    assert {t["name"] for t in doc["targets"]} >= {"learn s (100,000)", "learn 1M / 100k"}
    assert "EVOLT benchmark" in proc.stdout
    found = doc["variants"]  # the issue 15 rows, two rounds (--repeat's default)
    one, two = (next(r for r in found["rows"] if r["name"] == name) for name in ("--jobs 1", "--jobs 2"))
    assert found["jobs_speedup_rounds"] == pytest.approx([a / b for a, b in zip(one["runs"], two["runs"])])
    assert len(found["jobs_speedup_rounds"]) == 2
    assert found["jobs_speedup_median_round"] == pytest.approx(sum(found["jobs_speedup_rounds"]) / 2)
    assert "round by round" in proc.stdout
