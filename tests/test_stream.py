"""Streaming (bounded memory) learns exactly what learning in memory learns."""

from __future__ import annotations

import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from evolt_cli.tasks import learn as learn_module
from evolt_cli.logs import stream
from evolt_cli.logs.read import ActionFact, Snapshot, build_log
from evolt_cli.errors import EvoltError
from evolt_cli.tasks.learn import LearnOptions, learn
from evolt_cli.pipeline.occurrences import Occurrence, pair_actions, pair_stream
from evolt_cli.syntax.terms import Num
from evolt_cli.theory import to_prolog
from evolt_cli.knowledge.types import Value

from golden import ROOT, goldens


def both(files, bk, **options):
    opts = LearnOptions(**options)
    memory = learn(files, bk, options=opts, stream=False)
    streamed = learn(files, bk, options=opts, stream=True)
    return memory, streamed


@pytest.mark.parametrize("golden", goldens(), ids=lambda g: g.id)
def test_examples_stream_to_the_same_theory(golden, monkeypatch):
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(stream, "CHUNK_BYTES", 700)  # many chunks, cut everywhere
    args = golden.args()
    atol = float(args[args.index("--atol") + 1]) if "--atol" in args else 1e-9
    bk = [args[i + 1] for i, a in enumerate(args) if a == "--bk"]  # each task's own --bk files
    memory, streamed = both(golden.inputs(), bk, refine=golden.mode, atol=atol)
    assert to_prolog(streamed.theory) == to_prolog(memory.theory)
    assert streamed.summary == memory.summary
    assert not any("not streaming" in n for n in streamed.notes)


@pytest.fixture(scope="module")
def bench_log(tmp_path_factory):
    out = tmp_path_factory.mktemp("stream")
    cmd = [sys.executable, str(ROOT / "bench/gen.py"), "--snapshots", "900", "--episodes", "3", "--out", str(out)]
    subprocess.run(cmd, check=True, capture_output=True)
    return out


@pytest.mark.parametrize("refine", ["intersect", "changed"])
def test_multi_episode_log_streams_to_the_same_theory(bench_log, monkeypatch, refine):
    monkeypatch.setattr(stream, "CHUNK_BYTES", 4096)
    files = [str(bench_log / "states.pl"), str(bench_log / "actions.pl")]
    memory, streamed = both(files, [str(bench_log / "bk.pl")], refine=refine)
    assert to_prolog(streamed.theory) == to_prolog(memory.theory)


def test_unsorted_log_is_learned_in_memory_with_a_note(tmp_path):
    text = (ROOT / "data/robot/states.pl").read_text()
    blocks = text.split("state_spec(")
    shuffled = blocks[0] + "state_spec(" + "state_spec(".join(reversed(blocks[1:]))
    shuffled = shuffled.replace("]).state_spec(", "]).\nstate_spec(")
    (tmp_path / "states.pl").write_text(shuffled + "\n")
    files = [str(tmp_path / "states.pl"), str(ROOT / "data/robot/actions.pl")]
    memory, streamed = both(files, [str(ROOT / "bk/robot.pl")])
    assert to_prolog(streamed.theory) == to_prolog(memory.theory)
    assert any("not streaming" in n and "time stamps decrease" in n for n in streamed.notes)


def test_bad_input_reports_the_same_errors_when_streaming(tmp_path):
    bad = tmp_path / "bad.pl"
    bad.write_text("state_spec(1, [[x, 1:num]]).\naction(go, 2, [3:nosuch]).\nstate_spec(3, [[x, 2:num]).\n")
    messages = []
    for mode in (False, True):
        with pytest.raises(EvoltError) as err:
            learn([str(bad)], stream=mode)
        messages.append(str(err.value))
    assert messages[0] == messages[1] and "nosuch" in messages[0]


# -- the streaming pairing automaton against the in-memory pairing -------------

