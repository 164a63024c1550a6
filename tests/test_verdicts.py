"""Claims as data and verdicts computed from seed-level statistics: synthetic sweeps whose
answer is known (a clear difference, an equal pair, too few seeds), the configuration
dimension of the tables, the claims file's diagnostics, and the report without scipy."""

from __future__ import annotations

import csv
import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("scipy")

from sadsl.cli import main
from sadsl.errors import ClaimsError
from sadsl.experiments.analysis.aggregate import build_report
from sadsl.experiments.analysis.claims import Claim, bundled_claims, parse_claims
from sadsl.experiments.analysis.results import write_results
from sadsl.experiments.analysis.seedstats import analyse
from sadsl.experiments.analysis.summary import summary_document, summary_markdown
from sadsl.experiments.analysis.verdicts import evaluate_claims
from sadsl.experiments.run import RunRecord, write_run

EPISODES = list(range(1, 102, 10))


def _write(
    out: Path,
    task: str,
    method: str,
    finals: list[float],
    *,
    config: str | None = None,
    reach_at: list[int | None] | None = None,
    first_seed: int = 0,
) -> None:
    """One run per final value: the exact curve is 0 until ``reach_at`` (or the end), then
    the final value; the sampled curve draws 100 rollouts from it."""
    for i, final in enumerate(finals):
        seed = first_seed + i
        at = reach_at[i] if reach_at is not None else None
        exact = [
            final if (at is not None and e >= at) or e == EPISODES[-1] else 0.0 for e in EPISODES
        ]
        rng = np.random.default_rng(seed)
        succ = [int(rng.binomial(100, v)) for v in exact]
        rec = RunRecord(task, method, seed, "python", EPISODES[-1], 10, 1.0)
        rec.curve = {
            "episode": list(EPISODES),
            "steps": [10 * e for e in EPISODES],
            "successes": succ,
            "rollouts": [100] * len(EPISODES),
            "sampled_acceptance": [s / 100 for s in succ],
            "exact_acceptance": exact,
        }
        rec.train_seconds, rec.steps = 0.01, 1000
        rec.configuration = config or "exact"
        name = f"{task}__{method}__{seed}" + (f"__{config}" if config else "")
        write_run(rec, out / "runs" / name)


def _claim(kind: str, a: str, b: str | None = None, **kw: object) -> Claim:
    return Claim("toy", f"{a} {kind} {b}", "paper.tex:1", kind, a, b, **kw)  # type: ignore[arg-type]


def _verdicts(out: Path, *claims: Claim) -> dict[tuple[str, str], str]:
    analysis = analyse(build_report(out))
    return {(v.claim.text, v.configuration): v.verdict for v in evaluate_claims(claims, analysis)}


def _jitter(values: list[float]) -> list[float]:
    """The values moved by +-0.001 in turn: the same mean, seed by seed almost the same."""
    return [v + (0.001 if i % 2 else -0.001) for i, v in enumerate(values)]


def _spread(center: float, n: int, width: float, seed: int) -> list[float]:
    return np.clip(np.random.default_rng(seed).uniform(-width, width, n) + center, 0, 1).tolist()


def test_a_known_difference_and_an_equal_pair_are_judged_correctly(tmp_path: Path) -> None:
    good = _spread(0.85, 20, 0.05, 1)
    base = _spread(0.35, 20, 0.05, 2)
    _write(tmp_path, "toy", "symbolic", good)
    _write(tmp_path, "toy", "sparse", base)
    _write(tmp_path, "toy", "lavaei", _jitter(base))
    claims = (
        _claim("beats", "symbolic", "sparse"),
        _claim("beats", "sparse", "symbolic"),
        _claim("equal", "sparse", "lavaei"),
        _claim("equal", "symbolic", "sparse"),
        _claim("beats", "sparse", "lavaei"),
        _claim("learns", "symbolic"),
        _claim("nothing", "symbolic"),
    )
    got = _verdicts(tmp_path, *claims)
    assert [got[c.text, "exact"] for c in claims] == [
        "holds",
        "fails",
        "holds",
        "fails",
        "inconclusive",
        "holds",
        "fails",
    ]


