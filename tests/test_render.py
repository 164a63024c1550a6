"""Pictures: DOT structure and golden files, Graphviz rendering, Phi heatmaps, ``sadsl viz``.

Regenerate the golden DOT files after an intended change with
``python tests/test_render.py --regen`` (then review the diff).
Rendering tests skip when Graphviz ``dot`` is missing, unless ``SADSL_CI=1``.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from gridtasks import grid_of
from paths import GOLDEN_DOT as GOLDEN
from paths import ROOT

import sadsl
from sadsl.cli import main
from sadsl.compile import CompiledSpec, compile_spec
from sadsl.errors import NotApplicableError
from sadsl.render import (
    COMPACT_ABOVE,
    GraphvizMissingError,
    draw,
    live_locations,
    plot_potential,
    pretty_guard,
    save_figure,
    to_dot,
)
from sadsl.render.dot import PNG_DPI

SPECS = ROOT / "specs"
SPEC_FILES = sorted(SPECS.rglob("*.sa"))
SVG = "{http://www.w3.org/2000/svg}"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def golden_path(spec: Path) -> Path:
    """``specs/formulas/reach.sa`` -> ``tests/golden/dot/formulas__reach.dot``."""
    rel = spec.relative_to(SPECS).with_suffix("")
    return GOLDEN / ("__".join(rel.parts) + ".dot")


_COMPILED: dict[Path, CompiledSpec] = {}


def compiled_of(path: Path) -> CompiledSpec:
    if path not in _COMPILED:
        _COMPILED[path] = compile_spec(sadsl.load(path))
    return _COMPILED[path]


def need_dot() -> None:
    if shutil.which("dot"):
        return
    if os.environ.get("SADSL_CI") == "1":
        pytest.fail("SADSL_CI=1 but the Graphviz 'dot' program is not on PATH")
    pytest.skip("Graphviz 'dot' is not installed")


def need_matplotlib() -> None:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        if os.environ.get("SADSL_CI") == "1":
            pytest.fail("SADSL_CI=1 but matplotlib is not installed")
        pytest.skip("matplotlib is not installed")


# -- a reader for the DOT that to_dot writes (one statement per line) ---------------------------


@dataclass
class Dot:
    graph: dict[str, str] = field(default_factory=dict)
    nodes: dict[str, dict[str, str]] = field(default_factory=dict)
    edges: list[tuple[str, str, dict[str, str]]] = field(default_factory=list)
    ranks: list[tuple[str, list[str]]] = field(default_factory=list)
    chains: list[list[str]] = field(default_factory=list)

    def locations(self) -> dict[str, dict[str, str]]:
        return {k: v for k, v in self.nodes.items() if re.fullmatch(r"n\d+", k)}


def unquote(value: str) -> str:
    """A DOT string value as Graphviz draws it (label escapes \\\\, \\", \\n)."""
    if value.startswith('"'):
        body = value[1:-1]
        return re.sub(r"\\(.)", lambda m: "\n" if m.group(1) == "n" else m.group(1), body)
    return value


def parse_attrs(text: str) -> dict[str, str]:
    out: dict[str, str] = {}
    i = 0
    while i < len(text):
        m = re.compile(r"\s*(\w+)=").match(text, i)
        assert m, f"bad attribute list at {text[i:]!r}"
        key, i = m.group(1), m.end()
        if text[i] == '"':
            j = i + 1
            while text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            value, i = text[i : j + 1], j + 1
        elif text[i] == "<":
            depth, j = 0, i
            while True:
                depth += {"<": 1, ">": -1}.get(text[j], 0)
                j += 1
                if depth == 0:
                    break
            value, i = text[i:j], j
        else:
            m2 = re.compile(r"[^,\]]+").match(text, i)
            assert m2
            value, i = m2.group().strip(), m2.end()
        out[key] = unquote(value)
        if text.startswith(", ", i):
            i += 2
    return out


def parse_dot(text: str) -> Dot:
    lines = text.splitlines()
    assert lines[0].startswith("// ") and lines[1].startswith("digraph ")
    assert lines[-1] == "}"
    dot = Dot()
    for line in lines[2:-1]:
        if m := re.fullmatch(r"  graph \[(.*)\];", line):
            dot.graph = parse_attrs(m.group(1))
        elif re.fullmatch(r"  (node|edge) \[.*\];", line):
            continue
        elif m := re.fullmatch(r"  \{ rank=same; (eta\d+) \[(.*?)\]; ((?:n\d+; ?)*)\}", line):
            dot.nodes[m.group(1)] = parse_attrs(m.group(2))
            dot.ranks.append((m.group(1), re.findall(r"n\d+", m.group(3))))
        elif m := re.fullmatch(r"  (\w+(?: -> \w+){2,}) \[style=invis\];", line):
            dot.chains.append(m.group(1).split(" -> "))
        elif m := re.fullmatch(r"  (\w+) -> (\w+)(?: \[(.*)\])?;", line):
            dot.edges.append((m.group(1), m.group(2), parse_attrs(m.group(3) or "")))
        elif m := re.fullmatch(r"  (\w+) \[(.*)\];", line):
            dot.nodes[m.group(1)] = parse_attrs(m.group(2))
        else:
            raise AssertionError(f"unexpected DOT line {line!r}")
    return dot


# -- DOT structure ---------------------------------------------------------------------------


def test_pretty_guard() -> None:
    assert pretty_guard("!(A | C) & x >= 2 & y <= 3") == "¬(A ∨ C) ∧ x ≥ 2 ∧ y ≤ 3"
    assert pretty_guard("x != 1 -> y == 2") == "x ≠ 1 → y = 2"
    assert pretty_guard('"a<b" | x == 2') == '"a<b" ∨ x = 2'
    assert pretty_guard('"a & !b\\"|" & B') == '"a & !b\\"|" ∧ B'  # quotes kept verbatim
    wrapped = pretty_guard("!alpha & !beta & !gamma & !delta | epsilon", width=20)
    assert wrapped.split("\n") == ["¬alpha ∧ ¬beta", "∧ ¬gamma ∧ ¬delta", "∨ epsilon"]


@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: str(p.relative_to(SPECS)))
def test_dot_structure(path: Path) -> None:
    c = compiled_of(path)
    dot = parse_dot(to_dot(c))
    compact = c.n_locations > COMPACT_ABOVE
    nodes = dot.locations()
    assert sorted(nodes, key=lambda n: int(n[1:])) == [f"n{q}" for q in range(c.n_locations)]
    for q, name in enumerate(c.locations):
        attrs = nodes[f"n{q}"]
        assert attrs["label"].split("\n")[0] == name
        assert (attrs.get("shape") == "doublecircle") == (q == c.accepting)
        assert (attrs.get("style") == "dashed") == (q == c.rejecting)
    assert dot.nodes["init"]["style"] == "invis"
    assert [(s, d) for s, d, _a in dot.edges if s == "init"] == [("init", f"n{c.initial}")]
    drawn = {(s, d): a for s, d, a in dot.edges if s != "init"}
    assert len(drawn) == len([e for e in dot.edges if e[0] != "init"])  # parallel edges merged
    expected = {
        (int(s), int(d)): g
        for s, d, g in zip(c.edge_src, c.edge_dst, c.edge_guard, strict=True)
        if not (compact and (s == d or d == c.rejecting))
    }
    assert set(drawn) == {(f"n{s}", f"n{d}") for s, d in expected}
    for (s, d), guard in expected.items():
        attrs = drawn[(f"n{s}", f"n{d}")]
        if compact:
            assert "label" not in attrs and attrs["color"].startswith("#")
        else:
            assert attrs["label"] == pretty_guard(guard)
        assert (attrs.get("style") == "dashed") == (d == c.rejecting)


