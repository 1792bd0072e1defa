"""Theory constants and bindings as values (docs/background-knowledge.md#theory-constants, docs/background-knowledge.md#bindings-which-feature-a-relation-read).

A solution of a candidate relation carries, by the name of the clause
variable, what the data fixed about the hypothesis: a *theory constant* is a
number solved from an equation (``C = 2``); a *binding* is what an
enumeration chose -- a feature id bound by ``pre(F, V)`` / ``post(F, V)``
(a term, ``weight(c1)``), or a parameter position bound by ``param(I, V)``
(an integer, so it is kept like a constant).  Both are re-bound before the
clause is proved on a later observation (:func:`constant_term`), and two
solutions are the same when they agree name by name, numbers within the
tolerance and terms alike up to it (:func:`constants_match`).
"""

from __future__ import annotations

from ..syntax.terms import Atom, Num, Struct, Term, Var
from .termops import ground_params
from .tolerance import Tolerance

__all__ = ["ConstantValue", "Constants", "constant_term", "constants_match", "grounded", "is_binding"]

ConstantValue = int | float | Term
"""A solved theory constant (a number) or a binding (docs/background-knowledge.md#bindings-which-feature-a-relation-read: a feature id, a term)."""

Constants = tuple[tuple[str, ConstantValue], ...]


def is_binding(value: ConstantValue) -> bool:
    """Is ``value`` a feature binding (a term) rather than a number?"""
    return isinstance(value, (Atom, Struct, Num, Var))


def constant_term(value: ConstantValue) -> Term:
    """The term a constant or binding is bound to when a clause is proved with it."""
    return value if is_binding(value) else Num(value)


def constants_match(a: Constants, b: Constants, tol: Tolerance) -> bool:
    """Same names; numbers within the tolerance, bindings (terms) alike up to it.

    >>> tol = Tolerance()
    >>> constants_match((("C", 2),), (("C", 2.0000000001),), tol)
    True
    >>> constants_match((("F", Atom("w")),), (("F", Atom("v")),), tol), constants_match((("F", Atom("w")),), (("F", 2),), tol)
    (False, False)
    """
    if len(a) != len(b):
        return False
    for (na, va), (nb, vb) in zip(a, b):
        if na != nb:
            return False
        na_num, nb_num = not is_binding(va), not is_binding(vb)
        if na_num and nb_num:
            if not tol.eq(float(va), float(vb)):  # type: ignore[arg-type]
                return False
        elif na_num or nb_num or not tol.terms_eq(va, vb):  # type: ignore[arg-type]
            return False
    return True


def grounded(constants: Constants, params: tuple) -> Constants:
    """``constants`` with their bindings grounded in an occurrence's parameters.

    A lifted binding names a feature through the parameters (docs/logs.md#features-named-by-an-actions-parameters-lifted-ids,
    docs/background-knowledge.md#bindings-which-feature-a-relation-read); grounded by :func:`~evolt_cli.sld.termops.ground_params`, the
    rule ``pre/2`` reads ids by (13.2), it is the plain id it stands for in
    one occurrence.  A ``param(I)`` beyond the occurrence's parameters is left
    as it is (the proof then finds no such feature).

    >>> from evolt_cli.knowledge.types import Value
    >>> from evolt_cli.syntax.printer import term_to_text
    >>> lifted = Struct("distance", (Struct("param", (Num(2),)), Struct("param", (Num(3),))))
    >>> params = (Value(Atom("t1"), "obj"), Value(Atom("a"), "obj"), Value(Atom("b"), "obj"))
    >>> [(n, term_to_text(v)) for n, v in grounded((("F", lifted),), params)]
    [('F', 'distance(a, b)')]
    >>> grounded((("F", lifted),), params[:1]) == (("F", lifted),)
    True
    """
    if not any(type(v) is Struct for _, v in constants):
        return constants
    out = []
    for n, v in constants:
        g = ground_params(v, params) if type(v) is Struct else v
        out.append((n, v if g is None else g))
    return tuple(out)
