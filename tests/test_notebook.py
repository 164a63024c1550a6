"""How specs, compiled automata and run records look in notebooks (render/notebook.py)."""

from __future__ import annotations

import shutil
import subprocess
import sys
import types
from typing import Any

import pytest
from paths import ROOT

import sadsl
from sadsl.render import notebook

SPECS = ROOT / "specs"


@pytest.mark.parametrize("name", ["sequential", "branching", "reach", "recurrence"])
def test_spec_repr_is_one_short_readable_line(name: str) -> None:
    spec = sadsl.load(SPECS / f"{name}.sa")
    text = repr(spec)
    assert text.startswith(f"<Spec '{spec.name}': x : int [0, ") and text.endswith(">")
    assert "\n" not in text and len(text) < 200 and "Fraction" not in text
    assert ("automaton with" in text) or ("a formula" in text)


def test_spec_repr_counts_what_the_spec_has() -> None:
    spec = sadsl.parse(
        "var t : real [-0.5, 1.5]\nregion hot = t > 1\nautomaton {\n initial a\n accepting b\n"
        " a -> b on hot\n a -> a on else\n b -> b on true\n}\n"
    )
    assert repr(spec) == (
        "<Spec (unnamed): t : real [-0.5, 1.5]; regions hot; "
        "automaton with 2 locations and 3 edges>"
    )


def test_spec_displays_its_canonical_source() -> None:
    spec = sadsl.load(SPECS / "sequential.sa")
    shown = spec._repr_markdown_()
    assert shown.startswith("```\nspec sequential\n") and shown.endswith("\n```")
    assert sadsl.parse(shown.removeprefix("```\n").removesuffix("```")) == spec
    assert shown.removeprefix("```\n").removesuffix("```") == sadsl.format_spec(spec)


def test_compiled_spec_displays_as_svg_with_a_text_listing() -> None:
    if shutil.which("dot") is None:
        pytest.skip("Graphviz dot is not installed")
    c = sadsl.compile_spec(sadsl.load(SPECS / "sequential.sa"))
    bundle = c._repr_mimebundle_()
    assert set(bundle) == {"image/svg+xml", "text/plain"}
    svg = bundle["image/svg+xml"]
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg
    assert all(f">{name}<" in svg for name in c.locations)
    lines = bundle["text/plain"].splitlines()
    assert lines[0] == "CompiledSpec sequential: 4 locations, 7 edges; initial q0, accepting qF"
    assert "  q0 -> q1 on A" in lines and len(lines) == 1 + 7


def test_compiled_spec_falls_back_to_text_without_dot(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(notebook.shutil, "which", lambda _name: None)
    c = sadsl.compile_spec(sadsl.load(SPECS / "reach.sa"))
    bundle = c._repr_mimebundle_()
    assert list(bundle) == ["text/plain"] and "rejecting" in bundle["text/plain"]


def test_run_record_html_has_the_summary_and_the_curve(monkeypatch: pytest.MonkeyPatch) -> None:
    from sadsl.experiments.run import RunRecord

    record = RunRecord(
        "reach",
        "symbolic",
        0,
        "numba",
        100,
        25,
        0.9,
        curve={"episode": [1, 50, 100], "exact_acceptance": [0.0, 0.5, 0.875]},
    )
    page = notebook.run_html(record)
    assert "<th style='text-align:left'>final_exact_acceptance</th><td>0.875</td>" in page
    assert '<polyline points="8.0,112.0 ' in page and "exact acceptance" in page
    # IPython shows it through its HTML formatter, registered by type name
    seen: list[tuple[str, str, Any]] = []

    class Formatter:
        def for_type_by_name(self, module: str, name: str, fn: Any) -> None:
            seen.append((module, name, fn))

    shell = types.SimpleNamespace(
        display_formatter=types.SimpleNamespace(formatters={"text/html": Formatter()})
    )
    fake = types.ModuleType("IPython")
    fake.get_ipython = lambda: shell  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "IPython", fake)
    assert notebook.register_ipython()
    assert seen == [("sadsl.experiments.run", "RunRecord", notebook.run_html)]
    monkeypatch.setitem(sys.modules, "IPython", None)
    assert not notebook.register_ipython()


def test_the_displays_keep_import_sadsl_light() -> None:
    code = (
        "import sys, sadsl\n"
        "spec = sadsl.load('specs/reach.sa')\n"
        "repr(spec); spec._repr_markdown_()\n"
        "assert not {'numpy', 'graphviz', 'gymnasium'} & set(sys.modules), sorted(sys.modules)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
