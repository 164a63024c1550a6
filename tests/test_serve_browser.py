"""The playground in a real browser: Playwright driving headless Chromium from Debian's
``chromium`` package (launched by its path; never ``playwright install``).

Skipped when Playwright or Chromium is missing, unless ``SADSL_CI=1`` (.ci/run installs
both): then a failure.  The diagnostic latency on the bundled specs is printed (``-s``),
not asserted.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from paths import ROOT
from serving import ARGS, CHROMIUM, need, running

BROKEN = (
    "spec broken\nvar x : int [0, 5]\nregion A = x >= 3 & z <= 1\n"
    "automaton {\n  initial q0\n  accepting qF\n  q0 -> qF on A\n  q0 -> q0 on else\n"
    "  qF -> qF on true\n}\n"
)


def _playwright() -> Any:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        if os.environ.get("SADSL_CI") == "1":
            pytest.fail("SADSL_CI=1 but playwright is not installed")
        pytest.skip("playwright is not installed")
    if not (Path(CHROMIUM).exists() or shutil.which("chromium")):
        need("chromium", "Chromium")
    return sync_playwright


@pytest.fixture(scope="module")
def url() -> Iterator[str]:
    need("dot", "Graphviz")
    here = os.getcwd()
    os.chdir(ROOT)
    try:
        with running(["specs/reach.toml", "specs/sequential.toml"]) as u:
            yield u
    finally:
        os.chdir(here)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    sync_playwright = _playwright()
    with tempfile.TemporaryDirectory(prefix="sadsl-chromium-") as profile, sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM if Path(CHROMIUM).exists() else shutil.which("chromium"),
            args=ARGS,
            headless=True,
            accept_downloads=True,
            viewport={"width": 1400, "height": 1000},
            bypass_csp=True,  # the tests' wait_for_function evaluates strings
        )
        try:
            yield context
        finally:
            context.close()


@pytest.fixture
def page(browser: Any, url: str) -> Iterator[Any]:
    page = browser.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(url)
    page.evaluate("localStorage.clear()")
    page.goto(url)
    page.wait_for_selector("#automaton svg", timeout=20_000)
    yield page
    page.close()
    assert not errors, errors


def _type(page: Any, text: str) -> None:
    """Replace the editor's text, the last characters typed as keystrokes."""
    editor = page.locator("#text")
    editor.fill(text[:-3])
    editor.press("End")
    page.keyboard.press("Control+End")
    editor.press_sequentially(text[-3:], delay=20)


def _locations(path: str) -> int:
    import sadsl

    return sadsl.compile_spec(sadsl.load(ROOT / path)).n_locations


def _open(page: Any, key: str) -> None:
    page.select_option("#files", key)
    page.wait_for_function(
        f"document.querySelector('#files').value === {key!r} && "
        "document.querySelector('#automaton svg') !== null"
    )


def test_a_diagnostic_appears_at_its_line_then_the_fix_draws_the_automaton(page: Any) -> None:
    _open(page, "bundled/reach.sa")
    _type(page, BROKEN)
    squiggle = page.wait_for_selector(".squiggle[data-line='3']", timeout=10_000)
    assert squiggle.get_attribute("data-column") == "21"  # the z
    item = page.wait_for_selector(".diag[data-code='E104']")
    assert "undeclared variable 'z'" in item.inner_text()
    assert "hint:" in item.inner_text()
    assert page.locator("#gutter .bad").inner_text() == "3"
    # the fix: the automaton has q0 and qF (and the rejecting sink, when there is one)
    fixed = BROKEN.replace("z <= 1", "x <= 4")
    _type(page, fixed)
    page.wait_for_selector(".diag.ok")
    tmp = Path(tempfile.mkdtemp()) / "fixed.sa"
    tmp.write_text(fixed)
    want = str(_locations(str(tmp)))
    page.wait_for_function(
        f"document.querySelector('#automaton').dataset.locations === '{want}' && "
        "!document.querySelector('#automaton').classList.contains('stale')"
    )
    nodes = page.locator("#automaton g.node[data-location]")
    assert nodes.count() == int(want)
    # click q0: its heatmap is 6 x 1 cells (x, one variable: a table)
    nodes.first.click()
    page.wait_for_selector("#phi table")
    assert page.locator("#phi tr").count() == 1 + 6


