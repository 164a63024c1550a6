"""The bad-spec corpus: a tutorial of mistakes, one ``tests/bad_specs/NAME.sa`` per mistake.

Each ``NAME.sa`` starts with a one-line comment saying what mistake it shows, and
``NAME.expected`` holds exactly what ``sadsl check tests/bad_specs/NAME.sa`` prints (run from
the repository root): the rendered diagnostics on stderr, then ``--- stdout`` and stdout
when there is any, then ``--- exit N``.

Regenerate after an intended change of a message, then review every diff by eye::

    python tests/test_bad_specs.py --regen            # all cases
    python tests/test_bad_specs.py --regen NAME ...   # some cases
"""

from __future__ import annotations

import re
import sys
from fractions import Fraction

import pytest
from paths import ROOT as REPO

from sadsl.checks import analyse
from sadsl.cli import main
from sadsl.errors import Diagnostic, SadslError
from sadsl.ir import Automaton, Else, RegionRef, Spec, iter_subexprs
from sadsl.regions import Point, Region, Space, contains, region_of
from sadsl.syntax import decode_source
from sadsl.syntax import parse as parse_syntax

CORPUS = REPO / "tests" / "bad_specs"
CASES = sorted(p.stem for p in CORPUS.glob("*.sa"))
MIN_CASES = 40

# Every code the parser and the checker can emit, and whether the corpus shows it.
COVERED = {
    "E001",
    "E002",
    "E003",
    "E004",
    "E005",
    "E006",
    "E007",
    "E101",
    "E102",
    "E103",
    "E104",
    "E105",
    "E106",
    "E107",
    "E108",
    "E109",
    "E110",
    "E111",
    "E201",
    "E202",
    "E203",
    "E301",
    "E302",
    "E303",
    "E304",
    "E305",
    "E306",
    "E307",
    "E308",
    "E309",
    "E311",
    "E401",
    "E402",
    "E403",
    "E405",
    "E404",
    "E501",
    "W201",
    "W202",
    "W203",
    "W204",
    "W301",
    "W302",
    "W304",
}
NOT_COVERED = {
    "E601": "a compile-time error (sadsl compile --region-distance hausdorff); see test_compile.py",
    "E602": "a compile-time error (sadsl compile --dense yes); see test_compile.py",
    "E603": "a compile-time error (Hausdorff on a huge domain); see test_compile.py",
    "E604": "a compile-time error (dense tables beyond the memory limit); see test_compile.py",
    "E605": "a compile-time error (JSON tables beyond the memory limit); see test_hostile.py",
}
EMITTING_MODULES = tuple(
    str(p.relative_to(REPO))
    for package in ("syntax", "checks", "logic", "compile")
    for p in sorted((REPO / "sadsl" / package).glob("*.py"))
)


# -- running the CLI -----------------------------------------------------------------------


def _rel(name: str) -> str:
    return f"tests/bad_specs/{name}.sa"


def _format_run(stderr: str, stdout: str, code: int) -> str:
    out = stderr
    if stdout:
        out += "--- stdout\n" + stdout
    return out + f"--- exit {code}\n"


def _run_check(name: str, capsys: pytest.CaptureFixture[str] | None = None) -> str:
    """``sadsl check`` on one corpus file, from the repository root, as the expected text."""
    if capsys is None:  # --regen: capture by hand
        import contextlib
        import io
        import os

        err, out = io.StringIO(), io.StringIO()
        cwd = os.getcwd()
        os.chdir(REPO)
        try:
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
                code = main(["check", _rel(name)])
        finally:
            os.chdir(cwd)
        return _format_run(err.getvalue(), out.getvalue(), code)
    capsys.readouterr()
    code = main(["check", _rel(name)])
    captured = capsys.readouterr()
    return _format_run(captured.err, captured.out, code)


def _expected(name: str) -> str:
    return (CORPUS / f"{name}.expected").read_bytes().decode("utf-8")


