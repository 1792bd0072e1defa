"""How many of a planning domain's effects EVOLT states: the N-SAM benchmark.

``python bench/nsam.py FOLDER...`` takes folders of planning data in the format
N-SAM and SAM publish (the numeric-sam repository's ``datasets/<domain>/``):
one PDDL domain file (the ``.pddl`` whose form is ``(define (domain ...)``;
problem files are ignored) and ``*.trajectory`` files.  Nothing needs to be in
this repository: download the folders anywhere.  For each folder it

1. converts the domain and the first ``--max-trajectories`` trajectories (in
   natural order: ``pfile2`` before ``pfile10``) with ``evolt import pddl``;
2. runs ``evolt learn states.pl actions.pl --bk domain.pl`` with the standard
   background knowledge, timing it and reading the peak RSS of exactly that
   process (run from a ``--child`` copy of this script, whose
   ``RUSAGE_CHILDREN`` then holds that one process only);
3. compares, per action schema of the true domain, its effects with the
   learned theory.  Every candidate of every feature the theory says the
   action changes is turned into its PDDL effect, the way ``evolt export
   pddl`` does it (:func:`evolt_cli.pddl.exporter.effect_forms`), and
   both sides are put in one canonical form: parameters renamed ``?1 ?2 ..``
   by position, numbers written one way (``1.0`` is ``1``, ``(- 2)`` is
   ``-2``), ``(decrease F c)`` for a number ``c`` read as ``(increase F -c)``,
   ``(* 1 G)`` as ``G`` and ``(increase F (* -1 G))`` as ``(decrease F G)``,
   the arguments of ``+`` and ``*`` sorted.  A true effect is **stated** when
   it is among the candidates, and **exported** when it is the one
   ``evolt export pddl`` writes (not a ``; also fits:`` comment).  Candidates
   with a PDDL form that is not a true effect are **spurious**; candidates
   with no PDDL form (``increased``, ``toggled``, ...: true statements weaker
   than an effect) are counted apart as **weak**.  A spurious candidate that
   names a particular object (``(distance city0 city1)``, read through a
   binding to that object's feature) is also counted as **grounded**: the
   lifted action cannot state it, and the export ranks it last.

It prints one table (markdown) and writes ``--out``/results.json with every
effect and what the theory had on its feature.  An action the trajectories
never show has its effects counted as missed ("unobserved" in the JSON).

This script reads the true domain with :func:`evolt_cli.pddl.importer.read_domain`,
so it runs from a checkout (or with EVOLT installed).
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from evolt_cli.pddl.importer import SList, Sym, conjuncts, parse_sexprs, read_domain  # noqa: E402
from evolt_cli.pddl.exporter import effect_forms, export_theory  # noqa: E402
from evolt_cli.theory import read_theory_file  # noqa: E402


# --------------------------------------------------------------------------
# Canonical effects
# --------------------------------------------------------------------------


def _num(text: str) -> str | None:
    try:
        v = float(text)
    except ValueError:
        return None
    return str(int(v)) if v == int(v) and abs(v) < 1e15 else repr(v)


def _canon(x, names: dict[str, str]) -> str:
    if isinstance(x, Sym):
        n = _num(x.text)
        return n if n is not None else names.get(x.text, x.text)
    items = x.items
    if len(items) == 2 and isinstance(items[0], Sym) and items[0].text == "-":  # (- 2) is -2
        inner = _canon(items[1], names)
        if _num(inner) is not None:
            return _num(str(-float(inner)))
    parts = [_canon(i, names) for i in items]
    if parts and parts[0] in ("*", "+"):
        parts[1:] = sorted(parts[1:])
    if len(parts) == 3 and parts[0] == "*" and "1" in parts[1:]:  # (* 1 G) is G
        return parts[2] if parts[1] == "1" else parts[1]
    if len(parts) == 3 and parts[0] in ("increase", "decrease") and parts[2].startswith("(*"):
        factors = [_text(i) for i in parse_sexprs(parts[2], "<effect>")[0].items[1:]]
        if len(factors) == 2 and "-1" in factors:  # (increase F (* -1 G)) is (decrease F G)
            other = factors[1] if factors[0] == "-1" else factors[0]
            parts = ["decrease" if parts[0] == "increase" else "increase", parts[1], other]
    if len(parts) == 3 and parts[0] == "decrease" and _num(parts[2]) is not None:
        parts = ["increase", parts[1], _num(str(-float(parts[2])))]
    return "(" + " ".join(parts) + ")"


def canonical(text: str, names: dict[str, str] | None = None) -> str:
    """One PDDL effect in canonical form; ``?pI`` (the export's names) becomes ``?I``."""
    names = dict(names or {})
    (expr,) = parse_sexprs(text, "<effect>")
    for var in re.findall(r"\?p(\d+)", text):
        names.setdefault(f"?p{var}", f"?{var}")
    return _canon(expr, names)


def _target(effect: str) -> str:
    """The atom an effect changes: ``(increase (fuel ?1) 3)`` -> ``(fuel ?1)``."""
    (expr,) = parse_sexprs(effect, "<effect>")
    if expr.head() in ("increase", "decrease", "assign", "scale-up", "scale-down", "not"):
        expr = expr.items[1]
    return _canon(expr, {})


_OPERATORS = {"increase", "decrease", "assign", "scale-up", "scale-down", "not", "when", "and", "*", "+", "-", "/"}


def grounded(effect: str) -> bool:
    """Does the effect name a particular object (``(distance city0 city1)``), which the
    lifted action cannot?  Such a candidate is a coincidence of the data seen."""
    def walk(x) -> bool:
        if isinstance(x, Sym):
            return False
        head = x.head()
        if head in _OPERATORS:
            return any(walk(i) for i in x.items[1:])
        return any(isinstance(a, Sym) and not a.text.startswith("?") for a in x.items[1:])
    (expr,) = parse_sexprs(effect, "<effect>")
    return walk(expr)


def true_effects(domain_path: str) -> dict[str, list[str]]:
    """Per action of the domain, its effects in canonical form (a ``when`` kept whole)."""
    domain = read_domain(domain_path)
    out = {}
    for name, action in domain.actions.items():
        names = {var: f"?{i}" for i, (var, _) in enumerate(action.signature.params, 1)}
        out[name] = sorted(_canon(e, names) for e in conjuncts(action.effect))
    return out


# --------------------------------------------------------------------------
# Running EVOLT
# --------------------------------------------------------------------------


def evolt_command() -> list[str]:
    script = Path(sys.executable).with_name("evolt")
    return [str(script)] if script.exists() else [sys.executable, "-m", "evolt_cli"]


def run(cmd: list[str], timeout: float) -> tuple[int, float, str]:
    """Exit code, wall seconds and stderr of ``cmd``."""
    start = time.perf_counter()
    try:
        proc = subprocess.run(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        return -9, time.perf_counter() - start, f"{e.stderr or ''}\n(timed out)"
    return proc.returncode, time.perf_counter() - start, proc.stderr


def natural(path: Path) -> list:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", path.name)]


def find_domain(folder: Path) -> Path:
    for p in sorted(folder.glob("*.pddl")):
        text = p.read_text(encoding="utf-8", errors="replace").lower()
        if re.search(r"\(\s*define\s*\(\s*domain\b", text):
            return p
    raise SystemExit(f"{folder}: no PDDL domain file (a .pddl with (define (domain ...)))")


# --------------------------------------------------------------------------
# The comparison
# --------------------------------------------------------------------------


@dataclass
class ActionRow:
    action: str
    effects: int = 0
    stated: int = 0
    exported: int = 0
    spurious: int = 0
    spurious_grounded: int = 0
    weak: int = 0
    observed: bool = True
    detail: list[dict] = field(default_factory=list)
    spurious_effects: list[str] = field(default_factory=list)


def compare(truth: dict[str, list[str]], theory_path: str) -> list[ActionRow]:
    theory = read_theory_file(theory_path)
    forms = effect_forms(theory)
    exported_text = export_theory(theory, unsafe=True).text  # the effects the theory states, safe for a planner or not
    exported_domain = parse_sexprs(exported_text, "<export>")[0]
    chosen: dict[str, set[str]] = {}
    for section in exported_domain.items[2:]:
        if isinstance(section, SList) and section.head() == ":action":
            name = section.items[1].text
            parts = dict(zip([i.text for i in section.items[2::2]], section.items[3::2]))
            chosen[name] = {canonical_expr(e) for e in conjuncts(parts.get(":effect"))}
    rows = []
    for action, effects in truth.items():
        row = ActionRow(action, effects=len(effects), observed=action in forms)
        cands: dict[str, list[str]] = {}
        for _, fs in forms.get(action, []):
            for f in fs:
                if f is None:
                    row.weak += 1
                else:
                    c = canonical(f)
                    cands.setdefault(_target(c), []).append(c)
        all_forms = {c for cs in cands.values() for c in cs}
        for e in effects:
            stated, exported = e in all_forms, e in chosen.get(action, set())
            row.stated += stated
            row.exported += exported
            row.detail.append({"effect": e, "stated": stated, "exported": exported,
                               "candidates_on_target": cands.get(_target(e), [])})
        spurious = [c for c in sorted(all_forms) if c not in effects]
        row.spurious_effects = spurious
        row.spurious = sum(1 for cs in cands.values() for c in cs if c not in effects)
        row.spurious_grounded = sum(1 for cs in cands.values() for c in cs if c not in effects and grounded(c))
        rows.append(row)
    return rows


def canonical_expr(expr) -> str:
    names = {}
    text = _text(expr)
    for var in re.findall(r"\?p(\d+)", text):
        names[f"?p{var}"] = f"?{var}"
    return _canon(expr, names)


def _text(x) -> str:
    return x.text if isinstance(x, Sym) else "(" + " ".join(_text(i) for i in x.items) + ")"


# --------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------


def measure(folder: Path, out: Path, max_trajectories: int, timeout: float) -> dict:
    domain = find_domain(folder)
    trajectories = sorted(folder.glob("*.trajectory"), key=natural)[:max_trajectories]
    work = out / folder.name
    work.mkdir(parents=True, exist_ok=True)
    evolt = evolt_command()
    result: dict = {"folder": str(folder), "domain": str(domain), "trajectories": [t.name for t in trajectories]}
    code, secs, err = run([*evolt, "import", "pddl", str(domain), *map(str, trajectories), "-o", str(work), "--force"], timeout)
    result["import"] = {"exit": code, "seconds": round(secs, 3), "stderr": err.strip()[-2000:]}
    if code != 0:
        return result
    theory = work / "theory.pl"
    learn = [*evolt, "learn", str(work / "states.pl"), str(work / "actions.pl"), "--bk", str(work / "domain.pl"), "-o", str(theory), "--quiet"]
    code, secs, rss, err = run_learn(learn, timeout)
    result["learn"] = {"exit": code, "seconds": round(secs, 3), "peak_rss_mb": round(rss, 1), "stderr": err.strip()[-2000:]}
    if code != 0:
        return result
    rows = compare(true_effects(str(domain)), str(theory))
    result["actions"] = [asdict(r) for r in rows]
    result["totals"] = {k: sum(getattr(r, k) for r in rows) for k in ("effects", "stated", "exported", "spurious", "spurious_grounded", "weak")}
    result["schemas"] = len(rows)
    return result


def run_learn(cmd: list[str], timeout: float) -> tuple[int, float, float, str]:
    """``evolt learn`` with its own peak RSS: run through this script's ``--child`` mode,
    whose RUSAGE_CHILDREN then holds only that one process."""
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, __file__, "--child", *cmd], capture_output=True, text=True, timeout=timeout)
    secs = time.perf_counter() - start
    try:
        info = json.loads(proc.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        return proc.returncode or 1, secs, 0.0, proc.stderr
    return info["exit"], info["seconds"], info["rss_mb"], proc.stderr


def child(cmd: list[str]) -> None:
    import resource

    start = time.perf_counter()
    proc = subprocess.run(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
    secs = time.perf_counter() - start
    rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(json.dumps({"exit": proc.returncode, "seconds": secs, "rss_mb": rss}))


def table(results: list[dict]) -> str:
    lines = ["| domain | schemas | effects | stated | exported | spurious (of them grounded) | weak | learn s | peak RSS MB | trajectories |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in results:
        name = Path(r["folder"]).name
        if "totals" not in r:
            step = "learn" if "learn" in r else "import"
            lines.append(f"| {name} | {step} failed: {r[step]['stderr'].splitlines()[-1] if r[step]['stderr'] else r[step]['exit']} |")
            continue
        t = r["totals"]
        lines.append(f"| {name} | {r['schemas']} | {t['effects']} | {t['stated']} | {t['exported']} | {t['spurious']} ({t['spurious_grounded']}) | {t['weak']} "
                     f"| {r['learn']['seconds']:.2f} | {r['learn']['peak_rss_mb']:.0f} | {len(r['trajectories'])} |")
    return "\n".join(lines)


def missed(results: list[dict]) -> str:
    lines = []
    for r in results:
        for a in r.get("actions", []):
            for d in a["detail"]:
                if not d["stated"]:
                    why = "not observed" if not a["observed"] else "candidates: " + (", ".join(d["candidates_on_target"]) or "none")
                    lines.append(f"- {Path(r['folder']).name} {a['action']}: {d['effect']} ({why})")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        child(argv[1:])
        return 0
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folders", nargs="+", type=Path, help="folders holding one PDDL domain and *.trajectory files")
    ap.add_argument("--out", type=Path, default=REPO / "bench" / "out" / "nsam", help="work folder and results.json")
    ap.add_argument("--max-trajectories", type=int, default=30, help="trajectories per domain, in natural order (default 30)")
    ap.add_argument("--timeout", type=float, default=1800, help="seconds per step")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    results = [measure(f, args.out, args.max_trajectories, args.timeout) for f in args.folders]
    (args.out / "results.json").write_text(json.dumps(results, indent=1) + "\n", encoding="utf-8")
    print(table(results))
    gaps = missed(results)
    if gaps:
        print("\nEffects not stated:\n" + gaps)
    print(f"\n(details: {args.out / 'results.json'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
