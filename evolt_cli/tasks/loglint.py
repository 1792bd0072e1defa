"""Warnings about a log that reads without an error but cannot mean what it says.

Used by ``evolt check`` (:func:`~evolt_cli.tasks.check.lint`):

* **no snapshot at all** (an empty states file): every action is skipped;
* **actions in an episode without snapshots** while the states have some --
  typically an actions file without the ``episode(Id).`` markers of its
  states file: an action is paired only with snapshots of its own episode,
  so all of them are skipped ("no pre-state");
* **a feature name seen in very few snapshots and close to a frequent one**
  (``tmep`` once, ``temp`` everywhere else): a typo makes ``temp`` absent
  from that snapshot and ``tmep`` appear, which changes the theory.  A name
  is suspect when it occurs in at most a twentieth of the snapshots (at
  least one) and a name at most two edits away (:func:`difflib` similarity
  0.75 or more) occurs in at least four times as many and in half of them.
  ``evolt learn`` gives this warning too (:func:`typo_warnings`, from the
  census its reading gathered).
"""

from __future__ import annotations

import difflib
from ..errors import EvoltError
from ..logs.census import NameCensus, census_of
from ..logs.read import Log
from ..logs.records import DEFAULT_EPISODE


class LogWarning(EvoltError):
    """A log that reads, but that learning cannot use as written."""

    kind = "warning"


def lint_log(log: Log) -> list[EvoltError]:
    """Every warning of this module, in the order of the module docs."""
    return lint_snapshots(log) + lint_episodes(log) + lint_feature_names(log)


def lint_snapshots(log: Log) -> list[EvoltError]:
    if log.actions and not any(log.snapshots.values()):
        return [LogWarning(
            f"the logs hold no state snapshot: none of the {len(log.actions)} actions can be used",
            log.actions[0].pos,
            hint="give the states file too (state_spec/2 or state/2 facts); is it empty?",
        )]
    return []


def _episode_name(episode: str) -> str:
    return "no episode (no episode/1 marker before them)" if episode == DEFAULT_EPISODE else f"episode {episode}"


def lint_episodes(log: Log) -> list[EvoltError]:
    with_states = sorted(e for e, snaps in log.snapshots.items() if snaps)
    if not with_states:
        return []
    by_episode: dict[str, list] = {}
    for action in log.actions:
        if not log.snapshots.get(action.episode):
            by_episode.setdefault(action.episode, []).append(action)
    out: list[EvoltError] = []
    shown = ", ".join(with_states[:5]) + (", ..." if len(with_states) > 5 else "")
    for episode, actions in sorted(by_episode.items()):
        out.append(LogWarning(
            f"the {len(actions)} action(s) in {_episode_name(episode)} have no snapshot in their episode "
            f"(the states are in {shown}): every one of them is skipped",
            actions[0].pos,
            hint="an action is paired only with snapshots of its own episode: write the states' episode(Id). "
                 "markers into the actions' file too, each before that episode's actions",
        ))
    return out


def lint_feature_names(log: Log) -> list[EvoltError]:
    """The typo warnings of a log held in memory (see :func:`typo_warnings`)."""
    return typo_warnings(census_of(s for snapshots in log.snapshots.values() for s in snapshots))


def typo_warnings(census: NameCensus) -> list[EvoltError]:
    """An entry name in few snapshots and close to a frequent one (module docs), from the counts of ``census``.

    ``evolt check`` and ``evolt learn`` both give these, from a census of
    the log however it was read (:mod:`~evolt_cli.logs.census`).
    """
    counts, total = census.counts, census.total
    rare_limit = max(1, total // 20)
    frequent = [n for n, c in counts.items() if c * 2 >= total]
    out: list[EvoltError] = []
    for name, count in sorted(counts.items()):
        if count > rare_limit:
            continue
        close = [m for m in difflib.get_close_matches(name, frequent, n=3, cutoff=0.75)
                 if m != name and counts[m] >= 4 * count]
        if not close:
            continue
        meant = close[0]
        out.append(LogWarning(
            f"entry name {name} occurs in {count} of {total} snapshots, {meant} in {counts[meant]}: a typo for "
            f"{meant}? As written, {meant} is absent there and {name} appears, which changes the theory",
            census.first.get(name),
            hint=f"if it is {meant}, correct the entry; if not, ignore this warning",
        ))
    return out
