"""From an action's folded state to its part of the theory (docs/refinement.md#the-steps-of-learning, the end).

``evolt learn`` folds every occurrence into an
:class:`~evolt_cli.pipeline.fold.ActionFold` per action
(:mod:`~evolt_cli.tasks.learn`); this module turns those into the
:class:`~evolt_cli.theory.Theory`:

* :func:`candidates_of` prints the surviving hypotheses as candidates with
  their BK heads (:func:`candidate_head`: the parameter slot typed as
  ``Pi:ti``, head variables named like a ``Pi`` renamed), one per printed
  text -- two hypotheses whose constants print alike are one candidate;
* with ``--conditions``, :func:`conditions_of` runs the conditions step
  for every sometimes-effect (docs/conditions.md#the-condition-of-a-sometimes-effect),
  and :func:`action_theory` adds the action's requirements and its safe
  numeric region (:func:`numeric_region`) to ``action_requires``;
* :func:`theory_of` builds every action's theory, in name order, with the
  header of the run's options, and returns the notes the conditions step
  and the region make (a sometimes-effect no conjunction separates, a
  region that fell back to the hull of fewer points).

``evolt explain`` and ``evolt report`` reuse these on their own folds.
"""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

from ..knowledge.bk import BackgroundKnowledge, Relation
from ..knowledge.types import declared_params
from ..pipeline.conditions import Condition, conditions, requirements, sometimes_absent
from ..pipeline.everywhere import everywhere_prover, explainer, facts_of
from ..pipeline.fold import ActionFold
from ..pipeline.hypotheses import Hypothesis
from ..pipeline.region import Region, action_region, metric_names
from ..pipeline.settings import LearnOptions
from ..sld.tolerance import Tolerance
from ..syntax.terms import Atom, Struct, Term, Var, variable_names
from ..theory import ActionTheory, Candidate, Theory, candidate_text, canonical_constant, feature_text


def candidate_head(relation: Relation, param: int, param_types: Sequence[str]) -> Term:
    """The relation's first head, the parameter slot replaced by ``Pi:ti``.

    For an action with parameters, a head variable named like some ``Pi`` is
    renamed (binary candidates too), to a name fresh among the head's
    variables and all the ``Pi``: appending ``_`` until it is.
    """
    head = relation.clauses[0].head
    assert isinstance(head, Struct)
    if not param_types:
        return head
    reserved = {f"P{i}" for i in range(1, len(param_types) + 1)}
    taken = variable_names(head) | reserved
    renames: dict[str, str] = {}
    for name in sorted(variable_names(head) & reserved):
        new = name + "_"
        while new in taken:
            new += "_"
        taken.add(new)
        renames[name] = new
    renamed = _rename_vars(head, renames) if renames else head
    assert isinstance(renamed, Struct)
    if param == 0:
        return renamed
    slot = Struct(":", (Var(f"P{param}"), Atom(param_types[param - 1])))
    args = list(renamed.args)
    args[1] = slot
    return Struct(head.name, tuple(args))


def _rename_vars(term: Term, renames: dict[str, str]) -> Term:
    if isinstance(term, Var):
        new = renames.get(term.name)
        return term if new is None else Var(new, term.serial)
    if isinstance(term, Struct):
        return Struct(term.name, tuple(_rename_vars(a, renames) for a in term.args))
    return term


def candidates_of(
    hyps: Iterable[Hypothesis], bk: BackgroundKnowledge, params: Sequence[str], tol: Tolerance
) -> dict[Term, list[Candidate]]:
    """Printed candidates per feature, one per printed text (docs/background-knowledge.md#theory-constants: those are one)."""
    out: dict[Term, dict[str, Candidate]] = {}
    for h in sorted(hyps, key=repr):
        head = candidate_head(bk.candidates[h.relation], h.param, params)
        shown = Candidate(head, tuple((n, canonical_constant(v, tol.atol, tol.rtol)) for n, v in h.constants))
        out.setdefault(h.feature, {}).setdefault(candidate_text(shown), Candidate(head, h.constants))
    return {f: list(c.values()) for f, c in out.items()}


