"""docs/experiments.md quotes the generated report (docs/results/summary.md): its verdict
table and per-task tables must be the generated ones, so no hand-written verdict can
disagree with the data (issue 14)."""

from __future__ import annotations

import re

from paths import DOCS


def _tables(text: str, header: str) -> list[str]:
    return [
        m.group(0).rstrip()
        for m in re.finditer(rf"^{re.escape(header)}.*?(?=\n\n|\Z)", text, re.M | re.S)
    ]


def test_the_verdict_table_is_the_generated_one() -> None:
    doc = (DOCS / "experiments.md").read_text()
    generated = (DOCS / "results" / "summary.md").read_text()
    header = "| task | claim (source) |"
    assert _tables(generated, header), "summary.md has no verdict table"
    assert _tables(doc, header) == _tables(generated, header)


def test_the_per_task_tables_are_the_generated_ones() -> None:
    doc = (DOCS / "experiments.md").read_text()
    generated = (DOCS / "results" / "summary.md").read_text()
    for header in ("| configuration | method |", "| configuration | X vs Y |"):
        want = _tables(generated, header)
        assert len(want) == 4
        assert _tables(doc, header) == want


def test_the_results_cover_every_configuration_and_30_seeds() -> None:
    from sadsl import load_task

    names = {
        c.name
        for task in ("reach", "recurrence", "sequential", "branching")
        for c in load_task(DOCS.parent / "specs" / f"{task}.toml").configurations
    }
    generated = (DOCS / "results" / "summary.md").read_text()
    rows = [r for t in _tables(generated, "| configuration | method |") for r in t.splitlines()[2:]]
    assert {r.split(" | ")[0].strip("| ") for r in rows} == names
    assert {r.split(" | ")[2] for r in rows} == {"30"}
    claims = _tables(generated, "| task | claim (source) |")[0].splitlines()[0]
    assert all(f" {name} |" in claims for name in names)  # a verdict column per configuration
