"""Fuzzing the front end: whatever the input, sadsl answers with a Spec or a positioned error.

For every input, ``sadsl.parse``/``sadsl.load`` either return a :class:`~sadsl.ir.Spec` or
raise a :class:`~sadsl.errors.SadslError` (never another exception, never a hang), whose text
starts with ``file:line:col:``; ``sadsl check`` returns 0, 1 or 2 and does not raise.

Inputs: random bytes and text, token soup, mutations of the specs in ``specs/``, every
truncation of small specs, deep nesting, huge numbers, bad UTF-8, NUL bytes, CRLF, a BOM,
and random small automata whose witnesses (E305/E306/E307) are checked by brute force.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import random
import re
import signal
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from paths import ROOT as REPO
from test_bad_specs import edge_regions, witness_problems

import sadsl
from sadsl.checks import analyse
from sadsl.cli import main
from sadsl.errors import SadslError, SpecSyntaxError, render_diagnostic
from sadsl.ir import Automaton, Spec
from sadsl.regions import contains, enumerate_points
from sadsl.syntax import decode_source, format_spec
from sadsl.syntax import parse as parse_syntax
from sadsl.syntax.printer import RESERVED

GOOD_SPECS = sorted((REPO / "specs").rglob("*.sa"))
GOOD_TEXTS = [p.read_text(encoding="utf-8") for p in GOOD_SPECS]
SMALL_SPEC = """spec "é small"
var x : int [0, 3]
region "A" = x >= 2   # a comment
automaton {
  initial q0
  accepting q1
  q0 -> q1 on "A"
  q0 -> q0 on else
  q1 -> q1 on true
}
"""
TIME_LIMIT = 30.0  # seconds for one input: a hang guard (a hang fails the test instead of
# blocking it), not a speed test; loaded CI machines need the margin
FUZZ = settings(
    max_examples=150,
    deadline=None,  # the hard limit is TIME_LIMIT; CI machines are slow and noisy
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
_HEADER = re.compile(
    r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (error|warning): .+ \[[EW]\d{3}\]$"
)


# -- the oracle ----------------------------------------------------------------------------


class Hang(BaseException):
    """Raised by the alarm; a BaseException so that no ``except Exception`` swallows it."""


@contextlib.contextmanager
def time_limit(seconds: float = TIME_LIMIT) -> Iterator[None]:
    if threading.current_thread() is not threading.main_thread():  # pragma: no cover
        yield
        return

    def on_alarm(signum: int, frame: object) -> None:
        raise Hang(f"no answer within {seconds} s")

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def assert_good_error(exc: SadslError, filename: str, text: str | None) -> None:
    """The rendered error is non-empty and every diagnostic starts with file:line:col:."""
    rendered = str(exc)
    assert rendered.strip(), "an error with an empty message"
    assert exc.diagnostics
    n_lines = None if text is None else text.count("\n") + 1
    for i, d in enumerate(exc.diagnostics):
        assert d.span is not None, f"diagnostic without a position: {d}"
        if i == 0:
            assert rendered.startswith(f"{filename}:{d.span.line}:{d.span.column}: "), rendered
        assert d.span.file == filename
        assert d.span.line >= 1 and d.span.column >= 1, d
        if n_lines is not None:
            assert d.span.line <= n_lines, (d, n_lines)
        header = render_diagnostic(d).split("\n", 1)[0]
        m = _HEADER.match(header)
        assert m is not None, header
        assert (m["file"], int(m["line"]), int(m["col"])) == (filename, d.span.line, d.span.column)


def check_text(text: str, filename: str = "fuzz.sa", cli: Path | None = None) -> Spec | None:
    """``sadsl.parse`` answers with a Spec or a good SadslError, in time; with ``cli``, so
    does ``sadsl check`` on the text saved there."""
    spec: Spec | None = None
    try:
        with time_limit():
            spec = sadsl.parse(text, filename)
    except SadslError as exc:
        assert_good_error(exc, filename, text)
    else:
        assert isinstance(spec, Spec)
    if cli is not None:
        from_file = check_file(cli, text.encode("utf-8"))
        if not text.startswith("\ufeff"):  # a file's BOM is dropped, a string's is not
            assert (from_file is None) == (spec is None)
    return spec


def check_file(path: Path, data: bytes) -> Spec | None:
    """``sadsl.load`` and ``sadsl check`` on the same bytes."""
    path.write_bytes(data)
    name = str(path)
    spec: Spec | None = None
    try:
        with time_limit():
            spec = sadsl.load(path)
    except SadslError as exc:
        text = None
        with contextlib.suppress(SadslError):
            text = decode_source(data, name)
        assert_good_error(exc, name, text)
    err, out = io.StringIO(), io.StringIO()
    with time_limit(), contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = main(["check", name])
    assert code in (0, 1, 2), code
    assert (code == 0) == (spec is not None), (code, err.getvalue())
    if code == 1:
        assert err.getvalue().strip()
    return spec


def check_roundtrip(spec: Spec) -> None:
    """A spec that parses is printed to text that parses back to the same spec."""
    text = format_spec(spec)
    assert parse_syntax(text) == spec, text


@pytest.fixture(scope="module")
def fuzz_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz") / "input.sa"


# -- random input --------------------------------------------------------------------------

TOKENS = [
    *sorted(RESERVED),
    "x",
    "y",
    "A",
    "q0",
    "q1",
    '"q 2"',
    '"F"',
    "0",
    "1",
    "-3",
    "2.5",
    "15",
    "[",
    "]",
    "(",
    ")",
    "{",
    "}",
    ",",
    ":",
    "=",
    "==",
    "!=",
    "<",
    "<=",
    ">",
    ">=",
    "&",
    "|",
    "!",
    "->",
    "\n",
    "\n",
    "\n",
    "#c\n",
    "\t",
]
TOKEN_SOUP = st.lists(st.sampled_from(TOKENS), max_size=80).map(" ".join)
PRINTABLE = st.text(
    alphabet=st.one_of(
        st.characters(min_codepoint=32, max_codepoint=126), st.sampled_from("\n\t\r")
    ),
    max_size=300,
)


@FUZZ
@given(data=st.binary(max_size=400))
def test_random_bytes(data: bytes, fuzz_file: Path) -> None:
    check_file(fuzz_file, data)


@FUZZ
@given(text=st.text(max_size=300))
def test_random_text(text: str, fuzz_file: Path) -> None:
    check_text(text, cli=fuzz_file)


@FUZZ
@given(text=PRINTABLE)
def test_random_printable_text(text: str, fuzz_file: Path) -> None:
    check_text(text, cli=fuzz_file)


@settings(FUZZ, max_examples=300)
@given(text=TOKEN_SOUP)
def test_token_soup(text: str, fuzz_file: Path) -> None:
    spec = check_text(text, cli=fuzz_file)
    if spec is not None:
        check_roundtrip(spec)


def test_seeded_random_bytes(tmp_path: Path) -> None:
    """Plain seeded randomness, independent of hypothesis' shrinking heuristics."""
    rng = random.Random(20240611)
    path = tmp_path / "seeded.sa"
    alphabet = "".join(TOKENS).encode() + bytes(range(256))
    for _ in range(150):
        n = rng.randrange(0, 300)
        if rng.random() < 0.5:
            data = bytes(rng.randrange(256) for _ in range(n))
        else:
            data = bytes(rng.choice(alphabet) for _ in range(n))
        check_file(path, data)


