"""`evolt report` pages in a real browser: headless Chromium driven by Selenium.

Every shipped example's page (and one of a generated bench log) is loaded
from a file: no console error, every plot drawn with a non-zero size, and the
action and feature filters hide what they should.  The screenshot of the
held-out robot page is docs/report.png (rewritten with EVOLT_UPDATE_GOLDEN=1,
as `make docs` does).

Selenium (the test extra) drives the system's chromedriver; it needs Debian's
``chromium`` and ``chromium-driver`` (``.ci/run`` installs them).  Without them
the tests skip and say why.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from evolt_cli.cli import main

from report_pages import ROOT, examples

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")

pytest.importorskip("matplotlib", reason="evolt report needs the report extra: pip install -e '.[report]'")
webdriver = pytest.importorskip("selenium.webdriver", reason="the browser test needs selenium (the test extra)")
pytestmark = [
    pytest.mark.skipif(CHROMIUM is None, reason="no chromium on PATH (apt-get install chromium)"),
    pytest.mark.skipif(DRIVER is None, reason="no chromedriver on PATH (apt-get install chromium-driver)"),
]

SCREENSHOT = ROOT / "docs" / "report.png"


@pytest.fixture(scope="module")
def browser():
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1400,1000", "--hide-scrollbars"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    yield driver
    driver.quit()


def _write(args: list[str], target) -> None:
    old = os.getcwd()
    os.chdir(ROOT)
    try:
        result = CliRunner().invoke(main, ["report", *args, "-o", str(target), "-q"], catch_exceptions=False)
    finally:
        os.chdir(old)
    assert result.exit_code == 0, result.output


def _check_page(driver, path) -> None:
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    driver.get(path.as_uri())
    assert driver.execute_script("return document.readyState") == "complete"
    errors = [e for e in driver.get_log("browser") if e["level"] in ("SEVERE", "WARNING")]
    assert errors == [], errors
    plots = driver.find_elements(By.CSS_SELECTOR, "svg.plot")
    assert plots, "no plot on the page"
    for svg in plots:
        size = svg.size
        assert size["width"] > 0 and size["height"] > 0, svg.get_attribute("aria-label")
    sections = driver.find_elements(By.CSS_SELECTOR, "section.action")
    names = [s.get_attribute("data-action") for s in sections]
    assert all(s.is_displayed() for s in sections)
    chosen = names[-1]
    Select(driver.find_element(By.ID, "action-filter")).select_by_value(chosen)
    for s in sections:
        assert s.is_displayed() == (s.get_attribute("data-action") == chosen)
    rows = driver.find_elements(By.CSS_SELECTOR, "table.overview tr[data-action]")
    assert [r.get_attribute("data-action") for r in rows if r.is_displayed()] == [chosen]
    features = Select(driver.find_element(By.ID, "feature-filter"))
    values = [o.get_attribute("value") for o in features.options if o.get_attribute("value")]
    if values:
        Select(driver.find_element(By.ID, "action-filter")).select_by_value("")
        features.select_by_value(values[0])
        for el in driver.find_elements(By.CSS_SELECTOR, "[data-feature]"):
            wanted = el.get_attribute("data-feature") in ("", values[0])
            if not wanted:
                assert not el.is_displayed()
        shown = [el for el in driver.find_elements(By.CSS_SELECTOR, f'[data-feature="{values[0]}"]')]
        assert any(el.is_displayed() for el in shown)
        features.select_by_value("")
    Select(driver.find_element(By.ID, "action-filter")).select_by_value("")
    assert all(s.is_displayed() for s in sections)
    assert [e for e in driver.get_log("browser") if e["level"] == "SEVERE"] == []


def _learned_bench_log(tmp_path: Path, snapshots: int) -> tuple[Path, list[str], Path]:
    """A log of ``snapshots`` from bench/gen.py and the theory learned from it: (theory, log files, folder)."""
    out = tmp_path / "logs"
    subprocess.run([sys.executable, str(ROOT / "bench" / "gen.py"), "--snapshots", str(snapshots), "--out", str(out)],
                   check=True, capture_output=True)
    files = [str(out / "states.pl"), str(out / "actions.pl")]
    theory = tmp_path / "theory.pl"
    learned = CliRunner().invoke(main, ["learn", *files, "--bk", str(out / "bk.pl"), "-q", "-o", str(theory)],
                                 catch_exceptions=False)
    assert learned.exit_code == 0, learned.output
    return theory, files, out


@pytest.mark.parametrize("page", examples(), ids=lambda p: p.id)
def test_every_example_page_works_in_chromium(page, browser, tmp_path):
    target = tmp_path / f"{page.id}.html"
    _write(page.args(), target)
    _check_page(browser, target)


def test_a_bench_log_page_works_in_chromium(browser, tmp_path):
    """A generated log big enough for sampled plots (the 100k one is measured in docs/report.md)."""
    theory, files, out = _learned_bench_log(tmp_path, 12000)
    target = tmp_path / "bench.html"
    _write([str(theory), *files, "--bk", str(out / "bk.pl"), "--max-points", "500"], target)
    assert "every" in target.read_text() and "occurrence is plotted" in target.read_text()
    _check_page(browser, target)


def test_the_screenshot_in_docs_is_of_the_held_out_page(browser, tmp_path):
    page = next(p for p in examples() if p.id == "robot-heldout")
    target = tmp_path / "report.html"
    _write([*page.args(), "--action", "move_forward"], target)
    browser.set_window_size(1200, 1000)
    browser.get(target.as_uri())
    shot = tmp_path / "report.png"
    height = browser.execute_script("return document.body.scrollHeight")
    browser.set_window_size(1200, min(int(height) + 20, 2400))
    browser.save_screenshot(str(shot))
    browser.set_window_size(1400, 1000)
    data = shot.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    if os.environ.get("EVOLT_UPDATE_GOLDEN"):
        SCREENSHOT.write_bytes(data)
    assert SCREENSHOT.exists(), "run EVOLT_UPDATE_GOLDEN=1 pytest tests/test_report_browser.py to make docs/report.png"


@pytest.mark.skipif(not os.environ.get("EVOLT_REPORT_100K"),
                    reason="the 100k bench log's page takes a minute on a busy machine: EVOLT_REPORT_100K=1 runs it")
def test_the_100k_bench_page_is_small_and_works_in_chromium(browser, tmp_path):
    import time

    theory, files, out = _learned_bench_log(tmp_path, 100000)
    target = tmp_path / "bench.html"
    start = time.perf_counter()
    _write([str(theory), *files, "--bk", str(out / "bk.pl")], target)
    print(f"100k report: {time.perf_counter() - start:.1f} s, {target.stat().st_size} bytes")
    assert target.stat().st_size < 5_000_000
    assert "every 14th occurrence is plotted" in target.read_text()
    _check_page(browser, target)