times = st.lists(st.integers(0, 30), max_size=12)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["a", "b"]), times, times), min_size=1, max_size=3))
def test_pair_stream_agrees_with_pair_actions(episodes):
    snapshots, actions = [], []
    for episode, state_times, action_times in episodes:
        for t in sorted(set(state_times)):
            snapshots.append(Snapshot(episode, t, ()))
        for i, t in enumerate(action_times):
            actions.append(ActionFact(f"act{i % 2}", episode, t, (Value(Num(t), "num"),)))
    try:
        log = build_log(snapshots, actions, {}, (), [])
    except EvoltError:
        return  # e.g. the same episode listed twice with clashing times
    rank = {e: i for i, e in enumerate(log.snapshots)}
    every = [*(s for ss in log.snapshots.values() for s in ss), *log.actions]
    states_first = sorted(every, key=lambda f: (rank.get(f.episode, -1), f.time, isinstance(f, ActionFact)))
    actions_first = sorted(every, key=lambda f: (rank.get(f.episode, -1), f.time, isinstance(f, Snapshot)))
    if any(a.episode not in log.snapshots for a in log.actions):
        return  # actions in an episode without states: covered by the example tests

    def summary(items):
        out = []
        for item in items:
            a = item.action
            if isinstance(item, Occurrence):
                out.append((a.episode, a.time, a.name, "used", item.pre.time, item.post.time))
            else:
                out.append((a.episode, a.time, a.name, item.reason))
        return sorted(out)

    expected = summary(pair_actions(log))
    assert summary(pair_stream(states_first)) == expected
    assert summary(pair_stream(actions_first)) == expected


def test_a_name_keyed_only_late_in_the_log_restarts_with_the_right_keys(tmp_path, monkeypatch):
    lines = []
    for t in range(1, 80, 2):
        objects = "[obj_pos, [o1]:obj, [1, 2]:pos]" if t < 60 else "[obj_pos, [o1]:obj, [1, 2]:pos], [obj_pos, [o2]:obj, [5, 5]:pos]"
        lines.append(f"state_spec({t}, [[x, {t}:num], {objects}]).")
        lines.append(f"action(tick, {t + 1}, []).")
    (tmp_path / "log.pl").write_text("\n".join(lines) + "\n")
    monkeypatch.setattr(stream, "CHUNK_BYTES", 300)
    surveys = []
    real_survey = learn_module.survey
    monkeypatch.setattr(learn_module, "survey", lambda *a: surveys.append(1) or real_survey(*a))
    memory, streamed = both([str(tmp_path / "log.pl")], [])
    assert surveys == [1]  # the keys changed mid-stream: one full survey, then a clean pass
    assert to_prolog(streamed.theory) == to_prolog(memory.theory)
    assert streamed.inferred_keys == memory.inferred_keys == ("obj_pos",)
    assert "obj_pos(o1)" in to_prolog(streamed.theory)


def test_context_free_relations_are_recognised():
    from evolt_cli.knowledge.bk import knowledge_from_terms
    from evolt_cli.syntax.parser import parse_text
    from evolt_cli.pipeline.hypotheses import read_set

    bk = knowledge_from_terms(
        parse_text(
            "r1(X:num, Y:num) :- h(X, Y).\nh(X, Y) :- Y > X.\n"
            "r2(X:num, Y:num) :- g(X), Y > X.\ng(X) :- pre(x, X).\n"
            "r3(X:num, Y:num) :- G = true, call(G), Y > X.\n",
            "t.pl",
        ),
        "t.pl",
    )
    assert read_set(("r1", 2), bk.predicates) == ()  # context-free: remembered by its arguments
    assert read_set(("r2", 2), bk.predicates) != ()
    assert read_set(("r3", 2), bk.predicates) != ()


def test_min_support_streams_with_a_counting_pass(tmp_path, monkeypatch):
    """``--min-support P < 1`` streams in two passes (counts, then the fold), as memory does."""
    monkeypatch.syspath_prepend(str(ROOT / "bench"))
    import gen

    path = gen.noisy_support_log(80, tmp_path / "noisy.pl")
    monkeypatch.setattr(stream, "CHUNK_BYTES", 900)
    passes = []
    real = learn_module.change_totals
    monkeypatch.setattr(learn_module, "change_totals", lambda *a: passes.append(1) or real(*a))
    memory, streamed = both([str(path)], [], refine="changed", min_support=0.3)
    assert passes == [1, 1]
    assert not any("not streaming" in n for n in streamed.notes)
    assert to_prolog(streamed.theory) == to_prolog(memory.theory)
    assert "increased(_X:num, _Y:num)" in to_prolog(memory.theory)