# -- mutations of good specs ---------------------------------------------------------------

MUTATIONS = st.lists(
    st.tuples(
        st.sampled_from(
            [
                "del_char",
                "ins_char",
                "dup_char",
                "swap_chars",
                "del_line",
                "dup_line",
                "swap_lines",
                "ins_token",
                "del_span",
            ]
        ),
        st.integers(0, 10**6),
        st.integers(0, 10**6),
        st.one_of(st.sampled_from(TOKENS), st.characters()),
    ),
    min_size=1,
    max_size=4,
)


def mutate(text: str, ops: list[tuple[str, int, int, str]]) -> str:
    for kind, a, b, piece in ops:
        if kind.endswith("line") or kind.endswith("lines"):
            lines = text.split("\n")
            i, j = a % len(lines), b % len(lines)
            if kind == "del_line":
                del lines[i]
            elif kind == "dup_line":
                lines.insert(i, lines[i])
            else:
                lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
            continue
        if not text:
            text = piece
            continue
        i, j = a % len(text), b % len(text)
        if kind == "del_char":
            text = text[:i] + text[i + 1 :]
        elif kind == "ins_char":
            text = text[:i] + piece[:1] + text[i:]
        elif kind == "dup_char":
            text = text[:i] + text[i] + text[i:]
        elif kind == "swap_chars":
            chars = list(text)
            chars[i], chars[j] = chars[j], chars[i]
            text = "".join(chars)
        elif kind == "ins_token":
            text = text[:i] + " " + piece + " " + text[i:]
        else:  # del_span
            lo, hi = sorted((i, j))
            text = text[:lo] + text[hi : hi + 1 + (hi - lo) % 20]
    return text