def test_compact_layout_ranks_by_eta() -> None:
    c = compiled_of(SPECS / "recurrence.sa")
    assert c.n_locations == 237
    dot = parse_dot(to_dot(c))
    levels = sorted({float(e) for e in c.eta}, key=lambda e: (math.isinf(e), -e))
    assert len(dot.ranks) == len(levels)
    seen: list[str] = []
    for (head, members), level in zip(dot.ranks, levels, strict=True):
        assert dot.nodes[head]["label"] == "η = " + ("∞" if math.isinf(level) else str(int(level)))
        assert all(float(c.eta[int(n[1:])]) == level for n in members)
        seen += members
    assert sorted(seen) == sorted(dot.locations())  # every location in exactly one column
    assert dot.chains == [[h for h, _m in dot.ranks]]
    # edges into the rejecting sink are written into their source node
    folded = [
        (int(s), g)
        for s, d, g in zip(c.edge_src, c.edge_dst, c.edge_guard, strict=True)
        if d == c.rejecting and s != d
    ]
    assert folded
    for s, guard in folded:
        assert "✗ " + pretty_guard(guard, None) in dot.nodes[f"n{s}"]["label"].split("\n")
    legend = dot.graph["label"]
    assert legend.startswith("<<TABLE") and "237 locations, 637 edges" in legend
    assert to_dot(c, layout="full").count(" -> ") == 637 + 1  # every edge, and the initial arrow


