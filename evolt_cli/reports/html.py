"""The report page: one self-contained HTML file (no network when viewed).

:func:`render` turns a :class:`~evolt_cli.tasks.report.Report` into the page:

* a header: the theory, inputs, background knowledge, the verdict of
  ``evolt test`` and the filter (action, feature: a few lines of inline
  JavaScript that hide the sections and rows of other actions and features);
* an overview table, one row per action: occurrences used / seen by the
  theory and by the learner on these logs, and the test's counts per claim;
* per action: the theory's facts (changes, preserves, adds, deletes,
  ``when``, ``requires``), the candidates per feature with their constants,
  the test's refutations (each with its ``file:line:col``; anchors
  ``fail-ACTION-I`` that the plots link to), per numeric effect the plot of
  logged against predicted values (:mod:`.plots`), per sometimes-effect
  with a condition the tests tried, and the evolution of the candidates.

The numbers are also on the page as data: every number cell carries
``data-src``, a path (a JSON list of steps) into the JSON island ``<script type="application/json"
id="evolt-data">``, which holds the documents of ``evolt test --format json``
(``test``), of ``evolt learn --like THEORY --format json`` on the same logs
(``learned``) and of the theory file itself (``theory``).  A path's steps
are keys, or names (``name`` / ``feature``) in lists; a last step ``#`` is a
list's length.  So a test can check the page against the commands.
"""

from __future__ import annotations

import html
import json
from typing import Iterable

from ..syntax.printer import term_to_text
from ..tasks.claims import CLAIMS
from ..tasks.report import ActionPage, Report, narrowed_items
from ..tasks.tester import Failure, report_to_json
from ..theory import candidate_text, feature_text, test_text, to_json
from .plots import evolution_svg, prediction_svg, require

FORMAT = "evolt-report"
VERSION = 1


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _num(value: object, *path: str) -> str:
    src = json.dumps(list(path), ensure_ascii=False)
    return f'<span class="n" data-src="{_e(src)}">{_e(value)}</span>'


def _list(items: Iterable[str], empty: str = "none") -> str:
    items = list(items)
    if not items:
        return f'<span class="none">{_e(empty)}</span>'
    return " ".join(f"<code>{_e(i)}</code>" for i in items)


def _failure_row(action: str, i: int, f: Failure) -> str:
    r = f.refutation
    subject = []
    if r.feature is not None:
        subject.append(f"<code>{_e(feature_text(r.feature))}</code>")
    if r.candidate is not None:
        subject.append(f"<code>{_e(candidate_text(r.candidate))}</code>")
    if r.tests:
        subject.append("<code>" + _e(", ".join(term_to_text(t) for t in r.tests)) + "</code>")
    values = ""
    if r.feature is not None:
        before = "absent" if r.before is None else term_to_text(r.before.term)
        after = "absent" if r.after is None else term_to_text(r.after.term)
        values = f"{_e(before)} &rarr; {_e(after)}"
    params = ", ".join(term_to_text(p.term) for p in f.params)
    where = str(f.pos) if f.pos is not None else "unknown place"
    feature = feature_text(r.feature) if r.feature is not None else ""
    return (
        f'<tr id="fail-{_e(action)}-{i}" data-feature="{_e(feature)}"><td>{_e(r.claim)}</td><td>{" ".join(subject)}</td>'
        f"<td>{_e(r.reason)}</td><td>{values}</td><td>[{_e(params)}]</td>"
        f'<td class="where"><code>{_e(where)}</code><br><small>episode {_e(f.episode)}, time {_e(f.time)}</small></td></tr>'
    )


def _verdict(page: ActionPage) -> tuple[str, str]:
    t = page.test
    if not t.tested:
        return "untested", "not tested: no occurrence in these logs could be paired"
    if t.consistent == t.tested:
        return "ok", f"consistent in all {t.tested} occurrences"
    return "bad", f"refuted in {t.tested - t.consistent} of {t.tested} occurrences"


def _first(f: Failure) -> str:
    r = f.refutation
    where = str(f.pos) if f.pos is not None else "unknown place"
    values = ""
    if r.feature is not None and (r.before is not None or r.after is not None):
        before = "absent" if r.before is None else term_to_text(r.before.term)
        after = "absent" if r.after is None else term_to_text(r.after.term)
        values = f" ({_e(before)} &rarr; {_e(after)})"
    return f"first at <code>{_e(where)}</code>{values}"


