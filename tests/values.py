"""Short constructors for typed data values, shared by the engine and std tests."""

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
