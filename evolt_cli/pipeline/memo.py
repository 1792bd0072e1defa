"""What the fold remembers: the same work found again, by identity (:class:`Verdicts`).

The fold (:mod:`~evolt_cli.pipeline.fold`) proves every pooled hypothesis
again at every occurrence that counts for it.  Most of that work repeats:
the reader shares equal values between snapshots, and the feature map of
every snapshot of the same entries; a robot idles, turns back, walks the
same cells.  :class:`Verdicts` finds such work again by the identity of the
objects it was done on -- never by a value that merely looks the same --
and keeps those objects alive with what it remembers, so an identity is
never reused while it counts.  It runs the fold's own rules (the steps'
functions and :func:`~evolt_cli.pipeline.hypotheses.proved`), only fewer
times: ``memo=False`` folds without it, and the tests compare the two on
generated logs.
"""

from __future__ import annotations

from typing import Callable, Mapping

from ..knowledge.engine import Context
from ..sld.tolerance import Tolerance
from ..logs.read import Snapshot
from ..syntax.terms import Term
from .effects import effects
from .hypotheses import Hypothesis, Prover, proved, read_values
from .lifting import atom_positions, lift_at, lifted_ids, lifted_maps
from .occurrences import Occurrence
from .transitions import Transition, transitions

Features = Callable[[Snapshot], Mapping[Term, object]]  # a snapshot's feature map (the log's cache)
FeatureMap = Mapping[Term, object]


_NUMBERS = (int, float)
_UNSEEN = object()

VERDICT_LIMIT = 65_536
"""Verdicts remembered per fold (then forgotten at once, as the prover's memo)."""

ANALYSED_LIMIT = 16_384
"""Occurrences whose maps, effects and transitions are remembered (tens of megabytes at most)."""

ANALYSED_ENTRIES_LIMIT = 1 << 20
"""Feature entries of the lifted maps remembered, in all (then forgotten at once, with the occurrences).

A robot's map has a few features; a planning state's has hundreds, and lifting
makes a new map for nearly every occurrence (its objects are placed anew), so
16 384 occurrences of a planning log held gigabytes (issue 26)."""