def test_layout_switch() -> None:
    c = compiled_of(SPECS / "sequential.sa")
    compact = parse_dot(to_dot(c, layout="compact"))
    assert len(compact.ranks) == 4
    loops = [n["label"] for n in compact.locations().values() if "↻" in n["label"]]
    assert loops == ["q0\n↻ ¬A", "q1\n↻ ¬B", "q2\n↻ ¬C"]
    with pytest.raises(ValueError, match="'layout' must be one of 'auto', 'full', 'compact'"):
        to_dot(c, layout="huge")  # type: ignore[arg-type]


def test_annotations() -> None:
    c = compiled_of(SPECS / "examples" / "reach_avoid.sa")
    dot = parse_dot(to_dot(c, annotate=("eta", "phi_sym")))
    labels = {v["label"].split("\n")[0]: v["label"] for v in dot.locations().values()}
    assert labels == {"start": "start\nη = 1", "done": "done\nη = 0", "burnt": "burnt\nη = ∞"}
    edges = {(s, d): a["label"] for s, d, a in dot.edges if s != "init"}
    assert edges[("n0", "n1")] == "goal\nΦsym = 0"
    assert edges[("n0", "n2")] == "lava\nΦsym = ∞"
    assert edges[("n0", "n0")] == "¬(goal ∨ lava)\nΦsym = 1"
    with pytest.raises(ValueError, match=r"'annotate' \(an item\) must be one of 'eta', 'phi_sym'"):
        to_dot(c, annotate=["eta", "Phi"])


NASTY = r"""spec "odd \"names\" <&>"

var x : int [0, 3]
var y : int [0, 3]

region "a<b>&c" = x >= 2
region "q\\n" = y >= 2

automaton {
  initial "s:t\"a;r{t}"
  accepting "d\\o\\ne"
  "s:t\"a;r{t}" -> "mid -> [x]" on "a<b>&c"
  "s:t\"a;r{t}" -> "s:t\"a;r{t}" on else
  "mid -> [x]" -> "d\\o\\ne" on "q\\n" & x != 1
  "mid -> [x]" -> "mid -> [x]" on else
  "d\\o\\ne" -> "d\\o\\ne" on true
}
"""


def nasty() -> CompiledSpec:
    return compile_spec(sadsl.parse(NASTY))


@pytest.mark.parametrize("layout", ["full", "compact"])
def test_escaping_of_odd_names(layout: str) -> None:
    c = nasty()
    assert c.locations == ('s:t"a;r{t}', "mid -> [x]", "d\\o\\ne")
    dot = parse_dot(to_dot(c, layout=layout))  # type: ignore[arg-type]
    firsts = [dot.locations()[f"n{q}"]["label"].split("\n")[0] for q in range(3)]
    assert firsts == list(c.locations)
    qs = parse_dot(to_dot(compiled_of(SPECS / "examples" / "quoted_names.sa")))
    assert [n["label"] for n in qs.locations().values()] == ["start:here", "done\\ok"]
    assert {a["label"] for _s, _d, a in qs.edges if "label" in a} == {
        '"a<b" ∨ x = 2',
        '"F"',
        "true",
    }


def svg_texts(svg: bytes) -> dict[str, list[str]]:
    """Graphviz SVG: the text lines drawn for each node/edge, keyed by its title."""
    out = {}
    for g in ET.fromstring(svg).iter(f"{SVG}g"):
        title = g.find(f"{SVG}title")
        if title is not None and g.get("class") in ("node", "edge"):
            out[title.text or ""] = [t.text or "" for t in g.iter(f"{SVG}text")]
    return out


