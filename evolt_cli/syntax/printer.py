"""Writing terms back as Prolog text that both EVOLT and SWI-Prolog read.

The printer is the parser's inverse: ``parse(term_to_text(t)) == t`` for every
term the parser can produce (a property test checks it).  Operators are
written infix or prefix with the fewest parentheses their priorities allow;
atoms are quoted only when they must be; floats always carry a ``.`` so they
read back as floats; and two symbol characters are never glued together, so
``a - -3`` does not turn into ``a--3`` and ``x: -3`` not into ``x:-3``.

>>> from .parser import parse_text
>>> term_to_text(parse_text("p(X, [1, 2|T], 'it''s', 2.0, - 3, x-5:num).")[0])
"p(X, [1, 2|T], 'it\\\\'s', 2.0, - 3, x - 5:num)"
>>> format_float(1e-05), format_float(1e16), format_float(0.1)
('1.0e-5', '1.0e16', '0.1')
"""

from __future__ import annotations

import math
import re

from .terms import CONS, Atom, Num, Struct, Term, Var

INFIX: dict[str, tuple[int, str]] = {
    ":-": (1200, "xfx"),
    ";": (1100, "xfy"),
    "->": (1050, "xfy"),
    ",": (1000, "xfy"),
    **{op: (700, "xfx") for op in ("=", "\\=", "==", "\\==", "is", "=:=", "=\\=", "<", ">", "=<", ">=")},
    ":": (600, "xfy"),
    "+": (500, "yfx"),
    "-": (500, "yfx"),
    **{op: (400, "yfx") for op in ("*", "/", "//", "mod", "rem")},
    "**": (200, "xfx"),
    "^": (200, "xfy"),
}
PREFIX: dict[str, tuple[int, str]] = {":-": (1200, "fx"), "\\+": (900, "fy"), "-": (200, "fy")}

ARG_PRIORITY = 999
_PLAIN_ATOM = re.compile(r"[a-z][A-Za-z0-9_]*\Z")
_WORD_OPS = {"is", "mod", "rem"}
_SYMBOL_CHARS = set("+-*/\\^<>=~:.?@#&$")
_TIGHT = {":", "**", "^"}  # written without spaces around them


def quote_atom(name: str) -> str:
    """``name`` as an atom token: bare when possible, else single-quoted."""
    if name == "[]" or (_PLAIN_ATOM.match(name) and name not in _WORD_OPS):
        return name
    body = name.replace("\\", "\\\\").replace("'", "\\'").replace("\n", "\\n").replace("\t", "\\t")
    return f"'{body}'"


def format_float(value: float) -> str:
    """Shortest text that reads back as the same float, always with a ``.``."""
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "1.0e999" if value > 0 else "-1.0e999"
    text = repr(value)
    mantissa, _, exponent = text.partition("e")
    if "." not in mantissa:
        mantissa += ".0"
    if exponent:
        return f"{mantissa}e{int(exponent)}"
    return mantissa


def format_number(value: int | float) -> str:
    return str(value) if isinstance(value, int) else format_float(value)


def _var_name(var: Var) -> str:
    if var.name == "_" or var.serial == 0:
        return var.name
    return f"_{var.name}_{var.serial}" if var.serial > 0 else var.name


def _join(left: str, op: str, right: str) -> str:
    """``left op right`` with spaces where the operator needs them."""
    if op == ",":
        return f"{left}, {right}"
    if op in _TIGHT:
        sep_l = " " if left and left[-1] in _SYMBOL_CHARS else ""
        sep_r = " " if right and right[0] in _SYMBOL_CHARS else ""
        return f"{left}{sep_l}{op}{sep_r}{right}"
    return f"{left} {op} {right}"


def term_to_text(term: Term, priority: int = 1200) -> str:
    """Prolog text for ``term`` in a context that allows ``priority``."""
    if isinstance(term, Var):
        return _var_name(term)
    if isinstance(term, Num):
        return format_number(term.value)
    if isinstance(term, Atom):
        text = quote_atom(term.name)
        if term.name in INFIX or term.name in PREFIX:
            return text if text.startswith("'") else f"'{term.name}'"
        return text
    return _struct_text(term, priority)


def _list_text(term: Struct) -> str:
    items = []
    tail: Term = term
    while isinstance(tail, Struct) and tail.name == CONS and len(tail.args) == 2:
        items.append(term_to_text(tail.args[0], ARG_PRIORITY))
        tail = tail.args[1]
    body = ", ".join(items)
    if tail == Atom("[]"):
        return f"[{body}]"
    return f"[{body}|{term_to_text(tail, ARG_PRIORITY)}]"


def _struct_text(term: Struct, priority: int) -> str:
    name, args = term.name, term.args
    if name == CONS and len(args) == 2:
        return _list_text(term)
    if len(args) == 2 and name in INFIX:
        prec, kind = INFIX[name]
        left_max = prec if kind == "yfx" else prec - 1
        right_max = prec if kind == "xfy" else prec - 1
        text = _join(term_to_text(args[0], left_max), name, term_to_text(args[1], right_max))
        return f"({text})" if prec > priority else text
    if len(args) == 1 and name in PREFIX:
        prec, kind = PREFIX[name]
        arg_max = prec if kind == "fy" else prec - 1
        arg = term_to_text(args[0], arg_max)
        # `- 3` and `- 3**2` must not glue into the number -3
        needs_space = name == "-" and arg[:1].isdigit() or arg[:1] in _SYMBOL_CHARS or name.isalpha()
        if arg.startswith("("):
            needs_space = name == "-"
        text = f"{name} {arg}" if needs_space or name != "-" else f"{name}{arg}"
        return f"({text})" if prec > priority else text
    inner = ", ".join(term_to_text(a, ARG_PRIORITY) for a in args)
    functor = "'[]'" if name == "[]" else quote_atom(name)  # `[](x)` is not a term
    return f"{functor}({inner})"


def feature_text(feature: Term) -> str:
    """A feature id as written in theories: ``r_pos``, ``obj_pos(obst)/2``."""
    if isinstance(feature, Struct) and feature.name == "/" and len(feature.args) == 2:
        left, right = feature.args
        if isinstance(right, Num) and isinstance(right.value, int) and right.value >= 0:
            return f"{term_to_text(left, 400)}/{right.value}"
    return term_to_text(feature)


_TEST_OPS = {"=", "\\=", ">=", "=<"}


def condition_text(test: Term) -> str:
    """A condition test as written in theories (feature ids as in ``action_changes``).

    >>> from evolt_cli.syntax.terms import Atom, Num, Struct
    >>> grab = Struct("/", (Atom("obj_grab"), Num(1)))
    >>> condition_text(Struct("=", (grab, Atom("none"))))
    'obj_grab/1 = none'
    >>> condition_text(Struct("\\\\+", (Struct("clear_ahead", (Atom("r_pos"),)),)))
    '\\\\+ clear_ahead(r_pos)'
    """
    if isinstance(test, Struct):
        if test.name in _TEST_OPS and len(test.args) == 2:
            return f"{feature_text(test.args[0])} {test.name} {term_to_text(test.args[1], 699)}"
        if test.name == "\\+" and len(test.args) == 1:
            return "\\+ " + condition_text(test.args[0])
        if len(test.args) == 1:
            return f"{quote_atom(test.name)}({feature_text(test.args[0])})"
    return term_to_text(test)
