"""The fast reader's gaps: the text Lark reads, and the merge of its clauses with the fast facts.

:mod:`~evolt_cli.logs.fastread` reads the regular facts of a text itself and
leaves every other stretch (a *gap*: ``(index_in_facts, start, stop,
(stop_line, stop_col), fact_end)``) to Lark.  :func:`gap_text` is the text
Lark is given: the gaps in place and everything else blank, newlines kept, so
every line and column is that of the whole text (with ``sentinels``, the fact
after each gap is the clause ``x(0).`` spread over its place, see
:mod:`~evolt_cli.logs.gaperrors`).  :func:`merge_facts` then records the fast
facts and Lark's clauses in file order: a clause belongs to the gap whose text
holds its position, and the episode markers of both set the episode of what
follows them.
"""

from __future__ import annotations

from .records import ActionFact, Reader, Snapshot

__all__ = ["blank_between", "gap_text", "merge_facts"]


def gap_text(text: str, gaps: list, sentinels: bool = False) -> str:
    """The gaps in place, everything else blank (line and column kept).

    With ``sentinels``, the fact right after each gap is not blanked but
    replaced by the clause ``x(0).`` spread over its place (its first
    three and last two characters, newlines kept), see
    :func:`~evolt_cli.logs.gaperrors.whole_text_errors`.
    """
    pieces = []
    prev = 0
    for _, start, stop, _end, fact_end in gaps:
        pieces.append(blank_between(text, prev, start))
        pieces.append(text[start:stop])
        prev = stop
        if sentinels and fact_end is not None:
            pieces.append("x(0")
            pieces.append(blank_between(text, stop + 3, fact_end - 2))
            pieces.append(").")
            prev = fact_end
    return "".join(pieces)


def blank_between(text: str, start: int, stop: int) -> str:
    """Layout standing for ``text[start:stop]``: its newlines, then blanks up to ``stop``'s column."""
    nl = text.count("\n", start, stop)
    if nl:
        return "\n" * nl + " " * (stop - text.rfind("\n", start, stop) - 1)
    return " " * (stop - start)


def merge_facts(reader: Reader, facts: list, gaps: list, clauses, episode: str) -> str:
    """Record the fast ``facts`` and Lark's ``clauses`` of the ``gaps`` in ``reader``, in file order; return the episode at the end."""
    snapshots = reader.snapshots
    actions = reader.actions
    if not gaps:
        for fact in facts:
            cls = type(fact)
            if cls is Snapshot:
                snapshots.append(fact)
            elif cls is ActionFact:
                actions.append(fact)
            else:
                episode = fact
        return episode
    # Lark clauses belong to the gap whose text holds their position.
    bounds = [(index, end) for index, _start, _stop, end, _fact_end in gaps]
    ci = 0
    nclauses = len(clauses)
    gi = 0
    ngaps = len(bounds)
    for i in range(len(facts) + 1):
        while gi < ngaps and bounds[gi][0] == i:
            stop = bounds[gi][1]
            while ci < nclauses and (clauses[ci].pos.line, clauses[ci].pos.column) < stop:
                episode = reader.read_fact(clauses[ci], episode)
                ci += 1
            gi += 1
        if i == len(facts):
            break
        fact = facts[i]
        cls = type(fact)
        if cls is str:
            episode = fact
        elif cls is Snapshot:
            if fact.episode != episode:
                fact = Snapshot(episode, fact.time, fact.entries, fact.pos, fact.shape, fact.at)
            snapshots.append(fact)
        else:
            if fact.episode != episode:
                fact = ActionFact(fact.name, episode, fact.time, fact.params, fact.pos)
            actions.append(fact)
    while ci < nclauses:  # cannot happen: every clause lies in some gap
        episode = reader.read_fact(clauses[ci], episode)
        ci += 1
    return episode
