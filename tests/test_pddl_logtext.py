"""The snapshots import pddl writes (evolt_cli/pddl/logtext.py): the episode's way against the plain one.

:func:`episode_snapshots` makes each entry's text once per episode and puts
a state's true atoms and fluents into a list of false entries;
:func:`snapshot_text` makes every entry of one state afresh and sorts them.
On any run of states (atoms that hold now and then, fluents that come and
go, ints and floats of equal value, names that need quotes) the two write
the same text.
"""

from __future__ import annotations

from hypothesis import given, settings, strategies as st

from evolt_cli.pddl.logtext import State, episode_snapshots, snapshot_text

names = st.sampled_from(["at", "in", "fuel-used", "Load", "empty", "x", "drive_time"])
objects = st.sampled_from(["t1", "t2", "l1", "city-2", "Depot", "o"])
keys = st.builds(lambda n, objs: (n, *objs), names, st.lists(objects, max_size=2))
values = st.one_of(st.integers(-3, 3), st.sampled_from([0.0, 1.0, -2.5, 1e20, 0.1]))


@st.composite
def runs(draw):
    """A run of states over one episode's atoms and fluents; a name is a predicate or a function, never both."""
    ks = draw(st.lists(keys, unique=True, max_size=8))
    functions = draw(st.sets(names))
    atoms = sorted(k for k in ks if k[0] not in functions)
    fluents = [k for k in ks if k[0] in functions]
    states = []
    for _ in range(draw(st.integers(1, 4))):
        holds = frozenset(a for a in atoms if draw(st.booleans()))
        present = sorted((f, draw(values)) for f in fluents if draw(st.integers(0, 4)))  # now and then missing
        states.append(State(holds, tuple(present)))
    somewhere = sorted(set().union(*(s.atoms for s in states)))
    return states, draw(st.sampled_from([somewhere, atoms]))


@settings(max_examples=400, deadline=None)
@given(runs())
def test_the_episode_writes_every_snapshot_as_the_plain_way(run):
    states, atoms = run
    assert episode_snapshots(states, atoms) == [snapshot_text(2 * k + 1, s, atoms) for k, s in enumerate(states)]


def test_a_snapshot_text():
    state = State(frozenset({("at", "t1", "l1")}), ((("fuel-used",), 1.0), (("load", "t1"), 2)))
    atoms = [("at", "t1", "l1"), ("at", "t1", "l2")]
    expected = ("state_spec(3, [\n    [at, t1, l1, 1:bool],\n    [at, t1, l2, 0:bool],\n    ['fuel-used', 1.0:num],\n"
                "    [load, t1, 2:num]\n]).\n")
    assert snapshot_text(3, state, atoms) == expected
    assert episode_snapshots([State(frozenset(), ()), state], atoms)[1] == expected
    assert episode_snapshots([State(frozenset(), ())], []) == ["state_spec(1, []).\n"]