def _extra_verdicts(page: ActionPage) -> str:
    """What the test reports beyond refutations: unchecked claims, narrowed candidates, unexplained effects,
    pre-states outside the numeric region.

    Shown when the test reports them (``unchecked``: (claim, feature, reason); ``narrowed``: (feature,
    candidate) -> [occurrences, first failure]; ``unexplained``: feature -> [occurrences, first failure]).
    """
    t = page.test
    out = []
    unchecked = getattr(t, "unchecked", None) or ()
    if unchecked:
        items = "".join(f'<li data-feature="{_e(feature_text(f))}"><code>{_e(k)}</code> <code>{_e(feature_text(f))}</code>: '
                        f"{_e(why)}</li>" for k, f, why in unchecked)
        out.append(f'<div class="verdict-extra unchecked"><h4>Unchecked: no tested occurrence could check these '
                   f"claims</h4><ul>{items}</ul></div>")
    narrowed = narrowed_items(t)
    if narrowed:
        items = "".join(
            f'<li id="narrowed-{_e(page.name)}-{j}" data-feature="{_e(feature_text(f))}"><code>{_e(feature_text(f))}'
            f"</code> <code>{_e(c)}</code>: refuted in {n} occurrence{'s' if n != 1 else ''} where another candidate "
            f"held; {_first(first)}</li>"
            for j, ((f, c), (n, first)) in enumerate(narrowed)
        )
        out.append(f'<div class="verdict-extra narrowed"><h4>Narrowed: candidates these logs refute (the feature\'s '
                   f"claim still holds)</h4><ul>{items}</ul></div>")
    unexplained = getattr(t, "unexplained", None) or {}
    if unexplained:
        items = "".join(
            f'<li data-feature="{_e(feature_text(f))}"><code>{_e(feature_text(f))}</code>: had an effect in {n} '
            f"occurrence{'s' if n != 1 else ''} and the theory says nothing about it; {_first(first)}</li>"
            for f, (n, first) in sorted(unexplained.items(), key=lambda kv: feature_text(kv[0]))
        )
        out.append(f'<div class="verdict-extra unexplained"><h4>Unexplained effects</h4><ul>{items}</ul></div>')
    outside = getattr(t, "outside", 0)
    first = getattr(t, "outside_first", None)
    if outside and first is not None:
        tests = ", ".join(term_to_text(x) for x in first.refutation.tests)
        values = ", ".join(f"{feature_text(f)} = {'absent' if v is None else term_to_text(v.term)}"
                           for f, v in first.refutation.values)
        out.append(f'<div class="verdict-extra outside"><h4>Outside the numeric region: {outside} pre-state'
                   f"{'s' if outside != 1 else ''} (not refutations: the model is conservative there)</h4>"
                   f"<p><code>{_e(tests)}</code> does not hold{f' ({_e(values)})' if values else ''}; "
                   f"{_first(first)}</p></div>")
    return "".join(out)


def _facts(page: ActionPage) -> str:
    a = page.theory
    name = a.name
    when = "".join(
        f'<li data-feature="{_e(feature_text(f))}"><code>{_e(feature_text(f))}</code> when {_list(test_text(t) for t in tests)}</li>'
        for f, tests in a.when
    )
    rows = [
        ("observed", f"used {_num(a.used, 'theory', 'actions', name, 'used')} of {_num(a.seen, 'theory', 'actions', name, 'seen')} "
                     "occurrences when learned"),
        ("changes", _list(feature_text(f) for f in a.changes)),
        ("preserves", _list(feature_text(f) for f in a.preserves)),
        ("adds", _list(feature_text(f) for f in a.adds)),
        ("deletes", _list(feature_text(f) for f in a.deletes)),
        ("when", f"<ul>{when}</ul>" if when else _list(())),
        ("requires", _list(test_text(t) for t in a.requires)),
    ]
    if page.learned is not None:
        lr = page.learned
        rows.insert(1, ("on these logs", f"used {_num(lr.used, 'learned', 'actions', name, 'used')} of "
                        f"{_num(lr.seen, 'learned', 'actions', name, 'seen')} occurrences"))
    return '<dl class="facts">' + "".join(f"<dt>{k}</dt><dd>{v}</dd>" for k, v in rows) + "</dl>"