def test_clicking_a_location_shows_its_heatmap(page: Any) -> None:
    _open(page, "specs/sequential.toml")
    page.locator("#automaton g.node[data-location='q1']").click()
    page.wait_for_selector("#phi svg.heatmap")
    assert page.locator("#phi rect.cell").count() == 25 * 25
    assert page.locator("#phi").get_attribute("data-location") == "q1"
    title = page.locator("#phi rect.cell").first.locator("title").text_content()
    assert title.startswith("x = 0, y = 0: Φ = ")


def test_diagnostic_latency_on_the_bundled_specs(page: Any) -> None:
    specs = sorted(p.name for p in (ROOT / "specs").glob("*.sa"))
    measured = {}
    for name in specs:
        _open(page, f"bundled/{name}")
        page.wait_for_timeout(500)  # the drawing of the file just opened is done
        page.evaluate("window.sadslPlayground.latencies = []")
        page.locator("#text").click()
        page.keyboard.press("Control+End")
        page.keyboard.type("\n# edited")
        page.wait_for_function("window.sadslPlayground.latencies.length > 0")
        page.wait_for_timeout(400)  # the check of the last keystroke is the one that counts
        measured[name] = page.evaluate("window.sadslPlayground.latencies.at(-1)")
    print("\ndiagnostic latency after the last keystroke (ms, the 80 ms debounce included):")
    for name, ms in measured.items():
        print(f"  {name:20} {ms:5d}")


def test_train_streams_the_curve_and_stop_stops(page: Any) -> None:
    _open(page, "specs/reach.toml")
    page.wait_for_selector("#task-panel:not([hidden])")
    assert "p* = 1.000000" in page.inner_text("#pstar")
    page.select_option("#engine", "python")
    page.fill("#episodes", "300")
    page.click("#train")
    page.wait_for_function("Number(document.querySelector('#plot').dataset.points) >= 10")
    page.wait_for_function(
        "/final exact acceptance/.test(document.querySelector('#train-status').textContent)"
    )
    points = page.evaluate("window.sadslPlayground.points")
    assert points[-1][0] == 300 and len(points) == 61  # eval_every = 5: 1, 6, ..., 296, 300
    # a long run, stopped
    page.fill("#episodes", "900000")
    page.click("#train")
    page.wait_for_function("Number(document.querySelector('#plot').dataset.points) >= 3")
    page.click("#stop")
    page.wait_for_function(
        "/stopped after/.test(document.querySelector('#train-status').textContent)"
    )
    assert page.locator("#train").is_enabled()


@pytest.mark.parametrize(
    ("fmt", "command"),
    [
        ("json", ["compile", "specs/sequential.sa", "-o"]),
        ("svg", ["viz", "specs/sequential.sa", "-o"]),
        ("hoa", ["export", "specs/sequential.sa", "-o"]),
    ],
)
def test_downloads_match_the_cli(page: Any, fmt: str, command: list[str], tmp_path: Path) -> None:
    _open(page, "bundled/sequential.sa")
    with page.expect_download() as info:
        page.click(f"button.export[data-format='{fmt}']")
    download = info.value
    assert download.suggested_filename == f"sequential.{fmt}"
    got = tmp_path / f"page.{fmt}"
    download.save_as(got)
    want = tmp_path / f"cli.{fmt}"
    subprocess.run([sys.executable, "-m", "sadsl", *command, str(want)], cwd=ROOT, check=True)
    assert got.read_bytes() == want.read_bytes()


def test_the_text_survives_a_reload_and_fmt_formats(page: Any, url: str) -> None:
    _open(page, "bundled/reach.sa")
    _type(page, "spec kept\nvar x : int [0, 3]\nregion  A = x>=2\nformula F A\n# kept\n")
    page.wait_for_selector(".diag.ok")
    page.reload()
    page.wait_for_selector("#automaton svg")
    assert "region  A = x>=2" in page.input_value("#text")
    page.click("#fmt")
    page.wait_for_function("document.querySelector('#text').value.includes('region A = x >= 2')")
    assert "# kept" in page.input_value("#text")
