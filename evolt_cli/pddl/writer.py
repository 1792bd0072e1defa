"""The writer behind ``evolt export pddl``: one theory, one PDDL domain text.

:class:`Writer` goes action by action.  In the safe export (the default; the
rules are in :mod:`~evolt_cli.pddl.exporter`'s docstring) an action's
preconditions and effects are built first and the action is written only
when no part raised :class:`~evolt_cli.pddl.symbols.Unsafe`; a refused action
leaves one comment with the reason and adds to ``actions_left_out``.  What
it declared while being built is only kept when it is written (the
declarations are copied before and restored after a refusal).  With
``unsafe`` every action is written with what has a PDDL form, each
candidate stated in the theory's order (bound relations first) and the
others as comments -- the export of earlier versions, with types, exact
numbers and renamed keywords.  The domain's sections come last:
requirements, types, constants (unsafe only), predicates and functions with
typed arguments.
"""

from __future__ import annotations

import copy
import re
from fractions import Fraction
from typing import Mapping, Sequence

from ..knowledge.bk import BackgroundKnowledge
from ..pipeline.truth import closed_world
from ..syntax.printer import term_to_text
from ..syntax.terms import Atom, Num, Struct, Term
from ..theory import Theory, candidate_text, feature_text
from . import numeric as nm
from .facts import rank, required_features, simplicity, test_parts, when_pairs
from .symbols import (
    BOOL_RELATIONS,
    MAPPED,
    PARAMETER_RELATIONS,
    Declarations,
    Exported,
    Unsafe,
    bk_signature,
    feature_kinds,
    name_of,
    names_objects,
    param_index,
    pddl_name,
    pddl_type,
    theory_names,
)

__all__ = ["MAPPED", "PARAMETER_RELATIONS", "Exported", "Writer", "pddl_name"]