def _candidates(page: ActionPage, features: tuple[str, ...]) -> str:
    a = page.theory
    rows = []
    for f, cands in a.relations:
        ft = feature_text(f)
        if features and ft not in features:
            continue
        for i, c in enumerate(cands):
            constants = ", ".join(
                f"{n} = {v if isinstance(v, (int, float)) else term_to_text(v)}" for n, v in c.constants
            )
            head = f'<td rowspan="{len(cands)}"><code>{_e(ft)}</code><br><small>'
            head += f'{_num(len(cands), "theory", "actions", a.name, "relations", ft, "candidates", "#")} '
            head += f'candidate{"s" if len(cands) != 1 else ""}</small></td>'
            rows.append(f'<tr data-feature="{_e(ft)}">{head if i == 0 else ""}'
                        f"<td><code>{_e(term_to_text(c.head, 999))}</code></td><td>{_e(constants) or '&mdash;'}</td></tr>")
    if not rows:
        return '<p class="none">no candidates</p>'
    return ('<table class="cands"><thead><tr><th>feature</th><th>candidate</th><th>constants</th></tr></thead><tbody>'
            + "".join(rows) + "</tbody></table>")


def _test_block(page: ActionPage) -> str:
    t, name = page.test, page.name
    cells = "".join(f"<td>{_num(t.failed.get(k, 0), 'test', 'actions', name, 'failed', k)}</td>" for k in CLAIMS)
    table = (
        '<table class="counts"><thead><tr><th>seen</th><th>tested</th><th>consistent</th><th>skipped</th>'
        + "".join(f"<th>{k}</th>" for k in CLAIMS) + "</tr></thead><tbody><tr>"
        + f"<td>{_num(t.seen, 'test', 'actions', name, 'seen')}</td><td>{_num(t.tested, 'test', 'actions', name, 'tested')}</td>"
        + f"<td>{_num(t.consistent, 'test', 'actions', name, 'consistent')}</td>"
        + f"<td>{_num(t.skipped, 'test', 'actions', name, 'skipped')}</td>{cells}</tr></tbody></table>"
    )
    failures = ""
    if t.failures:
        shown = len(t.failures)
        failures = (
            f"<p>{_num(t.refutations, 'test', 'actions', name, 'refutations')} refuted claim{'s' if t.refutations != 1 else ''}; "
            f"{'the first ' + str(shown) if shown < t.refutations else 'all'} shown:</p>"
            '<table class="fails"><thead><tr><th>claim</th><th>about</th><th>reason</th><th>before &rarr; after</th>'
            "<th>params</th><th>where</th></tr></thead><tbody>"
            + "".join(_failure_row(name, i, f) for i, f in enumerate(t.failures)) + "</tbody></table>"
        )
    return table + _extra_verdicts(page) + failures


def _numeric(page: ActionPage, report: Report, salt: str) -> str:
    out = []
    for j, effect in enumerate(page.numeric):
        silent = [c for i, c in enumerate(effect.candidates) if all(p.predicted[i] is None for p in effect.points)]
        if len(silent) == len(effect.candidates) and not any(p.refuted is not None for p in effect.points):
            out.append(f'<div class="plot-box empty" data-feature="{_e(effect.feature)}"><code>{_e(effect.feature)}</code>: '
                       "no candidate computes a single value, so there is nothing to plot; they constrain the change: "
                       + _list(silent) + "</div>")
            continue
        svg = prediction_svg(page.name, effect, f"{salt}-p{j}")
        sampled = len(effect.points)
        note = f"{effect.occurrences} occurrences changed it"
        if effect.stride > 1:
            note += (f"; more than {report.max_points}, so every {_ordinal(effect.stride)} occurrence is plotted, "
                     f"and every refuted one: {sampled} points")
        else:
            note += f": all {sampled} plotted"
        silent_note = ""
        if silent:
            silent_note = ("<p class=\"silent\">These candidates constrain the change but compute no single value, "
                           "so they are not plotted: " + _list(silent) + "</p>")
        out.append(f'<figure class="plot-box" data-feature="{_e(effect.feature)}">{svg}<figcaption><code>'
                   f"{_e(effect.feature)}</code>: {_e(note)}.</figcaption>{silent_note}</figure>")
    if not out:
        return ""
    return "<h3>Numeric effects: logged against predicted</h3><div class=\"grid\">" + "".join(out) + "</div>"


