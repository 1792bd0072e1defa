"""The layers are visible and enforced (docs/DESIGN.md).

* import-linter checks the contracts in ``pyproject.toml``: each package
  imports only from the layers below it, and nothing below the CLI imports
  click or rich;
* this file checks what import-linter does not: no import circle between
  modules, no import of another module's ``_private`` name, no module over
  600 lines, no package over a fifth of the lines, at most 8 modules
  directly in ``evolt_cli/``, and no module of the product named like a test.
"""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PKG = ROOT / "evolt_cli"
MAX_LINES = 600


def _modules() -> dict[str, Path]:
    out = {}
    for path in PKG.rglob("*.py"):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _imports(modules: dict[str, Path]) -> tuple[dict[str, set[str]], list[str]]:
    """Module -> modules it imports (within the package); private-name imports."""
    edges: dict[str, set[str]] = {m: set() for m in modules}
    private = []
    for mod, path in modules.items():
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.ImportFrom):
                continue
            if node.level:
                base = mod.split(".") if is_pkg else mod.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("evolt_cli"):
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                if sub in modules:
                    edges[mod].add(sub)
                elif target in modules:
                    edges[mod].add(target)
                    if alias.name.startswith("_") and not alias.name.startswith("__") and target != mod:
                        private.append(f"{mod} imports {alias.name} from {target}")
    return edges, private


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (a package and its
    own submodules do not count)."""
    def real(a: str, b: str) -> bool:
        return not b.startswith(a + ".") and not a.startswith(b + ".")

    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if not real(v, w):
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def test_no_import_circles():
    edges, _ = _imports(_modules())
    assert _cycles(edges) == []


def test_no_private_names_imported_across_modules():
    _, private = _imports(_modules())
    assert private == []


def test_modules_are_small_and_say_what_they_own():
    too_big, undocumented = [], []
    for mod, path in _modules().items():
        text = path.read_text(encoding="utf-8")
        if text.count("\n") > MAX_LINES:
            too_big.append(f"{mod}: {text.count(chr(10))} lines")
        if not ast.get_docstring(ast.parse(text)) and path.name != "__main__.py":
            undocumented.append(mod)
    assert too_big == []
    assert undocumented == []


MAX_PACKAGE_SHARE = 0.20


def package_shares() -> dict[str, float]:
    """Each package of ``evolt_cli`` (and the modules at the top, together) as a share of all its lines."""
    lines: dict[str, int] = {}
    for path in PKG.rglob("*.py"):
        parts = path.relative_to(PKG).parts
        key = parts[0] if len(parts) > 1 else "(top)"
        lines[key] = lines.get(key, 0) + path.read_text(encoding="utf-8").count("\n")
    total = sum(lines.values())
    return {k: v / total for k, v in sorted(lines.items())}


def test_no_package_holds_more_than_a_fifth_of_the_code():
    shares = package_shares()
    assert len(shares) >= 10 and abs(sum(shares.values()) - 1) < 1e-9
    too_big = {k: f"{v:.1%}" for k, v in shares.items() if v > MAX_PACKAGE_SHARE}
    assert too_big == {}, f"split these packages (at most {MAX_PACKAGE_SHARE:.0%} of the lines each): {too_big}"


def test_few_modules_at_the_top():
    top = [p.name for p in PKG.glob("*.py") if p.name != "__init__.py"]
    assert len(top) <= 8, top


def test_no_module_of_the_product_is_named_like_a_test():
    """pytest collects ``test_*.py`` and ``*_test.py`` (and evolt_cli/ is among its testpaths, for the doctests)."""
    assert [p.name for p in PKG.rglob("*.py") if p.name.startswith("test_") or p.name.endswith("_test.py")] == []


def test_the_cycle_finder_finds_cycles():
    assert _cycles({"a": {"b"}, "b": {"a"}, "c": set()}) == [["a", "b"]]


def _lint_imports() -> str | None:
    exe = Path(sys.executable).parent / "lint-imports"
    return str(exe) if exe.exists() else shutil.which("lint-imports")


def test_layer_contracts_hold():
    exe = _lint_imports()
    if exe is None:
        pytest.fail("import-linter is not installed: pip install -e '.[test]'")
    proc = subprocess.run([exe, "--no-cache"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 broken" in proc.stdout