class Writer:
    def __init__(self, theory: Theory, redefined: Mapping[str, str], unsafe: bool, bk: BackgroundKnowledge | None) -> None:
        self.theory = theory
        self.redefined = redefined
        self.unsafe = unsafe
        self.kinds = feature_kinds(theory)
        self.signature, self.bk_types = bk_signature(bk)
        self.bk = bk
        self.closed = closed_world(bk.predicates) if bk is not None else frozenset()  # absent atoms read as 0
        for name, (kind, _) in self.signature.items():
            self.kinds[name] = kind
        self.domain = Declarations(allow_constants=unsafe, reserved=theory_names(theory) | {n.lower() for n in self.signature})
        self.action_names: set[str] = set()
        self.actions_left_out = 0
        self.unchecked: set[str] = set()  # actions whose candidates could not be checked (no --conditions)
        self.guards: list[str] = []  # the action's preconditions that effects ask for (when_agreeing)

    # -- atoms and candidates --------------------------------------------------------

    def kind_of(self, feature: Term, cands=()) -> str:
        name = name_of(feature)
        if name in self.kinds:
            return self.kinds[name]
        return "bool" if any(name_of(c.head) in (*BOOL_RELATIONS, "toggled") for c in cands) else "num"

    def feature_atom(self, feature: Term, cands, params: Sequence[str]) -> tuple[str | None, str]:
        """The feature as a PDDL atom (not yet declared) and its kind, ``bool`` or ``num``."""
        kind = self.kind_of(feature, cands)
        return self.domain.atom(feature, kind, params, declare=False), kind

    def coordinate_term(self, key: tuple[str, ...], names: dict, params: Sequence[str], declare: bool) -> str | None:
        atoms = [self.domain.atom(names[k], "num", params, declare) for k in key]
        if None in atoms:
            return None
        return atoms[0] if len(atoms) == 1 else f"(* {atoms[0]} {atoms[1]})"

    def form_effect(self, feature: Term, f: str, kind: str, form: nm.Linear, names: dict, params: Sequence[str], declare: bool = True) -> str | None:
        if kind == "bool":
            if form.coefs:
                return None
            return f if form.const == 1 else f"(not {f})" if form.const == 0 else None
        text = nm.effect_text(nm.coordinate(feature), f, form, lambda k: self.coordinate_term(k, names, params, declare))
        if declare and text and name_of(feature) == "total-cost" and isinstance(feature, Atom):
            self.domain.costs.append(dict(form.coefs) == {nm.coordinate(feature): 1} and form.const >= 0)
        return text

    def candidate_effect(self, c, feature: Term, f: str, kind: str, params: Sequence[str], declare: bool = True) -> str | None:
        """The candidate's PDDL effect on its own (``toggled`` has none: it takes two ``when`` effects)."""
        name = name_of(c.head)
        if name in self.redefined or name == "toggled" or (name in BOOL_RELATIONS) != (kind == "bool"):
            return None
        names: dict = {}
        form = nm.candidate_form(name, dict(c.constants), feature, names)
        return None if form is None else self.form_effect(feature, f, kind, form, names, params, declare)

    def why(self, c, f: str | None) -> str:
        name = name_of(c.head)
        if f is None:
            return "the feature has no PDDL form"
        if name in self.redefined:
            return f"{name} is redefined in {self.redefined[name]}"
        if name in PARAMETER_RELATIONS:
            return "it uses a numeric action parameter, which PDDL 2.1 does not have"
        return "no PDDL form"

    def left_out(self, lines: list[str], what: str) -> None:
        self.domain.left_out += 1
        lines.append(f"; left out: {what}")

    # -- tests -----------------------------------------------------------------------

    def test(self, test: Term, params: Sequence[str]) -> str | None:
        """One test of ``action_requires`` or ``action_when`` as a PDDL condition, or None."""
        parts = test_parts(test)
        if parts is None:
            return None
        op, lhs, rhs = parts
        i, j = param_index(lhs), param_index(rhs)
        if i and j and op in ("=", "\\="):
            self.domain.requirements.add(":equality")
            text = f"(= ?p{i} ?p{j})"
            if op == "\\=":
                self.domain.requirements.add(":negative-preconditions")
                return f"(not {text})"
            return text
        if i or j:
            return None
        value = nm.number_of(rhs)
        name = name_of(lhs)
        arithmetic = isinstance(lhs, Struct) and lhs.name in ("+", "-", "*", "/")
        guess = "bool" if op in ("=", "\\=") and value in (0, 1) and not arithmetic else "num"
        if self.kinds.get(name, guess) == "bool":
            f = self.domain.atom(lhs, "bool", params)
            if f is None or value not in (0, 1) or op not in ("=", "\\="):
                return None
            holds = (value == 1) == (op == "=")
            if not holds:
                self.domain.requirements.add(":negative-preconditions")
            return f if holds else f"(not {f})"
        text = nm.test_text(test, lambda t: self.domain.atom(t, "num", params) if self.kinds.get(name_of(t), "num") == "num" else None)
        if text and text.startswith("(not"):
            self.domain.requirements.add(":negative-preconditions")
        return text

    def preconditions(self, action) -> list[str]:
        lines: list[str] = []
        for test in getattr(action, "requires", ()):
            if isinstance(test, Struct) and test.name == "present" and len(test.args) == 1 and not self.unsafe:
                continue  # every PDDL atom has a truth value, every function of a problem a value
            if not self.unsafe and names_objects(test):
                self.left_out(lines, f"requires {term_to_text(test)} (it names an object of the training problems, not a parameter)")
                continue
            text = self.test(test, action.params)
            if text:
                lines.append(text)
            elif self.unsafe:
                self.left_out(lines, f"requires {term_to_text(test)} (no PDDL form)")
            else:
                raise Unsafe(f"requires {term_to_text(test)}, which has no PDDL form")
        return lines

    def conditional(self, key: str, effect: str, when: Mapping[str, tuple[Term, ...]], params: Sequence[str], plain_if: Term | None = None) -> list[str]:
        """The effect under its ``action_when`` condition; ``plain_if``: the one test that only
        says the feature was not yet at its new value (then the effect is plain)."""
        if key not in when:
            return [effect]
        tests = when[key]
        if plain_if is not None and len(tests) == 1 and term_to_text(tests[0]) == term_to_text(plain_if):
            return [effect]
        conds = [(t, self.test(t, params)) for t in tests]
        missing = [term_to_text(t) for t, c in conds if c is None]
        if missing:
            if not self.unsafe:
                raise Unsafe(f"the condition of {key}, {', '.join(missing)}, has no PDDL form")
            self.domain.left_out += 1
            return [f"; left out: {effect} when {', '.join(missing)} (a condition with no PDDL form)"]
        self.domain.requirements.add(":conditional-effects")
        texts = [c for _, c in conds]
        return [f"(when {texts[0] if len(texts) == 1 else '(and ' + ' '.join(texts) + ')'} {effect})"]

    # -- effects ---------------------------------------------------------------------

    def unsafe_effects(self, action) -> list[str]:
        lines: list[str] = []
        when, params = when_pairs(action), action.params
        done: set[str] = set()
        for feature, cands in action.relations:
            key = feature_text(feature)
            done.add(key)
            f, kind = self.feature_atom(feature, cands, params)
            forms = [(c, self.candidate_effect(c, feature, f, kind, params, declare=False) if f else None) for c in cands]
            usable = sorted([(c, e) for c, e in forms if e], key=lambda ce: rank(ce[0]))
            if usable:
                self.domain.atom(feature, kind, params)
                usable[0] = (usable[0][0], self.candidate_effect(usable[0][0], feature, f, kind, params))
            for c, e in forms:
                if not e:
                    self.left_out(lines, f"{candidate_text(c)} for {key} ({self.why(c, f)})")
            for c, e in usable[1:]:
                lines.append(f"; also fits: {e} ({candidate_text(c)} for {key})")
            if usable:
                lines.extend(self.conditional(key, usable[0][1], when, params))
        lines.extend(self.appearing(action, done, when))
        return lines

    def appearing(self, action, done: set[str], when) -> list[str]:
        lines: list[str] = []
        for features, positive in ((action.adds, True), (action.deletes, False)):
            for feature in features:
                key = feature_text(feature)
                if key in done:
                    continue
                f = None if self.kinds.get(name_of(feature)) == "num" else self.domain.atom(feature, "bool", action.params)
                if f is None:
                    if not self.unsafe:
                        raise Unsafe(f"{key} {'appears' if positive else 'disappears'}, which has no PDDL form")
                    self.left_out(lines, f"{'appears' if positive else 'disappears'}: {key} (no PDDL form)")
                else:
                    done.add(key)
                    lines.extend(self.conditional(key, f if positive else f"(not {f})", when, action.params))
        return lines

    def safe_effects(self, action) -> list[str]:
        lines: list[str] = []
        when, params = when_pairs(action), action.params
        support = {feature_text(f): (changed, used) for f, changed, used in getattr(action, "support", ())}
        names: dict = {}
        equalities = [e for t in getattr(action, "requires", ()) if (e := nm.equality_form(t, names)) is not None]
        done: set[str] = set()
        for feature, cands in action.relations:
            key = feature_text(feature)
            done.add(key)
            f, kind = self.feature_atom(feature, cands, params)
            if f is None:
                why = "it names an object that is not a parameter" if names_objects(feature) else "it has no PDDL form"
                raise Unsafe(f"it changes {key}, and {why}")
            if key not in when and key in support and support[key][0] < support[key][1]:
                raise Unsafe(f"{key} changed in {support[key][0]} of {support[key][1]} occurrences, with no condition")
            observed = equalities + [e for t in when.get(key, ()) if (e := nm.equality_form(t, names)) is not None]
            forms = self.when_agreeing(action, feature, key, kind, cands, observed, lines, when)
            best, form, fnames = forms[0]
            self.domain.atom(feature, kind, params)
            if kind == "bool" and form.coefs:  # a toggle
                lines.extend(self.toggle(action, feature, key, f, when))
                continue
            effect = self.form_effect(feature, f, kind, form, fnames, params)
            if effect is None:
                raise Unsafe(f"{candidate_text(best)} for {key} has no PDDL form")
            for c, other, onames in forms[1:]:
                also = self.form_effect(feature, f, kind, other, onames, params, declare=False)
                lines.append(f"; also fits: {also} ({candidate_text(c)} for {key})" if also else f"; also fits: {candidate_text(c)} for {key}")
            lines.extend(self.conditional(key, effect, when, params, self.not_yet(feature, kind, form)))
        lines.extend(self.appearing(action, done, when))
        for key in when:
            if key not in done:
                raise Unsafe(f"{key} changes under a condition, but no candidate says how")
        for feature in getattr(action, "changes", ()):
            if feature_text(feature) not in done:  # a change whose candidates were all refuted
                raise Unsafe(f"{feature_text(feature)} changes, but no candidate says how")
        kept = {feature_text(f) for f in getattr(action, "preserves", ())} | done | set(when)
        for feature in required_features(action, self.closed):
            if feature_text(feature) not in kept:  # in every pre-state, not preserved: it had an effect somewhere
                raise Unsafe(f"{feature_text(feature)} had an effect in some occurrences, and the theory does not say which")
        return lines

    def agreeing(self, action, feature: Term, key: str, kind: str, cands, equalities, lines: list[str]) -> list:
        """The candidates that state the new value, simplest first; all must agree on ``equalities``."""
        from ..pipeline.lifting import is_lifted

        forms = []
        for c in cands:
            name = name_of(c.head)
            if nm.is_weak(name):
                continue
            if name in self.redefined or (name in (*BOOL_RELATIONS, "toggled")) != (kind == "bool"):
                self.left_out(lines, f"{candidate_text(c)} for {key} ({self.why(c, key)})")
                continue
            fnames: dict = {}
            form = nm.candidate_form(name, dict(c.constants), feature, fnames)
            if form is None:
                self.left_out(lines, f"{candidate_text(c)} for {key} ({self.why(c, key)})")
                continue
            if any(not (isinstance(t, Atom) or is_lifted(t)) for t in fnames.values()):
                self.left_out(lines, f"{candidate_text(c)} for {key} (it reads a feature of a particular object, not of a parameter)")
                continue
            forms.append((simplicity(c), c, form, fnames))
        if not forms:
            raise Unsafe(f"no candidate for {key} says what its new value is")
        forms.sort(key=lambda x: x[0])
        best = forms[0]
        if getattr(self.theory, "max_tests", None) is None:  # learned without --conditions: no requires to check against
            self.unchecked.add(action.name)
            return [(c, form, fnames) for _, c, form, fnames in forms]
        for other in forms[1:]:
            if not nm.agree(best[2], other[2], equalities):
                raise Unsafe(f"{candidate_text(best[1])} and {candidate_text(other[1])} for {key} differ where the action was taken")
        return [(c, form, fnames) for _, c, form, fnames in forms]

    def when_agreeing(self, action, feature: Term, key: str, kind: str, cands, observed, lines: list[str], when) -> list:
        """:meth:`agreeing`; for a ``when`` predicate effect whose candidates differ (``became_true`` and
        ``toggled``), also where the constant candidate's pre-value holds, guarded by a precondition.

        ``became_true(0:bool, 1:bool)`` was proved in every occurrence in which the effect happened: the
        feature was 0 before each of them.  Under that equality the two agree.  The precondition
        ``(or (not COND) (not F))`` -- true before every used occurrence, since COND was false
        wherever nothing happened -- keeps the planner to states where the effect is the add.
        """
        scratch: list[str] = []
        try:
            forms = self.agreeing(action, feature, key, kind, cands, observed, scratch)
        except Unsafe:
            fixed = sorted({1 - int(nm.candidate_form(name_of(c.head), {}, feature).const) for c in cands if name_of(c.head) in BOOL_RELATIONS})
            if kind != "bool" or key not in when or len(fixed) != 1:
                raise
            before = fixed[0]
            eq = nm.Linear.of({nm.coordinate(feature): Fraction(1)}, Fraction(-before))
            forms = self.agreeing(action, feature, key, kind, cands, [*observed, eq], lines)
            f = self.domain.atom(feature, "bool", action.params)
            conds = [self.test(t, action.params) for t in when[key]]
            if f is None or None in conds:
                raise Unsafe(f"the condition of {key} has no PDDL form")
            self.domain.requirements.update((":disjunctive-preconditions", ":negative-preconditions"))
            flip = {">=": "<", "=<": ">", ">": "=<", "<": ">="}  # a comparison negated is a comparison
            negated = [
                self.test(Struct(flip[t.name], t.args), action.params) if isinstance(t, Struct) and t.name in flip and len(t.args) == 2
                else c[5:-1] if c.startswith("(not ") else f"(not {c})"
                for t, c in zip(when[key], conds)
            ]
            self.guards.append(f"(or {' '.join(negated)} {f if before == 1 else f'(not {f})'})")
            lines.append(f"; {key} was {before} before every occurrence with the effect: the precondition above keeps it so under its condition")
            return forms
        lines.extend(scratch)
        return forms

    def not_yet(self, feature: Term, kind: str, form: nm.Linear) -> Term | None:
        """The test saying only that the feature was not yet at the value the effect gives it."""
        if form.coefs:
            return None
        if kind == "bool":
            return Struct("=", (feature, Num(0 if form.const == 1 else 1)))
        v = form.const
        return Struct("\\=", (feature, Num(int(v) if v.denominator == 1 else float(v))))

    def toggle(self, action, feature: Term, key: str, f: str, when) -> list[str]:
        for test in getattr(action, "requires", ()):
            parts = test_parts(test)
            if parts and parts[0] == "=" and term_to_text(parts[1]) == term_to_text(feature) and nm.number_of(parts[2]) in (0, 1):
                return self.conditional(key, f"(not {f})" if nm.number_of(parts[2]) == 1 else f, when, action.params)
        if key in when:
            raise Unsafe(f"{key} toggles under a condition")
        self.domain.requirements.add(":conditional-effects")
        return [f"(when {f} (not {f}))", f"(when (not {f}) {f})"]

    # -- actions and the domain ----------------------------------------------------------

    def action(self, action) -> list[str]:
        params = []
        for i, t in enumerate(action.params, 1):
            pt = pddl_type(t)
            if t == "obj" or not pddl_name(pt):
                params.append(f"?p{i}")
            else:
                self.domain.types.add(t)
                params.append(f"?p{i} - {pt}")
        name = action.name if pddl_name(action.name) else "a-" + re.sub(r"[^A-Za-z0-9_-]", "-", action.name)
        base, k = name, 2
        while name.lower() in self.action_names:  # PDDL names are case-insensitive
            name, k = f"{base}-{k}", k + 1
        self.action_names.add(name.lower())
        saved = copy.deepcopy(self.domain)
        self.guards = []
        try:
            pre = self.preconditions(action)
            eff = self.unsafe_effects(action) if self.unsafe else self.safe_effects(action)
            pre += self.guards
        except Unsafe as why:
            self.domain = saved
            self.actions_left_out += 1
            return [f"  ; left out: action {term_to_text(Atom(action.name))}, since {why} (not safe for a planner)"]
        out = [f"  (:action {name}"]
        if name != action.name:
            out.append(f"    ; the theory's action {term_to_text(Atom(action.name))}")
        out.append(f"    :parameters ({' '.join(params)})")
        for keyword, body in ((":precondition", pre), (":effect", eff)):
            out.append(f"    {keyword} (and")
            out.extend(f"      {line}" for line in body)
            out.append("    )")
        out.append("  )")
        return out

    def declared_signature(self) -> None:
        """Every predicate and function of the BK's signature is declared (what a problem may use)."""
        for name, (kind, types) in sorted(self.signature.items()):
            if name not in self.domain.kinds:
                self.domain.kinds[name] = (kind, len(types))
                if kind == "num" and name != "total-cost":
                    self.domain.requirements.add(":numeric-fluents")

    def arg_types(self, name: str, arity: int) -> list[str]:
        kind_types = self.signature.get(name)
        if kind_types and len(kind_types[1]) == arity:
            return [pddl_type(t) for t in kind_types[1]]
        out = []
        for seen in self.domain.arg_types.get(name, [set() for _ in range(arity)]):
            common = None
            for t in sorted(seen):
                common = t if common is None else (self.bk.types.common_supertype(common, t) if self.bk else (common if common == t else "obj"))
                common = common or "obj"
            out.append(pddl_type(common or "obj"))
        return out

    def types_section(self) -> list[str]:
        types = set(self.domain.types) | set(self.bk_types)
        for t in list(types):
            chain = self.bk.types.ancestors(t) if self.bk is not None else (t,)
            types.update(x for x in chain if x != "obj")
        if not types:
            return []
        by_parent: dict[str, list[str]] = {}
        for t in sorted(types):
            parent = self.bk_types.get(t) or "obj"
            if not pddl_name(pddl_type(t)):
                continue
            by_parent.setdefault(pddl_type(parent) if pddl_name(pddl_type(parent)) else "object", []).append(pddl_type(t))
        self.domain.requirements.add(":typing")
        return ["  (:types " + " ".join(" ".join(ts) + f" - {p}" for p, ts in sorted(by_parent.items())) + ")"]

    def text(self, name: str, source: str) -> str:
        actions = [line for a in self.theory.actions for line in ["", *self.action(a)]]
        d = self.domain
        if not self.unsafe:
            self.declared_signature()
        for n in d.kinds:
            d.symbol(n)  # renamings known before the header lists them
        if d.costs or "total-cost" in d.kinds:
            d.requirements.discard(":action-costs")
            if all(d.costs):
                d.requirements.add(":action-costs")
            else:
                d.requirements.add(":numeric-fluents")
        types = self.types_section()
        head = [f"; PDDL domain exported by `evolt export pddl` from {source}."]
        if self.unsafe:
            head.append("; UNSAFE (--unsafe): every action is written with what has a PDDL form; plans found with it may fail.")
        else:
            head.append("; Safe: an action is written only when all of it can be (docs/planning.md).")
            if self.actions_left_out:
                head.append(f"; {self.actions_left_out} action(s) are left out as not safe, each named in a comment below.")
            if getattr(self.theory, "max_tests", None) is None:
                head.append("; The theory was learned without --conditions: it has no preconditions, so a planner may take any action anywhere.")
            if self.unchecked:
                head.append(
                    f"; Without --conditions nothing was checked against a region for {', '.join(term_to_text(Atom(n)) for n in sorted(self.unchecked))}: "
                    "the simplest candidate is written without checking that the others agree with it."
                )
            if getattr(self.theory, "min_support", 1) < 1:
                head.append("; The theory was learned with --min-support below 1: its effects may be wrong in some states.")
        if d.left_out:
            head.append(f"; {d.left_out} candidate(s) or test(s) with no PDDL form are left out, each named in a comment below.")
        for old, new in sorted(d.renamed.items()):
            head.append(f"; {new} is the theory's {term_to_text(Atom(old))} (renamed: PDDL cannot take the name)")
        body = [f"(define (domain {name})", f"  (:requirements {' '.join(sorted(d.requirements))})", *types]
        if d.constants:
            body.append(f"  (:constants {' '.join(sorted(d.constants))})")
        typed = ":typing" in d.requirements
        declared = {w for line in types for w in line.replace("(:types", "").replace(")", "").split() if w != "-"} - {"object"}
        for section, kind in ((":predicates", "bool"), (":functions", "num")):
            decls = []
            for n, (k, arity) in sorted(d.kinds.items()):
                if k != kind:
                    continue
                args = [f"?x{i}" + (f" - {t}" if typed and pddl_name(t) and t in declared else "") for i, t in enumerate(self.arg_types(n, arity), 1)]
                decls.append("(" + " ".join([d.symbol(n), *args]) + ")")
            if decls:
                body.append(f"  ({section}")
                body.extend(f"    {decl}" for decl in decls)
                body.append("  )")
        head = [line.replace("\r", "\\r").replace("\n", "\\n") for line in head]  # a path or name from data stays one comment line
        return "\n".join(head + body + actions + [")", ""])

