"""Arguments at the public boundary (sadsl/support/arguments.py) and the functions that use it.

Convention: a wrong *type* raises ArgumentTypeError (a TypeError, C090), a bad *value*
ArgumentValueError (a ValueError, C091); both are SadslErrors with a hint, and pickle.
NaN and +-inf fail every range check.
"""

from __future__ import annotations

import math
import pickle
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from paths import ROOT

import sadsl
from sadsl.compile import CompiledSpec
from sadsl.errors import ArgumentTypeError, ArgumentValueError, CompiledFileError, SadslError
from sadsl.render import draw, plot_potential, to_dot
from sadsl.support.arguments import (
    Arg,
    arg,
    check_choice,
    check_index,
    check_instance,
    check_number,
    check_path,
    check_strings,
    describe,
    instance_of,
)
from sadsl.support.sizes import format_bytes, parse_size

SEQ = sadsl.load(ROOT / "specs" / "sequential.sa")
COMPILED = sadsl.compile_spec(SEQ)
THERMO = sadsl.compile_spec(sadsl.load(ROOT / "specs" / "examples" / "thermostat.sa"))
A = arg("f", "x")
NON_FINITE = [math.nan, math.inf, -math.inf, np.float64("nan"), np.float32("inf")]


# -- the number validator ------------------------------------------------------------------


@pytest.mark.parametrize("value", NON_FINITE)
@pytest.mark.parametrize(
    "bounds",
    [{}, {"lo": 0}, {"hi": 1}, {"lo": 0, "hi": 1}, {"lo": -math.inf}, {"lo": 0, "lo_open": True}],
)
def test_non_finite_numbers_fail_every_range(value: float, bounds: dict[str, Any]) -> None:
    with pytest.raises(ArgumentValueError, match="must be a finite number") as info:
        check_number(A, value, **bounds)
    assert info.value.diagnostics[0].code == "C091"


@given(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-10, 10) | st.none(),
    st.floats(-10, 10) | st.none(),
)
def test_number_validator_is_exactly_the_range(
    x: float, lo: float | None, hi: float | None
) -> None:
    ok = math.isfinite(x) and (lo is None or x >= lo) and (hi is None or x <= hi)
    try:
        assert check_number(A, x, lo=lo, hi=hi) == x
        assert ok
    except ArgumentValueError:
        assert not ok


@pytest.mark.parametrize("value", [True, False, "1", None, [1], 1j, b"1"])
def test_non_numbers_are_type_errors(value: object) -> None:
    with pytest.raises(ArgumentTypeError) as info:
        check_number(A, value, lo=0)
    assert isinstance(info.value, TypeError) and info.value.diagnostics[0].code == "C090"


def test_numbers_of_every_kind() -> None:
    assert check_number(A, np.int64(3), integer=True) == 3
    assert type(check_number(A, np.int64(3), integer=True)) is int
    assert check_number(A, np.float32(0.5), lo=0, hi=1) == 0.5
    assert check_number(A, Fraction(1, 3), lo=0) == Fraction(1, 3)
    assert check_number(A, 10**400, lo=0, integer=True) == 10**400  # ints are exact
    with pytest.raises(ArgumentValueError, match="finite"):
        check_number(A, Fraction(10**400, 3))  # too large for a float
    with pytest.raises(ArgumentTypeError, match=r"must be an integer, got 2\.0"):
        check_number(A, 2.0, integer=True)
    with pytest.raises(ArgumentValueError, match=r"must be in \(0, 1\], got 0"):
        check_number(A, 0, lo=0, hi=1, lo_open=True)
    with pytest.raises(ArgumentValueError, match="must be >= 1, got -5") as info:
        check_number(A, -5, lo=1, integer=True)
    assert info.value.diagnostics[0].hint == "pass an integer >= 1"


def test_other_validators() -> None:
    assert check_choice(A, "l1", ("l1", "linf")) == "l1"
    with pytest.raises(ArgumentValueError, match="got 'l7'") as info:
        check_choice(A, "l7", ("l1", "linf"))
    assert info.value.diagnostics[0].hint == "use one of 'l1', 'linf'"
    with pytest.raises(ArgumentValueError) as info:
        check_choice(A, "linff", ("l1", "linf"))
    assert info.value.diagnostics[0].hint == "did you mean 'linf'?"
    with pytest.raises(ArgumentTypeError):
        check_choice(A, 1, ("l1",))
    assert check_strings(A, ["eta"], ("eta", "phi_sym")) == ("eta",)
    with pytest.raises(ArgumentTypeError, match="a list or tuple of strings") as info:
        check_strings(A, "eta", ("eta",))
    assert "write ('eta',)" in str(info.value)
    assert check_index(A, np.int16(2), 3) == 2
    for bad in (-1, 3, 99):
        with pytest.raises(ArgumentValueError, match="out of range"):
            check_index(A, bad, 3)
    for bad in (True, 1.0, "0", None):
        with pytest.raises(ArgumentTypeError):
            check_index(A, bad, 3)
    assert check_path(A, "x.json") == Path("x.json")
    for bad in (b"x", None, 3):
        with pytest.raises(ArgumentTypeError):
            check_path(A, bad)
    with pytest.raises(ArgumentValueError):
        check_path(A, "")
    assert check_instance(A, 3, int, "an int") == 3
    assert describe("x" * 100).endswith("...") and describe(None) == "None"


