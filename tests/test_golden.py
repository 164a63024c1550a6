"""Golden files: the compiled JSON of every spec in specs/ (``sadsl-compiled/1``), byte for byte
as ``sadsl compile SPEC -o OUT.json`` writes it (the layout of sadsl/compile/files.py).

Regenerate after an intended change with ``python tests/test_golden.py --regen`` and
review the diff.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from paths import ROOT

import sadsl
from sadsl.cli import main
from sadsl.compile.layout import dumps

SPECS = sorted((ROOT / "specs").rglob("*.sa"))
GOLDEN = ROOT / "tests" / "golden" / "compiled"


def golden_path(spec: Path) -> Path:
    rel = spec.relative_to(ROOT / "specs").with_suffix(".json")
    return GOLDEN / str(rel).replace("/", "__")


def compiled_text(spec: Path) -> str:
    return dumps(sadsl.compile_spec(sadsl.load(spec)).to_dict()) + "\n"


@pytest.mark.parametrize("spec", SPECS, ids=[str(p.relative_to(ROOT / "specs")) for p in SPECS])
def test_compiled_json_matches_golden(spec: Path) -> None:
    golden = golden_path(spec)
    assert golden.is_file(), f"missing golden file; run: python {__file__} --regen"
    assert compiled_text(spec) == golden.read_text(), f"{spec.name}: compiled output changed"


def test_sadsl_compile_writes_the_golden_bytes(tmp_path: Path) -> None:
    spec = ROOT / "specs" / "sequential.sa"
    assert main(["compile", str(spec), "-o", str(tmp_path / "out.json")]) == 0
    assert (tmp_path / "out.json").read_text() == golden_path(spec).read_text()


def test_every_golden_file_has_a_spec() -> None:
    expected = {golden_path(s).name for s in SPECS}
    assert {p.name for p in GOLDEN.glob("*.json")} == expected


if __name__ == "__main__":
    if "--regen" not in sys.argv:
        raise SystemExit(f"usage: python {sys.argv[0]} --regen")
    GOLDEN.mkdir(parents=True, exist_ok=True)
    for old in GOLDEN.glob("*.json"):
        old.unlink()
    for spec in SPECS:
        golden_path(spec).write_text(compiled_text(spec))
        print("wrote", golden_path(spec).relative_to(ROOT))
