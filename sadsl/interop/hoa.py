"""The public HOA functions: to_hoa, from_hoa, import_stub, expand_import.

>>> import sadsl
>>> text = sadsl.to_hoa(sadsl.compile_spec(sadsl.load("specs/sequential.sa")))
>>> print(import_stub(text, "sequential.hoa"))
var x : int [0, 24]
var y : int [0, 24]
<BLANKLINE>
region A = x >= 22 & y >= 22
region B = x >= 22 & y <= 2
region C = x <= 2 & y >= 22
<BLANKLINE>
automaton from "sequential.hoa" with A = A, B = B, C = C
<BLANKLINE>
>>> decls = "var x, y : int [0, 24]\\nregion B = x >= 22 & y <= 2\\nregion C = x <= 2 & y >= 22"
>>> spec = from_hoa(text, {"A": "x >= 22 & y >= 22", "B": "B", "C": "C"}, decls)
>>> print(sadsl.format_spec(spec).split("automaton")[1])
 {
  initial q0
  accepting qF
  locations q0, q1, q2, qF
  q0 -> q0 on !(x >= 22 & y >= 22)
  q0 -> q1 on x >= 22 & y >= 22
  q1 -> q1 on !B
  q1 -> q2 on B
  q2 -> q2 on !C
  q2 -> qF on C
  qF -> qF on true
}
<BLANKLINE>
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import TYPE_CHECKING

from ..errors import SpecError
from ..ir import Automaton, AutomatonImport, Edge, Expr, Spec
from ..symbolic import SymbolicAutomaton
from ..syntax.printer import format_expr, format_name

if TYPE_CHECKING:
    from ..checks.imported import HoaReader
    from ..compile import CompiledSpec

__all__ = ["expand_import", "from_hoa", "import_stub", "to_hoa"]


def to_hoa(
    compiled: CompiledSpec | SymbolicAutomaton, name: str | None = None, *, plain: bool = False
) -> str:
    """HOA v1 text of a compiled spec (or a checked automaton): see docs/interop.md.
    ``plain``: without the ``sadsl-vars`` and ``sadsl-regions`` headers, for parsers that
    reject headers they do not know (hoa-utils 0.1.0 does)."""
    from .._version import __version__
    from .hoa_write import write_hoa

    if isinstance(compiled, SymbolicAutomaton):
        return write_hoa(compiled, name, __version__, plain=plain)
    title = name if name is not None else compiled.name
    return write_hoa(compiled.automaton, title, __version__, plain=plain)


def automaton_ir(auto: SymbolicAutomaton) -> Automaton:
    """The explicit IR automaton of a checked one: one edge per (source, target)."""
    names = auto.locations
    return Automaton(
        initial=(names[auto.initial],),
        accepting=tuple(names[q] for q in sorted(auto.accepting)),
        edges=tuple(Edge(names[e.src], names[e.dst], e.guard) for e in auto.edges),
        locations=names,
    )


def expand_import(spec: Spec, read_hoa: HoaReader | None = None) -> Spec:
    """``spec`` with ``automaton from "FILE.hoa" ...`` replaced by the explicit automaton.

    Any other spec is returned unchanged.  Raises SpecError when the spec has errors.
    """
    from ..checks import analyse

    if not isinstance(spec.body, AutomatonImport):
        return spec
    result = analyse(spec, read_hoa=read_hoa)
    if result.automaton is None:
        raise SpecError(result.errors)
    return dataclasses.replace(spec, body=automaton_ir(result.automaton))


def from_hoa(
    text: str,
    bindings: Mapping[str, str | Expr],
    declarations: str = "",
    *,
    filename: str = "<hoa>",
) -> Spec:
    """A spec whose automaton is the HOA automaton ``text``, each AP bound to a predicate.

    ``bindings`` maps every atomic proposition (by name) to a predicate over the variables
    and regions of ``declarations`` (``.sa`` lines: ``var ...`` and ``region ...``), as text
    or IR.  The spec is checked like ``automaton from "FILE" with ...`` and returned with the
    explicit automaton.  Raises SpecError listing every error (those of the HOA text too), or
    SpecSyntaxError when the declarations or a predicate is not valid ``.sa`` text.
    """
    from ..checks.stages import parse

    binds = ", ".join(
        f"{format_name(ap)} = ({p if isinstance(p, str) else format_expr(p)})"
        for ap, p in bindings.items()
    )
    source = f"{declarations.rstrip()}\nautomaton from {_quote(filename)}"
    source += f" with {binds}\n" if binds else "\n"
    spec = parse(source, "<from_hoa>", check=False)
    return expand_import(spec, lambda _path: (text, filename))


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


_STUB = """\
# {path} has no sadsl-vars or sadsl-regions headers (another tool wrote it, or
# 'sadsl export --plain'): declare the variables (and regions) its atomic propositions
# talk about, e.g.
#   var x : int [0, 10]
#   region goal = x >= 8
# bind each proposition below to a predicate over them, and delete the TODO line.
TODO: declare the variables and regions (see above), then delete this line

{body}
"""


def import_stub(text: str, path: str) -> str:
    """The ``.sa`` text that imports a HOA file written by sadsl, from its ``sadsl-`` headers.

    Variables and regions come from ``sadsl-vars:`` and ``sadsl-regions:``; every atomic
    proposition is bound to its own name read as a predicate (a region, or a comparison).
    Without those headers the stub says what to fill in, in comments, above a ``TODO``
    line that fails ``sadsl check`` with one error until it is done.
    """
    from ..checks.hoa.read import unquote
    from ..syntax.hoa import parse_hoa
    from ..syntax.hoa_model import HoaAP, HoaOther

    auto = parse_hoa(text, path).automata[0]
    lines: list[str] = []
    regions: list[str] = []
    aps: tuple[str, ...] = ()
    for h in auto.headers:
        values = [unquote(v) for v in h.values] if isinstance(h, HoaOther) else []
        if isinstance(h, HoaOther) and h.name == "sadsl-vars":
            for name, kind, lo, hi in zip(*[iter(values)] * 4, strict=False):
                lines.append(f"var {format_name(name)} : {kind} [{lo}, {hi}]")
        elif isinstance(h, HoaOther) and h.name == "sadsl-regions":
            lines.append("")
            for name, expr in zip(*[iter(values)] * 2, strict=False):
                regions.append(name)
                lines.append(f"region {format_name(name)} = {expr}")
        elif isinstance(h, HoaAP):
            aps = h.names
    binds = ", ".join(f"{format_name(a)} = {format_name(a) if a in regions else a}" for a in aps)
    body = f"automaton from {_quote(path)}" + (f" with {binds}" if binds else "")
    if not lines and aps:  # no sadsl- headers: the user declares what the APs talk about
        return _STUB.format(path=path, body=body)
    lines.append(f"\n{body}")
    from ..syntax import format_spec, parse

    return format_spec(parse("\n".join(lines) + "\n", "<stub>"))  # canonical: fmt keeps it
