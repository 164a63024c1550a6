"""The parser, the transformer and the printer: every construct, round trips, positions."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import given, settings
from paths import ROOT
from strategies import formulas, predicates, specs

from sadsl.checks import analyse
from sadsl.errors import SpecSyntaxError
from sadsl.ir import (
    Always,
    And,
    Automaton,
    BoolConst,
    Bounds,
    Compare,
    Else,
    Eventually,
    Formula,
    Implies,
    Next,
    Not,
    Or,
    RegionRef,
    Until,
)
from sadsl.syntax import format_expr, format_number, format_spec, parse
from sadsl.syntax.parser import make_parser

SPECS = sorted((ROOT / "specs").rglob("*.sa"))


def expr_of(text: str) -> object:
    spec = parse(f"region R = {text}\n")
    return spec.regions[0].expr


def test_grammar_has_no_conflicts() -> None:
    make_parser.cache_clear()
    try:
        make_parser(strict=True)
    finally:
        make_parser.cache_clear()


def test_every_predicate_construct() -> None:
    assert expr_of("true") == BoolConst(True)
    assert expr_of("false") == BoolConst(False)
    for op in ("<", "<=", ">", ">=", "==", "!="):
        assert expr_of(f"x {op} 3") == Compare("x", op, Fraction(3))  # type: ignore[arg-type]
        assert expr_of(f"-2.5 {op} x") == Compare("x", op, Fraction(-5, 2), var_first=False)  # type: ignore[arg-type]
    assert expr_of("x >= +4") == Compare("x", ">=", Fraction(4))
    assert expr_of("!A") == Not(RegionRef("A"))
    assert expr_of("A & B | C") == Or(And(RegionRef("A"), RegionRef("B")), RegionRef("C"))
    assert expr_of("A | B & C") == Or(RegionRef("A"), And(RegionRef("B"), RegionRef("C")))
    assert expr_of("A -> B -> C") == Implies(
        RegionRef("A"), Implies(RegionRef("B"), RegionRef("C"))
    )
    assert expr_of("A & B & C") == And(And(RegionRef("A"), RegionRef("B")), RegionRef("C"))
    assert expr_of("!(A | B)") == Not(Or(RegionRef("A"), RegionRef("B")))
    assert expr_of('"F" & "a:b"') == And(RegionRef("F"), RegionRef("a:b"))


def test_temporal_constructs() -> None:
    f = parse("formula G[0,10] (F[0,5] A & F[0,5] B)\n").body
    assert isinstance(f, Formula)
    inner = And(
        Eventually(RegionRef("A"), Bounds(Fraction(0), Fraction(5))),
        Eventually(RegionRef("B"), Bounds(Fraction(0), Fraction(5))),
    )
    assert f.expr == Always(inner, Bounds(Fraction(0), Fraction(10)))
    g = parse("formula X A U B U[1,2] C & F G D\n").body
    assert isinstance(g, Formula)
    assert g.expr == And(
        Until(
            Next(RegionRef("A")),
            Until(RegionRef("B"), RegionRef("C"), Bounds(Fraction(1), Fraction(2))),
        ),
        Eventually(Always(RegionRef("D"))),
    )


def test_automaton_constructs() -> None:
    spec = parse(
        "spec s\nvar x, y : int [0, 3]\nvar t : real [-1.5, 2]\n"
        "automaton {\n  initial a\n  accepting b, c\n  locations a, b, c\n"
        "  a -> b on x == 1\n  a -> a on else\n  b -> b on true\n  c -> c on true\n}\n"
    )
    assert spec.name == "s"
    assert [v.name for v in spec.variables] == ["x", "y", "t"]
    assert spec.variables[2].lo == Fraction(-3, 2)
    auto = spec.body
    assert isinstance(auto, Automaton)
    assert auto.initial == ("a",)
    assert auto.accepting == ("b", "c")
    assert auto.locations == ("a", "b", "c")
    assert isinstance(auto.edges[1].guard, Else)


def test_newlines_inside_parentheses_and_comments() -> None:
    spec = parse("# head\n\nregion A = (x >= 1 &   # why\n   y <= 2)\n\n# tail\n")
    assert spec.regions[0].expr == And(
        Compare("x", ">=", Fraction(1)), Compare("y", "<=", Fraction(2))
    )


def test_crlf_bom_and_no_final_newline() -> None:
    assert parse("region A = true\r\nregion B = false").regions[1].name == "B"


def test_spans_point_at_the_source() -> None:
    spec = parse("region A = x >= 22 & y <= 2\n", "f.sa")
    expr = spec.regions[0].expr
    assert isinstance(expr, And)
    span = expr.right.span
    assert span is not None
    assert (span.file, span.line, span.column, span.end_column) == ("f.sa", 1, 22, 28)


def test_printer_minimal_parentheses() -> None:
    assert format_expr(Or(And(RegionRef("A"), RegionRef("B")), RegionRef("C"))) == "A & B | C"
    assert format_expr(And(RegionRef("A"), Or(RegionRef("B"), RegionRef("C")))) == "A & (B | C)"
    assert format_expr(And(RegionRef("A"), And(RegionRef("B"), RegionRef("C")))) == "A & (B & C)"
    assert format_expr(Not(And(RegionRef("A"), RegionRef("B")))) == "!(A & B)"
    assert format_expr(Eventually(RegionRef("A"), Bounds(Fraction(0), Fraction(5)))) == "F[0,5] A"
    assert format_expr(RegionRef("a<b")) == '"a<b"'


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (Fraction(3), "3"),
        (Fraction(-5, 2), "-2.5"),
        (Fraction(1, 8), "0.125"),
        (Fraction(-1, 20), "-0.05"),
    ],
)
def test_format_number_is_exact(value: Fraction, text: str) -> None:
    assert format_number(value) == text
    assert Fraction(text) == value


def test_format_number_rejects_non_decimal() -> None:
    with pytest.raises(ValueError, match="finite decimal"):
        format_number(Fraction(1, 3))


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.name)
def test_specs_round_trip(path: Path) -> None:
    spec = parse(path.read_text(), str(path))
    assert parse(format_spec(spec)) == spec


@settings(max_examples=300, deadline=None)
@given(specs())
def test_print_parse_round_trip(spec: object) -> None:
    text = format_spec(spec)  # type: ignore[arg-type]
    assert parse(text) == spec


@settings(max_examples=300, deadline=None)
@given(predicates())
def test_predicate_round_trip(expr: object) -> None:
    assert expr_of(format_expr(expr)) == expr  # type: ignore[arg-type]


@settings(max_examples=300, deadline=None)
@given(formulas())
def test_formula_round_trip(expr: object) -> None:
    body = parse(f"formula {format_expr(expr)}\n").body  # type: ignore[arg-type]
    assert isinstance(body, Formula)
    assert body.expr == expr


def test_syntax_errors_carry_position_and_words() -> None:
    with pytest.raises(SpecSyntaxError) as info:
        parse("region A = x = 2\n", "bad.sa")
    text = str(info.value)
    assert text.startswith("bad.sa:1:14: error: unexpected '='")
    assert "a comparison (<, <=, >, >=, ==, !=)" in text
    assert "__ANON" not in text and "EQUAL" not in text
    assert "    1 | region A = x = 2" in text
    assert "^" in text.splitlines()[2]


def test_long_chains_parse_without_recursion_errors() -> None:
    terms = " & ".join(f"x >= {i}" for i in range(150))
    spec = parse(f"region A = {terms}\n")
    assert parse(format_spec(spec)) == spec


# -- operator words as names (issue 18) -------------------------------------------------------

GUARD_G = (
    "var x : int [0, 5]\nregion G = x >= 3\nregion B = x <= 1\nautomaton {\n  initial q0\n"
    "  accepting q1\n  q0 -> q1 on G & !B\n  q0 -> q0 on else\n  q1 -> q1 on true\n}\n"
)


@pytest.mark.parametrize("word", ["X", "F", "G", "U", "W", "R", "M"])
def test_operator_words_are_names_in_guards(word: str) -> None:
    text = GUARD_G.replace("G", word)
    spec = parse(text)
    assert [r.name for r in spec.regions] == [word, "B"]
    assert [d.code for d in analyse(spec).errors] == []
    body = spec.body
    assert isinstance(body, Automaton)
    assert body.edges[0].guard == And(RegionRef(word), Not(RegionRef("B")))


@pytest.mark.parametrize(
    ("text", "expr"),
    [
        ("G", RegionRef("G")),
        ("G & B", And(RegionRef("G"), RegionRef("B"))),
        ("F G", Eventually(RegionRef("G"))),
        ("G G", Always(RegionRef("G"))),
        ("X X", Next(RegionRef("X"))),
        ("G U B", Until(RegionRef("G"), RegionRef("B"))),
        ("U & F", And(RegionRef("U"), RegionRef("F"))),
        ("A U U", Until(RegionRef("A"), RegionRef("U"))),
        ("F[0,5] U", Eventually(RegionRef("U"), Bounds(Fraction(0), Fraction(5)))),
        ("G[0,3] F", Always(RegionRef("F"), Bounds(Fraction(0), Fraction(3)))),
        ("X >= 3", Compare("X", ">=", Fraction(3))),
        ("U < 3", Compare("U", "<", Fraction(3))),
        ("3 <= G", Compare("G", "<=", Fraction(3), var_first=False)),
        ("F (U)", Eventually(RegionRef("U"))),
        ('F "U"', Eventually(RegionRef("U"))),
        ("!U -> G", Implies(Not(RegionRef("U")), RegionRef("G"))),
        ("F G[0,2] A", Eventually(Always(RegionRef("A"), Bounds(Fraction(0), Fraction(2))))),
    ],
)
def test_operator_words_in_formulas(text: str, expr: object) -> None:
    """A word is the operator when an operand follows it, and a name otherwise."""
    body = parse(f"formula {text}\n").body
    assert isinstance(body, Formula)
    assert body.expr == expr


@pytest.mark.parametrize("prefix", ["X", "F", "G"])
def test_until_right_after_a_prefix_operator_names_the_fix(prefix: str) -> None:
    with pytest.raises(SpecSyntaxError) as info:
        parse(f"var x : int [0, 3]\nregion U = x >= 1\nformula {prefix} U\n", "u.sa")
    (d,) = info.value.diagnostics
    assert d.code == "E002" and d.span is not None and (d.span.line, d.span.column) == (3, 12)
    assert d.hint == (
        f"'U' right after '{prefix}' is read as the operator 'until'; for a region or "
        f'variable named U write {prefix} (U) or {prefix} "U"'
    )


def test_an_operator_word_without_operand_is_an_undeclared_name() -> None:
    spec = parse("var x : int [0, 3]\nregion A = x >= 1\nformula A & G\n")
    (d,) = analyse(spec).errors
    assert d.code == "E105" and d.hint is not None
    assert "'G' is read as a region name here because no operand follows it" in d.hint


def test_canonical_form_quotes_operator_words() -> None:
    """Quoted in the canonical form: unambiguous to a reader without the parsing rule."""
    spec = parse(GUARD_G)
    text = format_spec(spec)
    assert 'region "G" = x >= 3' in text and 'q0 -> q1 on "G" & !B' in text
    assert parse(text) == spec


# -- escapes in quoted names (issue 19) -------------------------------------------------------


def test_the_two_escapes() -> None:
    spec = parse('region "a\\"b" = true\nregion "c\\\\nd" = true\n')
    assert [r.name for r in spec.regions] == ['a"b', "c\\nd"]
    assert parse(format_spec(spec)) == spec


@pytest.mark.parametrize(("escape", "column"), [("\\n", 10), ("\\t", 10), ("\\q", 10)])
def test_unknown_escapes_are_errors(escape: str, column: int) -> None:
    with pytest.raises(SpecSyntaxError) as info:
        parse(f'var x : int [0, 1]\nregion "a{escape}b" = x >= 1\n', "e.sa")
    (d,) = info.value.diagnostics
    assert d.code == "E007" and d.span is not None
    assert (d.span.line, d.span.column, d.span.end_column) == (2, column, column + 2)
    assert d.message == f"unknown escape '{escape}' in a quoted name"
    assert d.hint is not None and f"write \\\\{escape[1]}" in d.hint


def test_a_backslash_at_the_end_of_the_line_is_an_unclosed_name() -> None:
    with pytest.raises(SpecSyntaxError) as info:
        parse('region "a\\\n', "e.sa")
    assert info.value.diagnostics[0].code == "E001"


# -- flat chains are not nesting (issue 19) ---------------------------------------------------


@pytest.mark.parametrize("op", ["&", "|", "->"])
@pytest.mark.parametrize("n", [200, 5_000])
def test_flat_chains_are_not_too_deep(op: str, n: int) -> None:
    terms = f" {op} ".join(["x >= 1"] * n)
    spec = parse(f"var x : int [0, 9]\nregion A = {terms}\nformula F[0,2] A\n")
    assert analyse(spec).errors == ()


def test_real_nesting_is_still_too_deep() -> None:
    for text in ("(" * 201 + "x >= 1" + ")" * 201, "!" * 201 + "x >= 1", "X " * 201 + "x >= 1"):
        with pytest.raises(SpecSyntaxError) as info:
            parse(f"var x : int [0, 9]\nregion A = {text}\n")
        assert info.value.diagnostics[0].code == "E004"
    with pytest.raises(SpecSyntaxError) as info:  # until nests: a U (b U c)
        parse("formula " + " U ".join(["A"] * 202) + "\n")
    assert info.value.diagnostics[0].code == "E004"
    nested = "(" * 150 + " & ".join(["x >= 1"] * 300) + ")" * 150
    assert parse(f"var x : int [0, 9]\nregion A = {nested}\n").regions