def test_equal_is_paired_by_seed_when_both_methods_ran_the_same_seeds(tmp_path: Path) -> None:
    """Seed s trains every method on the same random numbers: two methods that agree seed
    by seed are equal although their seeds spread widely; without the pairing (other
    seeds) the same values cannot show it."""
    base = _spread(0.5, 30, 0.45, 4)
    near = _jitter(base)
    _write(tmp_path / "same", "toy", "sparse", base)
    _write(tmp_path / "same", "toy", "lavaei", near)
    claim = _claim("equal", "sparse", "lavaei")
    assert _verdicts(tmp_path / "same", claim) == {(claim.text, "exact"): "holds"}
    _write(tmp_path / "other", "toy", "sparse", base)
    _write(tmp_path / "other", "toy", "lavaei", near[1:] + near[:1], first_seed=100)
    assert _verdicts(tmp_path / "other", claim) == {(claim.text, "exact"): "inconclusive"}


def test_overlapping_methods_with_few_seeds_are_inconclusive(tmp_path: Path) -> None:
    _write(tmp_path, "toy", "symbolic", [0.2, 0.9, 0.5])
    _write(tmp_path, "toy", "sparse", [0.3, 0.8, 0.4])
    claims = (_claim("beats", "symbolic", "sparse"), _claim("equal", "symbolic", "sparse"))
    assert set(_verdicts(tmp_path, *claims).values()) == {"inconclusive"}


def test_sooner_and_not_run(tmp_path: Path) -> None:
    _write(tmp_path, "toy", "symbolic", [1.0] * 6, reach_at=[11, 21, 11, 21, 11, 11])
    _write(tmp_path, "toy", "sparse", [1.0] * 6, reach_at=[61, 71, 81, None, 61, 91])
    _write(tmp_path, "toy", "lavaei", [0.5] * 6)
    claims = (
        _claim("sooner", "symbolic"),
        _claim("sooner", "sparse"),
        _claim("beats", "symbolic", "taumdp"),
    )
    got = _verdicts(tmp_path, *claims)
    assert [got[c.text, "exact"] for c in claims] == ["holds", "fails", "not run"]


def test_configuration_is_a_dimension_of_tables_and_verdicts(tmp_path: Path) -> None:
    _write(tmp_path, "toy", "symbolic", [0.9, 0.95, 0.92, 0.97])
    _write(tmp_path, "toy", "sparse", [0.1, 0.15, 0.12, 0.17])
    _write(tmp_path, "toy", "symbolic", [0.1, 0.12, 0.11, 0.2], config="paper")
    _write(tmp_path, "toy", "sparse", [0.9, 0.93, 0.95, 0.97], config="paper")
    got = _verdicts(tmp_path, _claim("beats", "symbolic", "sparse"))
    assert got == {
        ("symbolic beats sparse", "exact"): "holds",
        ("symbolic beats sparse", "paper"): "fails",
    }
    write_results(tmp_path, plots=False)
    with open(tmp_path / "curves.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == [
        "task",
        "method",
        "seed",
        "episode",
        "steps",
        "successes",
        "rollouts",
        "sampled_acceptance",
        "exact_acceptance",
        "configuration",
    ]
    assert {r[-1] for r in rows[1:]} == {"exact", "paper"}
    with open(tmp_path / "pooled.csv", newline="") as fh:
        pooled = list(csv.reader(fh))
    assert pooled[0][-1] == "configuration" and pooled[0][:3] == ["task", "method", "episode"]
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["format"] == "sadsl-summary/2"
    assert {(g["method"], g["configuration"]) for g in doc["groups"]} == {
        ("symbolic", "exact"),
        ("sparse", "exact"),
        ("symbolic", "paper"),
        ("sparse", "paper"),
    }
    for g in doc["groups"]:
        for stat in g["statistics"].values():
            assert stat["estimator"] in doc["estimators"]
    for p in doc["pairs"]:
        assert p["probability_of_improvement"]["estimator"] in doc["estimators"]
        assert len(p["probability_of_improvement"]["ci95"]) == 2
    md = (tmp_path / "summary.md").read_text()
    assert "| task | claim (source) | comparison | exact | paper |" not in md  # no toy claims
    assert "| paper | symbolic | 4 |" in md and "| exact | sparse | 4 |" in md


