"""The HOA reader: grammar, a corpus of good (Spot-style) and malformed files, witnesses.

``tests/hoa/good/NAME.hoa`` is imported by ``NAME.sa`` and must check and compile;
``tests/hoa/bad/NAME.sa`` imports ``NAME.hoa`` (or a missing file) and ``NAME.expected``
holds exactly what ``sadsl check tests/hoa/bad/NAME.sa`` prints from the repository root.
Regenerate after an intended change of a message, then review the diff::

    python tests/test_hoa.py --regen [NAME ...]
"""

from __future__ import annotations

import re
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from paths import ROOT

import sadsl
import sadsl.interop
from sadsl.checks import analyse
from sadsl.checks.hoa.labels import label_region
from sadsl.checks.hoa.read import read_graph
from sadsl.cli import main
from sadsl.errors import SpecSyntaxError
from sadsl.ir import AutomatonImport
from sadsl.regions import Region, Space, atom, contains, region_of
from sadsl.syntax import parse
from sadsl.syntax.hoa import make_hoa_parser, parse_hoa
from sadsl.syntax.hoa_model import HoaOther, HoaProperties, LabelAlias

GOOD = ROOT / "tests" / "hoa" / "good"
BAD = ROOT / "tests" / "hoa" / "bad"
GOOD_CASES = sorted(p.stem for p in GOOD.glob("*.sa"))
BAD_CASES = sorted(p.stem for p in BAD.glob("*.sa"))
CODE = re.compile(r"\[(H\d{3})\]$", re.MULTILINE)


def test_grammar_has_no_conflicts() -> None:
    make_hoa_parser.cache_clear()
    try:
        make_hoa_parser(strict=True)
    finally:
        make_hoa_parser.cache_clear()


# -- the reader ----------------------------------------------------------------------------

FA = """HOA: v1 States: 2 Start: 1 AP: 1 "a" acc-name: Buchi Acceptance: 1 Inf(0)
--BODY-- State: 0 {0} [t] 0 State: 1 [0] 0 [!0] 1 --END--"""


def test_newlines_are_whitespace_and_headers_come_in_any_order() -> None:
    one_line = read_graph(parse_hoa(FA))
    shuffled = read_graph(
        parse_hoa(
            'HOA: v1\nAcceptance:\n 1\n Inf(0)\nAP: 1\n"a"\nStart: 1\nacc-name:\nBuchi\n'
            "States: 2\n--BODY--\nState: 0 {0}\n[t] 0\nState: 1\n[0] 0\n[!0] 1\n--END--\n"
        )
    )
    assert one_line.transitions == shuffled.transitions
    assert (one_line.initial, one_line.aps, one_line.marked_states) == (1, ("a",), {0})


def test_comments_nest_and_strings_hide_them() -> None:
    text = FA.replace(
        "States: 2", '/* a /* nested */ comment */ States: 2 name: "/* not a comment"'
    )
    g = read_graph(parse_hoa(text))
    assert g.name == "/* not a comment"
    with pytest.raises(SpecSyntaxError) as info:
        parse_hoa(FA.replace("States: 2", "/* /* */ States: 2"))
    assert info.value.diagnostics[0].code == "H004"


def test_abort_is_a_token_only_on_its_own() -> None:
    hoa = parse_hoa(FA.replace("acc-name: Buchi", "acc-name: Buchi tool-x: foo--ABORT--"))
    assert HoaOther("tool-x", ("foo--ABORT--",)) in hoa.automata[0].headers
    with pytest.raises(SpecSyntaxError) as info:
        parse_hoa(FA.replace("--END--", "--ABORT--"))
    assert info.value.diagnostics[0].code == "H005"


def test_v1_1_negated_properties_and_misc_headers() -> None:
    text = FA.replace("HOA: v1", 'HOA: v1.1 properties: !complete spot-x: t 3 "s" id')
    headers = parse_hoa(text).automata[0].headers
    assert HoaProperties(("!complete",)) in headers
    assert HoaOther("spot-x", ("t", "3", '"s"', "id")) in headers
    read_graph(parse_hoa(text))


def test_aliases_stay_shared() -> None:
    text = FA.replace("AP: 1", "Alias: @g 0 Alias: @h @g & @g AP: 1").replace("[0] 0", "[@h] 0")
    g = read_graph(parse_hoa(text))
    assert [name for name, _ in g.aliases] == ["@g", "@h"]
    assert any(isinstance(t.label, LabelAlias) for t in g.transitions)


