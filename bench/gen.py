"""Deterministic synthetic robot logs for the EVOLT benchmark (issue 6).

``python bench/gen.py --snapshots N --out DIR [--episodes E] [--seed S]``
writes three files in the SPEC 2 format:

``DIR/states.pl``
    ``N`` state snapshots (``state_spec/2`` facts), one per line, about 150
    bytes each, split over ``E`` episodes (``episode(eK).`` markers).  Inside
    an episode the snapshots are at the odd times ``1, 3, 5, ...``.
``DIR/actions.pl``
    the commands, one ``action/3`` fact per line, each at an even time between
    two snapshots, with the same episode markers (SPEC 2.4: markers do not
    carry over from one file to the next).  By default an action is issued in
    every second gap (``--action-every 2``), the gaps in between are idle
    (the robot waits, the snapshot repeats), so ``N`` snapshots give about
    ``N / 2`` actions: 100 000 snapshots, 50 000 actions, as issue 6 asks.
``DIR/bk.pl``
    ``key(obj_pos, 1).`` and a ``travel_x/3`` that knows the heading, which
    replaces the orientation-blind one of ``bk/std.pl`` (SPEC 5.1, 8).

The simulated world (values consistent with ``bk/std.pl``, SPEC 9):

* ``r_pos [X, Y]:pos`` -- ``X`` printed with two decimals (``-12.50``), so
  float and negative number parsing is exercised; ``Y`` an integer.
* ``r_orient A:angle`` -- 0 or 180.
* ``obj_num K:num`` -- the number of objects lying on the floor (not held).
* ``obj_grab G:obj`` -- ``none`` or the held object.
* ``obj_pos [oI]:obj, [X,Y]:pos`` -- one keyed entry per object (integer
  grid positions, written without a space); objects never move.

The four actions:

* ``move_forward(D:dist)`` -- ``D`` in 0.25 .. 2.50 (two decimals); ``X``
  grows by ``2 * D`` when heading 0, shrinks by ``2 * D`` when heading 180.
* ``turn(180:angle)`` -- ``A := (A + 180) mod 360``.
* ``grab(O:obj)`` -- only when holding nothing: ``obj_grab`` from ``none`` to
  ``O``, ``obj_num`` decremented.
* ``drop(O:obj)`` -- only when holding ``O``: back to ``none``, ``obj_num``
  incremented.

Determinism: every episode has its own ``random.Random`` seeded from
``(seed, episode number)`` and only ``Random.random()`` is used (the one
method whose sequence Python promises to keep), positions are kept as integer
hundredths, and nothing depends on the clock.  Output is streamed in blocks, so
a million snapshots need no more memory than ten.
"""

from __future__ import annotations

import argparse
import random
import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Iterator, Sequence, TextIO

X_LIMIT_CENTS = 5000          # the robot stays within -50.00 .. 50.00
MOVE_CENTS = tuple(range(25, 251, 25))   # move_forward distances 0.25 .. 2.50
SPEED = 2                     # the travel_x constant C the learner must find
TURN = 180
BLOCK = 2000                  # lines buffered before one write

BK_TEXT = """\
% Background knowledge for the synthetic benchmark logs (bench/gen.py).
% obj_pos is keyed by its first component, the object.
key(obj_pos, 1).

% A heading-aware travel_x: replaces the one of bk/std.pl.
travel_x([X1, Y]:pos, D:dist, [X2, Y]:pos) :-
    orientation_we(Z),
    X2 =:= X1 + Z * C * D.

orientation_we(1) :- pre(r_orient, 0).
orientation_we(-1) :- pre(r_orient, 180).
"""


@dataclass(frozen=True)
class GenConfig:
    """What to generate: the only inputs of the generator."""

    snapshots: int
    episodes: int = 4
    seed: int = 1
    action_every: int = 2
    objects: int = 2


@dataclass(frozen=True)
class Robot:
    """One snapshot of the simulated world (positions in integer hundredths)."""

    x_cents: int
    y: int
    angle: int
    grab: str
    objects: tuple[tuple[str, int, int], ...]   # (name, x, y) on the grid

    @property
    def on_floor(self) -> int:
        return len(self.objects) - (self.grab != "none")


@dataclass(frozen=True)
class Action:
    name: str
    param: str            # the typed parameter as written, e.g. "1.25:dist"


@dataclass(frozen=True)
class Summary:
    """What :func:`generate` wrote."""

    snapshots: int
    actions: int
    episodes: int
    states_bytes: int
    actions_bytes: int


# ---------------------------------------------------------------- randomness

def pick(rng: random.Random, n: int) -> int:
    """A uniform integer in ``0 .. n-1`` from ``Random.random()`` alone."""
    return min(int(rng.random() * n), n - 1)


