"""Short constructors for typed data values and feature ids, shared by the tests."""

from evolt_cli.syntax.parser import parse_text
from evolt_cli.syntax.terms import Atom, Num, mklist
from evolt_cli.knowledge.types import Value


def n(x):
    return Value(Num(x), "num")


def ang(x):
    return Value(Num(x), "angle")


def pos(x, y):
    return Value(mklist([Num(x), Num(y)]), "pos")


def b(x):
    return Value(Num(x), "bool")


def o(name):
    return Value(Atom(name), "obj")


def fid(text: str):
    """A feature id as written in theories, e.g. ``obj_pos(param(1))/2``."""
    return parse_text(f"f({text}).", "<test>")[0].args[0]
