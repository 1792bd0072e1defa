"""PDDL domains and problems, read with the PyPI ``pddl`` package.

The ``pddl`` package (AI-Planning/pddl, a Lark LALR grammar) parses the text;
this module turns what it builds into the small model the importer, the
simulator and the exporter share (:class:`Domain`, :class:`Problem`), and
every refusal of the package into a located :class:`~evolt_cli.errors.EvoltError`.

**Reading leniently where PDDL is lenient.**  Three things the package refuses
although published domains write them, each handled without moving a
character, so that the package's line and column stay the file's:

* PDDL is case-insensitive, the grammar's keywords are lower case: the text
  is lower-cased before parsing (same length);
* ``?f1 ?f2 -farm`` (the type glued to its dash, as numeric-sam's domains
  write it) is given the blank it lacks, ``?f1 ?f2 - farm``; positions the
  package reports after it on that line are moved back by one column;
* a missing ``(:requirements ...)`` entry: EVOLT reads what the file says
  rather than checking what it promises to a planner, so the transformer
  below (a subclass of the package's) takes every requirement as declared;
  it also accepts an action without ``:precondition`` or ``:effect``
  (0.5.1 fails on those with a ``TypeError``) and refuses a predicate or
  function declared twice (which the package keeps silently).

**Errors.**  A Lark error carries the line and column: the message says what
the grammar expected there.  The package's own errors (an undeclared
predicate, a keyword used as a name) carry a message only: it is located at
the first occurrence of the name it quotes.  A ``:durative-action`` is named as
such.  Nesting deeper than Python's recursion allows is a located error too.

Numbers: the package's grammar reads unsigned decimals only (``2``, ``0.5``);
``-2`` or ``1e9`` in a domain or a problem is a located error saying so.
Every number read is kept exact (:class:`~fractions.Fraction` of its text).
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Callable

from ..errors import DataError, ParseError, Pos, Related
from ..syntax.parser import read_source

OBJECT = "object"


@dataclass(frozen=True, slots=True)
class Signature:
    """A predicate, function or action: its name and typed parameters."""

    name: str
    params: tuple[tuple[str, str], ...]  # (?var, type)
    pos: Pos


@dataclass(frozen=True, slots=True)
class Action:
    """An action schema; ``precondition`` and ``effect`` are the ``pddl`` package's formulas."""

    signature: Signature
    precondition: Any
    effect: Any


@dataclass
class Domain:
    name: str
    file: str
    types: dict[str, str] = field(default_factory=dict)  # type -> parent ("object" at the top)
    constants: dict[str, str] = field(default_factory=dict)  # name -> type
    predicates: dict[str, Signature] = field(default_factory=dict)
    functions: dict[str, Signature] = field(default_factory=dict)
    actions: dict[str, Action] = field(default_factory=dict)
    src: "Source | None" = None


@dataclass
class Problem:
    name: str
    domain_name: str
    file: str
    objects: dict[str, str]  # name -> type (domain constants included)
    atoms: frozenset[tuple[str, ...]]
    fluents: dict[tuple[str, ...], Fraction]
    goal: Any
    metric_functions: frozenset[str]
    src: "Source | None" = None
    floats: frozenset[tuple[str, ...]] = frozenset()  # fluents whose :init value is written with a point


# --------------------------------------------------------------------------
# The package, made lenient
# --------------------------------------------------------------------------


class _Twice(Exception):
    def __init__(self, what: str, name: str) -> None:
        super().__init__(f"{what} {name} is declared twice")
        self.what, self.name = what, name