def test_the_bundled_claims_cite_the_paper(root: Path) -> None:
    paper = root.parent / "shared" / "paper"
    claims = bundled_claims()
    assert {c.task for c in claims} == {"reach", "recurrence", "sequential", "branching"}
    ours = [c for c in claims if c.source.startswith("docs/")]  # sadsl's own (issue 26)
    for c in ours:
        name, line = c.source.split(":")
        stated = (root / name).read_text(encoding="utf-8").splitlines()[int(line) - 1]
        assert c.kind == "sooner_in" and "sooner" in stated and "counterfactual" in stated
    tex = paper / "symbolic-automata-rl.tex"
    if not tex.is_file():
        pytest.skip("the paper's source is not next to this checkout")
    lines = tex.read_text(encoding="utf-8").splitlines()
    for c in claims:
        if c in ours:
            continue
        name, line = c.source.split(":")
        assert name == tex.name
        window = " ".join(lines[int(line) - 1 : int(line) + 3]).lower()
        quoted = re.sub(r"\[[^]]*\]|\([^)]*\)", " ", c.text).lower()  # [our insertions]
        words = set(re.findall(r"[a-z]+", quoted)) - set(re.findall(r"[a-z]+", window))
        assert not words, (c.source, c.text, words)


BAD = """\
[[claim]]
task = "reach"
text = "x"
source = "paper.tex"
kind = "beat"
a = "symbolic"

[[claim]]
task = "reach"
text = "y"
source = "paper.tex:3"
kind = "equal"
a = "symbolic"
b = "symbolc"
margin = 2
colour = "red"

[[claim]]
task = "reach"
source = "paper.tex:4"
kind = "sooner"
a = "symbolic"
level = 0.95
"""


def test_a_bad_claims_file_reports_every_problem_at_its_line() -> None:
    with pytest.raises(ClaimsError) as info:
        parse_claims(BAD, "bad.toml", methods=frozenset({"symbolic", "sparse"}))
    found = [(d.code, d.span.line if d.span else 0) for d in info.value.diagnostics]
    assert sorted(found) == [
        ("R002", 16),  # unknown key colour
        ("R003", 18),  # missing text
        ("R005", 5),  # kind = "beat" (did you mean 'beats'?)
        ("R005", 14),  # unknown method symbolc
        ("R005", 15),  # margin out of range
        ("R005", 23),  # level not measured
        ("R006", 4),  # source without a line
    ]
    text = str(info.value)
    assert "bad.toml:5:1: error: claim 1: unknown kind 'beat' [R005]" in text
    assert "did you mean 'beats'?" in text and "did you mean 'symbolic'?" in text
    with pytest.raises(ClaimsError, match=r"R001"):
        parse_claims("[[claim]\n", "broken.toml")