@settings(FUZZ, max_examples=400)
@given(seed=st.sampled_from([*GOOD_TEXTS, SMALL_SPEC]), ops=MUTATIONS)
def test_mutated_good_specs(
    seed: str, ops: list[tuple[str, int, int, str]], fuzz_file: Path
) -> None:
    text = mutate(seed, ops)
    spec = check_text(text, cli=fuzz_file)
    if spec is not None:
        check_roundtrip(spec)


def test_good_specs_pass() -> None:
    for path, text in zip(GOOD_SPECS, GOOD_TEXTS, strict=True):
        spec = check_text(text, str(path))
        assert spec is not None, path
        check_roundtrip(spec)


def test_every_truncation(tmp_path: Path) -> None:
    """Cut small specs at every character (and every byte, splitting UTF-8 sequences)."""
    for text in (SMALL_SPEC, (REPO / "specs" / "examples" / "quoted_names.sa").read_text("utf-8")):
        for i in range(len(text) + 1):
            check_text(text[:i], "cut.sa")
    data = SMALL_SPEC.encode("utf-8")
    path = tmp_path / "cut.sa"
    for i in range(len(data) + 1):
        path.write_bytes(data[:i])
        try:
            sadsl.load(path)
        except SadslError as exc:
            assert_good_error(exc, str(path), None)
    # Sample the CLI on some cuts too.
    for i in range(0, len(data) + 1, 7):
        check_file(path, data[:i])


# -- deep nesting and huge numbers ---------------------------------------------------------


def _spec_with_region(expr: str) -> str:
    return (
        "var x : int [0, 5]\nvar y : real [0, 1]\n"
        f"region A = {expr}\n"
        "automaton {\n  initial q0\n  accepting q1\n  q0 -> q1 on A\n  q0 -> q0 on else\n"
        "  q1 -> q1 on true\n}\n"
    )


def _spec_with_formula(expr: str) -> str:
    return f"var x : int [0, 5]\nregion A = x >= 3\nformula {expr}\n"


DEEP = {
    "parens": "(" * 10_000 + "x >= 1" + ")" * 10_000,
    "unclosed_parens": "(" * 10_000 + "x >= 1",
    "negations": "!" * 10_000 + "x >= 1",
    "and_chain": " & ".join(["x >= 1"] * 5_000),
    "or_chain": " | ".join(["x >= 1"] * 5_000),
    "implies_chain": " -> ".join(["x >= 1"] * 5_000),
    "mixed_chain": " & ".join(["(x >= 1 | !(y < 0.5))"] * 2_000),
    "brackets": "[" * 10_000,
    "braces": "{" * 10_000,
}
DEEP_FORMULAS = {
    "nexts": "X " * 10_000 + "A",
    "eventually": "F " * 10_000 + "A",
    "bounded_always": "G[0,1] " * 5_000 + "A",
    "until_chain": " U ".join(["A"] * 5_000),
}


@pytest.mark.parametrize("name", sorted(DEEP))
def test_deep_nesting(name: str) -> None:
    check_text(_spec_with_region(DEEP[name]))


@pytest.mark.parametrize("name", sorted(DEEP_FORMULAS))
def test_deep_formulas(name: str) -> None:
    check_text(_spec_with_formula(DEEP_FORMULAS[name]))


def test_deep_nesting_inside_automaton() -> None:
    edges = "".join(f"  q0 -> q{i} on x == {i}\n" for i in range(1, 1_000))
    check_text("var x : int [0, 5000]\nautomaton {\n  initial q0\n  accepting q1\n" + edges + "}\n")
    edges = "".join(f"  q0 -> q{i} on x >= {i % 6}\n" for i in range(1, 200))
    check_text("var x : int [0, 5]\nautomaton {\n  initial q0\n  accepting q1\n" + edges + "}\n")
    guard = " | ".join(f"x == {i % 6}" for i in range(3_000))
    check_text(
        "var x : int [0, 5]\nautomaton {\n  initial q0\n  accepting q0\n"
        f"  q0 -> q0 on {guard}\n}}\n"
    )


HUGE_NUMBERS = [
    "9" * 1000,
    "-" + "9" * 1000,
    "0." + "1" * 1000,
    "1" + "0" * 15,
    "1" + "0" * 15 + "1",
    "-" + "1" + "0" * 15,
    "0" * 1000 + "1",
    "1e999",
    "1E999",
    "1e-999",
    "inf",
    "NaN",
    "0x10",
    "1_000",
    "00000000000000000000000000000000000000000000000003",
    "3." + "0" * 60,
]