@pytest.mark.parametrize("layout", ["full", "compact"])
def test_graphviz_draws_odd_names_as_written(layout: str) -> None:
    need_dot()
    c = nasty()
    svg = subprocess.run(
        ["dot", "-Tsvg"],
        input=to_dot(c, layout=layout).encode(),
        capture_output=True,
        check=True,  # type: ignore[arg-type]
    ).stdout
    texts = svg_texts(svg)
    for q, name in enumerate(c.locations):
        assert texts[f"n{q}"][0] == name
    if layout == "full":
        assert texts["n0->n1"] == ['"a<b>&c"']
        assert texts["n1->n2"] == ['"q\\\\n" ∧ x ≠ 1']
    else:
        assert texts["n0"] == ['s:t"a;r{t}', '↻ ¬"a<b>&c"']


# -- golden DOT ------------------------------------------------------------------------------


@pytest.mark.parametrize("path", SPEC_FILES, ids=lambda p: str(p.relative_to(SPECS)))
def test_golden_dot(path: Path) -> None:
    golden = golden_path(path)
    assert golden.exists(), f"missing {golden}: run python tests/test_render.py --regen"
    text = to_dot(compiled_of(path))
    assert text == to_dot(compiled_of(path))
    assert text == golden.read_text(encoding="utf-8"), (
        f"{golden.name} is out of date: run python tests/test_render.py --regen and review"
    )


def test_no_stale_golden_files() -> None:
    assert sorted(GOLDEN.glob("*.dot")) == sorted(golden_path(p) for p in SPEC_FILES)


def regenerate() -> None:
    GOLDEN.mkdir(parents=True, exist_ok=True)
    for old in GOLDEN.glob("*.dot"):
        old.unlink()
    for path in SPEC_FILES:
        golden_path(path).write_text(to_dot(compiled_of(path)), encoding="utf-8")
        print(f"wrote {golden_path(path).relative_to(ROOT)}")


# -- rendering -------------------------------------------------------------------------------


def png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == PNG_SIGNATURE and data[12:16] == b"IHDR"
    width, height = struct.unpack(">II", data[16:24])
    return width, height


def svg_size(data: bytes) -> tuple[float, float]:
    root = ET.fromstring(data)
    assert root.tag == f"{SVG}svg"

    def num(v: str | None) -> float:
        assert v is not None
        m = re.match(r"[0-9.]+", v)
        assert m
        return float(m.group())

    return num(root.get("width")), num(root.get("height"))


def check_picture(path: Path) -> None:
    data = path.read_bytes()
    if path.suffix == ".png":
        w, h = png_size(data)
    elif path.suffix == ".svg":
        w, h = svg_size(data)
    else:
        assert data.startswith(b"%PDF-") and data.rstrip().endswith(b"%%EOF")
        w = h = 1
    assert w > 0 and h > 0


@pytest.mark.parametrize("fmt", ["svg", "png", "pdf"])
@pytest.mark.parametrize("spec", ["sequential.sa", "recurrence.sa", "examples/quoted_names.sa"])
def test_render_automaton(tmp_path: Path, spec: str, fmt: str) -> None:
    need_dot()
    c = compiled_of(SPECS / spec)
    out = draw(c, tmp_path / f"a.{fmt}", annotate=("eta", "phi_sym"))
    assert out == tmp_path / f"a.{fmt}"
    check_picture(out)
    again = draw(c, tmp_path / f"b.{fmt}", annotate=("eta", "phi_sym"))
    assert out.read_bytes() == again.read_bytes()  # byte-stable
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"a.{fmt}", f"b.{fmt}"]  # atomic