def test_the_cli_rejects_a_bad_claims_file_before_the_sweep(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "claims.toml"
    bad.write_text(BAD)
    out = tmp_path / "out"
    assert main(["experiment", "reach", "--claims", str(bad), "--out", str(out)]) == 1
    assert "[R005]" in capsys.readouterr().err
    assert not (out / "runs").exists()


def test_without_scipy_the_report_is_written_without_intervals(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _write(tmp_path, "toy", "symbolic", [0.9, 0.95])
    for name in [m for m in sys.modules if m == "scipy" or m.startswith("scipy.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "scipy", None)  # import scipy -> ImportError
    notes: list[str] = []
    write_results(tmp_path, plots=False, note=notes.append)
    assert notes and "pip install 'sadsl[stats]'" in notes[0]
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert "statistics" not in doc["groups"][0]
    assert "| exact | symbolic | 2 |" in (tmp_path / "summary.md").read_text()


def test_one_writer_renders_summary_md_with_and_without_the_seed_level_statistics(
    tmp_path: Path,
) -> None:
    """Both forms of summary.md come from one writer, block by block; the form without
    statistics is pinned to the bytes the report wrote before the writers were merged."""
    _write(tmp_path, "toy", "symbolic", [0.9, 0.95], reach_at=[31, None])
    _write(tmp_path, "toy", "sparse", [0.1, 0.2])
    report = build_report(tmp_path)
    plain = summary_markdown(report, wall_seconds=3.25, images=False)
    assert plain == (
        "# Experiment summary\n\nSweep wall time: 3.2 s.\n\nEpisodes until the exact "
        "acceptance probability of the greedy policy first reaches 0.9 p* and 0.99 p*: median "
        'over seeds (min-max); "never" when at most half of the seeds get there. Final: exact '
        "acceptance (mean over seeds) and the pooled sampled estimate with its Wilson 95% "
        "interval. AUC: area under the exact curve, normalised.\n\n## toy\n\np* = 1.000000"
        "\n\n| configuration | method | seeds | to 0.9 p* | to 0.99 p* | final exact | final "
        "sampled (95% CI) | AUC | wall s | steps/s |\n|---|---|---|---|---|---|---|---|---|---|\n"
        "| exact | symbolic | 2 | 66 (31-101) | never | 0.925 | 0.915 [0.868, 0.946] | 0.361 "
        "| 0.0 | 100,000 |\n| exact | sparse | 2 | never | never | 0.150 | 0.155 [0.111, 0.212] "
        "| 0.007 | 0.0 | 100,000 |\n"
    )
    analysis = analyse(report)
    verdicts = evaluate_claims((_claim("beats", "symbolic", "sparse"),), analysis)
    full = summary_markdown(report, analysis, verdicts, 3.25, images=True)
    head, _, tasks = full.partition("\n\n## toy\n\n")
    assert head.startswith("# Experiment summary\n\nSweep wall time: 3.2 s.\n\nEvery statistic")
    assert "\n\n## The paper's claims\n\n" in head
    assert "| toy | “symbolic beats sparse” (paper.tex:1) | symbolic beats sparse (final) " in head
    blocks = tasks.split("\n\n")
    assert blocks[:2] == ["p* = 1.000000", "![toy](toy.png) ![toy profile](toy_profile.png)"]
    assert blocks[2].startswith("| configuration | method | seeds | final exact | IQM |")
    assert blocks[3].startswith("| configuration | X vs Y |") and len(blocks) == 4
    assert full.endswith(" |\n")
    assert set(summary_document(report)) == {"format", "groups"}
    assert summary_document(report, analysis, verdicts)["claims"][0]["verdict"] == "holds"


def test_sooner_in_compares_one_method_across_configurations(tmp_path: Path) -> None:
    """Issue 26: counterfactual updates against none, the same method in two configurations;
    decided once, under the configuration that should be sooner."""
    _write(tmp_path, "toy", "symbolic", [1.0] * 6, reach_at=[61, 71, 81, None, 61, 91])
    _write(tmp_path, "toy", "symbolic", [1.0] * 6, config="cf", reach_at=[11, 21, 11, 21, 11, 11])
    _write(tmp_path, "toy", "sparse", [1.0] * 6, reach_at=[11] * 6)
    _write(tmp_path, "toy", "sparse", [1.0] * 6, config="cf", reach_at=[11] * 6)
    kw = {"level": 0.9, "configuration": "cf", "baseline": "exact"}
    claims = (
        _claim("sooner_in", "symbolic", **kw),
        _claim("sooner_in", "sparse", **kw),
        _claim("sooner_in", "symbolic", level=0.9, configuration="exact", baseline="cf"),
        _claim("sooner_in", "lavaei", **kw),
    )
    analysis = analyse(build_report(tmp_path))
    got = [(v.configuration, v.verdict) for v in evaluate_claims(claims, analysis)]
    assert got == [("cf", "holds"), ("cf", "inconclusive"), ("exact", "fails"), ("cf", "not run")]
    assert claims[0].comparison() == "symbolic reaches 0.9·p* sooner in cf than in exact"


def test_sooner_in_needs_two_configurations() -> None:
    bad = (
        '[[claim]]\ntask = "t"\ntext = "x"\nsource = "a.md:1"\nkind = "sooner_in"\na = "symbolic"\n'
        'configuration = "cf"\nlevel = 0.5\n'
    )
    with pytest.raises(ClaimsError) as info:
        parse_claims(bad, "c.toml", methods=frozenset({"symbolic"}))
    shown = str(info.value)
    assert "missing key 'baseline'" in shown and "'level' must be one of" in shown
