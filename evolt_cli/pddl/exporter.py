"""PDDL out: a learned theory as a PDDL 2.1 domain a planner can trust (``evolt export pddl``).

Every action of the theory becomes a ``(:action ...)`` with parameters
``?p1 .. ?pk``, typed with the theory's parameter types (``?p1 - truck``); the
types under ``obj`` that the BK declares become ``(:types ...)`` (``obj`` is
PDDL's ``object``), and predicates and functions are declared with typed
arguments: the signature ``evolt import pddl`` wrote into the BK
(``pddl_predicate/2``, ``pddl_function/2``) when ``--bk`` gives it, else the
most specific common type of the parameters seen at each argument.  Feature
ids become atoms: ``current_load(param(3))`` is ``(current_load ?p3)``.  A
name PDDL or EVOLT reserves (``either``, ``param``) or that PDDL cannot spell
is renamed (``either-1``), never dropped; the header lists the renamings.

**Safe by default** (docs/planning.md).  An action is written only when all of
it can be written safely; otherwise it is left out whole, with a comment
saying why, and counted (``--unsafe`` writes what it can and says so in the
header).  Per action:

* *effects*: a feature of ``relation_is`` whose change happened every time, or
  a sometimes-effect under its ``action_when`` condition as ``(when ...)``; a
  sometimes-effect without condition (``effect_support`` below ``used``) is
  not safe.  Under ``intersect`` a feature of ``relation_is`` that is in
  neither ``action_changes`` nor ``action_when`` is a set effect whose
  candidates hold in every used occurrence (docs/conditions.md#set-effects):
  its plain effect is written.  A feature that ``action_requires`` names
  but that is not preserved had an effect somewhere: when nothing says which,
  the action is not safe.  Its candidates are read as linear forms
  (:mod:`~evolt_cli.pddl.numeric`); relations that only bound the change
  (``increased``) state nothing; a candidate reading a feature of a
  particular object (not a parameter) cannot be said in a lifted domain and
  is a comment; the others must *agree* on the action's equalities in
  ``action_requires`` (``F = V`` and the region's ``Lhs = Rhs``), else the
  action is not safe.  The simplest agreeing one is written -- fewer bindings,
  then no fitted constant, then integral constants, then the text -- the
  others are ``; also fits:`` comments.  A condition that only says the
  feature was not yet at its new value (``F = 0`` for an effect making it 1)
  is the plain effect; a toggle is a plain add or delete when
  ``action_requires`` fixes the old value, else two ``when`` effects.  Under
  a condition, ``became_true`` beside ``toggled`` fixes the old value where
  the effect happened: the add is written with the precondition ``(or (not
  COND) (not F))``, true before every logged occurrence.
  Constants are exact (``(/ 2 3)``); a form ``a*F + ...`` with ``a = 1`` is
  ``increase`` / ``decrease``, any other ``assign``.  Features that appear
  or disappear (``action_adds`` / ``action_deletes``) are add / delete
  effects when they are predicates.
* *preconditions*: the tests of ``action_requires`` over lifted and 0-ary
  features, numeric ones in any arithmetic (``(>= (- (fuel ?p1) (* 4 (distance
  ?p2 ?p3))) 0)``); ``present(F)`` says nothing in PDDL (every atom has a
  truth value, every function of a problem a value) and is dropped; a test
  naming an object that is not a parameter (``at(hoist1, distributor0) = 1``,
  ``param(1) = rover1``) describes the training problems, and is a comment,
  never a PDDL constant; a test with no PDDL form is not safe.
* ``:action-costs`` only when ``total-cost`` is increased by non-negative
  constants and nothing else, ``:numeric-fluents`` for every other function.

:func:`effect_forms` gives the PDDL effect of every candidate (what
``bench/nsam.py`` compares with a true domain).
"""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

from ..knowledge.bk import STD_NAME, BackgroundKnowledge, load_bk
from ..theory import Theory, feature_text, read_theory_file
from .symbols import MAPPED, PARAMETER_RELATIONS, Exported, domain_name, pddl_name, pddl_number
from .writer import Writer
from ..sld.termops import param_index as _param_index  # the one rule of param(I), which symbols.py uses too


def export_theory(
    theory: Theory,
    name: str = "evolt",
    source: str = "a theory",
    redefined: Mapping[str, str] = {},
    unsafe: bool = False,
    bk: BackgroundKnowledge | None = None,
) -> Exported:
    """The theory as PDDL domain text; ``redefined`` maps relation names to the file redefining them."""
    writer = Writer(theory, redefined, unsafe, bk)
    text = writer.text(name, source)
    return Exported(text, writer.domain.left_out, writer.actions_left_out)


def effect_forms(theory: Theory, redefined: Mapping[str, str] = {}) -> dict[str, list[tuple[str, list[str | None]]]]:
    """Per action, per feature of ``relation_is`` (theory order): the PDDL effect
    of every candidate, ``None`` for one without a PDDL form.

    These are the effects the export chooses from (it states one and lists
    the others as ``; also fits:``); ``bench/nsam.py`` compares them with the
    effects of the domain the trajectories came from.
    """
    writer = Writer(theory, redefined, True, None)
    out: dict[str, list[tuple[str, list[str | None]]]] = {}
    for action in theory.actions:
        rows = []
        for feature, cands in action.relations:
            f, kind = writer.feature_atom(feature, cands, action.params)
            rows.append((feature_text(feature), [writer.candidate_effect(c, feature, f, kind, action.params) if f else None for c in cands]))
        out[action.name] = rows
    return out


def redefined_relations(bk_files: Sequence[str], use_std: bool = True) -> dict[str, str]:
    """The relations of the table that a ``--bk`` file (not ``bk/std.pl``) defines."""
    bk = load_bk(bk_files, use_std)
    return _redefined(bk)


def _redefined(bk: BackgroundKnowledge) -> dict[str, str]:
    out = {}
    for (name, _), clauses in bk.predicates.items():
        files = {c.pos.file for c in clauses if c.pos}
        if name in MAPPED | PARAMETER_RELATIONS and files and files != {STD_NAME}:
            out[name] = sorted(files - {STD_NAME})[0]
    return out


def export_file(path: str, bk_files: Iterable[str] = (), use_std: bool = True, name: str | None = None, unsafe: bool = False) -> Exported:
    """Read the theory at ``path`` (and the BK) and export it."""
    theory = read_theory_file(path)
    bk_files = tuple(bk_files)
    bk = load_bk(bk_files, use_std) if bk_files else None
    redefined = _redefined(bk) if bk is not None else {}
    return export_theory(theory, name or domain_name(path), path, redefined, unsafe, bk)


_ = _param_index

__all__ = [
    "Exported", "MAPPED", "domain_name", "effect_forms", "export_file", "export_theory", "pddl_name", "pddl_number",
    "redefined_relations",
]  # fmt: skip