@pytest.mark.parametrize("number", HUGE_NUMBERS)
def test_huge_numbers(number: str) -> None:
    check_text(_spec_with_region(f"x >= {number}"))
    check_text(_spec_with_region(f"{number} < y"))
    check_text(f"var x : real [0, {number}]\n")
    check_text(f"var x : int [{number}, 5]\n")
    if number != "1" + "0" * 15:  # in range: a real (and slow, E404) translation
        check_text(_spec_with_formula(f"F[0,{number}] A"))
        check_text(_spec_with_formula(f"A U[{number},{number}] A"))


@FUZZ
@given(
    value=st.one_of(
        st.integers(-(10**40), 10**40),
        st.decimals(allow_nan=False, allow_infinity=False, places=6),
        st.integers(0, 1000).map(lambda n: "9" * n),
    ),
    where=st.sampled_from(["guard", "bound", "time"]),
)
def test_random_numbers(value: object, where: str) -> None:
    number = str(value)
    if where == "guard":
        check_text(_spec_with_region(f"x != {number} | y == {number}"))
    elif where == "bound":
        check_text(f"var x : int [{number}, {number}]\nformula true\n")
    elif len(number) < 4 or len(number) > 16:  # long in-range windows: see test_known_...
        check_text(_spec_with_formula(f"G[{number},{number}] A"))


# -- encodings, NUL, CRLF, BOM -------------------------------------------------------------