def _parsers() -> tuple[Callable[[str], Any], Callable[[str], Any]]:
    """The domain and problem parsers (each built once, when first used: building a grammar takes 0.3 s)."""
    global _PARSERS
    if _PARSERS is None:
        from pddl.parser.domain import DomainParser, DomainTransformer
        from pddl.parser.problem import ProblemParser
        from pddl.logic.base import And
        from pddl.requirements import Requirements

        every = set(Requirements)

        class Lenient(DomainTransformer):  # type: ignore[misc]
            def __init__(self, *args: Any, **kwargs: Any) -> None:
                super().__init__(*args, **kwargs)
                self._extended_requirements = set(every)

            def requirements(self, args: Any) -> dict:
                super().requirements(args)
                self._extended_requirements = set(every)
                return dict(requirements=every)

            def predicates(self, args: Any) -> dict:
                names = [p.name for p in args[2:-1]]
                for i, n in enumerate(names):
                    if n in names[:i]:
                        raise _Twice("predicate", str(n))
                return super().predicates(args)

            def functions(self, args: Any) -> dict:
                names = [f.name for f in args[2]]
                for i, n in enumerate(names):
                    if n in names[:i]:
                        raise _Twice("function", str(n))
                return super().functions(args)

            def action_def(self, args: Any) -> Any:
                body = args[5]
                children = [c for c in body.children if c is not None]
                keys = {str(c) for c in children[::2]}
                for key in (":precondition", ":effect"):  # missing: the empty conjunction
                    if key not in keys:
                        children += [key, And()]
                body.children = children
                if args[4] is None:
                    args = [*args[:4], [], *args[5:]]
                return super().action_def(args)

            def domain(self, args: Any) -> Any:
                return super().domain([*args[:-1], dict(requirements=every), args[-1]])

        class LenientDomainParser(_cached(DomainParser)):  # type: ignore[misc]
            transformer_cls = Lenient

        def fresh(make: Callable[[], Any]) -> Callable[[str], Any]:
            built: list[Any] = []  # each grammar is built on first use: a trajectory import never reads a problem

            def parse(text: str) -> Any:
                if not built:
                    built.append(make())
                parser = built[0]
                parser._transformer.__init__()  # a failed parse leaves the transformer half-way
                return parser(text)

            return parse

        _PARSERS = (fresh(LenientDomainParser), fresh(_cached(ProblemParser)))
    return _PARSERS


def _cached(parser_cls: type) -> type:
    """The package's parser class, its Lark grammar kept built in the user's cache folder.

    ``BaseParser.__init__`` of the package (0.5.x) builds the Lark LALR parser
    of its grammar for the class's start symbol, which takes about 0.35 s of
    every run; here the same parser is built with Lark's ``cache``: kept, as
    EVOLT's own grammar is (:func:`~evolt_cli.syntax.larkparse`), in the
    user's own cache folder (:func:`~evolt_cli.resources.cache_file`; none:
    built every time), under a name of the package's and Lark's versions.
    Lark checks the file against the grammar text, its options, the grammar
    files it imports and its own version, and builds again when any differs,
    so a cached parser reads every text as a fresh one does (a test compares
    both, errors included).
    """
    import lark
    import pddl
    from lark import Lark, Transformer
    from pddl.parser import GRAMMAR_FILE, PARSERS_DIRECTORY

    from .. import resources

    class Cached(parser_cls):  # type: ignore[misc, valid-type]
        def __init__(self) -> None:
            Transformer.__init__(self)  # what BaseParser.__init__ does, with the cache
            self._transformer = self.transformer_cls()
            name = f"pddl{pddl.__version__}-{self.start_symbol}-lark{lark.__version__}-py{sys.version_info[0]}{sys.version_info[1]}.cache"
            cache = resources.cache_file(name)
            self._parser = Lark(GRAMMAR_FILE.read_text(), parser="lalr", import_paths=[PARSERS_DIRECTORY],
                                start=self.start_symbol, transformer=self._transformer, cache=cache or False)

    Cached.__name__ = Cached.__qualname__ = "Cached" + parser_cls.__name__
    return Cached


_PARSERS: tuple[Callable[[str], Any], Callable[[str], Any]] | None = None
_GLUED = re.compile(r"(?<=\s)-(?=[a-z])")
_COMMENT = re.compile(r";[^\n]*")


