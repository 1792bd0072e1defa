"""The report's plots: matplotlib figures rendered to inline SVG.

matplotlib is the optional extra ``evolt[report]``; :func:`require` imports
it (with the Agg backend, never a window) and raises a
:class:`~evolt_cli.errors.UsageError` naming the extra when it is missing.

Every figure is made deterministic, so the same report gives the same bytes:
``svg.hashsalt`` is fixed per figure (a distinct salt per plot also keeps the
ids of the SVG fragments unique on the page, which holds many), the SVG
metadata carries no date, and text is written as text (``svg.fonttype
none``: smaller than paths, and the page's fonts show it).

* :func:`prediction_svg` -- one numeric effect: the logged post-value (x)
  against the value each candidate predicts (y), the diagonal where they
  agree, occurrences the test refuted (a claim, or a narrowed candidate)
  circled in red and linked to the refutation on the page (``#fail-ACTION-I``,
  ``#narrowed-ACTION-J``).
* :func:`evolution_svg` -- one feature: the candidates still in the pool
  after each occurrence folded, a step line.
"""

from __future__ import annotations

import io
import re
from typing import Any, Sequence

from ..errors import UsageError
from ..tasks.report import Evolution, NumericEffect

COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")
MARKERS = ("o", "s", "^", "D", "v", "P")
REFUTED = "#d62728"

_plt: Any = None


def require() -> Any:
    """``matplotlib.pyplot`` on the Agg backend, or a UsageError naming the extra."""
    global _plt
    if _plt is None:
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            raise UsageError(
                "evolt report needs matplotlib, which is not installed",
                hint="install the report extra: pip install 'evolt[report]'",
            ) from None
        _plt = plt
    return _plt


def _figure(width: float, height: float, salt: str):
    plt = require()
    plt.rcParams.update({
        "svg.hashsalt": salt,
        "svg.fonttype": "none",
        "font.family": "sans-serif",
        "font.size": 8,
        "axes.spines.top": False,
        "axes.spines.right": False,
        "axes.grid": True,
        "grid.color": "#e6e6e6",
        "grid.linewidth": 0.6,
    })
    return plt.subplots(figsize=(width, height))


_HEADER = re.compile(r"\A.*?(?=<svg)", re.S)
_METADATA = re.compile(r"\s*<metadata>.*?</metadata>", re.S)


def _svg(fig, label: str) -> str:
    plt = require()
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None, "Title": label}, bbox_inches="tight")
    plt.close(fig)
    text = _METADATA.sub("", _HEADER.sub("", buf.getvalue()), count=1)
    return text.replace("<svg ", f'<svg role="img" aria-label="{_attr(label)}" class="plot" ', 1)


def _attr(text: str) -> str:
    return text.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;").replace(">", "&gt;")


def prediction_svg(action: str, effect: NumericEffect, salt: str) -> str:
    """Logged against predicted values of one numeric effect (module docs)."""
    fig, ax = _figure(4.8, 3.3, salt)
    lo, hi = None, None
    drawn = 0
    for ci, name in enumerate(effect.candidates):
        color = COLORS[ci % len(COLORS)]
        for comp in range(effect.components):
            xs, ys = [], []
            for p in effect.points:
                pred = p.predicted[ci]
                if pred is None:
                    continue
                xs.append(p.logged[comp])
                ys.append(pred[comp])
            if not xs:
                continue
            drawn += 1
            label = effect.labels[ci] + (f", component {comp + 1}" if effect.components > 1 else "")
            ax.scatter(xs, ys, s=14, c=color, marker=MARKERS[comp % len(MARKERS)], alpha=0.7, linewidths=0,
                       label=label, zorder=2)
            lo = min([lo, *xs, *ys] if lo is not None else [*xs, *ys])
            hi = max([hi, *xs, *ys] if hi is not None else [*xs, *ys])
    refuted = [p for p in effect.points if p.refuted is not None]
    if refuted:
        xs, ys, urls = [], [], []
        for p in refuted:
            pred = next((q for q in p.predicted if q is not None), None)
            for comp in range(effect.components):
                xs.append(p.logged[comp])
                ys.append(pred[comp] if pred is not None else p.logged[comp])
                urls.append(f"#{p.refuted}")
        ring = ax.scatter(xs, ys, s=70, facecolors="none", edgecolors=REFUTED, linewidths=1.4, zorder=3,
                          label="refuted by the test (click: where)")  # or a narrowed candidate's counter-example
        ring.set_urls(urls)
        lo = min([lo, *xs, *ys] if lo is not None else [*xs, *ys])
        hi = max([hi, *xs, *ys] if hi is not None else [*xs, *ys])
    if lo is not None and hi is not None:
        pad = (hi - lo) * 0.05 or 1.0
        ax.plot([lo - pad, hi + pad], [lo - pad, hi + pad], color="#999999", linewidth=0.8, linestyle="--",
                zorder=1, label="predicted = logged")
    else:
        ax.text(0.5, 0.5, "no candidate computes a value", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel(f"logged post-value of {effect.feature}")
    ax.set_ylabel("predicted by the candidate")
    if drawn or refuted:
        ax.legend(loc="upper left", fontsize=7, frameon=False)
    return _svg(fig, f"{action}: {effect.feature}, logged against predicted")


def evolution_svg(action: str, feature: str, series: Sequence[tuple[int, int]], evolution: Evolution, salt: str) -> str:
    """Candidates of one feature in the pool against occurrences folded (module docs)."""
    fig, ax = _figure(3.6, 2.2, salt)
    end = evolution.steps + 1  # the count after the last occurrence, drawn over one more step
    xs = [k for k, _ in series] + [end]
    ys = [n for _, n in series] + [series[-1][1] if series else 0]
    ax.step(xs, ys, where="post", color=COLORS[0], linewidth=1.4)
    ax.fill_between(xs, ys, step="post", color=COLORS[0], alpha=0.12)
    ax.set_xlim(0, end)
    if evolution.steps > 100:  # the early occurrences decide most: a log scale shows them
        ax.set_xscale("symlog", linthresh=1)
        ax.set_xlabel(f"occurrences of {action} folded (log scale)")
    ax.set_ylim(0, max(max(ys), 1) * 1.15)
    ax.yaxis.get_major_locator().set_params(integer=True)
    if evolution.steps <= 100:
        ax.xaxis.get_major_locator().set_params(integer=True)
        ax.set_xlabel(f"occurrences of {action} folded")
    ax.set_ylabel("candidates")
    ax.set_title(feature, fontsize=8, loc="left")
    return _svg(fig, f"{action}: candidates of {feature} against occurrences folded")