def _ordinal(n: int) -> str:
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def _conditions(page: ActionPage) -> str:
    out = []
    for c in page.conditions:
        ft = feature_text(c.feature)
        chosen = {t.text for t in c.tests} if c.tests is not None else set()
        verdict = ("chosen: " + ", ".join(sorted(chosen))) if c.tests is not None else "no condition separates them"
        def separation(t) -> float:  # true in the positives, false in the negatives: 1
            return t.in_positives / max(c.positives, 1) - t.in_negatives / max(c.negatives, 1)

        tried = sorted(c.tried, key=lambda t: (t.text not in chosen, -separation(t), t.text))
        rows = "".join(
            f'<tr class="{"chosen" if t.text in chosen else ""}"><td><code>{_e(t.text)}</code></td>'
            f"<td>{t.in_positives} / {c.positives}</td><td>{t.in_negatives} / {c.negatives}</td></tr>"
            for t in tried
        )
        out.append(
            f'<div class="cond" data-feature="{_e(ft)}"><h4><code>{_e(ft)}</code>: effect in '
            f"{c.positives} of {c.positives + c.negatives} used occurrences; {_e(verdict)}</h4>"
            f'<p class="hint">{len(c.tried)} tests tried; the chosen first, then by how well each alone separates '
            "the occurrences with an effect (positives) from those without (negatives).</p>"
            '<div class="scroll"><table class="tests"><thead><tr><th>test</th><th>true in positives</th>'
            f"<th>true in negatives</th></tr></thead><tbody>{rows}</tbody></table></div></div>"
        )
    if not out:
        return ""
    return "<h3>Conditions: the tests tried</h3>" + "".join(out)


def _evolution(page: ActionPage, salt: str) -> str:
    ev = page.evolution
    if not ev.series:
        return ""
    figs = "".join(
        f'<figure class="plot-box small" data-feature="{_e(f)}">'
        f"{evolution_svg(page.name, f, ev.series[f], ev, f'{salt}-e{i}')}</figure>"
        for i, f in enumerate(sorted(ev.series))
    )
    return ("<h3>Evolution: candidates in the running per feature, occurrence by occurrence</h3>"
            f"<p class=\"hint\">{ev.steps} occurrences folded in log order, as <code>evolt learn</code> folds them.</p>"
            f'<div class="grid">{figs}</div>')


def _action(page: ActionPage, report: Report, index: int) -> str:
    a = page.theory
    cls, verdict = _verdict(page)
    params = ", ".join(f"P{i}:{t}" for i, t in enumerate(a.params, start=1))
    salt = f"evolt-{index}"
    return (
        f'<section class="action" id="action-{_e(a.name)}" data-action="{_e(a.name)}">'
        f'<h2><code>{_e(a.name)}({_e(params)})</code> <span class="badge {cls}">{_e(verdict)}</span></h2>'
        f'<div class="cols"><div>{_facts(page)}</div><div>{_candidates(page, report.features)}</div></div>'
        f"<h3>Test on these logs</h3>{_test_block(page)}"
        f"{_numeric(page, report, salt)}{_conditions(page)}{_evolution(page, salt)}</section>"
    )


def _overview(report: Report) -> str:
    rows = []
    for page in report.actions:
        t, n = page.test, page.name
        cls, _ = _verdict(page)
        lu = page.learned.used if page.learned else 0
        ls = page.learned.seen if page.learned else 0
        rows.append(
            f'<tr data-action="{_e(n)}"><td><a href="#action-{_e(n)}"><code>{_e(n)}</code></a></td>'
            f"<td>{_num(page.theory.used, 'theory', 'actions', n, 'used')} / {_num(page.theory.seen, 'theory', 'actions', n, 'seen')}</td>"
            f"<td>{_num(lu, 'learned', 'actions', n, 'used')} / {_num(ls, 'learned', 'actions', n, 'seen')}</td>"
            f"<td>{_num(t.tested, 'test', 'actions', n, 'tested')}</td><td>{_num(t.consistent, 'test', 'actions', n, 'consistent')}</td>"
            f"<td>{_num(t.refutations, 'test', 'actions', n, 'refutations')}</td>"
            f'<td><span class="dot {cls}"></span></td></tr>'
        )
    return ('<table class="overview"><thead><tr><th>action</th><th>used / seen (theory)</th>'
            "<th>used / seen (these logs)</th><th>tested</th><th>consistent</th><th>refuted claims</th><th></th></tr>"
            "</thead><tbody>" + "".join(rows) + "</tbody></table>")


