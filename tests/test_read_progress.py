"""Reading progress (issue 26): the bar has a total in bytes from the start, and is told bytes as reading goes."""

from __future__ import annotations

from pathlib import Path

from evolt_cli.knowledge.bk import load_bk
from evolt_cli.logs import fastread
from evolt_cli.logs.read import log_bytes, read_logs
from evolt_cli.tasks.learn import learn

TYPES = load_bk([], True).types


def _log(tmp_path: Path, n: int) -> list[str]:
    states = tmp_path / "states.pl"
    actions = tmp_path / "actions.pl"
    states.write_text("".join(f"state_spec({2 * t}, [[x, {t}:num]]).\n" for t in range(n)))
    actions.write_text("".join(f"action(inc, {2 * t + 1}, []).\n" for t in range(n - 1)))
    return [str(states), str(actions)]


def test_reading_tells_every_byte_in_steps(tmp_path, monkeypatch):
    monkeypatch.setattr(fastread, "PROGRESS_EVERY", 1000)
    files = _log(tmp_path, 2000)
    told: list[int] = []
    log = read_logs(files, TYPES, {}, told.append)
    assert sum(told) == log_bytes(files) == sum(Path(f).stat().st_size for f in files)
    assert len(told) > 20 and max(told) < 2000  # as reading goes, not once at the end
    assert len(log.actions) == 1999


class Recorder:
    def __init__(self) -> None:
        self.events: list[tuple] = []

    def stage(self, description: str, total: int | None) -> None:
        self.events.append(("stage", description, total))

    def advance(self, n: int) -> None:
        self.events.append(("advance", n))


def _told_in(events: list[tuple], stage: str) -> tuple[int | None, int]:
    total, told, inside = None, 0, False
    for e in events:
        if e[0] == "stage":
            inside = e[1] == stage
            if inside:
                total = e[2]
        elif inside:
            told += e[1]
    return total, told


def test_learn_shows_reading_as_a_share_of_the_bytes(tmp_path):
    files = _log(tmp_path, 300)
    bar = Recorder()
    learn(files, [], True, progress=bar)
    total, told = _told_in(bar.events, "reading logs")
    assert total == log_bytes(files) and told == total


def test_streaming_learn_counts_the_bytes_read(tmp_path):
    files = _log(tmp_path, 300)
    bar = Recorder()
    learn(files, [], True, progress=bar, stream=True)
    total, told = _told_in(bar.events, "learning (streaming)")
    assert total == log_bytes(files) and told == total