# -- episode markers anywhere (issue 11) -----------------------------------

_LAYOUTS = [
    "{a}\n{m}\n{b}\n",  # the usual: a marker on a line of its own
    "{a} {m}\n{b}\n",  # after a fact on its line
    "{a}\n{m} {b}\n",  # before a fact on its line
    "{a}\n    {m}\n{b}\n",  # indented
    "{a}\n/* c */ {m} % c\n{b}\n",  # between comments
    "{a}\n{m}\n\n\n{b}\n",
]


@pytest.mark.parametrize("layout", _LAYOUTS)
@pytest.mark.parametrize("chunk", [40, 97, 1000])
def test_episode_markers_in_any_layout_stream_like_memory(tmp_path, monkeypatch, layout, chunk):
    monkeypatch.setattr(stream, "CHUNK_BYTES", chunk)
    def facts(e, times):
        return " ".join(f"state_spec({t}, [[x, {t * e}]]). action(inc, {t}, [])." for t in times)

    # the last facts of episode e-1, the marker of episode e, its first facts
    parts = [facts(1, range(1, 4)) + "\n"]
    for e in range(2, 5):
        parts.append(layout.format(a=facts(e - 1, range(4, 7)), m=f"episode(e{e}).", b=facts(e, range(1, 4))))
    parts.append(facts(4, range(4, 7)) + "\n")
    (tmp_path / "log.pl").write_text("".join(parts))
    memory, streamed = both([str(tmp_path / "log.pl")], [])
    assert not any("not streaming" in n for n in streamed.notes), streamed.notes
    assert to_prolog(streamed.theory) == to_prolog(memory.theory)
    assert streamed.summary == memory.summary


def test_read_text_returns_the_episode_in_force_at_the_end():
    from evolt_cli.knowledge.bk import load_bk
    from evolt_cli.logs.fastread import read_text, read_text_lark
    from evolt_cli.logs.read import Reader

    types = load_bk([]).types
    for text in ("state_spec(1, [[x, 1]]). episode(e2).\n", "  episode(e2). % x\n", "episode(e1).\nepisode( e2 ) .\n"):
        for reader_fn in (read_text, read_text_lark):
            assert reader_fn(Reader(types), text, "t.pl", "e0") == "e2", (text, reader_fn)
    assert read_text(Reader(types), "state_spec(1, [[x, 1]]).\n", "t.pl", "e0") == "e0"


def test_a_byte_order_mark_streams_like_memory(tmp_path, monkeypatch):
    monkeypatch.setattr(stream, "CHUNK_BYTES", 64)
    text = "".join(f"state_spec({t}, [[x, {t}]]).\naction(inc, {t}, []).\n" for t in range(1, 9))
    (tmp_path / "log.pl").write_bytes(b"\xef\xbb\xbf" + text.encode())
    memory, streamed = both([str(tmp_path / "log.pl")], [])
    assert not any("not streaming" in n for n in streamed.notes), streamed.notes
    assert to_prolog(streamed.theory) == to_prolog(memory.theory)
    assert "action_observed(inc, 7, 8)." in to_prolog(memory.theory)  # the first fact was read, too


# -- the chunked merge against the plain fact-by-fact merge ---------------------

import heapq
from itertools import chain

from evolt_cli.logs.records import episode_key


def _plain_items(path, types, index, watch, chunk_bytes=None):
    """The plain path: every fact of a chunk in file order, checked and keyed one by one."""
    last = None
    seq = 0
    for reader in stream.read_chunks(path, types, chunk_bytes):
        watch.chunk(reader)
        facts = sorted(reader.snapshots + reader.actions, key=lambda f: (f.pos.line, f.pos.column))
        for fact in facts:
            key = (episode_key(fact.episode), fact.time)
            if last is not None and key < last:
                raise stream.NotStreamable("time stamps decrease within an episode, or episodes are out of order")
            last = key
            seq += 1
            yield (key[0], key[1], index, seq, fact)


def _events(facts, watch):
    """What a consumer sees: every fact (kind, episode, time, where), then the error if any, and the watch."""
    out = []
    try:
        for f in facts:
            out.append((type(f).__name__, f.episode, f.time, f.pos.file, f.pos.line, f.pos.column))
    except stream.NotStreamable as exc:
        out.append(("stops", type(exc).__name__, str(exc)))
    return out, watch.keys, watch.counts, watch.inferred


