"""``evolt diff``: what changed in the *meaning* of two theories.

A theory lives in git and is re-learned in CI; ``git diff`` shows bytes, this
module shows meaning.  Both files are read into the model of
:mod:`evolt_cli.theory`, so comments, layout and the order of facts, features
and candidates cannot make a difference: they are gone before the comparison
starts.  The header lines (inputs, bk, refine, tolerance) are not compared;
what they influence shows up in the facts -- but when the learning options
(refine, min-support, atol, rtol, max-steps) differ, the report says so in a
note, since a changed option explains a changed meaning.  With
``ignore_counts`` (``--ignore-counts``) the occurrence counts (``used``,
``seen``, the numbers of ``effect_support``) are not compared, so adding logs
alone is no difference.

The comparison, per action name:

* actions only in NEW are *added*, only in OLD *removed* (by name);
* for an action in both: changed parameter types; changed ``used``/``seen``
  counts (``action_observed/3``); per feature of ``relation_is``, candidates
  added and removed; candidates whose constants changed; features added to or
  removed from ``action_preserves``/``changes``/``adds``/``deletes`` (set
  differences); changed ``effect_support/4`` counts, or support that appears or
  vanishes; with conditions, the tests added to or removed from each
  ``action_when/3`` (per feature) and from ``action_requires/2``, by their text.

A candidate's identity is its head text plus the names of its constants, so
``where(travel_x(...), ['C' = 2])`` and ``where(travel_x(...), ['C' = 3])`` are
one candidate whose constant changed, not a removal and an addition.  Two
values are the same when ``|new - old| <= atol + rtol * |old|`` (the
tolerance given to :func:`diff_theories`).  When one feature holds
several candidates of the same identity (two solutions of one relation), the
ones equal within the tolerance are matched first, the rest pairwise in
sorted order; what is left over is added or removed.

The report of a :class:`TheoryDiff`, as text and as JSON, is
:mod:`evolt_cli.reports.diff`.

A candidate's bindings (the features it read, ``['F' = weight(param(1))]``)
are part of its identity: a changed binding is a candidate removed and one
added.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Iterable, Sequence

from ..syntax.printer import term_to_text
from ..syntax.terms import Term
from ..theory import ActionTheory, Candidate, Theory, candidate_text, feature_text, read_theory_file, test_text
from ..sld.constants import is_binding
from ..sld.tolerance import Tolerance


JSON_VERSION = 1
Number = int | float


# --------------------------------------------------------------------------
# The result
# --------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ConstantChange:
    name: str
    old: Number
    new: Number


@dataclass(frozen=True, slots=True)
class CandidateChange:
    """One candidate (same head and constant names) whose constants changed."""

    head: str
    old: str  # full candidate text, as in the theory file
    new: str
    constants: tuple[ConstantChange, ...]  # only those beyond the tolerance


@dataclass(frozen=True, slots=True)
class FeatureDiff:
    """How the candidates of one feature of ``relation_is`` differ."""

    feature: str
    added: tuple[str, ...] = ()
    removed: tuple[str, ...] = ()
    changed: tuple[CandidateChange, ...] = ()

    @property
    def equal(self) -> bool:
        return not (self.added or self.removed or self.changed)


@dataclass(frozen=True, slots=True)
class SetDiff:
    """Features that entered (``added``) or left (``removed``) a feature list."""

    added: tuple[str, ...] = ()
    removed: tuple[str, ...] = ()

    @property
    def equal(self) -> bool:
        return not (self.added or self.removed)


@dataclass(frozen=True, slots=True)
class Change:
    """A value that differs; ``None`` on a side means absent there."""

    old: object
    new: object


@dataclass(frozen=True, slots=True)
class SupportChange:
    feature: str
    old: tuple[int, int] | None  # (changed, used), None when OLD has no effect_support
    new: tuple[int, int] | None


@dataclass(frozen=True, slots=True)
class ActionDiff:
    """Everything that differs in one action present in both theories."""

    name: str
    params: Change | None = None
    used: Change | None = None
    seen: Change | None = None
    relations: tuple[FeatureDiff, ...] = ()
    preserves: SetDiff = SetDiff()
    changes: SetDiff = SetDiff()
    adds: SetDiff = SetDiff()
    deletes: SetDiff = SetDiff()
    support: tuple[SupportChange, ...] = ()
    requires: SetDiff = SetDiff()  # tests of action_requires/2
    when: tuple[FeatureDiff, ...] = ()  # per feature: tests of action_when/3 added, removed

    @property
    def equal(self) -> bool:
        return (
            self.params is None
            and self.used is None
            and self.seen is None
            and not self.relations
            and all(s.equal for s in self.feature_lists().values())
            and not self.support
            and not self.when
        )

    def feature_lists(self) -> dict[str, SetDiff]:
        return {"preserves": self.preserves, "changes": self.changes, "adds": self.adds, "deletes": self.deletes,
                "requires": self.requires}


@dataclass(frozen=True, slots=True)
class SettingChange:
    """A learning option recorded in the headers that differs (informative only)."""

    name: str  # refine, min-support, atol, rtol, max-steps
    old: object
    new: object


@dataclass(frozen=True, slots=True)
class TheoryDiff:
    """The semantic difference between two theories."""

    actions_added: tuple[str, ...] = ()
    actions_removed: tuple[str, ...] = ()
    actions: tuple[ActionDiff, ...] = ()  # only actions that differ
    tolerance: Tolerance = field(default_factory=Tolerance)
    old: str = "old"
    new: str = "new"
    settings: tuple[SettingChange, ...] = ()  # header options that differ; never part of ``equal``
    ignore_counts: bool = False

    @property
    def equal(self) -> bool:
        return not (self.actions_added or self.actions_removed or self.actions)


# --------------------------------------------------------------------------
# Comparing
# --------------------------------------------------------------------------


def _numbers(candidate: Candidate) -> list[tuple[str, Number]]:
    """The theory constants; bindings (feature ids, docs/background-knowledge.md#bindings-which-feature-a-relation-read) are part of the identity instead."""
    return sorted((n, v) for n, v in candidate.constants if not is_binding(v))


def _identity(candidate: Candidate) -> tuple[str, tuple[str, ...], tuple[tuple[str, str], ...]]:
    bindings = tuple(sorted((n, feature_text(v)) for n, v in candidate.constants if is_binding(v)))
    return term_to_text(candidate.head, 999), tuple(name for name, _ in _numbers(candidate)), bindings


def _values(candidate: Candidate) -> tuple[Number, ...]:
    return tuple(value for _, value in _numbers(candidate))


def _same_constants(old: Candidate, new: Candidate, tol: Tolerance) -> bool:
    return all(tol.eq(n, o) for o, n in zip(_values(old), _values(new)))


def _constant_changes(old: Candidate, new: Candidate, tol: Tolerance) -> tuple[ConstantChange, ...]:
    olds, news = dict(_numbers(old)), dict(_numbers(new))
    return tuple(
        ConstantChange(name, olds[name], news[name]) for name in sorted(olds) if not tol.eq(news[name], olds[name])
    )


def _match_group(
    old: list[Candidate], new: list[Candidate], tol: Tolerance
) -> tuple[list[Candidate], list[Candidate], list[CandidateChange]]:
    """Pair candidates of one identity: equal first, then changed, rest added/removed."""
    old = sorted(old, key=_values)
    new = sorted(new, key=_values)
    for o in list(old):
        match = next((n for n in new if _same_constants(o, n, tol)), None)
        if match is not None:
            old.remove(o)
            new.remove(match)
    changed = [
        CandidateChange(term_to_text(o.head, 999), candidate_text(o), candidate_text(n), _constant_changes(o, n, tol))
        for o, n in zip(old, new)
    ]
    paired = len(changed)
    return old[paired:], new[paired:], changed


def _group(candidates: Iterable[Candidate]) -> dict[tuple[str, tuple[str, ...]], list[Candidate]]:
    groups: dict[tuple[str, tuple[str, ...]], list[Candidate]] = {}
    for c in candidates:
        groups.setdefault(_identity(c), []).append(c)
    return groups


def diff_candidates(
    feature: str, old: Sequence[Candidate], new: Sequence[Candidate], tol: Tolerance
) -> FeatureDiff:
    """How the candidates of one feature differ."""
    old_groups, new_groups = _group(old), _group(new)
    added: list[str] = []
    removed: list[str] = []
    changed: list[CandidateChange] = []
    for key in sorted(old_groups.keys() | new_groups.keys()):
        gone, came, moved = _match_group(old_groups.get(key, []), new_groups.get(key, []), tol)
        removed.extend(map(candidate_text, gone))
        added.extend(map(candidate_text, came))
        changed.extend(moved)
    return FeatureDiff(feature, tuple(sorted(added)), tuple(sorted(removed)), tuple(sorted(changed, key=lambda c: c.old)))


def _relations(old: ActionTheory, new: ActionTheory, tol: Tolerance) -> tuple[FeatureDiff, ...]:
    olds = {feature_text(f): cands for f, cands in old.relations}
    news = {feature_text(f): cands for f, cands in new.relations}
    diffs = (diff_candidates(f, olds.get(f, ()), news.get(f, ()), tol) for f in sorted(olds.keys() | news.keys()))
    return tuple(d for d in diffs if not d.equal)


def _set_diff(old: Iterable[Term], new: Iterable[Term]) -> SetDiff:
    olds, news = set(map(feature_text, old)), set(map(feature_text, new))
    return SetDiff(tuple(sorted(news - olds)), tuple(sorted(olds - news)))


def _support(old: ActionTheory, new: ActionTheory, ignore_counts: bool = False) -> tuple[SupportChange, ...]:
    olds = {feature_text(f): (c, u) for f, c, u in old.support}
    news = {feature_text(f): (c, u) for f, c, u in new.support}
    differ = (lambda a, b: (a is None) != (b is None)) if ignore_counts else (lambda a, b: a != b)
    return tuple(
        SupportChange(f, olds.get(f), news.get(f))
        for f in sorted(olds.keys() | news.keys())
        if differ(olds.get(f), news.get(f))
    )


def _change(old: object, new: object) -> Change | None:
    return None if old == new else Change(old, new)


def diff_actions(
    old: ActionTheory, new: ActionTheory, tol: Tolerance = Tolerance(), ignore_counts: bool = False
) -> ActionDiff:
    """Everything that differs between two theories of the same action.

    ``ignore_counts``: ``used``/``seen`` and the numbers of ``effect_support``
    are not compared (only whether a feature has support at all), so adding
    logs alone is no difference.
    """
    return ActionDiff(
        name=new.name,
        params=_change(tuple(old.params), tuple(new.params)),
        used=None if ignore_counts else _change(old.used, new.used),
        seen=None if ignore_counts else _change(old.seen, new.seen),
        relations=_relations(old, new, tol),
        preserves=_set_diff(old.preserves, new.preserves),
        changes=_set_diff(old.changes, new.changes),
        adds=_set_diff(old.adds, new.adds),
        deletes=_set_diff(old.deletes, new.deletes),
        support=_support(old, new, ignore_counts),
        requires=_test_diff(old.requires, new.requires),
        when=_when(old, new),
    )


def _test_diff(old: Iterable[Term], new: Iterable[Term]) -> SetDiff:
    olds, news = set(map(test_text, old)), set(map(test_text, new))
    return SetDiff(tuple(sorted(news - olds)), tuple(sorted(olds - news)))


def _when(old: ActionTheory, new: ActionTheory) -> tuple[FeatureDiff, ...]:
    """Per feature of ``action_when``: tests added and removed (a new or gone fact: all of them)."""
    olds = {feature_text(f): tests for f, tests in old.when}
    news = {feature_text(f): tests for f, tests in new.when}
    out = []
    for feature in sorted(set(olds) | set(news)):
        d = _test_diff(olds.get(feature, ()), news.get(feature, ()))
        if not d.equal:
            out.append(FeatureDiff(feature, d.added, d.removed))
    return tuple(out)


_SETTINGS = (("refine", "refine"), ("min-support", "min_support"), ("atol", "atol"), ("rtol", "rtol"),
             ("max-steps", "max_steps"), ("max-tests", "max_tests"),
             ("precondition-degree", "precondition_degree"), ("lift", "lift"))


def settings_changes(old: Theory, new: Theory) -> tuple[SettingChange, ...]:
    """The learning options of the two headers that differ (absent ones are skipped)."""
    out = []
    for label, attr in _SETTINGS:
        a, b = getattr(old, attr, None), getattr(new, attr, None)
        if a is not None and b is not None and a != b:
            out.append(SettingChange(label, a, b))
    return tuple(out)


def diff_theories(
    old: Theory,
    new: Theory,
    tol: Tolerance = Tolerance(),
    old_label: str = "old",
    new_label: str = "new",
    ignore_counts: bool = False,
) -> TheoryDiff:
    """The semantic difference between ``old`` and ``new`` (module docs)."""
    olds = {a.name: a for a in old.actions}
    news = {a.name: a for a in new.actions}
    common = sorted(olds.keys() & news.keys())
    diffs = (diff_actions(olds[name], news[name], tol, ignore_counts) for name in common)
    return TheoryDiff(
        actions_added=tuple(sorted(news.keys() - olds.keys())),
        actions_removed=tuple(sorted(olds.keys() - news.keys())),
        actions=tuple(d for d in diffs if not d.equal),
        tolerance=tol,
        old=old_label,
        new=new_label,
        settings=settings_changes(old, new),
        ignore_counts=ignore_counts,
    )


def diff_files(
    old_path: str | os.PathLike[str],
    new_path: str | os.PathLike[str],
    tol: Tolerance = Tolerance(),
    ignore_counts: bool = False,
) -> TheoryDiff:
    """Read two theory files (Prolog or JSON) and compare them; read errors propagate."""
    old = read_theory_file(old_path)
    new = read_theory_file(new_path)
    return diff_theories(old, new, tol, str(old_path), str(new_path), ignore_counts)