@dataclass(frozen=True, slots=True)
class Source:
    """A PDDL file's text as the package reads it, and the way back to the file's columns."""

    file: str
    text: str
    inserted: dict[int, tuple[int, ...]]  # line -> columns (of ``text``) of the blanks added there

    def pos(self, offset: int) -> Pos:
        """The file position of ``offset`` in ``text``."""
        line = self.text.count("\n", 0, offset) + 1
        return self.fix(line, offset - (self.text.rfind("\n", 0, offset) + 1) + 1)

    def fix(self, line: int, column: int) -> Pos:
        return Pos(self.file, line, column - sum(1 for c in self.inserted.get(line, ()) if c < column))

    def locate(self, name: str, start: int = 0) -> Pos:
        """The position of the symbol ``name`` (the file's first line when it is not there)."""
        at = _find(self.text, name.lower(), start)
        return self.pos(at) if at is not None else Pos(self.file, 1, 1)


def source(path: str, text: str) -> Source:
    """Lower-cased (PDDL is case-insensitive), comments blanked, glued dashes given their blank."""
    text = _COMMENT.sub(lambda m: " " * len(m.group()), text.lower())
    inserted: dict[int, list[int]] = {}
    parts, last = [], 0
    for m in _GLUED.finditer(text):
        parts.append(text[last : m.end()])
        new_offset = sum(map(len, parts))
        line = text.count("\n", 0, m.end()) + 1
        column = new_offset - ("".join(parts).rfind("\n") + 1) + 1
        inserted.setdefault(line, []).append(column)
        parts.append(" ")
        last = m.end()
    parts.append(text[last:])
    return Source(path, "".join(parts), {k: tuple(v) for k, v in inserted.items()})


def _find(text: str, name: str, start: int = 0) -> int | None:
    """Where the symbol ``name`` first stands in ``text`` (from ``start``), as a whole token."""
    m = re.compile(r"(?<![\w?:-])" + re.escape(name) + r"(?![\w-])").search(text, start)
    return m.start() if m else None


def _call(parse: Callable[[str], Any], src: Source, what: str) -> Any:
    """``parse(text)``, every failure a located error (the package also sets ``sys.tracebacklimit``)."""
    from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

    text, file = src.text, src.file
    limit = getattr(sys, "tracebacklimit", None)
    hint = f"the PDDL reader (the pddl package) expects a PDDL 2.1 {what}"
    try:
        return parse(text)
    except _Twice as err:
        first = src.locate(err.name)
        second = src.locate(err.name, (_find(text, err.name) or 0) + 1)
        raise DataError(str(err), second, "declare it once", (Related(first, "first declared here"),)) from None
    except UnexpectedInput as err:
        pos = src.fix(getattr(err, "line", 1) or 1, getattr(err, "column", 1) or 1)
        offset = getattr(err, "pos_in_stream", None)
        rest = text[offset : offset + 40] if isinstance(offset, int) else ""
        if rest.startswith(":durative-action"):
            raise DataError("durative actions are not read", pos, "EVOLT reads instantaneous :action definitions") from None
        if isinstance(err, UnexpectedToken):
            got = str(err.token) or "the end of the file"
            expected = sorted(err.expected or ())
        elif isinstance(err, UnexpectedCharacters):
            got = text[err.pos_in_stream] if err.pos_in_stream < len(text) else "the end of the file"
            expected = sorted(err.allowed or ())
        elif isinstance(err, UnexpectedEOF):
            got, expected = "the end of the file", sorted(err.expected or ())
        else:
            got, expected = "this", []
        after_digit = isinstance(offset, int) and offset > 0 and text[offset - 1].isdigit()
        if (got == "-" and "NUMBER" in expected) or (re.fullmatch(r"e[-+]?[0-9]*", got) and after_digit):
            start = offset if isinstance(offset, int) else 0
            while after_digit and start > 0 and (text[start - 1].isdigit() or text[start - 1] == "."):
                start -= 1
            pos = src.pos(start) if after_digit else pos
            raise DataError(
                f"cannot read the number here ({text[start:start + 40].split()[0].rstrip(')')!r})",
                pos,
                "numbers in a PDDL domain or problem are unsigned decimals (2, 0.5): no sign, no exponent",
            ) from None
        words = ", ".join(_TERMINALS.get(e, e.lower()) for e in expected[:8])
        raise ParseError(f"unexpected {got!r} in this PDDL {what}" + (f"; expected {words}" if words else ""), pos, hint) from None
    except RecursionError:
        raise DataError(f"this PDDL {what} is nested too deeply to read", Pos(file, 1, 1), "flatten nested (and ...) forms") from None
    except Exception as err:  # the package's own refusals carry a message, no position
        message = str(err).strip() or type(err).__name__
        quoted = re.findall(r"'([^']+)'", message)
        pos = src.locate(quoted[0]) if quoted else Pos(file, 1, 1)
        raise DataError(f"the PDDL {what} is refused: {message}", pos, hint) from None
    finally:
        if limit is None:
            if hasattr(sys, "tracebacklimit"):
                del sys.tracebacklimit
        else:
            sys.tracebacklimit = limit


