"""Copy the generated tables of docs/results/summary.md into docs/experiments.md.

docs/experiments.md quotes the report's verdict table and its per-task tables
(tests/test_results_doc.py checks that they are the generated ones).  After
``sadsl experiment --out docs/results``, run

    python benchmarks/sync_results_doc.py

to replace each quoted table, in order, with the generated one (the prose around them is
left alone; read it again against the new numbers).
"""

from __future__ import annotations

import re
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1] / "docs"
HEADERS = ("| task | claim (source) |", "| configuration | method |", "| configuration | X vs Y |")


def _spans(text: str, header: str) -> list[tuple[int, int]]:
    return [
        (m.start(), m.end())
        for m in re.finditer(rf"^{re.escape(header)}.*?(?=\n\n|\Z)", text, re.M | re.S)
    ]


def main() -> None:
    doc_path = DOCS / "experiments.md"
    doc = doc_path.read_text()
    generated = (DOCS / "results" / "summary.md").read_text()
    for header in HEADERS:
        new = [generated[a:b] for a, b in _spans(generated, header)]
        old = _spans(doc, header)
        if len(new) != len(old):
            raise SystemExit(
                f"{header}: summary.md has {len(new)} tables, experiments.md {len(old)}; "
                "add or remove the quoted tables by hand first"
            )
        for (a, b), table in reversed(list(zip(old, new, strict=True))):
            doc = doc[:a] + table + doc[b:]
    doc_path.write_text(doc)
    print(f"updated {doc_path}")


if __name__ == "__main__":
    main()
