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

from .lexis import SYMBOL_CHARS
from .terms import CONS, QUOTED_NIL, Atom, Num, Struct, Term, Var

INFIX: dict[str, tuple[int, str]] = {
    ":-": (1200, "xfx"),
    ";": (1100, "xfy"),
    "->": (1050, "xfy"),
    ",": (1000, "xfy"),
    **{op: (700, "xfx") for op in ("=", "\\=", "==", "\\==", "=..", "is", "=:=", "=\\=", "<", ">", "=<", ">=")},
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
_SYMBOL_CHARS = frozenset(SYMBOL_CHARS)
_TIGHT = {":", "**", "^"}  # written without spaces around them


def quote_atom(name: str) -> str:
    """``name`` as an atom token: bare when possible, else single-quoted."""
    if name == "[]" or (_PLAIN_ATOM.match(name) and name not in _WORD_OPS):
        return name
    if name == QUOTED_NIL:
        return "'[]'"
    return "'" + "".join(_escape(c) for c in name) + "'"


_CHAR_ESCAPES = {"\\": "\\\\", "'": "\\'", "\n": "\\n", "\t": "\\t"}


def _escape(char: str) -> str:
    """One character inside a quoted atom: escaped when SWI-Prolog would not read it plainly."""
    found = _CHAR_ESCAPES.get(char)
    if found is not None:
        return found
    return char if char.isprintable() or char == " " else f"\\x{ord(char):x}\\"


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
    if op in _TIGHT or op == "/" and right.isdigit():  # obj_grab/1, as feature ids are written
        sep_l = " " if left and left[-1] in _SYMBOL_CHARS else ""
        sep_r = " " if right and right[0] in _SYMBOL_CHARS else ""
        return f"{left}{sep_l}{op}{sep_r}{right}"
    return f"{left} {op} {right}"


def term_to_text(term: Term, priority: int = 1200) -> str:
    """Prolog text for ``term`` in a context that allows ``priority``.

    Iterative (an explicit stack of tasks), so however deep a term is nested
    the printer never reaches Python's recursion limit: an error message may
    quote a term just under the parser's nesting limit.
    """
    out: list[str] = []
    tasks: list[tuple] = [(term, priority)]
    while tasks:
        task = tasks.pop()
        if len(task) == 3:  # (combine, count, None): join the last `count` texts
            combine, count, _ = task
            parts = out[len(out) - count :] if count else []
            del out[len(out) - count :]
            out.append(combine(parts))
            continue
        t, prio = task
        if not isinstance(t, Struct):
            out.append(_leaf_text(t))
            continue
        combine, children = _struct_plan(t, prio)
        tasks.append((combine, len(children), None))
        tasks.extend(reversed(children))
    return out[0]


def _leaf_text(term: Term) -> str:
    if isinstance(term, Var):
        return _var_name(term)
    if isinstance(term, Num):
        return format_number(term.value)
    text = quote_atom(term.name)
    if term.name in INFIX or term.name in PREFIX:
        return text if text.startswith("'") else f"'{term.name}'"
    return text


def _struct_plan(term: Struct, priority: int):
    """How to print ``term``: a function of its children's texts, and the children ``(term, priority)``."""
    name, args = term.name, term.args
    if name == CONS and len(args) == 2:
        items: list[Term] = []
        tail: Term = term
        while isinstance(tail, Struct) and tail.name == CONS and len(tail.args) == 2:
            items.append(tail.args[0])
            tail = tail.args[1]
        children = [(item, ARG_PRIORITY) for item in items]
        if tail == Atom("[]"):
            return (lambda parts: "[" + ", ".join(parts) + "]"), children
        children.append((tail, ARG_PRIORITY))
        return (lambda parts: "[" + ", ".join(parts[:-1]) + "|" + parts[-1] + "]"), children
    if len(args) == 2 and name in INFIX:
        prec, kind = INFIX[name]
        left_max = prec if kind == "yfx" else prec - 1
        right_max = prec if kind == "xfy" else prec - 1

        def infix(parts: list[str]) -> str:
            text = _join(parts[0], name, parts[1])
            return f"({text})" if prec > priority else text

        return infix, [(args[0], left_max), (args[1], right_max)]
    if len(args) == 1 and name in PREFIX:
        prec, kind = PREFIX[name]
        arg_max = prec if kind == "fy" else prec - 1

        def prefix(parts: list[str]) -> str:
            arg = parts[0]
            # `- 3` and `- 3**2` must not glue into the number -3
            needs_space = name == "-" and arg[:1].isdigit() or arg[:1] in _SYMBOL_CHARS or name.isalpha()
            if arg.startswith("("):
                needs_space = name == "-"
            text = f"{name} {arg}" if needs_space or name != "-" else f"{name}{arg}"
            return f"({text})" if prec > priority else text

        return prefix, [(args[0], arg_max)]
    functor = "'[]'" if name == "[]" else quote_atom(name)  # `[](x)` is not a term
    return (lambda parts: f"{functor}(" + ", ".join(parts) + ")"), [(a, ARG_PRIORITY) for a in args]
