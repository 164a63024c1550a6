"""``sadsl fmt``: the canonical form keeps comments, statement order and the parse.

Properties (hypothesis): for any spec, decorated with random comments (own-line, trailing,
inside wrapped expressions) and blank lines, formatting preserves the parse and the
comments in order, and formatting twice changes nothing.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from paths import ROOT
from strategies import specs

from sadsl.cli import main
from sadsl.errors import SpecSyntaxError
from sadsl.ir import (
    Automaton,
    Compare,
    Else,
    Eventually,
    Formula,
    Region,
    RegionRef,
    Spec,
    Variable,
)
from sadsl.syntax import format_source, format_spec, parse, parse_with_layout

SPECS = sorted((ROOT / "specs").rglob("*.sa"))

MESSY = """\
# header comment

spec  demo   # the name
# about vars
var x, y : int [0, 9]   # grid
var z : real [0, 1]

# regions first
region A = (x >= 1  # lower
   & x <= 3)        # upper
region B = x == 2
# a note about C


region C = A | B
automaton {  # the task
  # start here
  initial q
  accepting f

  # edges
  q -> f on A   # go
  q -> q on else
  f -> f on true
  # last words inside
}
# after the body
region D = true  # declared last
# end of file
"""

MESSY_FORMATTED = """\
# header comment

spec demo  # the name

# about vars
var x, y : int [0, 9]  # grid
var z : real [0, 1]

# regions first
# lower
region A = x >= 1 & x <= 3  # upper
region B = x == 2
# a note about C

region C = A | B

automaton {  # the task
  # start here
  initial q
  accepting f

  # edges
  q -> f on A  # go
  q -> q on else
  f -> f on true
  # last words inside
}

# after the body
region D = true  # declared last
# end of file
"""


def comment_texts(text: str) -> list[str]:
    return [c.text for c in parse_with_layout(text)[1].comments]


def test_comments_stay_with_their_statements() -> None:
    out = format_source(MESSY)
    assert out == MESSY_FORMATTED
    assert format_source(out) == out
    assert parse(out) == parse(MESSY)
    assert comment_texts(out) == [t.rstrip() for t in comment_texts(MESSY)]


def test_statements_keep_their_order() -> None:
    text = "region A = x >= 1\nvar x : int [0, 3]\nformula F A\nregion B = A\n"
    out = format_source(text)
    assert out == "region A = x >= 1\n\nvar x : int [0, 3]\n\nformula F A\n\nregion B = A\n"
    assert parse(out) == parse(text)
    auto = (
        "automaton {\n  q -> q on true\n  accepting q\n  initial q\n  accepting r\n"
        "  r -> r on true\n}\n"
    )
    assert format_source(auto) == auto


def test_specs_built_in_python_are_printed_in_group_order() -> None:
    x = Variable("x", "int", Fraction(0), Fraction(3))
    a = Region("A", Compare("x", ">=", Fraction(1)))
    bare = Spec(None, (x,), (a,), Formula(Eventually(RegionRef("A"))))
    assert format_spec(bare) == "var x : int [0, 3]\n\nregion A = x >= 1\n\nformula F A\n"
    parsed = parse("region A = x >= 1\nvar x : int [0, 3]\nformula F A\n")
    mixed = dataclasses.replace(parsed, regions=(a,))  # one statement without a position
    assert format_spec(mixed) == format_spec(bare)


@pytest.mark.parametrize("path", SPECS, ids=lambda p: str(p.relative_to(ROOT / "specs")))
def test_bundled_specs_are_formatted(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    assert format_source(text, str(path)) == text


def test_fmt_check_passes_on_every_bundled_spec() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "sadsl", "fmt", "--check", *map(str, SPECS)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout == done.stderr == ""


def test_fmt_write_keeps_comments(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "s.sa"
    src.write_text(MESSY)
    assert main(["fmt", "--check", str(src)]) == 1
    assert main(["fmt", "-w", str(src)]) == 0
    assert src.read_text() == MESSY_FORMATTED
    assert main(["fmt", "--check", str(src)]) == 0
    capsys.readouterr()


def test_expand_keeps_the_comments(capsys: pytest.CaptureFixture[str]) -> None:
    text = (ROOT / "specs" / "reach.sa").read_text()
    assert main(["fmt", "--expand", str(ROOT / "specs" / "reach.sa")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("# The paper's bounded-reach task (map01)")
    assert comment_texts(out) == comment_texts(text)
    assert "formula" not in out.replace("# ", "") or "formula F" not in out
    assert isinstance(parse(out).body, Automaton)


def test_a_comment_after_the_formula_goes_to_its_automaton(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = tmp_path / "f.sa"
    src.write_text("var x : int [0, 3]\nregion A = x >= 1\n# the goal\nformula F[0,1] A  # soon\n")
    assert main(["fmt", "--expand", str(src)]) == 0
    out = capsys.readouterr().out
    assert "region A = x >= 1\n\n# the goal\nautomaton {  # soon\n  initial q0\n" in out


def test_syntax_errors_are_reported_as_by_check(tmp_path: Path) -> None:
    with pytest.raises(SpecSyntaxError):
        format_source("region A = x = 1\n")


# -- the property ---------------------------------------------------------------------------

COMMENT = st.text(
    st.characters(blacklist_categories=("Cs", "Cc"), blacklist_characters="\n\r\x85\u2028\u2029"),
    max_size=12,
).map(lambda t: "#" + t)


@st.composite
def decorated(draw: st.DrawFn) -> tuple[Spec, str]:
    """A spec and its text with random comments, blank lines and wrapped expressions."""
    spec = draw(specs())
    text = format_spec(spec)
    wrapped = _wrap_some(parse(text), text, draw)
    lines = wrapped.split("\n")[:-1] if wrapped else []
    out: list[str] = []
    for line in lines:
        for _ in range(draw(st.integers(0, 2))):
            if draw(st.booleans()):
                out.append("")
            out.append(draw(st.sampled_from(["", "  ", "\t"])) + draw(COMMENT))
        if line and draw(st.booleans()):
            line += draw(st.sampled_from([" ", "   "])) + draw(COMMENT)
        out.append(line)
    for _ in range(draw(st.integers(0, 2))):
        out.append(draw(COMMENT))
    return spec, "\n".join(out) + "\n"


def _wrap_some(spec: Spec, text: str, draw: st.DrawFn) -> str:
    """Wrap some expressions over three lines, with a comment after the '('."""
    spans = [r.expr.span for r in spec.regions]
    if isinstance(spec.body, Formula):
        spans.append(spec.body.expr.span)
    elif isinstance(spec.body, Automaton):
        spans += [e.guard.span for e in spec.body.edges if not isinstance(e.guard, Else)]
    lines = text.split("\n")
    for span in sorted((s for s in spans if s is not None), reverse=True):
        if span.line != span.end_line or not draw(st.booleans()):
            continue
        row = lines[span.line - 1]
        lo, hi = span.column - 1, span.end_column - 1
        note = draw(COMMENT)
        lines[span.line - 1] = f"{row[:lo]}(  {note}\n    {row[lo:hi]}\n  ){row[hi:]}"
    return "\n".join(lines)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(decorated())
def test_formatting_preserves_the_parse_and_the_comments(case: tuple[Spec, str]) -> None:
    spec, text = case
    assert parse(text) == spec
    out = format_source(text)
    assert parse(out) == spec
    assert comment_texts(out) == [t.rstrip() for t in comment_texts(text)]
    assert format_source(out) == out