def test_labels_spans_codes_and_classes_are_the_callers() -> None:
    """The task-file / Gymnasium layers reuse the validators with their own codes."""
    from sadsl.errors import TaskError

    task_arg = Arg("[train] discount", type_code="T004", value_code="T005", value_error=TaskError)
    with pytest.raises(TaskError, match=r"\[train\] discount must be a finite number") as info:
        check_number(task_arg, math.nan, lo=0, hi=1)
    assert info.value.diagnostics[0].code == "T005"


def test_instance_of_keeps_the_function() -> None:
    @instance_of("spec", sadsl.Spec, "a Spec", where="demo")
    def names(prefix: str, spec: sadsl.Spec, *, upper: bool = False) -> str:
        """Doc."""
        return prefix + (spec.name or "")

    assert names("<", SEQ) == "<sequential" and names("<", spec=SEQ) == "<sequential"
    assert names.__doc__ == "Doc." and names.__name__ == "names"
    with pytest.raises(ArgumentTypeError, match="demo: argument 'spec' must be a Spec, got str"):
        names("<", "nope")  # type: ignore[arg-type]
    with pytest.raises(ArgumentTypeError):
        names("<", spec=None)  # type: ignore[arg-type]


def test_sizes() -> None:
    a = Arg("--max-table-memory")
    assert parse_size(a, "512M") == 512 * 2**20 and parse_size(a, "8GiB") == 8 * 2**30
    assert parse_size(a, "1e3") == 1000 and parse_size(a, "2kb") == 2048
    for bad in ("", "G", "-1", "inf", "nan", "8X", "1..2"):
        with pytest.raises(ArgumentValueError):
            parse_size(a, bad)
    assert format_bytes(3_999_999_999_999_999_999) == "3.47 EiB"
    assert format_bytes(1023) == "1023 B" and format_bytes(1024**3 - 1) == "1.00 GiB"


def test_argument_errors_pickle() -> None:
    with pytest.raises(ArgumentTypeError) as info:
        check_number(A, "x")
    again = pickle.loads(pickle.dumps(info.value))
    assert type(again) is ArgumentTypeError and str(again) == str(info.value)


# -- the public functions ------------------------------------------------------------------