def _filters(report: Report) -> str:
    actions = "".join(f'<option value="{_e(p.name)}">{_e(p.name)}</option>' for p in report.actions)
    features = sorted({feature_text(f) for p in report.actions for f, _ in p.theory.relations}
                      | {f for p in report.actions for f in p.evolution.series})
    if report.features:
        features = [f for f in features if f in report.features]
    feats = "".join(f'<option value="{_e(f)}">{_e(f)}</option>' for f in features)
    return ('<div class="filters"><label>action <select id="action-filter"><option value="">all</option>'
            f'{actions}</select></label> <label>feature <select id="feature-filter"><option value="">all</option>'
            f"{feats}</select></label></div>")


def report_document(report: Report) -> dict:
    """The page's data (its JSON island): the test, learn and theory documents, and what is shown."""
    return {
        "format": FORMAT,
        "version": VERSION,
        "theory": json.loads(to_json(report.theory)),
        "test": json.loads(report_to_json(report.test)),
        "learned": json.loads(to_json(report.learned)),
        "shown": {"actions": [p.name for p in report.actions], "features": list(report.features),
                  "max_points": report.max_points,
                  "plots": {p.name: {e.feature: {"occurrences": e.occurrences, "plotted": len(e.points),
                                                 "every": e.stride} for e in p.numeric} for p in report.actions}},
    }


def _island(report: Report) -> str:
    text = json.dumps(report_document(report), sort_keys=True, separators=(",", ":"), allow_nan=False)
    return '<script type="application/json" id="evolt-data">' + text.replace("</", "<\\/") + "</script>"


_SCRIPT = """
(function () {
  var act = document.getElementById('action-filter'), feat = document.getElementById('feature-filter');
  function apply() {
    var a = act.value, f = feat.value;
    document.querySelectorAll('[data-action]').forEach(function (el) {
      el.hidden = a !== '' && el.getAttribute('data-action') !== a;
    });
    document.querySelectorAll('[data-feature]').forEach(function (el) {
      var g = el.getAttribute('data-feature');
      el.hidden = f !== '' && g !== '' && g !== f;
    });
  }
  act.addEventListener('change', apply);
  feat.addEventListener('change', apply);
  apply();
})();
"""