def test_png_automata_are_print_resolution(tmp_path: Path) -> None:
    need_dot()
    c = compiled_of(SPECS / "sequential.sa")
    annotate = ("eta", "phi_sym")
    w96, h96 = png_size(draw(c, tmp_path / "a.png", annotate=annotate, dpi=96).read_bytes())
    w, h = png_size(draw(c, tmp_path / "b.png", annotate=annotate).read_bytes())
    assert PNG_DPI == 300
    assert abs(w / w96 - 300 / 96) < 0.02 and abs(h / h96 - 300 / 96) < 0.05
    assert w >= 2000  # the sequential automaton was 796 px wide at Graphviz's 96 dpi
    again = draw(c, tmp_path / "c.png", annotate=annotate)
    assert again.read_bytes() == (tmp_path / "b.png").read_bytes()  # byte-stable
    svg = draw(c, tmp_path / "a.svg", annotate=annotate).read_bytes()
    assert draw(c, tmp_path / "b.svg", annotate=annotate, dpi=96).read_bytes() == svg
    assert (tmp_path / "b.svg").read_text().count("dpi") == 0


def test_render_dot_needs_no_graphviz(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PATH", str(tmp_path / "nothing"))
    c = compiled_of(SPECS / "sequential.sa")
    out = draw(c, tmp_path / "a.dot")
    assert out.read_text(encoding="utf-8") == to_dot(c)
    with pytest.raises(GraphvizMissingError) as info:
        draw(c, tmp_path / "a.svg")
    assert info.value.dot_path == tmp_path / "a.dot"
    assert info.value.diagnostics[0].code == "E702"
    assert "apt-get install graphviz" in str(info.value)
    assert not (tmp_path / "a.svg").exists()
    with pytest.raises(ValueError, match=r"drawn as \.dot, \.svg, \.png or \.pdf"):
        draw(c, tmp_path / "a.jpg")


# -- heatmaps --------------------------------------------------------------------------------


def panels(fig: object) -> dict[str, object]:
    axes = fig.axes  # type: ignore[attr-defined]
    return {
        ax.get_label().removeprefix("potential:"): ax for ax in axes if ax.get_label() != "colorbar"
    }


@pytest.mark.parametrize("spec", ["sequential.sa", "branching.sa", "reach.sa"])
def test_heatmap_panels_and_data(spec: str) -> None:
    need_matplotlib()
    c = compiled_of(SPECS / spec)
    assert c.potential is not None
    fig = plot_potential(c)
    live = live_locations(c)
    assert len(fig.axes) == len(live) + 1
    assert [ax.get_label() for ax in fig.axes][-1] == "colorbar"
    shown = panels(fig)
    assert list(shown) == [c.locations[q] for q in live]
    x, y = c.space.variables
    for q in live:
        ax = shown[c.locations[q]]
        image = ax.images[0]  # type: ignore[attr-defined]
        assert np.array_equal(np.ma.getdata(image.get_array()), c.potential[q])
        assert image.origin == "lower"  # x (the row) grows upwards: NORTH up
        assert image.get_extent() == [y.lo - 0.5, y.hi + 0.5, x.lo - 0.5, x.hi + 0.5]
        eta = int(c.eta[q])
        assert ax.get_title() == f"{c.locations[q]}   η = {eta}"  # type: ignore[attr-defined]
        outlines = [col for col in ax.collections if col.get_gid() == "region"]  # type: ignore[attr-defined]
        regions = list(c.automaton.regions.values())
        assert len(outlines) == len(regions)
        for col, region in zip(outlines, regions, strict=True):
            boxes = sorted(
                (b[1].lo - 0.5, b[0].lo - 0.5, b[1].hi + 0.5, b[0].hi + 0.5) for b in region.boxes
            )
            drawn = sorted(tuple(p.get_extents().extents) for p in col.get_paths())
            assert drawn == boxes
        images = [im.norm for im in fig.axes[0].images]  # type: ignore[attr-defined]
        assert image.norm.vmin == images[0].vmin and image.norm.vmax == images[0].vmax


def test_heatmap_walls_start_and_locations() -> None:
    need_matplotlib()
    from sadsl import load_task

    task = load_task(SPECS / "branching.toml")
    c = compiled_of(SPECS / "branching.sa")
    fig = plot_potential(
        c, walls=grid_of(task).walls, start=grid_of(task).start, locations=["q2", 0]
    )
    shown = panels(fig)
    assert list(shown) == ["q2", "q0"]
    for ax in shown.values():
        (walls,) = [col for col in ax.collections if col.get_gid() == "walls"]  # type: ignore[attr-defined]
        cells = sorted(
            (round(p.get_extents().y0 + 0.5), round(p.get_extents().x0 + 0.5))
            for p in walls.get_paths()
        )
        assert cells == sorted(grid_of(task).walls)
        (star,) = [line for line in ax.lines if line.get_gid() == "start"]  # type: ignore[attr-defined]
        assert (star.get_ydata()[0], star.get_xdata()[0]) == grid_of(task).start
    with pytest.raises(ValueError, match="no location named 'q9'"):
        plot_potential(c, locations=["q9"])
    with pytest.raises(ValueError, match="outside the spec's domain"):
        plot_potential(c, walls=[(16, 0)])


def test_heatmap_row_variable_is_x_whatever_the_order() -> None:
    need_matplotlib()
    swapped = (
        "var y : int [0, 9]\nvar x : int [0, 24]\nregion A = x >= 20 & y >= 7\n"
        "automaton {\n  initial q0\n  accepting qF\n  q0 -> qF on A\n  q0 -> q0 on else\n"
        "  qF -> qF on true\n}\n"
    )
    c = compile_spec(sadsl.parse(swapped))
    assert c.variables == ("y", "x") and c.potential is not None
    ax = panels(plot_potential(c, locations=["q0"]))["q0"]
    image = ax.images[0]  # type: ignore[attr-defined]
    assert np.array_equal(np.ma.getdata(image.get_array()), c.potential[0].T)
    assert image.get_extent() == [-0.5, 9.5, -0.5, 24.5]


@pytest.mark.parametrize("spec", ["examples/thermostat.sa", "examples/quoted_names.sa"])
def test_heatmap_needs_two_int_variables(spec: str) -> None:
    with pytest.raises(NotApplicableError) as info:
        plot_potential(compiled_of(SPECS / spec))
    assert info.value.diagnostics[0].code == "E701"
    assert "two or more int variables" in str(info.value)


@pytest.mark.parametrize("fmt", ["png", "svg", "pdf"])
def test_heatmap_files_are_byte_stable(tmp_path: Path, fmt: str) -> None:
    need_matplotlib()
    c = compiled_of(SPECS / "branching.sa")
    first = save_figure(plot_potential(c, start=(0, 0)), tmp_path / f"a.{fmt}")
    second = save_figure(plot_potential(c, start=(0, 0)), tmp_path / f"b.{fmt}")
    check_picture(first)
    assert first.read_bytes() == second.read_bytes()
    if fmt == "png":
        assert b"Matplotlib" not in first.read_bytes()
    if fmt == "svg":
        assert b"<dc:date>" not in first.read_bytes()


# -- the command line ------------------------------------------------------------------------


def test_cli_dot_to_stdout_and_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = str(SPECS / "sequential.sa")
    assert main(["viz", spec]) == 0
    c = compiled_of(SPECS / "sequential.sa")
    assert capsys.readouterr().out == to_dot(c)
    assert main(["viz", spec, "-o", str(tmp_path / "s.dot"), "--annotate", "eta,phi_sym"]) == 0
    assert (tmp_path / "s.dot").read_text(encoding="utf-8") == to_dot(
        c, annotate=["eta", "phi_sym"]
    )


def test_cli_svg(tmp_path: Path) -> None:
    need_dot()
    assert main(["viz", str(SPECS / "branching.sa"), "-o", str(tmp_path / "b.svg")]) == 0
    check_picture(tmp_path / "b.svg")


def test_cli_without_graphviz(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("PATH", str(tmp_path / "nothing"))
    out = tmp_path / "pics" / "seq.png"
    out.parent.mkdir()  # (a missing directory is announced on stderr: one more line)
    assert main(["viz", str(SPECS / "sequential.sa"), "-o", str(out)]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "apt-get install graphviz" in err and "brew" in err
    assert str(out.with_suffix(".dot")) in err
    assert not out.exists()
    assert out.with_suffix(".dot").read_text(encoding="utf-8") == to_dot(
        compiled_of(SPECS / "sequential.sa")
    )


def test_cli_potential(tmp_path: Path) -> None:
    need_matplotlib()
    out = tmp_path / "p.png"
    args = ["viz", str(SPECS / "sequential.sa"), "--potential", "-o", str(out)]
    assert main([*args, "--task", str(SPECS / "sequential.toml"), "--locations", "q0,q2"]) == 0
    check_picture(out)
    first = out.read_bytes()
    assert main([*args, "--task", str(SPECS / "sequential.toml"), "--locations", "q0,q2"]) == 0
    assert out.read_bytes() == first


def test_cli_without_matplotlib(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    args = ["viz", str(SPECS / "sequential.sa"), "--potential", "-o", str(tmp_path / "p.png")]
    assert main(args) == 3
    assert "pip install 'sadsl[plot]'" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["examples/thermostat.sa", "--potential", "-o", "OUT.png"], 1, "[E701]"),
        (["examples/quoted_names.sa", "--potential", "-o", "OUT.png"], 1, "[E701]"),
        (["sequential.sa", "-o", "OUT.jpg"], 2, "use .dot, .svg, .png or .pdf"),
        (["sequential.sa", "--potential", "-o", "OUT.dot"], 2, "use .png, .svg or .pdf"),
        (["sequential.sa", "--potential"], 2, "--potential needs -o"),
        (["sequential.sa", "--annotate", "eta,colour"], 2, "unknown --annotate value(s) colour"),
        (["sequential.sa", "--task", "sequential.toml"], 2, "go with --potential"),
        (
            ["sequential.sa", "--potential", "-o", "OUT.png", "--locations", "q7"],
            2,
            "no location named 'q7'",
        ),
        (
            ["reach.sa", "--potential", "-o", "OUT.png", "--task", "branching.toml"],
            2,
            "branching.toml does not fit this spec",
        ),
    ],
)
def test_cli_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], code: int, message: str
) -> None:
    def arg(a: str) -> str:
        if a.startswith("OUT."):
            return str(tmp_path / a)
        return str(SPECS / a) if a.endswith((".sa", ".toml")) else a

    argv = [arg(a) for a in args]
    assert main(["viz", *argv]) == code
    err = capsys.readouterr().err
    assert message in err
    if code == 1:
        assert err.startswith(str(SPECS / args[0]) + ": error:")
    assert list(tmp_path.iterdir()) == []


