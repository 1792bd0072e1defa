"""Hypothesis strategies for terms the EVOLT parser can produce (docs/logs.md#syntax-of-every-file).

Shared by the parser, printer and type tests.  ``terms()`` generates atoms
(plain, needing quotes, with escapes, operator names), numbers (negative,
float, exponent, huge), variables (named and anonymous), compound terms,
lists with and without tails, and every operator of docs/logs.md#syntax-of-every-file nested at random
priorities.  Anonymous variables are renumbered in reading order, as the
parser numbers them, so ``parse(print(t)) == t`` can be asserted exactly.

``strict(t)`` is a comparison key that also tells ``3`` from ``3.0`` and
anonymous variables apart, which plain term equality does not.
"""

from __future__ import annotations

import string

from hypothesis import strategies as st

from evolt_cli.syntax.terms import CONS, NIL, Atom, Num, Struct, Term, Var

INFIX_OPS = (
    ":-", ";", "->", ",",
    "=", "\\=", "==", "\\==", "=..", "=:=", "=\\=", "<", ">", "=<", ">=", "is",
    ":", "+", "-", "*", "/", "//", "mod", "rem", "**", "^",
)
PREFIX_OPS = (":-", "\\+", "-")

_PLAIN_START = string.ascii_lowercase
_ALNUM = string.ascii_letters + string.digits + "_"

plain_atom_names = st.builds(
    lambda first, rest: first + rest,
    st.sampled_from(_PLAIN_START),
    st.text(_ALNUM, max_size=6),
)

# Names that must be quoted: upper case or digit first, symbols, spaces,
# quotes, backslashes, newlines and tabs (escaped), percent signs and comment
# openers, non-ASCII letters, the empty atom, and words that are operators.
_TRICKY_CHARS = "'\\\n\t %/*.,()[]|:-+ \"`AZ09_éß中"
quoted_atom_names = st.one_of(
    st.text(st.sampled_from(_TRICKY_CHARS) | st.sampled_from(_ALNUM), min_size=0, max_size=8),
    st.sampled_from(["", "[]", "Huey", "it's", "a\\b", "/*", "%", "is", "mod", "rem", "'", "''", "{}", "[|]"]),
    st.sampled_from(INFIX_OPS + PREFIX_OPS),
    st.text(
        st.characters(blacklist_categories=("Cs",), blacklist_characters="\n\r"),
        max_size=6,
    ),
)

atom_names = st.one_of(plain_atom_names, quoted_atom_names)
atoms = atom_names.map(Atom)

ints = st.one_of(
    st.integers(min_value=-1000, max_value=1000),
    st.integers(min_value=-(10**30), max_value=10**30),
)
floats = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.sampled_from([0.5, -0.25, 2.5, 1.0e-3, 1e6, 1e16, 1e-5, -1e300, 5e-324, 0.1]),
)
numbers = st.one_of(ints, floats).map(Num)

var_names = st.builds(
    lambda first, rest: first + rest,
    st.sampled_from(string.ascii_uppercase + "_"),
    st.text(_ALNUM, max_size=5),
).filter(lambda n: n != "_")
variables = st.one_of(var_names.map(Var), st.just(Var("_", 0)))

leaves = st.one_of(atoms, numbers, variables, st.just(NIL))


def _extend(children: st.SearchStrategy[Term]) -> st.SearchStrategy[Term]:
    args = st.lists(children, min_size=1, max_size=4).map(tuple)
    return st.one_of(
        # compound terms, any functor (including operator names with the wrong arity)
        st.builds(Struct, atom_names, args),
        # infix and prefix operators
        st.builds(lambda op, a, b: Struct(op, (a, b)), st.sampled_from(INFIX_OPS), children, children),
        st.builds(lambda op, a: Struct(op, (a,)), st.sampled_from(PREFIX_OPS), children),
        # lists, proper and with a tail
        st.builds(lambda items: _mklist(items, NIL), st.lists(children, min_size=1, max_size=4)),
        st.builds(_mklist, st.lists(children, min_size=1, max_size=3), children),
        # typed values, the form every log is made of
        st.builds(lambda v, t: Struct(":", (v, Atom(t))), children, plain_atom_names),
    )


def _mklist(items: list[Term], tail: Term) -> Term:
    result = tail
    for item in reversed(items):
        result = Struct(CONS, (item, result))
    return result


def renumber_anonymous(term: Term) -> Term:
    """Give each ``_`` the serial the parser gives it: -1, -2, ... in reading order."""
    counter = [0]

    def walk(t: Term) -> Term:
        if isinstance(t, Var) and t.name == "_":
            counter[0] += 1
            return Var("_", -counter[0])
        if isinstance(t, Struct):
            return Struct(t.name, tuple(walk(a) for a in t.args))
        return t

    return walk(term)


terms = st.recursive(leaves, _extend, max_leaves=25).map(renumber_anonymous)
"""Any term the parser can produce (depth well below MAX_DEPTH)."""

small_leaves = st.one_of(
    st.sampled_from([Atom("a"), Atom("-"), Atom("[]"), Atom("is"), Var("X"), Var("_", 0)]),
    st.integers(-3, 3).map(Num),
    st.sampled_from([Num(2.5), Num(-0.5), Num(1e-3)]),
)


def _operators(children: st.SearchStrategy[Term]) -> st.SearchStrategy[Term]:
    return st.one_of(
        st.builds(lambda op, a, b: Struct(op, (a, b)), st.sampled_from(INFIX_OPS), children, children),
        st.builds(lambda op, a: Struct(op, (a,)), st.sampled_from(PREFIX_OPS), children),
    )


operator_terms = st.recursive(small_leaves, _operators, max_leaves=8).map(renumber_anonymous)
"""Dense operator nests over a few leaves: where priorities and spacing go wrong."""


def strict(term: Term):
    """A comparison key: like ``==`` but ``3`` differs from ``3.0`` and ``_`` s are told apart."""
    if isinstance(term, Num):
        value = term.value
        return ("num", type(value).__name__, repr(value) if isinstance(value, float) else value)
    if isinstance(term, Atom):
        return ("atom", term.name)
    if isinstance(term, Var):
        return ("var", term.name, term.serial)
    return ("struct", term.name, tuple(strict(a) for a in term.args))


# Text the parser is fed in fuzz tests: Prolog-ish fragments glued at random,
# which reach far more of the grammar than uniformly random characters.
_FRAGMENTS = [
    "p", "q(", "X", "_", "'", "'a", "\\'", "1", "-3", "2.5", "1e6", "1.0e-3", "(", ")", "[", "]", "|",
    ",", ".", ". ", ".\n", ":-", ";", "->", "\\+", "=", "is", " mod ", ":", "num", "-", "+", "*", "**",
    "^", "%c\n", "/*", "*/", " ", "\n", "\t", '"', "state_spec(", "action(", "é", "\x00", "\r",
]
prologish_text = st.lists(st.sampled_from(_FRAGMENTS), max_size=40).map("".join)