_TERMINALS = {"RPAR": "')'", "LPAR": "'('", "NAME": "a name", "NUMBER": "a number", "VARIABLE": "a ?variable"}


def _type(tags: Any) -> str:
    tags = sorted(str(t) for t in tags or ())
    if not tags:
        return OBJECT
    return tags[0] if len(tags) == 1 else "(either " + " ".join(tags) + ")"


def _signature(src: Source, name: str, terms: Any, start: int = 0) -> Signature:
    params = tuple((f"?{t.name}", _type(t.type_tags)) for t in terms)
    return Signature(name, params, src.locate(name, start))


def number(value: Any) -> Fraction:
    """A number the package read, exact: ``0.1`` is 1/10 (from its shortest text)."""
    return Fraction(str(value))


def read_domain(path: str) -> Domain:
    """The PDDL domain at ``path``; errors located in it."""
    src = source(path, read_source(path))
    text = src.text
    if re.match(r"\s*\(\s*define\s*\(\s*problem\b", text):
        raise DataError("expected (domain NAME), this is a problem file", src.locate("problem"), "give the domain file first")
    parsed = _call(_parsers()[0], src, "domain")
    domain = Domain(str(parsed.name), path, src=src)
    domain.types = {str(t): str(p) if p else OBJECT for t, p in sorted(parsed.types.items())}
    domain.constants = {str(c.name): _type(c.type_tags) for c in sorted(parsed.constants, key=lambda c: str(c.name))}
    preds_at = text.find(":predicates")
    for p in sorted(parsed.predicates, key=lambda p: str(p.name)):
        domain.predicates[str(p.name)] = _signature(src, str(p.name), p.terms, max(preds_at, 0))
    funcs_at = text.find(":functions")
    for f in sorted(parsed.functions, key=lambda f: str(f.name)):
        domain.functions[str(f.name)] = _signature(src, str(f.name), f.terms, max(funcs_at, 0))
    for name in sorted(domain.predicates.keys() & domain.functions.keys()):
        raise DataError(f"{name} is both a predicate and a function", domain.functions[name].pos, "rename one of them")
    for a in sorted(parsed.actions, key=lambda a: str(a.name)):
        start = text.find(":action")
        sig = _signature(src, str(a.name), a.parameters, max(start, 0))
        domain.actions[sig.name] = Action(sig, a.precondition, a.effect)
        _declared(domain, src, a, max(start, 0))
    return domain


def _declared(domain: Domain, src: Source, action: Any, start: int) -> None:
    """Every predicate and function an action uses is declared (the package does not check)."""
    todo = [action.precondition, action.effect]
    while todo:
        x = todo.pop()
        kind = type(x).__name__
        table, what = {"Predicate": (domain.predicates, "predicate"), "NumericFunction": (domain.functions, "function")}.get(kind, (None, ""))
        if table is not None:
            if str(x.name) not in table:
                at = _find(src.text, f"({x.name}", start)
                pos = src.pos(at + 1) if at is not None else src.locate(str(x.name), start)
                raise DataError(f"{what} {x.name} is not declared", pos, f"declare it in (:{what}s ...)", (Related(domain.actions[str(action.name)].signature.pos, f"in action {action.name}"),))
            continue
        for attr in ("operands", "argument", "condition", "effect"):
            child = getattr(x, attr, None)
            if child is None:
                continue
            todo.extend(child if isinstance(child, (tuple, list)) else [child])