# -- the corpus ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", CASES)
def test_bad_spec_output(
    name: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(REPO)
    assert (CORPUS / f"{name}.expected").is_file(), f"run: python {__file__} --regen {name}"
    assert _run_check(name, capsys) == _expected(name)


@pytest.mark.parametrize("name", CASES)
def test_bad_spec_explains_itself(name: str) -> None:
    """A tutorial of mistakes: the first line is a comment saying what the mistake is."""
    data = (CORPUS / f"{name}.sa").read_bytes().removeprefix(b"\xef\xbb\xbf")
    first = data.split(b"\n", 1)[0].decode("utf-8").rstrip("\r")
    assert first.startswith("# ") and len(first) > 10, first


def test_corpus_size() -> None:
    assert len(CASES) >= MIN_CASES
    stray = {p.stem for p in CORPUS.glob("*.expected")} - set(CASES)
    assert not stray, f"expected files without a spec: {sorted(stray)}"


def _codes_in_expected() -> set[str]:
    found: set[str] = set()
    for name in CASES:
        found.update(re.findall(r"\[([EW]\d{3})\]$", _expected(name), re.MULTILINE))
    return found


def test_every_covered_code_appears() -> None:
    missing = COVERED - _codes_in_expected()
    assert not missing, f"codes with no corpus case: {sorted(missing)}"


def test_every_emitted_code_is_accounted_for() -> None:
    """A new diagnostic code must get a corpus case (or a reason in NOT_COVERED)."""
    assert len(EMITTING_MODULES) > 20, EMITTING_MODULES
    emitted: set[str] = set()
    for module in EMITTING_MODULES:
        emitted.update(re.findall(r'"([EW]\d{3})"', (REPO / module).read_text(encoding="utf-8")))
    unaccounted = emitted - COVERED - set(NOT_COVERED)
    assert not unaccounted, f"codes emitted but neither covered nor explained: {unaccounted}"
    assert not COVERED & set(NOT_COVERED)


def test_exit_codes() -> None:
    """Errors exit 1; a file with warnings only exits 0 and says 'ok' on stdout."""
    for name in CASES:
        text = _expected(name)
        code = int(text.rsplit("--- exit ", 1)[1])
        has_error = re.search(r": error: .*\[E\d{3}\]$", text, re.MULTILINE) is not None
        assert code == (1 if has_error else 0), name
        if not has_error:
            assert f"{_rel(name)}: ok" in text, name


# -- witnesses are real --------------------------------------------------------------------

_VALUE = re.compile(r"""("(?:[^"\\]|\\.)*"|[A-Za-z_][A-Za-z0-9_]*) = (-?[0-9]+(?:\.[0-9]+)?)""")
_AT = re.compile(r"(?:holds?|taken) at (.*?)(?: \[|$)")
_NAME = r"""("(?:[^"\\]|\\.)*"|[A-Za-z_][A-Za-z0-9_]*)"""


def _unquote(name: str) -> str:
    if name.startswith('"'):
        return re.sub(r"\\(.)", r"\1", name[1:-1])
    return name


def parse_valuation(text: str, space: Space) -> Point:
    """``x = 3, y = 4.5`` -> a point of ``space`` (every variable must be given)."""
    values = {_unquote(m.group(1)): Fraction(m.group(2)) for m in _VALUE.finditer(text)}
    assert set(values) == set(space.names), (text, space.names)
    point = space.point(values)
    assert space.in_domain(point), f"witness {text} is outside the domain"
    return point


def _region_env(spec: Spec, space: Space) -> dict[str, Region]:
    exprs = {r.name: r.expr for r in spec.regions}
    env: dict[str, Region] = {}
    while len(env) < len(exprs):
        progress = False
        for name, expr in exprs.items():
            refs = {e.name for e in iter_subexprs(expr) if isinstance(e, RegionRef)}
            if name not in env and refs <= set(env):
                env[name] = region_of(expr, space, env)
                progress = True
        assert progress, "a spec with witnesses has well-formed regions"
    return env


def edge_regions(spec: Spec, space: Space) -> dict[tuple[str, str], Region]:
    """The region on which each (src, dst) is taken: parallel edges joined, 'else' resolved."""
    assert isinstance(spec.body, Automaton)
    env = _region_env(spec, space)
    explicit: dict[str, Region] = {}
    out: dict[tuple[str, str], Region] = {}
    for e in spec.body.edges:
        if not isinstance(e.guard, Else):
            r = region_of(e.guard, space, env)
            explicit[e.src] = explicit.get(e.src, space.empty()) | r
            out[e.src, e.dst] = out.get((e.src, e.dst), space.empty()) | r
    for e in spec.body.edges:
        if isinstance(e.guard, Else):
            r = space.full() - explicit.get(e.src, space.empty())
            out[e.src, e.dst] = out.get((e.src, e.dst), space.empty()) | r
    return out


def witness_problems(spec: Spec, diags: tuple[Diagnostic, ...], space: Space) -> list[str]:
    """Every E305/E306/E307 whose printed valuation does not show the problem it claims."""
    problems: list[str] = []
    regions: dict[tuple[str, str], Region] | None = None
    for d in diags:
        if d.code not in ("E305", "E306", "E307"):
            continue
        if regions is None:
            regions = edge_regions(spec, space)
        text = " ".join((d.message, *d.notes))
        at = _AT.search(text)
        assert at is not None, text
        point = parse_valuation(at.group(1), space)
        if d.code == "E305":
            m = re.search(rf"the guards of {_NAME} -> {_NAME} and {_NAME} -> {_NAME} overlap", text)
            assert m is not None, text
            src, a, src2, b = (_unquote(g) for g in m.groups())
            assert src == src2 and a != b, text
            if not (contains(regions[src, a], point) and contains(regions[src, b], point)):
                problems.append(f"E305: not both guards hold: {text}")
        elif d.code == "E306":
            m = re.search(rf"location '{_NAME}'", text)
            assert m is not None, text
            q = _unquote(m.group(1))
            if any(s == q and contains(r, point) for (s, _), r in regions.items()):
                problems.append(f"E306: a guard holds: {text}")
        else:
            m = re.search(rf"edge {_NAME} -> {_NAME} leaves", text)
            assert m is not None, text
            src, dst = (_unquote(g) for g in m.groups())
            assert isinstance(spec.body, Automaton) and src in spec.body.accepting
            assert dst not in spec.body.accepting, text
            if not contains(regions[src, dst], point):
                problems.append(f"E307: the edge is not taken there: {text}")
    return problems


def _witness_cases() -> list[str]:
    """The cases whose expected output has a witness (collected before --regen too)."""
    exists = [n for n in CASES if (CORPUS / f"{n}.expected").is_file()]
    return [n for n in exists if re.search(r"\[E30[567]\]", _expected(n))]


def test_witness_cases_exist() -> None:
    codes = {c for n in _witness_cases() for c in re.findall(r"\[(E30[567])\]", _expected(n))}
    assert codes == {"E305", "E306", "E307"}


@pytest.mark.parametrize("name", _witness_cases())
def test_witnesses_are_real(name: str) -> None:
    path = CORPUS / f"{name}.sa"
    spec = parse_syntax(decode_source(path.read_bytes(), _rel(name)), _rel(name))
    analysis = analyse(spec)
    assert analysis.space is not None
    assert analysis.diagnostics, name
    assert witness_problems(spec, analysis.diagnostics, analysis.space) == []


def test_witness_checker_catches_wrong_witnesses() -> None:
    """The oracle above is not vacuous: made-up wrong valuations are caught."""
    name = "multi_automaton_semantics"
    path = CORPUS / f"{name}.sa"
    spec = parse_syntax(decode_source(path.read_bytes(), _rel(name)), _rel(name))
    space = analyse(spec).space
    assert space is not None
    wrong = (
        Diagnostic(
            "error",
            "E305",
            "the guards of a -> b and a -> c overlap",
            None,
            None,
            ("both hold at x = 9, y = 9",),
        ),
        Diagnostic("error", "E306", "location 'b' is not complete: no guard holds at x = 0, y = 0"),
        Diagnostic(
            "error",
            "E307",
            "edge c -> a leaves the accepting set",
            None,
            None,
            ("it is taken at x = 0, y = 0",),
        ),
    )
    assert len(witness_problems(spec, wrong, space)) == 3
    with pytest.raises(AssertionError, match="outside the domain"):
        parse_valuation("x = 10, y = 0", space)


# -- regressions: problems found by the corpus work, now fixed ------------------------------


def _diagnostics_of(text: str) -> tuple[Diagnostic, ...]:
    try:
        spec = parse_syntax(text, "t.sa")
    except SadslError as exc:
        return exc.diagnostics
    return analyse(spec).diagnostics


def _rendered(text: str) -> str:
    from sadsl.errors import render_diagnostics

    return render_diagnostics(_diagnostics_of(text))


@pytest.mark.parametrize("sep", ["\f", "\v", "\x1c", "\x85", "\u2028", "\u2029"])
def test_regression_quoted_line_matches_reported_line(sep: str) -> None:
    text = f"# a comment{sep}with an odd line break\nvar x : int [0, 5]\nregion A = x = 3\n"
    assert "    3 | region A = x = 3\n" in _rendered(text)


@pytest.mark.parametrize(
    "text",
    [
        "var x : int [0, 5]\nregion A = x >= 3\nformula A U\n",
        "var x : int [0, 5]\nregion A = x >= 3 & (\n",
        "var x : int [0, 5]\nregion U = x >= 3\nautomaton {\n  initial q\n  accepting q\n"
        "  q -> q on F U\n}\n",
    ],
)
def test_regression_edge_hint_only_for_edges(text: str) -> None:
    (d,) = _diagnostics_of(text)
    assert "after 'on'" not in (d.hint or "")


def test_regression_one_body_hint_only_after_a_body() -> None:
    text = "var x : int [0, 5]\nregion A = (x >= 3\nautomaton {\n  initial q\n}\n"
    (d,) = _diagnostics_of(text)
    assert "one body" not in (d.hint or "")


@pytest.mark.parametrize("formula", ["G !A", "F[0,5] (A & x <= 1)"])
def test_regression_formula_never_accepted_has_no_internal_warning(formula: str) -> None:
    text = f"var x : int [0, 5]\nregion A = x >= 3\nformula {formula}\n"
    assert [d.code for d in _diagnostics_of(text)] == ["E403"]


def test_regression_span_includes_closing_paren() -> None:
    line = "region A = X (x >= 3)"
    (d,) = _diagnostics_of(f"var x : int [0, 5]\n{line}\nformula F[0,2] A\n")
    assert d.code == "E308" and d.span is not None
    assert (d.span.column, d.span.end_column) == (line.index("X") + 1, len(line) + 1)


def test_regression_reserved_names_are_not_double_quoted() -> None:
    text = (
        "var x : int [0, 5]\nregion U = x >= 3\nautomaton {\n"
        "  initial q\n  accepting q\n  q -> q on true\n}\n"
    )
    assert "'\"U\"'" not in _rendered(text)


def test_regression_compared_region_is_not_unused() -> None:
    text = (
        "var x : int [0, 5]\nregion A = x >= 3\nregion B = A <= 1\nautomaton {\n"
        "  initial q\n  accepting q\n  q -> q on B\n}\n"
    )
    assert "W204" not in {d.code for d in _diagnostics_of(text) if "'A'" in d.message}


def test_regression_complex_guard_points_at_the_guard() -> None:
    names = "abcdefghijklmnop"
    text = "".join(f"var {c} : int [0, 9]\n" for c in names) + (
        "automaton {\n  initial q0\n  accepting q1\n  q0 -> q1 on "
        + " & ".join(f"{c} != 5" for c in names)
        + "\n  q0 -> q0 on else\n  q1 -> q1 on true\n}\n"
    )
    (d,) = _diagnostics_of(text)
    assert d.code == "E501" and d.span is not None and d.span.line == len(names) + 4


# -- regeneration --------------------------------------------------------------------------


def _regen(names: list[str]) -> None:
    for name in names or CASES:
        if name not in CASES:
            raise SystemExit(f"no such case: {name}")
        target = CORPUS / f"{name}.expected"
        new = _run_check(name)
        old = target.read_bytes().decode("utf-8") if target.exists() else None
        if new != old:
            target.write_bytes(new.encode("utf-8"))
            print(f"{'updated' if old is not None else 'created'} {target.relative_to(REPO)}")


if __name__ == "__main__":
    if len(sys.argv) >= 2 and sys.argv[1] == "--regen":
        _regen(sys.argv[2:])
    else:
        raise SystemExit(f"usage: python {sys.argv[0]} --regen [NAME ...]")
