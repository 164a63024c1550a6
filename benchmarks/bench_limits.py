"""Inputs that used to be slow without any limit (issue 19), timed end to end.

Each case is a generated spec run through ``sadsl check`` (and ``sadsl compile`` where
the issue timed compilation); the outcome (ok, or the error code) is printed with the
time.  Run: ``python benchmarks/bench_limits.py [CASE ...]`` (default: every case).
"""

from __future__ import annotations

import random
import sys
import time
from collections.abc import Callable

from sadsl.checks import analyse
from sadsl.compile import compile_spec
from sadsl.errors import SadslError
from sadsl.syntax import parse

_AUTOMATON = (
    "automaton {{\n  initial q\n  accepting f\n  q -> f on {guard}\n  q -> q on else\n"
    "  f -> f on true\n}}\n"
)


def _points(n: int, seed: int = 0) -> list[tuple[int, int, int]]:
    rng = random.Random(seed)
    cells = {(rng.randrange(100), rng.randrange(100), rng.randrange(100)) for _ in range(2 * n)}
    return sorted(cells)[:n]


def union_of_points(n: int = 3000, group: int = 100) -> str:
    """``n`` points of a 100^3 grid, as regions of ``group`` points and their union."""
    pts = _points(n)
    lines = ["var x, y, z : int [0, 99]"]
    groups = [pts[i : i + group] for i in range(0, len(pts), group)]
    for k, g in enumerate(groups):
        terms = " | ".join(f"(x == {a} & y == {b} & z == {c})" for a, b, c in g)
        lines.append(f"region P{k} = {terms}")
    lines.append("region P = " + " | ".join(f"P{k}" for k in range(len(groups))))
    return "\n".join(lines) + "\n" + _AUTOMATON.format(guard="P")


def flat_union_of_points(n: int = 3000) -> str:
    """The same points as one flat chain of ``|`` (rejected as E004 before the fix)."""
    terms = " | ".join(f"(x == {a} & y == {b} & z == {c})" for a, b, c in _points(n))
    return f"var x, y, z : int [0, 99]\nregion P = {terms}\n" + _AUTOMATON.format(guard="P")


def chain_of_regions(n: int = 20_000) -> str:
    """``region R{i} = R{i-1} & ...``: each region uses the previous one (declared last first)."""
    lines = ["var x : int [0, 99]", "region R0 = x >= 0"]
    lines += [f"region R{i} = R{i - 1} & x <= {99 - i % 50}" for i in range(1, n)]
    body = [lines[0], *reversed(lines[1:])]
    return "\n".join(body) + "\n" + _AUTOMATON.format(guard=f"R{n - 1}")


def long_until(hi: int = 100_000) -> str:
    return f"var x : int [0, 9]\nregion A = x <= 4\nregion B = x == 9\nformula A U[0,{hi}] B\n"


def long_eventually(hi: int = 100_000) -> str:
    return f"var x : int [0, 9]\nregion A = x == 9\nformula F[0,{hi}] A\n"


def flat_conjunction(n: int = 200) -> str:
    terms = " & ".join(["x >= 1"] * n)
    return f"var x : int [0, 9]\nregion A = {terms}\n" + _AUTOMATON.format(guard="A")


CASES: dict[str, tuple[Callable[[], str], bool]] = {  # name -> (spec, also compile)
    "union_of_3000_points": (union_of_points, False),
    "flat_union_of_3000_points": (flat_union_of_points, False),
    "chain_of_20000_regions": (chain_of_regions, False),
    "until_0_100000": (long_until, False),
    "eventually_0_100000": (long_eventually, True),
    "flat_conjunction_200": (flat_conjunction, False),
}


def run(name: str) -> tuple[str, float, float]:
    """(outcome, wall seconds, cpu seconds); the outcome is 'ok' or the first error code.

    Like ``sadsl check`` (parse + analyse), or ``sadsl compile`` (parse + compile_spec,
    which checks the spec itself) for the cases that also compile.
    """
    make, also_compile = CASES[name]
    text = make()
    t0, c0 = time.perf_counter(), time.process_time()
    errors: list[str]
    try:
        spec = parse(text, f"<{name}>")
        if also_compile:
            compile_spec(spec)
            errors = []
        else:
            errors = [d.code for d in analyse(spec).diagnostics if d.severity == "error"]
    except SadslError as exc:
        errors = [d.code for d in exc.diagnostics]
    return (errors[0] if errors else "ok"), time.perf_counter() - t0, time.process_time() - c0


def main(names: list[str]) -> None:
    for name in names or list(CASES):
        outcome, wall, cpu = run(name)
        print(f"{name:28} {outcome:6} {wall:8.2f} s wall {cpu:8.2f} s cpu", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