def episode_rng(seed: int, episode: int) -> random.Random:
    return random.Random(seed * 1_000_003 + episode)


# ---------------------------------------------------------------- the world

def initial_robot(rng: random.Random, n_objects: int) -> Robot:
    objects = tuple(
        (f"o{i + 1}", pick(rng, 101) - 50, pick(rng, 21) - 10)
        for i in range(n_objects)
    )
    return Robot(
        x_cents=(pick(rng, 41) - 20) * 25,
        y=pick(rng, 21) - 10,
        angle=TURN * pick(rng, 2),
        grab="none",
        objects=objects,
    )


def move_delta(robot: Robot, d_cents: int) -> int:
    """Change of ``x`` (hundredths) for ``move_forward(d)``."""
    return SPEED * d_cents * (1 if robot.angle == 0 else -1)


def choose_action(rng: random.Random, robot: Robot) -> Action:
    """The robot's policy: mostly move, sometimes turn, grab or drop."""
    roll = rng.random()
    if roll < 0.55:
        d = MOVE_CENTS[pick(rng, len(MOVE_CENTS))]
        if abs(robot.x_cents + move_delta(robot, d)) <= X_LIMIT_CENTS:
            return Action("move_forward", f"{cents(d)}:dist")
        return Action("turn", f"{TURN}:angle")
    if roll < 0.75:
        return Action("turn", f"{TURN}:angle")
    if robot.grab == "none":
        name = robot.objects[pick(rng, len(robot.objects))][0]
        return Action("grab", f"{name}:obj")
    return Action("drop", f"{robot.grab}:obj")


def apply_action(robot: Robot, action: Action) -> Robot:
    """The simulated physics: the post-state of ``action`` in ``robot``."""
    value = action.param.split(":")[0]
    if action.name == "move_forward":
        d_cents = round(float(value) * 100)
        return replace(robot, x_cents=robot.x_cents + move_delta(robot, d_cents))
    if action.name == "turn":
        return replace(robot, angle=(robot.angle + int(value)) % 360)
    if action.name == "grab":
        return replace(robot, grab=value)
    if action.name == "drop":
        return replace(robot, grab="none")
    raise ValueError(f"unknown action {action.name}")


# ---------------------------------------------------------------- text

def cents(value: int) -> str:
    """Hundredths as a fixed two-decimal literal: ``-1250`` -> ``-12.50``."""
    sign = "-" if value < 0 else ""
    whole, frac = divmod(abs(value), 100)
    return f"{sign}{whole}.{frac:02d}"


def objects_text(robot: Robot) -> str:
    return "".join(
        f", [obj_pos, [{name}]:obj, [{x},{y}]:pos]"
        for name, x, y in robot.objects
    )


def state_line(t: int, robot: Robot, objects: str) -> str:
    return (
        f"state_spec({t}, [[r_pos, [{cents(robot.x_cents)}, {robot.y}]:pos], "
        f"[r_orient, {robot.angle}:angle], [obj_num, {robot.on_floor}:num], "
        f"[obj_grab, {robot.grab}:obj]{objects}]).\n"
    )


def action_line(t: int, action: Action) -> str:
    return f"action({action.name}, {t}, [{action.param}]).\n"


# ---------------------------------------------------------------- episodes