_fact = st.tuples(st.sampled_from(["s", "a", "s2", "%"]), st.sampled_from(["e1", "e2", "e10"]), st.integers(0, 5))


def _write_log(path, facts, ordered):
    if ordered:
        facts = sorted(facts, key=lambda f: (episode_key(f[1]), f[2]))
    lines, episode = [], None
    for kind, ep, t in facts:
        if ep != episode:
            lines.append(f"episode({ep}).")
            episode = ep
        if kind == "%":
            lines.append("% a comment line, long enough to make a chunk of its own")
        elif kind == "a":
            lines.append(f"action(go, {t}, [{t}:num]).")
        else:
            lines.append(f"state_spec({t}, [[x, {t}:num], [y, [o{len(kind)}]:obj, 1:num]]).")
    path.write_text("\n".join(lines) + "\n")


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.lists(_fact, max_size=14), st.booleans()), min_size=1, max_size=3),
    st.sampled_from([30, 64, 200, 4096]),
)
def test_merged_facts_are_the_plain_merge_of_every_file(tmp_path_factory, logs, chunk):
    """Equal (episode, time) facts across files come in file order; errors come at the same fact."""
    from evolt_cli.knowledge.bk import load_bk

    types = load_bk([]).types
    out = tmp_path_factory.mktemp("merge")
    files = []
    for i, (facts, ordered) in enumerate(logs):
        _write_log(out / f"log{i}.pl", facts, ordered or i % 2 == 0)
        files.append(str(out / f"log{i}.pl"))
    old = stream.CHUNK_BYTES
    stream.CHUNK_BYTES = chunk
    try:
        plain_watch, fast_watch = stream.Watch({}), stream.Watch({})
        plain = heapq.merge(*(_plain_items(p, types, i, plain_watch) for i, p in enumerate(files)))
        expected = _events((item[4] for item in plain), plain_watch)
        assert _events(stream.merged_facts(files, types, fast_watch), fast_watch) == expected
    finally:
        stream.CHUNK_BYTES = old


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(st.lists(st.tuples(st.integers(0, 3), st.integers(0, 3)), max_size=5), max_size=4), max_size=4),
       st.sets(st.integers(0, 3)))
def test_merged_batches_ask_every_stream_when_the_plain_merge_would(streams, failing):
    """The same items, and every stream asked for its next list (or failing) at the same point of the output."""

    def make(log):
        def source(i, lists):
            seq = 0
            for items in lists:
                keyed = []
                for a, b in sorted(items):
                    seq += 1
                    keyed.append((a, b, i, seq, f"{i}.{seq}"))
                log.append(("ask", i))
                yield keyed
            log.append(("ask", i))
            if i in failing:
                raise stream.NotStreamable(f"stream {i}")

        return [source(i, lists) for i, lists in enumerate(streams)]

    def consume(items, log):
        try:
            for item in items:
                log.append(("got", item[4]))
        except stream.NotStreamable as exc:
            log.append(("stops", str(exc)))
        return log

    # the keys of each stream never decrease across its lists
    streams = [[sorted(items) for items in lists] for lists in streams]
    for lists in streams:
        flat = sorted(x for items in lists for x in items)
        at = 0
        for k, items in enumerate(lists):
            lists[k] = flat[at : at + len(items)]
            at += len(items)
    plain_log: list = []
    plain = consume(heapq.merge(*(chain.from_iterable(s) for s in make(plain_log))), plain_log)
    fast_log: list = []
    fast = consume(chain.from_iterable(stream.merged_batches(make(fast_log))), fast_log)
    assert fast == plain