Call = Callable[[], object]
TYPE_CASES: list[tuple[str, Call, str]] = [
    ("parse(None)", lambda: sadsl.parse(None), "sadsl.parse: argument 'text' must be a str"),
    ("parse(bytes)", lambda: sadsl.parse(b"var x : int [0, 1]"), "decode bytes first"),
    ("parse(text, 5)", lambda: sadsl.parse("x", 5), "argument 'filename' must be a str"),
    ("load(None)", lambda: sadsl.load(None), "sadsl.load: argument 'path' must be a path"),
    ("check(None)", lambda: sadsl.check(None), "sadsl.check: argument 'spec' must be a Spec"),
    ("check(str)", lambda: sadsl.check("var x"), "parse one first"),
    ("format_spec(None)", lambda: sadsl.format_spec(None), "sadsl.format_spec: argument 'spec'"),
    ("compile_spec(None)", lambda: sadsl.compile_spec(None), "sadsl.compile_spec: argument 'spec'"),
    (
        "compile_spec(dense='x')",
        lambda: sadsl.compile_spec(SEQ, dense="x"),
        "'dense' must be True, False or None",
    ),
    (
        "compile_spec(metric=1)",
        lambda: sadsl.compile_spec(SEQ, metric=1),
        "'metric' must be one of",
    ),
    (
        "to_dot(None)",
        lambda: to_dot(None),
        "sadsl.to_dot: argument 'compiled' must be a CompiledSpec",
    ),
    ("to_dot(spec)", lambda: to_dot(SEQ), "compile the spec first"),
    ("to_dot(annotate='eta')", lambda: to_dot(COMPILED, annotate="eta"), "write ('eta',)"),
    ("draw(None)", lambda: draw(None, "/tmp/x.svg"), "sadsl.draw: argument 'compiled'"),
    ("draw(c, None)", lambda: draw(COMPILED, None), "argument 'path' must be a path"),
    (
        "plot_potential(None)",
        lambda: plot_potential(None),
        "sadsl.plot_potential: argument 'compiled'",
    ),
    (
        "plot_potential(walls=3)",
        lambda: plot_potential(COMPILED, walls=3),
        "'walls' must be a list of cells",
    ),
    (
        "plot_potential(start=x)",
        lambda: plot_potential(COMPILED, start="ab"),
        "'start' must be a cell",
    ),
    ("from_json(None)", lambda: CompiledSpec.from_json(None), "from_json: argument 'text'"),
    ("load(3)", lambda: CompiledSpec.load(3), "CompiledSpec.load: argument 'path'"),
    (
        "step(1.0, v)",
        lambda: COMPILED.step(1.0, {"x": 0, "y": 0}),
        "CompiledSpec.step: argument 'q'",
    ),
    (
        "step(True, v)",
        lambda: COMPILED.step(True, {"x": 0, "y": 0}),
        "must be an integer location index, got bool True",
    ),
    ("step(0, None)", lambda: COMPILED.step(0, None), "argument 'valuation' must be a mapping"),
    ("step(0, 'ab')", lambda: COMPILED.step(0, "ab"), "argument 'valuation' must be a mapping"),
    (
        "step(0, x=str)",
        lambda: COMPILED.step(0, {"x": "a", "y": 0}),
        "CompiledSpec.step: valuation['x'] must be an integer, got str 'a'",
    ),
    (
        "step(0, x=True)",
        lambda: COMPILED.step(0, {"x": True, "y": 0}),
        "must be an integer, got bool True",
    ),
    ("step(0, x=1.5)", lambda: COMPILED.step(0, {"x": 1.5, "y": 0}), "must be an integer, got 1.5"),
]
VALUE_CASES: list[tuple[str, Call, str]] = [
    ("compile_spec(metric='l7')", lambda: sadsl.compile_spec(SEQ, metric="l7"), "got 'l7'"),
    (
        "compile_spec(region_distance)",
        lambda: sadsl.compile_spec(SEQ, region_distance="x"),
        "'region_distance' must be one of",
    ),
    (
        "compile_spec(max_table_bytes=-1)",
        lambda: sadsl.compile_spec(SEQ, max_table_bytes=-1),
        "'max_table_bytes' must be >= 0",
    ),
    ("to_dot(layout)", lambda: to_dot(COMPILED, layout="huge"), "'layout' must be one of"),
    (
        "draw(dpi=0)",
        lambda: draw(COMPILED, "/tmp/x.png", dpi=0),
        "'dpi' must be between 1 and 2400",
    ),
    (
        "potential_at(-1)",
        lambda: COMPILED.potential_at(-1, {"x": 0, "y": 0}),
        "'q' is -1, out of range (valid location indexes: 0 to 3)",
    ),
    ("step(99)", lambda: COMPILED.step(99, {"x": 0, "y": 0}), "'q' is 99, out of range"),
    ("step(0, missing)", lambda: COMPILED.step(0, {"x": 0}), "lacks y (the variables are x, y)"),
    ("step(0, unknown)", lambda: COMPILED.step(0, {"x": 0, "y": 0, "z": 1}), "has unknown z"),
    ("step(0, 3 values)", lambda: COMPILED.step(0, [0, 0, 0]), "has 3 values, the spec has 2"),
    (
        "step(0, outside)",
        lambda: COMPILED.step(0, {"x": 99, "y": 0}),
        "x = 99, y = 0 is outside the domain",
    ),
    (
        "potential_at(0, nan)",
        lambda: THERMO.potential_at(0, {"temp": math.nan, "humidity": 0}),
        "must be a finite number, got nan",
    ),
    (
        "potential_at(0, inf)",
        lambda: THERMO.potential_at(0, [math.inf, 0]),
        "must be a finite number, got inf",
    ),
]


@pytest.mark.parametrize(("name", "call", "message"), TYPE_CASES, ids=[c[0] for c in TYPE_CASES])
def test_wrong_types_at_the_public_boundary(name: str, call: Call, message: str) -> None:
    with pytest.raises(ArgumentTypeError) as info:
        call()
    assert isinstance(info.value, TypeError) and isinstance(info.value, SadslError)
    assert message in str(info.value), str(info.value)
    assert info.value.diagnostics[0].code == "C090"


@pytest.mark.parametrize(("name", "call", "message"), VALUE_CASES, ids=[c[0] for c in VALUE_CASES])
def test_bad_values_at_the_public_boundary(name: str, call: Call, message: str) -> None:
    with pytest.raises(ArgumentValueError) as info:
        call()
    assert isinstance(info.value, ValueError) and isinstance(info.value, SadslError)
    assert message in str(info.value), str(info.value)
    assert info.value.diagnostics[0].code == "C091"


@pytest.mark.parametrize("data", [None, [], "x", 3, {"format": None}, {}])
def test_from_dict_of_anything_is_a_compiled_file_error(data: object) -> None:
    with pytest.raises(CompiledFileError) as info:
        CompiledSpec.from_dict(data)  # type: ignore[arg-type]
    assert info.value.diagnostics[0].code == "C002"


def test_good_valuations_still_work() -> None:
    assert COMPILED.step(0, {"x": 23, "y": 23}) == 1
    assert COMPILED.step(np.int64(0), (np.int64(23), 23)) == 1
    assert COMPILED.potential_at(0, {"x": 10, "y": 10}) == 84
    here = THERMO.potential_at(0, {"temp": Fraction(41, 2), "humidity": 0})
    assert here == THERMO.potential_at(0, [20.5, 0]) == 1.0  # 21.5 - 20.5