def test_viz_is_lazy() -> None:
    """``import sadsl``, ``sadsl --help`` and drawing DOT load neither matplotlib nor graphviz."""
    code = (
        "import sys, io, contextlib\n"
        "import sadsl, sadsl.render\n"
        "from sadsl.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    main(['--help']); main(['viz', '--help'])\n"
        "    main(['viz', 'specs/sequential.sa'])\n"
        "bad = [m for m in ('matplotlib', 'graphviz') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True)


if __name__ == "__main__":
    if sys.argv[1:] == ["--regen"]:
        regenerate()
    else:
        sys.exit("usage: python tests/test_render.py --regen   (rewrite tests/golden/dot/*.dot)")


def test_heatmap_of_a_plane_of_more_variables() -> None:
    """Taxi's four variables: the plane of the taxi's position at a fixed errand."""
    need_matplotlib()
    c = compiled_of(SPECS / "taxi.sa")
    at = {"passenger": 0, "destination": 1}
    with pytest.raises(sadsl.errors.ArgumentValueError, match="gives no value for 'passenger'"):
        plot_potential(c, locations=["carry_to_G"])
    fig = plot_potential(c, locations=["fetch_R_to_G", "carry_to_G"], at=at)
    shown = panels(fig)
    for name, ax in shown.items():
        image = ax.images[0]  # type: ignore[attr-defined]
        want = c.potential[c.location_index(name)][:, :, 0, 1]
        assert np.array_equal(np.ma.getdata(image.get_array()), want)
    assert "at passenger = 0, destination = 1" in fig.texts[0].get_text()
    # only the regions that meet the plane are outlined: `riding` (passenger == 4) is not
    outlines = [c for c in shown["carry_to_G"].collections if c.get_gid() == "region"]
    assert len(outlines) == 5 and sum(len(o.get_paths()) for o in outlines) == 4
    flipped = plot_potential(c, locations=["carry_to_G"], axes=("taxi_col", "taxi_row"), at=at)
    image = panels(flipped)["carry_to_G"].images[0]  # type: ignore[attr-defined]
    want = c.potential[c.location_index("carry_to_G")][:, :, 0, 1].T
    assert np.array_equal(np.ma.getdata(image.get_array()), want)