def test_chunks_share_what_they_recognise_within_the_lexicon_limit(tmp_path, monkeypatch):
    from evolt_cli.knowledge.bk import load_bk
    from evolt_cli.logs.fastlex import Recogniser
    from evolt_cli.logs.fastread import LEXICON_CACHES
    from evolt_cli.logs.records import Reader

    types = load_bk([]).types
    recogniser = Recogniser(Reader(types))
    assert all(type(getattr(recogniser, name)) is dict for name in LEXICON_CACHES)  # the caches a lexicon carries
    text = "".join(f"state_spec({t}, [[x, 1:num], [y, [o1]:obj, 2:num]]).\n" for t in range(40))
    (tmp_path / "log.pl").write_text(text)
    shapes = [s.shape for r in stream.read_chunks(str(tmp_path / "log.pl"), types, 200) for s in r.snapshots]
    assert len(shapes) == 40 and all(s is shapes[0] for s in shapes)  # one layout for every chunk
    monkeypatch.setattr(stream, "LEXICON_LIMIT", 1)  # forgotten after every chunk
    shapes = [s.shape for r in stream.read_chunks(str(tmp_path / "log.pl"), types, 200) for s in r.snapshots]
    assert len(shapes) == 40 and len({id(s) for s in shapes}) > 1


@settings(max_examples=25, deadline=None)
@given(st.lists(st.lists(_fact, max_size=12), min_size=1, max_size=3), st.sampled_from([40, 120, 4096]))
def test_generated_multi_file_logs_stream_like_memory(tmp_path_factory, logs, chunk):
    out = tmp_path_factory.mktemp("multi")
    files = []
    states: set = set()  # one state per (episode, time) over all files (else an error): the rest become actions

    def unique(fact):
        kind, key = fact[0], fact[1:]
        if kind in "a%":
            return fact
        if key in states:
            return ("a", *key)
        states.add(key)
        return fact

    logs = [[unique(f) for f in facts] for facts in logs]
    for i, facts in enumerate(logs):
        _write_log(out / f"log{i}.pl", facts, True)
        files.append(str(out / f"log{i}.pl"))
    old = stream.CHUNK_BYTES
    stream.CHUNK_BYTES = chunk
    try:
        try:
            memory = learn(files, [], stream=False)
        except EvoltError as err:
            with pytest.raises(EvoltError) as again:
                learn(files, [], stream=True)
            assert str(again.value) == str(err)
            return
        streamed = learn(files, [], stream=True)
    finally:
        stream.CHUNK_BYTES = old
    assert not any("not streaming" in n for n in streamed.notes), streamed.notes
    assert to_prolog(streamed.theory) == to_prolog(memory.theory)
    assert streamed.summary == memory.summary


def test_forgetting_every_memo_at_once_streams_the_same(bench_log, monkeypatch):
    """The bounds of what streaming remembers (layouts checked, lexicon) change nothing but speed."""
    monkeypatch.setattr(stream, "CHUNK_BYTES", 4096)
    monkeypatch.setattr(stream, "SHAPES_LIMIT", 1)
    monkeypatch.setattr(stream, "LEXICON_LIMIT", 1)
    files = [str(bench_log / "states.pl"), str(bench_log / "actions.pl")]
    memory, streamed = both(files, [str(bench_log / "bk.pl")])
    assert not any("not streaming" in n for n in streamed.notes)
    assert to_prolog(streamed.theory) == to_prolog(memory.theory)


def test_the_first_chunk_of_any_file_decides_keys_without_a_survey(tmp_path, monkeypatch):
    """Keys repeating in the first chunk of the second file settle before any fact is learned."""
    monkeypatch.setattr(stream, "CHUNK_BYTES", 300)
    one = "".join(f"state_spec({t}, [[x, {t}:num], [obj_pos, [o1]:obj, [1, {t}]:pos]]).\naction(tick, {t + 1}, []).\n"
                  for t in range(1, 40, 4))
    two = "".join(f"state_spec({t}, [[x, {t}:num], [obj_pos, [o1]:obj, [1, {t}]:pos], [obj_pos, [o2]:obj, [5, 5]:pos]]).\n"
                  f"action(tick, {t + 1}, []).\n" for t in range(3, 40, 4))
    (tmp_path / "one.pl").write_text(one)
    (tmp_path / "two.pl").write_text(two)
    surveys = []
    real_survey = learn_module.survey
    monkeypatch.setattr(learn_module, "survey", lambda *a: surveys.append(1) or real_survey(*a))
    memory, streamed = both([str(tmp_path / "one.pl"), str(tmp_path / "two.pl")], [])
    assert surveys == []
    assert not any("not streaming" in n for n in streamed.notes)
    assert to_prolog(streamed.theory) == to_prolog(memory.theory)
    assert streamed.inferred_keys == memory.inferred_keys == ("obj_pos",)