@pytest.mark.parametrize("path", GOOD_SPECS, ids=lambda p: str(p.relative_to(REPO)))
def test_line_endings_and_bom(path: Path, tmp_path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    plain = sadsl.parse(text, check=False)
    crlf = text.replace("\n", "\r\n")
    assert sadsl.parse(crlf, check=False) == plain
    target = tmp_path / path.name
    for data in (b"\xef\xbb\xbf" + text.encode(), b"\xef\xbb\xbf" + crlf.encode()):
        target.write_bytes(data)
        assert sadsl.load(target, check=False) == plain
        assert check_file(target, data) is not None
    # A bare CR (classic Mac line ending) is no line break: a first-line comment then
    # swallows the whole file; otherwise the first CR is an error.  So is a NUL byte.
    mac = text.replace("\n", "\r")
    if not mac.startswith("#"):
        with pytest.raises(SpecSyntaxError) as info:
            sadsl.parse(mac, "bad.sa", check=False)
        assert_good_error(info.value, "bad.sa", mac)
    nul = text.replace("\n", "\n\x00", 1)
    with pytest.raises(SpecSyntaxError) as info:
        sadsl.parse(nul, "bad.sa", check=False)
    assert_good_error(info.value, "bad.sa", nul)
    (d,) = info.value.diagnostics
    assert (d.code, d.span and d.span.line, d.span and d.span.column) == ("E001", 2, 1)


@FUZZ
@given(
    seed=st.sampled_from(GOOD_TEXTS),
    where=st.integers(0, 10**6),
    bad=st.sampled_from([b"\xff", b"\xfe", b"\xc3", b"\x80", b"\xe2\x82", b"\xed\xa0\x80"]),
)
def test_invalid_utf8_is_located(seed: str, where: int, bad: bytes, fuzz_file: Path) -> None:
    data = seed.encode("utf-8")
    i = where % (len(data) + 1)
    assume(i == len(data) or (data[i] & 0xC0) != 0x80)  # cut at a character boundary
    corrupted = data[:i] + bad + data[i:]
    fuzz_file.write_bytes(corrupted)
    with pytest.raises(SpecSyntaxError) as info:
        sadsl.load(fuzz_file)
    (d,) = info.value.diagnostics
    assert d.code == "E005"
    before = data[:i].decode("utf-8")
    assert d.span is not None
    assert d.span.line == before.count("\n") + 1
    assert d.span.column == len(before) - (before.rfind("\n") + 1) + 1
    assert_good_error(info.value, str(fuzz_file), None)
    assert check_file(fuzz_file, corrupted) is None


@FUZZ
@given(
    seed=st.sampled_from(GOOD_TEXTS),
    where=st.lists(st.integers(0, 10**6), min_size=1, max_size=3),
    what=st.sampled_from(["\x00", "\r", "\r\n", "\ufeff", "\x1b", "\u00a0", "\t", "\f"]),
)
def test_control_characters(seed: str, where: list[int], what: str, fuzz_file: Path) -> None:
    text = seed
    for w in where:
        i = w % (len(text) + 1)
        text = text[:i] + what + text[i:]
    check_text(text, cli=fuzz_file)


# -- random automata: the checker's verdicts and witnesses are right --------------------------

_VARS = {"x": ("int", 0, 3), "y": ("int", 0, 2)}
_ATOMS = st.builds(
    lambda v, op, k: f"{v} {op} {k}",
    st.sampled_from(sorted(_VARS)),
    st.sampled_from(["<", "<=", ">", ">=", "==", "!="]),
    st.integers(-1, 4),
)
_GUARDS = st.recursive(
    st.one_of(_ATOMS, st.sampled_from(["true", "false", "A", "B"])),
    lambda inner: st.one_of(
        st.builds(lambda a: f"!({a})", inner),
        st.builds(lambda a, b: f"({a}) & ({b})", inner, inner),
        st.builds(lambda a, b: f"({a}) | ({b})", inner, inner),
        st.builds(lambda a, b: f"({a}) -> ({b})", inner, inner),
    ),
    max_leaves=4,
)
_LOCS = ["q0", "q1", "q2"]


@st.composite
def automata(draw: st.DrawFn) -> str:
    lines = [f"var {v} : {k} [{lo}, {hi}]" for v, (k, lo, hi) in _VARS.items()]
    lines += ["region A = x >= 2", "region B = y == 1 | x == 0", "automaton {", "  initial q0"]
    accepting = draw(st.lists(st.sampled_from(_LOCS), min_size=1, max_size=2, unique=True))
    lines.append("  accepting " + ", ".join(accepting))
    for src in _LOCS:
        n = draw(st.integers(0, 3))
        for _ in range(n):
            dst = draw(st.sampled_from(_LOCS))
            lines.append(f"  {src} -> {dst} on {draw(_GUARDS)}")
        if draw(st.booleans()):
            lines.append(f"  {src} -> {draw(st.sampled_from(_LOCS))} on else")
    lines.append("}")
    return "\n".join(lines) + "\n"


@settings(FUZZ, max_examples=300)
@given(text=automata())
def test_random_automata_verdicts_and_witnesses(text: str) -> None:
    spec = parse_syntax(text, "auto.sa")
    with time_limit():
        analysis = analyse(spec)
    assert analysis.space is not None
    space = analysis.space
    diags = analysis.diagnostics
    assert witness_problems(spec, diags, space) == []
    # Brute force over the finite domain: which locations overlap, miss points, or leak.
    assert isinstance(spec.body, Automaton)
    regions = edge_regions(spec, space)
    points = list(enumerate_points(space))
    locations = list(
        dict.fromkeys(
            itertools.chain(
                spec.body.initial, spec.body.accepting, *((e.src, e.dst) for e in spec.body.edges)
            )
        )
    )
    accepting = set(spec.body.accepting)
    overlap, incomplete, leaks = set(), set(), set()
    for q in locations:
        outs = {dst: r for (src, dst), r in regions.items() if src == q}
        for p in points:
            taken = [dst for dst, r in outs.items() if contains(r, p)]
            if len(taken) > 1:
                overlap.add(q)
            if not taken:
                incomplete.add(q)
            if q in accepting and any(dst not in accepting for dst in taken):
                leaks.add(q)

    def flagged(code: str) -> set[str]:
        found = set()
        for d in diags:
            m = re.search(r"location '(\w+)'|edge (\w+) ->", d.message)
            if d.code == code and m is not None:
                found.add(m.group(1) or m.group(2))
        return found

    assert flagged("E305") == overlap, text
    assert flagged("E306") == incomplete, text
    assert flagged("E307") == leaks, text
    if not analysis.errors:
        assert analysis.automaton is not None
        for q, name in enumerate(analysis.automaton.locations):
            for p in points:
                dst = analysis.automaton.step(q, p)
                assert contains(regions[name, analysis.automaton.locations[dst]], p)


# -- known problems --------------------------------------------------------------------------


@pytest.mark.parametrize("text", ["", "\n", "# nothing but a comment\n"])
def test_empty_spec_error_has_a_position(text: str) -> None:
    with pytest.raises(SadslError) as info:
        sadsl.parse(text, "empty.sa")
    assert re.match(r"empty\.sa:1:\d+: ", str(info.value))


def test_regression_long_time_window_is_fast() -> None:
    """F[0,N] A has N+2 locations; checking them was O(N^2) ('declared' was a list).

    About 2 s on one core now (minutes before the fix); the limit leaves room for load.
    """
    with time_limit(20.0):
        sadsl.parse(_spec_with_formula("F[0,30000] A"))


@pytest.mark.parametrize("text", ["sepc reach\n", "@\n", "}\n", "\ufeffvar x : int [0, 1]\n"])
def test_regression_no_internal_names_at_file_start(text: str) -> None:
    with pytest.raises(SadslError) as info:
        sadsl.parse(text, "start.sa")
    message = info.value.diagnostics[0].message
    assert "_body" not in message and "__start" not in message and "_decl" not in message