def episode_sizes(snapshots: int, episodes: int) -> list[int]:
    """Snapshots per episode: as even as possible, each episode at least 2."""
    episodes = max(1, min(episodes, snapshots // 2)) if snapshots >= 2 else 1
    base, extra = divmod(snapshots, episodes)
    return [base + (i < extra) for i in range(episodes)]


def episode_lines(cfg: GenConfig, index: int, size: int) -> Iterator[tuple[str | None, str | None]]:
    """``(state line, action line)`` pairs of one episode, in time order.

    Either element may be ``None``; the states and actions go to two files.
    """
    rng = episode_rng(cfg.seed, index)
    robot = initial_robot(rng, cfg.objects)
    objects = objects_text(robot)       # objects never move: format once
    for i in range(size):
        yield state_line(2 * i + 1, robot, objects), None
        if i + 1 < size and i % cfg.action_every == 0:
            action = choose_action(rng, robot)
            robot = apply_action(robot, action)
            yield None, action_line(2 * i + 2, action)


def header(kind: str, cfg: GenConfig) -> str:
    return (
        f"% EVOLT benchmark {kind}: bench/gen.py --snapshots {cfg.snapshots} "
        f"--episodes {cfg.episodes} --seed {cfg.seed} "
        f"--action-every {cfg.action_every} --objects {cfg.objects}\n"
    )


class BlockWriter:
    """Collects lines and writes them in blocks (streaming, bounded memory)."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.lines: list[str] = []
        self.count = 0

    def add(self, line: str, counted: bool = True) -> None:
        self.lines.append(line)
        self.count += counted
        if len(self.lines) >= BLOCK:
            self.flush()

    def flush(self) -> None:
        self.stream.write("".join(self.lines))
        self.lines.clear()


def write_logs(cfg: GenConfig, states: TextIO, actions: TextIO) -> tuple[int, int, int]:
    """Stream both logs; returns (snapshots, actions, episodes) written."""
    s_out, a_out = BlockWriter(states), BlockWriter(actions)
    s_out.add(header("states", cfg), counted=False)
    a_out.add(header("actions", cfg), counted=False)
    sizes = episode_sizes(cfg.snapshots, cfg.episodes)
    for index, size in enumerate(sizes, start=1):
        marker = f"episode(e{index}).\n"
        s_out.add(marker, counted=False)
        a_out.add(marker, counted=False)
        for s_line, a_line in episode_lines(cfg, index, size):
            if s_line is not None:
                s_out.add(s_line)
            if a_line is not None:
                a_out.add(a_line)
    s_out.flush()
    a_out.flush()
    return s_out.count, a_out.count, len(sizes)


def generate(cfg: GenConfig, out_dir: Path) -> Summary:
    """Write ``states.pl``, ``actions.pl`` and ``bk.pl`` into ``out_dir``."""
    if cfg.snapshots < 1 or cfg.episodes < 1 or cfg.action_every < 1 or cfg.objects < 1:
        raise ValueError("snapshots, episodes, action-every and objects must be >= 1")
    out_dir.mkdir(parents=True, exist_ok=True)
    states_path, actions_path = out_dir / "states.pl", out_dir / "actions.pl"
    with open(states_path, "w", encoding="utf-8", newline="\n") as states, \
            open(actions_path, "w", encoding="utf-8", newline="\n") as actions:
        n_states, n_actions, n_episodes = write_logs(cfg, states, actions)
    (out_dir / "bk.pl").write_text(BK_TEXT, encoding="utf-8", newline="\n")
    return Summary(
        snapshots=n_states,
        actions=n_actions,
        episodes=n_episodes,
        states_bytes=states_path.stat().st_size,
        actions_bytes=actions_path.stat().st_size,
    )


# ---------------------------------------------------------------- CLI

def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bench/gen.py",
        description="Write deterministic synthetic robot logs (states.pl, "
                    "actions.pl, bk.pl) for the EVOLT benchmark.",
    )
    parser.add_argument("--snapshots", type=int, required=True,
                        help="number of state snapshots (state_spec facts)")
    parser.add_argument("--out", type=Path, required=True, help="output directory")
    parser.add_argument("--episodes", type=int, default=GenConfig.episodes,
                        help="number of episodes (default %(default)s)")
    parser.add_argument("--seed", type=int, default=GenConfig.seed,
                        help="random seed (default %(default)s)")
    parser.add_argument("--action-every", type=int, default=GenConfig.action_every,
                        help="an action in every K-th gap between snapshots "
                             "(default %(default)s: about N/2 actions)")
    parser.add_argument("--objects", type=int, default=GenConfig.objects,
                        help="number of keyed objects (default %(default)s)")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    cfg = GenConfig(args.snapshots, args.episodes, args.seed, args.action_every, args.objects)
    try:
        summary = generate(cfg, args.out)
    except ValueError as exc:
        print(f"bench/gen.py: error: {exc}", file=sys.stderr)
        return 2
    print(
        f"{summary.snapshots} snapshots, {summary.actions} actions, "
        f"{summary.episodes} episodes; states.pl {summary.states_bytes} bytes "
        f"({summary.states_bytes / max(summary.snapshots, 1):.0f} B/snapshot), "
        f"actions.pl {summary.actions_bytes} bytes -> {args.out}",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())


def noisy_support_log(occurrences: int, path: Path, seed: int = 1) -> Path:
    """A log for ``--refine changed --min-support P < 1`` (issue 10, item 9).

    One action ``go(D)`` moves ``x`` by ``2 * D`` plus noise of up to 0.001,
    far beyond the tolerance: every occurrence solves constants of its own,
    the worst case for the support pool.  Deterministic, like the rest.
    """
    rng = random.Random(seed)
    x = 0.0
    lines = []
    for i in range(occurrences):
        d = round(rng.uniform(0.5, 2.5), 2)
        lines.append(f"state_spec({2 * i + 1}, [[x, {x!r}:num]]).")
        lines.append(f"action(go, {2 * i + 2}, [{d}:num]).")
        x = x + 2 * d + rng.uniform(-0.001, 0.001)
    lines.append(f"state_spec({2 * occurrences + 1}, [[x, {x!r}:num]]).")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path