_STYLE = """
:root { --ink: #1d2330; --muted: #5d6677; --line: #dde2ea; --ok: #1b8a4b; --bad: #c62828; --warn: #b26a00; }
* { box-sizing: border-box; }
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color: var(--ink); margin: 0;
       background: #f5f7fa; }
header { background: #1d2330; color: #fff; padding: 18px 28px; }
header h1 { margin: 0 0 6px; font-size: 20px; font-weight: 600; }
header .meta { color: #c3cad6; font-size: 12.5px; }
header code { color: #fff; }
main { padding: 18px 28px 40px; max-width: 1400px; }
.summary { display: flex; flex-wrap: wrap; gap: 14px; align-items: center; margin: 0 0 14px; }
.verdict { font-weight: 600; padding: 4px 10px; border-radius: 4px; color: #fff; }
.verdict.pass { background: var(--ok); } .verdict.fail { background: var(--bad); }
.filters { margin-left: auto; } .filters label { margin-left: 12px; color: var(--muted); }
.filters select { font: inherit; padding: 2px 6px; }
section.action, .card { background: #fff; border: 1px solid var(--line); border-radius: 6px; padding: 14px 18px;
                        margin: 0 0 18px; }
h2 { font-size: 17px; margin: 0 0 10px; } h3 { font-size: 14.5px; margin: 18px 0 8px; color: #2d3a55; }
h4 { font-size: 13px; margin: 10px 0 6px; font-weight: 600; }
code { font: 12.5px/1.3 ui-monospace, "SFMono-Regular", Menlo, Consolas, monospace; }
table { border-collapse: collapse; font-size: 13px; }
th, td { border-bottom: 1px solid var(--line); padding: 4px 10px 4px 0; text-align: left; vertical-align: top; }
th { color: var(--muted); font-weight: 600; font-size: 12px; }
.counts td, .overview td:not(:first-child) { font-variant-numeric: tabular-nums; }
.cols { display: grid; grid-template-columns: minmax(280px, 1fr) minmax(320px, 1.4fr); gap: 20px; }
dl.facts { display: grid; grid-template-columns: max-content 1fr; gap: 4px 14px; margin: 0; }
dl.facts dt { color: var(--muted); } dl.facts dd { margin: 0; } dl.facts ul { margin: 0; padding-left: 16px; }
.none { color: #9aa3b2; font-style: italic; }
.badge { font-size: 12px; font-weight: 500; padding: 2px 8px; border-radius: 10px; vertical-align: middle; }
.badge.ok { background: #e3f4ea; color: var(--ok); } .badge.bad { background: #fde7e7; color: var(--bad); }
.badge.untested { background: #fff3dc; color: var(--warn); }
.dot { display: inline-block; width: 10px; height: 10px; border-radius: 5px; }
.dot.ok { background: var(--ok); } .dot.bad { background: var(--bad); } .dot.untested { background: var(--warn); }
.fails tr:target, .verdict-extra li:target { background: #fff3c4; } .where code { white-space: nowrap; }
.grid { display: flex; flex-wrap: wrap; gap: 14px; }
figure.plot-box { margin: 0; border: 1px solid var(--line); border-radius: 4px; padding: 6px; background: #fff;
                  flex: 0 1 480px; }
figure.plot-box.small { flex: 0 1 360px; }
div.plot-box.empty { max-width: 480px; font-size: 12.5px; color: var(--muted); border: 1px dashed var(--line);
                     padding: 10px; border-radius: 4px; }
figure svg.plot { display: block; width: 100%; height: auto; }
figcaption { font-size: 12px; color: var(--muted); margin-top: 4px; }
.silent { font-size: 12px; color: var(--muted); margin: 4px 0 0; max-width: 560px; }
tr.chosen td { background: #e3f4ea; font-weight: 600; }
.scroll { max-height: 260px; overflow-y: auto; display: inline-block; border: 1px solid var(--line); border-radius: 4px; padding: 0 8px; }
.scroll thead th { position: sticky; top: 0; background: #fff; }
.notes { font-size: 12.5px; color: var(--muted); } .hint { color: var(--muted); font-size: 12.5px; margin: 0 0 6px; }
.verdict-extra { margin: 8px 0; font-size: 13px; padding: 6px 10px; border-left: 3px solid var(--warn);
                 background: #fffaf0; } .verdict-extra h4 { margin: 2px 0 4px; }
.verdict-extra ul { margin: 0; padding-left: 18px; }
[hidden] { display: none !important; }
"""


def render(report: Report) -> str:
    """The whole page (module docs); deterministic: the same report gives the same bytes."""
    require()
    t = report.test
    verdict = "PASS" if t.passed else "FAIL"
    if t.tested:
        share = f"{t.consistent / t.tested * 100:.1f}%"
        line = (f"{_num(t.tested, 'test', 'tested')} occurrences tested, {_num(t.consistent, 'test', 'consistent')} "
                f"consistent ({share}), {_num(t.skipped, 'test', 'skipped')} skipped, {_num(sum(n for _, n in t.unknown), 'test', 'unknown')} "
                "of actions the theory does not name")
    else:
        line = "nothing tested: no occurrence of the theory's actions could be paired with states"
    notes = "".join(f"<li>{_e(n)}</li>" for n in report.notes)
    warnings = "".join(f"<li>{_e(w)}</li>" for w in t.warnings)
    title = f"EVOLT report: {report.theory_file}"
    body = (
        f"<header><h1>{_e(title)}</h1><div class=\"meta\">logs: {_list(t.inputs)} &middot; background knowledge: "
        f"{_list(t.bk)} &middot; refine <code>{_e(report.theory.refine)}</code>, atol "
        f"<code>{t.tolerance.atol:g}</code>, rtol <code>{t.tolerance.rtol:g}</code></div></header><main>"
        f'<div class="summary"><span class="verdict {verdict.lower()}">evolt test: {verdict}</span><span>{line}</span>'
        f"{_filters(report)}</div>"
        + (f'<ul class="notes">{notes}{warnings}</ul>' if notes or warnings else "")
        + f'<div class="card">{_overview(report)}</div>'
        + "".join(_action(p, report, i) for i, p in enumerate(report.actions))
        + "<p class=\"notes\">Written by <code>evolt report</code>. Plots: matplotlib. Each numeric plot shows at most "
        f"{report.max_points} sampled occurrences (every k-th in log order) plus every refuted one.</p></main>"
    )
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{_e(title)}</title><style>{_STYLE}</style></head><body>{body}"
        f"{_island(report)}<script>{_SCRIPT}</script></body></html>\n"
    )