def conditions_of(
    runs: Mapping[str, ActionFold], options: LearnOptions, bk: BackgroundKnowledge | None = None,
    warnings: list | None = None,
) -> dict[str, dict[Term, Condition]]:
    """The conditions step (docs/conditions.md#the-condition-of-a-sometimes-effect) for every action: its sometimes-effects' searches.

    With ``bk`` and ``--refine intersect``, a sometimes-effect whose candidates
    also hold where it had no effect needs no condition (docs/conditions.md#set-effects);
    the warnings of those proofs (a relation past the step limit, a BK error) go to ``warnings``.
    """
    if not options.conditions:
        return {}
    prover = everywhere_prover(bk, options)
    out = {}
    for name, run in runs.items():
        if run.conditions is not None:
            out[name] = conditions(
                run.conditions, run.conditions.effects, options.max_tests, options.min_support, options.tol,
                None if prover is None else explainer(run, prover),
            )
    if prover is not None and warnings is not None:
        warnings.extend(prover.engine.warnings)
    return out


def condition_notes(found: Mapping[str, Mapping[Term, Condition]], options: LearnOptions) -> list[str]:
    """One note per sometimes-effect that no condition separates."""
    notes = []
    for name in sorted(found):
        for f, c in sorted(found[name].items(), key=lambda item: feature_text(item[0])):
            if c.tests is None and not c.everywhere:
                notes.append(
                    f"{name}: {feature_text(f)} had an effect in {c.positives} of {c.positives + c.negatives} "
                    f"used occurrences and no conjunction of at most {options.max_tests} tests separates them; "
                    "it is refined as without --conditions"
                )
    return notes


def numeric_region(run: ActionFold, bk: BackgroundKnowledge, options: LearnOptions, survivors) -> Region | None:
    """The safe numeric region of an action with ``--conditions`` (docs/conditions.md#the-safe-numeric-region), or None."""
    if not options.conditions or run.conditions is None or not run.conditions.n:
        return None
    return action_region(run.conditions, survivors, metric_names(bk.predicates), options.precondition_degree)


def region_note(name: str, region: Region) -> str | None:
    """The note for an action whose region is the hull of some of its observed points only."""
    if region.fallback is None:
        return None
    return (
        f"{name}: its numeric region lies inside the hull of its observed pre-states but is not all of it "
        f"({region.fallback}); {region.points - region.kept} of the {region.points} may fall outside it"
    )


def action_theory(
    name: str,
    run: ActionFold,
    bk: BackgroundKnowledge,
    options: LearnOptions,
    found: Mapping[Term, Condition] | None = None,
    absent=None,
    notes: list[str] | None = None,
) -> ActionTheory:
    found = found or {}
    when = tuple((f, tuple(t.term for t in c.tests)) for f, c in found.items() if c.tests is not None)
    facts = facts_of(run, options, found)
    params = declared_params(bk.predicates, bk.types, name, run.params)  # docs/planning.md#import
    relations = candidates_of(facts.survivors, bk, params, options.tol)
    requires: tuple = ()
    if options.conditions and run.conditions is not None and absent is not None:
        requires = tuple(t.term for t in requirements(run.conditions, absent, bk.types))
        region = numeric_region(run, bk, options, facts.survivors)
        if region is not None:
            requires += region.tests
            note = region_note(name, region)
            if note is not None and notes is not None:
                notes.append(note)
    return ActionTheory(
        name=name,
        params=params,
        relations=tuple((f, tuple(c)) for f, c in relations.items()),
        used=run.state.used,
        seen=run.seen,
        preserves=facts.preserves,
        changes=facts.changes,
        adds=facts.adds,
        deletes=facts.deletes,
        support=facts.support,
        when=when,
        requires=requires,
    )


def theory_of(
    runs: Mapping[str, ActionFold], bk: BackgroundKnowledge, options: LearnOptions, files: Sequence[str],
    warnings: list | None = None,
) -> tuple[Theory, list[str]]:
    """The theory of folded states (the conditions step included), and the notes it makes
    (the conditions step's proofs add their warnings to ``warnings``)."""
    found = conditions_of(runs, options, bk, warnings)
    absent = sometimes_absent(r.conditions for r in runs.values() if r.conditions is not None)
    notes: list[str] = []
    actions = tuple(
        action_theory(name, runs[name], bk, options, found.get(name), absent, notes) for name in sorted(runs)
    )
    theory = Theory(
        actions=actions,
        inputs=tuple(sorted(files)),
        bk=tuple(bk.files),
        refine=options.refine,
        atol=options.atol,
        rtol=options.rtol,
        min_support=options.min_support,
        max_steps=options.max_steps,
        max_tests=options.max_tests if options.conditions else None,
        precondition_degree=options.precondition_degree if options.conditions and options.precondition_degree != 1 else None,
        lift=options.lift,
    )
    return theory, condition_notes(found, options) + notes