def read_problem(path: str, domain: Domain) -> Problem:
    """The PDDL problem at ``path``, for ``domain``; errors located in the problem file."""
    from pddl.logic.functions import EqualTo, NumericFunction, NumericValue
    from pddl.logic.predicates import Predicate

    src = source(path, read_source(path))
    text = src.text
    if re.match(r"\s*\(\s*define\s*\(\s*domain\b", text):
        raise DataError("expected (problem NAME), this is a domain file", src.locate("domain"), "give PROBLEM PLAN pairs after the domain")
    parsed = _call(_parsers()[1], src, "problem")
    if str(parsed.domain_name) != domain.name:
        raise DataError(
            f"this problem is for domain {parsed.domain_name}, not {domain.name}",
            src.locate(str(parsed.domain_name), max(text.find(":domain"), 0)),
            f"give problems of {domain.file}",
            (Related(domain.src.locate(domain.name), "the domain is named here"),),
        )
    objects = dict(domain.constants)
    for c in parsed.objects:
        objects[str(c.name)] = _type(c.type_tags)
    for name, t in objects.items():
        if t != OBJECT and t not in domain.types:
            raise DataError(f"object {name} has type {t}, which the domain does not declare", src.locate(name), "declare the type in (:types ...)")
    atoms: set[tuple[str, ...]] = set()
    fluents: dict[tuple[str, ...], Fraction] = {}
    floats: set[tuple[str, ...]] = set()
    init_at = max(text.find(":init"), 0)
    for item in parsed.init:
        if isinstance(item, Predicate):
            ground = (str(item.name), *(str(t.name) for t in item.terms))
            _check_ground(ground, domain.predicates, "predicate", objects, src, init_at)
            atoms.add(ground)
        elif isinstance(item, EqualTo) and isinstance(item.operands[0], NumericFunction) and isinstance(item.operands[1], NumericValue):
            f = item.operands[0]
            ground = (str(f.name), *(str(t.name) for t in f.terms))
            _check_ground(ground, domain.functions, "function", objects, src, init_at)
            fluents[ground] = number(item.operands[1].value)
            if isinstance(item.operands[1].value, float):
                floats.add(ground)
        else:
            raise DataError(f"cannot read {item} in :init", src.locate(":init"), "write atoms (p o1 ..) and (= (f o1 ..) number)")
    metric = frozenset()
    if parsed.metric is not None:
        metric = frozenset(str(f.name) for f in _functions_in(parsed.metric.expression))
    return Problem(str(parsed.name), str(parsed.domain_name), path, objects, frozenset(atoms), fluents, parsed.goal, metric, src, frozenset(floats))


def _check_ground(ground: tuple[str, ...], table: dict[str, Signature], what: str, objects: dict[str, str], src: Source, start: int) -> None:
    name, *args = ground
    if name not in table:
        raise DataError(f"{what} {name} is not declared in the domain", src.locate(name, start), "the problem must use the domain's names")
    if len(args) != len(table[name].params):
        raise DataError(f"{what} {name} takes {len(table[name].params)} argument(s), not {len(args)}", src.locate(name, start))
    for a in args:
        if a not in objects:
            raise DataError(f"object {a} is not declared", src.locate(a, start), "declare it in (:objects ...)")


def _functions_in(expr: Any) -> list[Any]:
    from pddl.logic.functions import BinaryFunction, NumericFunction

    out, todo = [], [expr]
    while todo:
        x = todo.pop()
        if isinstance(x, NumericFunction):
            out.append(x)
        elif isinstance(x, BinaryFunction):
            todo.extend(x.operands)
    return out