class Verdicts:
    """What a fold has worked out before, remembered by identity (the plain path recomputes it).

    The reader shares equal values between snapshots, and the feature map of
    every snapshot with the same entries (:class:`~evolt_cli.logs.records.FeatureCache`).
    So, with everything kept alive with what is remembered (an identity is
    then never reused), two things are found again instead of worked out:

    * an occurrence whose pre- and post-state maps and whose tuple of
      parameters are the very same objects as an earlier one's (the fast
      reader shares the parameters of one text): its lifted maps (a map is
      lifted once per placement of atoms among the parameters), effects,
      transitions and context are the earlier ones,
      and so is whether any hypothesis holds on it -- a proof is a function
      of the relation, the arguments, the bound constants and the context
      (:meth:`analysed` numbers it, ``here``);
    * a hypothesis with number constants, of a relation whose reads of the
      context are fixed by its text (:func:`~evolt_cli.pipeline.hypotheses.read_set`:
      none, or ground ``pre/2``, ``post/2``, ``param/2`` goals), holds on a
      transition by its values and the values of those entries alone.

    Used only with the prover's memo on (``memo=False`` is the plain path
    the tests compare with).
    """

    def __init__(self) -> None:
        self._known: dict[tuple[int, int, int, int], tuple] = {}
        self._analysed: dict[tuple, tuple] = {}
        self._at: dict[tuple[int, int], tuple] = {}
        self._lifted: dict[tuple[int, tuple], tuple] = {}
        self._positions: dict[int, tuple] = {}  # id(params) -> (params, their atom_positions)
        self._plans: dict[int, tuple] = {}  # id(h) -> (h, its read set or None: not by values, its slot)
        self._weight = 0  # feature entries of the lifted maps held by _analysed and _lifted
        self._ids: dict[tuple, dict[Term, tuple | None]] = {}  # positions -> feature id -> its lifted ids
        self._ids_weight = 0  # entries of _ids, in all (then forgotten at once)

    def analysed(self, occ: Occurrence, features: Features, lift: bool, tol: Tolerance) -> tuple:
        """``(pre, post, plain pre, plain post, effects, transitions, by slot, pre features, here, context)``."""
        plain_pre, plain_post = features(occ.pre), features(occ.post)
        params = occ.action.params  # the fast reader shares the tuple of one parameters text
        key = (id(plain_pre), id(plain_post), id(params))
        found = self._analysed.get(key)
        if found is None:
            if len(self._analysed) >= ANALYSED_LIMIT or self._weight >= ANALYSED_ENTRIES_LIMIT:
                self._analysed.clear()
                self._at.clear()
                self._lifted.clear()
                self._weight = 0
            pre, post, _, _ = lifted_maps(plain_pre, plain_post, params, lift, self._lift)
            eff = effects(pre, post, tol)
            trans = transitions(eff, pre, post, params)
            by_slot = {(t.feature, t.param): t for t in trans}
            ctx = Context(plain_pre, plain_post, params)  # it keeps the parameters alive with their id
            found = (pre, post, plain_pre, plain_post, eff, trans, by_slot, frozenset(pre), len(self._analysed), ctx)
            self._analysed[key] = found
            self._weight += len(plain_pre) + len(plain_post)  # the plain maps and pre's features, kept alive here
        return found

    def _lift(self, plain: FeatureMap, params: tuple) -> FeatureMap:
        """:func:`~evolt_cli.pipeline.lifting.lift`, remembered: the post-state of one occurrence is usually the pre-state of the next.

        A map is lifted once per placement of atoms among the parameters
        (:func:`~evolt_cli.pipeline.lifting.atom_positions`), found once per tuple of parameters;
        every map lifted at one placement takes its lifted ids from one memo of
        :func:`~evolt_cli.pipeline.lifting.lifted_ids`, so the pre- and post-state of an
        occurrence share their keys, objects and all (effects compares them by identity).
        """
        at = self._positions.get(id(params))
        if at is None or at[0] is not params:
            if len(self._positions) >= ANALYSED_LIMIT:
                self._positions.clear()
            at = self._positions[id(params)] = (params, atom_positions(params))
        positions = at[1]
        if not positions:
            return plain
        key = (id(plain), positions)
        found = self._lifted.get(key)
        if found is None:
            if self._ids_weight >= ANALYSED_ENTRIES_LIMIT:
                self._ids.clear()
                self._ids_weight = 0
            ids = self._ids.get(positions)
            if ids is None:
                ids = self._ids[positions] = {}
            before = len(ids)

            def ids_of(feature: Term) -> tuple[Term, ...] | None:
                got = ids.get(feature, _UNSEEN)
                if got is _UNSEEN:
                    got = ids[feature] = lifted_ids(feature, positions)
                return got  # type: ignore[return-value]

            found = self._lifted[key] = (lift_at(plain, positions, ids_of), plain)
            self._weight += len(plain)
            self._ids_weight += len(ids) - before
        return found[0]

    def proved(self, h: Hypothesis, by_slot: Mapping[tuple[Term, int], Transition], ctx: Context,
               prover: Prover, here: int | None = None) -> bool:
        """:func:`~evolt_cli.pipeline.hypotheses.proved`, remembered (``here``: the number :meth:`analysed` gave)."""
        hid = id(h)
        at = self._at
        if here is not None:
            known = at.get((hid, here))
            if known is not None:
                return known[0]
        plan = self._plans.get(hid)
        if plan is None or plan[0] is not h:
            if len(self._plans) >= VERDICT_LIMIT:
                self._plans.clear()
            reads = prover.read_sets.get(h.relation)
            if reads is not None and not all(type(v) in _NUMBERS for _, v in h.constants):
                reads = None  # a term constant may be grounded in the occurrence's parameters
            plan = self._plans[hid] = (h, reads, (h.feature, h.param))
        reads = plan[1]
        if reads is None:
            verdict = proved(h, by_slot, ctx, prover)
        else:
            t = by_slot.get(plan[2])
            if t is None:
                return False
            if reads:
                seen = read_values(reads, ctx)
                key: tuple = (hid, id(t.before), id(t.value), id(t.after), *[id(v) for v in seen])
            else:
                seen, key = (), (hid, id(t.before), id(t.value), id(t.after))
            known = self._known.get(key)
            if known is None:
                if len(self._known) >= VERDICT_LIMIT:
                    self._known.clear()
                known = self._known[key] = (proved(h, by_slot, ctx, prover, remember=False), h, t.before, t.value,
                                            t.after, seen)
            verdict = known[0]
        if here is not None:
            if len(at) >= VERDICT_LIMIT:
                at.clear()
            at[(hid, here)] = (verdict, h)
        return verdict