def test_spans_point_into_the_hoa_file() -> None:
    text = 'HOA: v1\nStates: 2\nStart: 1\nAP: 1 "a"\nAcceptance: 1 Inf(0)\n--BODY--\n'
    text += "State: 0 {0}\n  [t] 0\nState: 1\n  [0] 0\n  [!0] 1\n--END--\n"
    g = read_graph(parse_hoa(text, "x.hoa"))
    t = g.transitions[2]
    assert t.span is not None and (t.span.line, t.span.column, t.span.end_column) == (11, 3, 9)
    assert t.span.file == "x.hoa"


# -- label semantics: an oracle on random automata -----------------------------------------------


@st.composite
def random_hoa(draw: st.DrawFn) -> tuple[str, int, list[list[int]], int]:
    """A deterministic, complete HOA automaton with random labels over k APs (explicit, implicit
    or aliased), and its transition table over the 2^k valuations."""
    k = draw(st.integers(1, 3))
    n = draw(st.integers(1, 4))
    table = [[draw(st.integers(0, n - 1)) for _ in range(1 << k)] for _ in range(n)]
    sink = n  # an accepting sink, reached from nowhere: the checks only need it to exist
    style = draw(st.sampled_from(["explicit", "implicit", "alias"]))
    lines = [
        "HOA: v1",
        f"States: {n + 1}",
        "Start: 0",
        f"AP: {k}" + "".join(f' "p{i}"' for i in range(k)),
    ]
    if style == "alias":
        lines += [f"Alias: @p{i} {i}" for i in range(k)]
    lines += ["acc-name: Buchi", "Acceptance: 1 Inf(0)", "--BODY--"]
    for q in range(n):
        lines.append(f"State: {q} /* state {q} */")
        if style == "implicit":
            lines.append(" ".join(str(t) for t in table[q]))
            continue
        for t in sorted(set(table[q])):
            cubes = []
            for m in range(1 << k):
                if table[q][m] == t:
                    lits = [
                        ("" if m >> i & 1 else "!") + (f"@p{i}" if style == "alias" else str(i))
                        for i in range(k)
                    ]
                    cubes.append("(" + " & ".join(lits) + ")")
            lines.append(f"[{' | '.join(cubes)}] {t}")
    lines += [f"State: {sink} {{0}}", f"[t] {sink}", "--END--"]
    return "\n".join(lines), k, table, n


@settings(max_examples=60, deadline=None)
@given(random_hoa())
def test_labels_mean_what_they_say(case: tuple[str, int, list[list[int]], int]) -> None:
    text, k, table, n = case
    g = read_graph(parse_hoa(text))
    space = Space.of([(f"p{i}", "int", 0, 1) for i in range(k)])
    aps = [atom(space, f"p{i}", "==", 1) for i in range(k)]
    aliases = {name: label_region(expr, aps, {}, space) for name, expr in g.aliases}
    for q in range(n):
        for m in range(1 << k):
            point = tuple(m >> i & 1 for i in range(k))
            dsts = {
                t.dst
                for t in g.transitions
                if t.src == q and contains(label_region(t.label, aps, aliases, space), point)
            }
            assert dsts == {table[q][m]}


