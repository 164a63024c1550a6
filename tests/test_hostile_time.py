"""The hostile-input corpus for time (issue 28): inputs that were quadratic now run in
near-linear time, and what is still super-linear has a limit with its own code (E502).

The sizes are the issue's (2,000 intervals, a 20,001-state HOA chain); the bounds on the
wall time are generous (a shared, loaded machine) but far below the minutes these inputs
took before.
"""

from __future__ import annotations

import itertools
import random
import time
from fractions import Fraction
from pathlib import Path

import pytest

import sadsl
from sadsl.errors import SpecError
from sadsl.regions import Region, Space
from sadsl.regions._boxes import Interval, _subtract_sweep, meet_sweep

INTERVALS = 2000


def _intervals(n: int) -> str:
    return " | ".join(f"(x > {2 * i} & x < {2 * i + 1})" for i in range(n))


def test_a_region_of_2000_intervals_checks_in_seconds(tmp_path: Path) -> None:
    """> 60 s before (999 intervals: 46 s): the complement was quadratic."""
    p = tmp_path / "many.sa"
    p.write_text(
        f"spec many\nvar x : real [0, 100000]\nregion A = {_intervals(INTERVALS)}\n"
        "region B = !A\nformula F[0,5] (A | B)\n"
    )
    t0 = time.perf_counter()
    spec = sadsl.load(p)
    assert time.perf_counter() - t0 < 30
    assert spec.regions[0].name == "A"


def _chain_hoa(n: int) -> str:
    """A deterministic, complete chain of ``n`` states, then an accepting and a rejecting sink."""
    acc, rej = n, n + 1
    lines = [
        "HOA: v1",
        f"States: {n + 2}",
        "Start: 0",
        'AP: 1 "A"',
        "acc-name: Buchi",
        "Acceptance: 1 Inf(0)",
        "properties: trans-labels explicit-labels state-acc deterministic complete",
        "--BODY--",
    ]
    for i in range(n):
        lines += [f"State: {i}", f"[!0] {i + 1 if i + 1 < n else rej}", f"[0] {acc}"]
    lines += [f"State: {acc} {{0}}", f"[t] {acc}", f"State: {rej}", f"[t] {rej}", "--END--"]
    return "\n".join(lines) + "\n"


def test_a_20001_state_hoa_chain_reads_in_seconds(tmp_path: Path) -> None:
    """> 60 s before: the accepting states and reachability rescanned every transition."""
    (tmp_path / "chain.hoa").write_text(_chain_hoa(20_001))
    p = tmp_path / "imp.sa"
    p.write_text('spec imp\nvar x : int [0, 5]\nautomaton from "chain.hoa" with A = x >= 4\n')
    t0 = time.perf_counter()
    spec = sadsl.load(p)
    assert time.perf_counter() - t0 < 40
    assert spec.name == "imp"


def test_an_export_reads_back(tmp_path: Path) -> None:
    """The exported file of a spec reads back (and as fast as the spec, to a factor)."""
    from sadsl.compile import compile_spec
    from sadsl.interop import to_hoa

    p = tmp_path / "long.sa"
    p.write_text("spec long\nvar x : int [0, 5]\nregion A = x >= 4\nformula F[0,1500] A\n")
    t0 = time.perf_counter()
    compiled = compile_spec(sadsl.load(p), dense=False)
    spec_seconds = time.perf_counter() - t0
    (tmp_path / "long.hoa").write_text(to_hoa(compiled))
    q = tmp_path / "imp.sa"
    q.write_text('spec imp\nvar x : int [0, 5]\nautomaton from "long.hoa" with A = x >= 4\n')
    t0 = time.perf_counter()
    back = compile_spec(sadsl.load(q), dense=False)
    assert time.perf_counter() - t0 < 10 * spec_seconds + 10
    assert back.n_locations == compiled.n_locations


def test_quadratic_work_over_several_variables_is_refused(tmp_path: Path) -> None:
    """Two regions of 1,500 boxes each in two variables: 2.25M comparisons, E502 at once."""
    a = " | ".join(f"(x == {i} & y == {i})" for i in range(1500))
    b = " | ".join(f"(x == {i} & y == {i + 1})" for i in range(1500))
    p = tmp_path / "square.sa"
    p.write_text(
        f"spec sq\nvar x : int [0, 2000]\nvar y : int [0, 2000]\nregion A = {a}\n"
        f"region B = {b}\nregion C = A & B\nformula F C\n"
    )
    t0 = time.perf_counter()
    with pytest.raises(SpecError) as info:
        sadsl.load(p)
    assert time.perf_counter() - t0 < 30
    codes = [(d.code, d.span.line if d.span else None) for d in info.value.diagnostics]
    assert ("E502", 6) in codes, codes
    d = next(d for d in info.value.diagnostics if d.code == "E502")
    assert "2,250,000 comparisons of boxes, more than the limit of 2,000,000" in d.message


# -- the sweeps agree with the box-at-a-time algorithm -----------------------------------------


def _random_union(rng: random.Random, kind: str, n: int) -> tuple[tuple[Interval], ...]:
    out = []
    for _ in range(n):
        lo = rng.randint(0, 60)
        hi = lo + rng.randint(0, 8)
        if kind == "int":
            out.append((Interval(lo, hi),))
        else:
            out.append((Interval(lo, hi, rng.random() < 0.5, rng.random() < 0.5),))
    return tuple(out)


def _points(kind: str) -> list[int | Fraction]:
    if kind == "int":
        return list(range(-1, 72))
    return [Fraction(k, 2) for k in range(-2, 144)]


@pytest.mark.parametrize("kind", ["int", "real"])
@pytest.mark.parametrize("seed", range(40))
def test_sweeps_agree_with_the_sequential_algebra(kind: str, seed: int) -> None:
    rng = random.Random(seed)
    space = Space.of([("x", kind, 0, 70)])
    a = _random_union(rng, kind, rng.randint(0, 12))
    b = _random_union(rng, kind, rng.randint(0, 12))
    ra, rb = Region(space, a), Region(space, b)
    small_minus = ra - rb  # below the sweep's threshold: the box-at-a-time loop
    small_meet = ra & rb
    minus = Region(space, _subtract_sweep(a, b, kind))
    meet = Region(space, meet_sweep(a, b, kind))
    for v in _points(kind):
        p = (v,)
        in_a = any(box[0].contains(v) for box in a)
        in_b = any(box[0].contains(v) for box in b)
        assert sadsl.regions.contains(minus, p) == (in_a and not in_b)
        assert sadsl.regions.contains(small_minus, p) == (in_a and not in_b)
        assert sadsl.regions.contains(meet, p) == (in_a and in_b)
        assert sadsl.regions.contains(small_meet, p) == (in_a and in_b)
    for boxes in (minus.boxes, meet.boxes):  # sorted, disjoint, non-touching
        for (i,), (j,) in itertools.pairwise(boxes):
            assert i.hi <= j.lo
