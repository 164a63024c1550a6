"""Checks of ``automaton from "FILE.hoa" with ...``: the bindings, then the HOA file's own checks.

The predicates bound to the atomic propositions are checked like guards (names, no temporal
operators, constants).  The file is read relative to the spec file (H101 at the path when it
cannot be read), parsed and checked by :mod:`sadsl.checks.hoa` (H0xx in the HOA file, H1xx for
what the bindings make of it), and becomes the checked symbolic automaton.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from ..errors import SadslError
from ..ir import AutomatonImport
from ..regions import Region, RegionTooComplex, Space, region_of
from ..support.inputs import input_limit, read_input
from ..symbolic import SymbolicAutomaton
from ..syntax.printer import format_name
from .formula import FormulaChecks

__all__ = ["MAX_HOA_BYTES", "HoaReader", "ImportChecks", "read_hoa_file"]

HoaReader = Callable[[str], tuple[str, str]]  # path as written -> (text, file name)
MAX_HOA_BYTES = 64 * 2**20


def read_hoa_file(spec_file: str | None) -> HoaReader:
    """A reader of HOA files relative to the directory of ``spec_file`` (or the working one)."""
    base = Path(spec_file).parent if spec_file and not spec_file.startswith("<") else Path()

    def read(path: str) -> tuple[str, str]:
        target = base / path
        data = read_input(target, limit=min(MAX_HOA_BYTES, input_limit()))
        text = data.decode("utf-8")  # UnicodeDecodeError is a ValueError
        return text, str(target)

    return read


class ImportChecks(FormulaChecks):
    def imported(
        self,
        imp: AutomatonImport,
        space: Space,
        env: dict[str, Region],
        read: HoaReader | None,
    ) -> SymbolicAutomaton | None:
        regions: dict[str, Region] = {}
        for b in imp.bindings:
            where = f"the binding of {format_name(b.ap)}"
            if not self.expression(b.expr, where, temporal_ok=False):
                continue
            self.constants(b.expr, space)
            try:
                regions.setdefault(b.ap, region_of(b.expr, space, env))
            except RegionTooComplex as err:
                self.error(
                    err.code,
                    f"{where} is too complex: {err}",
                    b.expr.span or b.span,
                    "split it into simpler regions",
                )
        if read is None:
            source = self.spec.span.source if self.spec.span is not None else None
            read = read_hoa_file(source.name if source is not None else None)
        try:
            text, name = read(imp.path)
        except (OSError, ValueError) as err:
            reason = (
                f"it is not valid UTF-8 ({err.reason})"
                if isinstance(err, UnicodeDecodeError)
                else (err.strerror if isinstance(err, OSError) and err.strerror else str(err))
            )
            self.error(
                "H101",
                f"cannot read the HOA file {imp.path!r}: {reason}",
                imp.path_span or imp.span,
                "the path is relative to the spec file's directory",
            )
            return None
        from ..syntax.hoa import parse_hoa
        from .hoa.bind import bind_graph
        from .hoa.read import read_graph

        try:
            graph = read_graph(parse_hoa(text, name))
        except SadslError as err:
            self.diags.extend(err.diagnostics)
            return None
        exprs = {r.name: r.expr for r in self.spec.regions if r.name in env}
        auto, diags = bind_graph(
            graph, imp.bindings, regions, space, imp.path_span or imp.span, env, exprs, imp.path
        )
        self.diags.extend(diags)
        return auto