# -- the corpus ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", GOOD_CASES)
def test_good_files_import_and_compile(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    path = GOOD / f"{name}.sa"
    spec = parse(path.read_text(encoding="utf-8"), str(path.relative_to(ROOT)))
    result = analyse(spec)
    assert result.ok, [d.message for d in result.errors]
    compiled = sadsl.compile_spec(spec)
    assert compiled.n_locations >= 2
    expanded = sadsl.interop.expand_import(spec)
    again = sadsl.compile_spec(parse(sadsl.format_spec(expanded)))
    assert again.to_dict()["eta"] == compiled.to_dict()["eta"]
    assert list(again.phi_sym) == list(compiled.phi_sym)


def _rel(name: str) -> str:
    return f"tests/hoa/bad/{name}.sa"


def _run_check(name: str) -> str:
    import contextlib
    import io
    import os

    err, out = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            code = main(["check", _rel(name)])
    finally:
        os.chdir(cwd)
    text = err.getvalue()
    if out.getvalue():
        text += "--- stdout\n" + out.getvalue()
    return text + f"--- exit {code}\n"


def _expected(name: str) -> str:
    return (BAD / f"{name}.expected").read_bytes().decode("utf-8")


@pytest.mark.parametrize("name", BAD_CASES)
def test_bad_file_output(name: str) -> None:
    assert (BAD / f"{name}.expected").is_file(), f"run: python {__file__} --regen {name}"
    assert _run_check(name) == _expected(name)


@pytest.mark.parametrize("name", BAD_CASES)
def test_bad_file_explains_itself(name: str) -> None:
    first = (BAD / f"{name}.sa").read_text(encoding="utf-8").split("\n", 1)[0]
    assert first.startswith("# ") and len(first) > 10, first


def _emitted_codes() -> set[str]:
    found: set[str] = set()
    for path in (ROOT / "sadsl").rglob("*.py"):
        found.update(re.findall(r'"(H\d{3})"', path.read_text(encoding="utf-8")))
    return found


NOT_IN_CORPUS = {"H112": "an export error (sadsl export); see test_interop.py"}


def test_every_h_code_has_a_corpus_case_and_an_entry_in_the_catalogue() -> None:
    emitted = _emitted_codes()
    assert len(emitted) >= 30, sorted(emitted)
    shown = {c for n in BAD_CASES for c in CODE.findall(_expected(n))}
    assert emitted - shown == set(NOT_IN_CORPUS), "codes with no corpus case"
    catalogue = (ROOT / "docs" / "errors.md").read_text(encoding="utf-8")
    documented = set(re.findall(r"^\| (H\d{3}) \|", catalogue, re.MULTILINE))
    assert documented == emitted


def test_exit_codes_follow_the_severity() -> None:
    for name in BAD_CASES:
        text = _expected(name)
        has_error = re.search(r": error: .*\[[EH]\d{3}\]$", text, re.MULTILINE) is not None
        assert text.endswith(f"--- exit {1 if has_error else 0}\n"), name


# -- witnesses are real ------------------------------------------------------------------------

_AT = re.compile(r"at (x = -?\d+)")


def _witness_cases() -> list[str]:
    """The cases whose expected output has a witness (collected before --regen too)."""
    exists = [n for n in BAD_CASES if (BAD / f"{n}.expected").is_file()]
    return [n for n in exists if re.search(r"\[H10[5-8]\]", _expected(n))]


@pytest.mark.parametrize("name", _witness_cases())
def test_witnesses_are_real(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every valuation in H105-H108 shows the problem, checked on the HOA labels directly."""
    monkeypatch.chdir(ROOT)
    spec = parse((BAD / f"{name}.sa").read_text(encoding="utf-8"), _rel(name))
    result = analyse(spec)
    assert result.space is not None
    space = result.space
    graph = read_graph(parse_hoa((BAD / f"{name}.hoa").read_text(encoding="utf-8")))
    env: dict[str, Region] = {}
    for r in spec.regions:  # the corpus's regions use no other region
        env[r.name] = region_of(r.expr, space, env)
    assert isinstance(spec.body, AutomatonImport)
    binding = {b.ap: region_of(b.expr, space, env) for b in spec.body.bindings}
    aps = [binding[a] for a in graph.aps]

    def targets(q: int, x: int) -> set[int]:
        return {
            t.dst
            for t in graph.transitions
            if t.src == q and contains(label_region(t.label, aps, {}, space), (x,))
        }

    checked = 0
    for d in result.diagnostics:
        if d.code not in ("H105", "H106", "H107", "H108"):
            continue
        text = " ".join((d.message, *d.notes))
        at = _AT.search(text)
        if at is None:
            assert "dead end" in text
            continue
        x = int(at.group(1).split("= ")[1])
        numbers = [int(n) for n in re.findall(r"HOA state (\d+)", text)]
        checked += 1
        if d.code == "H105":
            m = re.search(r"HOA state (\d+) .* states (\d+) and (\d+)", text)
            assert m is not None
            q, a, b = (int(g) for g in m.groups())
            assert {a, b} <= targets(q, x)
        elif d.code == "H106":
            assert targets(numbers[0], x) == set()
        elif d.code == "H107":
            m = re.search(r"HOA state (\d+) .* moves to state (\d+)", text)
            assert m is not None
            assert int(m.group(2)) in targets(int(m.group(1)), x)
        else:
            m = re.search(r"edge (\d+) -> (\d+)", text)
            assert m is not None
            assert int(m.group(2)) in targets(int(m.group(1)), x)
    assert checked


# -- regeneration ------------------------------------------------------------------------------


def _regen(names: list[str]) -> None:
    for name in names or BAD_CASES:
        target = BAD / f"{name}.expected"
        new = _run_check(name)
        old = target.read_bytes().decode("utf-8") if target.exists() else None
        if new != old:
            target.write_bytes(new.encode("utf-8"))
            print(f"{'updated' if old is not None else 'created'} {target.relative_to(ROOT)}")


if __name__ == "__main__":
    if len(sys.argv) >= 2 and sys.argv[1] == "--regen":
        _regen(sys.argv[2:])
    else:
        raise SystemExit(f"usage: python {sys.argv[0]} --regen [NAME ...]")
