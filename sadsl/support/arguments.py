"""Argument validators for every public boundary: one way to say "wrong type" or "bad value".

Each validator takes an :class:`Arg` (what the value is called, where it came from, which
codes and error classes to raise) and the value, and returns the value - converted where
that is the point (``check_number`` gives an ``int`` or a ``float``) - or raises.

Conventions (docs/errors.md, "Arguments"): a value of the wrong *type* raises
:class:`~sadsl.errors.ArgumentTypeError` (a ``TypeError``), a value of the right type that
is out of range, not finite or not one of the choices raises
:class:`~sadsl.errors.ArgumentValueError` (a ``ValueError``); both are ``SadslError``\\ s
with a code and a hint.  Task files, CLI flags and the Gymnasium constructors reuse the
same validators with their own codes, labels, spans and error classes.

Numbers: ``bool`` is never a number here, and NaN and +-inf are rejected by every number
check *before* any range comparison (``nan < lo`` is False in Python).

>>> check_number(arg("f", "rate"), 0.5, lo=0, hi=1)
0.5
>>> check_number(arg("f", "rate"), float("nan"), lo=0, hi=1)
Traceback (most recent call last):
...
sadsl.errors.ArgumentValueError: error: f: argument 'rate' must be a finite number, got nan [C091]
hint: pass a number between 0 and 1
"""

from __future__ import annotations

import difflib
import functools
import math
import numbers
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from fractions import Fraction
from pathlib import Path
from typing import Any, ParamSpec, TypeVar

from ..errors import ArgumentTypeError, ArgumentValueError, Diagnostic, SadslError, Span

__all__ = [
    "TYPE_CODE",
    "VALUE_CODE",
    "Arg",
    "arg",
    "check_choice",
    "check_index",
    "check_instance",
    "check_number",
    "check_path",
    "check_strings",
    "describe",
    "instance_of",
]

#: Codes of the Python API's argument errors (other layers pass their own).
TYPE_CODE = "C090"
VALUE_CODE = "C091"

T = TypeVar("T")


@dataclass(frozen=True, slots=True)
class Arg:
    """What is being validated, as the messages name it, and how to report a problem.

    ``label`` is the subject of the message ("sadsl.compile_spec: argument 'metric'",
    "[train] discount"); ``span`` positions it in a file, if it came from one.
    """

    label: str
    span: Span | None = None
    type_code: str = TYPE_CODE
    value_code: str = VALUE_CODE
    type_error: type[SadslError] = ArgumentTypeError
    value_error: type[SadslError] = ArgumentValueError

    def type_problem(self, expected: str, value: object, hint: str | None = None) -> SadslError:
        message = f"{self.label} must be {expected}, got {describe(value)}"
        return self.type_error([Diagnostic("error", self.type_code, message, self.span, hint)])

    def value_problem(self, problem: str, hint: str | None = None) -> SadslError:
        message = f"{self.label} {problem}"
        return self.value_error([Diagnostic("error", self.value_code, message, self.span, hint)])


def arg(function: str, name: str) -> Arg:
    """The :class:`Arg` of parameter ``name`` of the public function ``function``."""
    return Arg(f"{function}: argument {name!r}")


def describe(value: object) -> str:
    """A short description of a value for a message: its type and a truncated repr."""
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    if value is None or isinstance(value, bool | int | float | str):
        kind = type(value).__name__
        return text if kind in ("NoneType", "float", "int") else f"{kind} {text}"
    return f"{type(value).__name__} {text}" if len(text) <= 40 else type(value).__name__


def check_instance(
    a: Arg, value: Any, types: type | tuple[type, ...], expected: str, hint: str | None = None
) -> Any:
    """``value`` itself if it is an instance of ``types`` (``expected`` says so in words)."""
    if not isinstance(value, types):
        raise a.type_problem(expected, value, hint)
    return value


def check_choice(a: Arg, value: object, choices: Sequence[str]) -> str:
    """A string among ``choices``; the hint suggests the closest one."""
    listed = ", ".join(repr(c) for c in choices)
    if not isinstance(value, str):
        raise a.type_problem(f"one of {listed}", value)
    if value not in choices:
        close = difflib.get_close_matches(value, list(choices), n=1)
        hint = f"did you mean {close[0]!r}?" if close else f"use one of {listed}"
        raise a.value_problem(f"must be one of {listed}, got {value!r}", hint)
    return value


def check_strings(a: Arg, value: object, choices: Sequence[str]) -> tuple[str, ...]:
    """An iterable of strings among ``choices`` (a single string is refused: wrap it)."""
    if isinstance(value, str | bytes) or not isinstance(value, Iterable):
        wrap = f"; write ({value!r},)" if isinstance(value, str) else ""
        raise a.type_problem("a list or tuple of strings", value, f"pass a tuple{wrap}")
    out = tuple(value)
    for item in out:
        check_choice(replace(a, label=f"{a.label} (an item)"), item, choices)
    return out


def _range_text(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> str:
    def num(x: float) -> str:
        return str(int(x)) if float(x).is_integer() else repr(float(x))

    if lo is not None and hi is not None:
        if not lo_open and not hi_open:
            return f"between {num(lo)} and {num(hi)}"
        return f"in {'(' if lo_open else '['}{num(lo)}, {num(hi)}{')' if hi_open else ']'}"
    if lo is not None:
        return f"{'>' if lo_open else '>='} {num(lo)}"
    if hi is not None:
        return f"{'<' if hi_open else '<='} {num(hi)}"
    return "finite"


def check_number(
    a: Arg,
    value: object,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
    integer: bool = False,
) -> Any:
    """A finite real number within the bounds, as ``int`` (``integer=True``) or ``float``.

    ``bool`` is refused; NaN and +-inf are refused before the range is compared.  Python
    and numpy integers are accepted, as are ``Fraction``\\ s for ``integer=False``.
    """
    kind = "an integer" if integer else "a number"
    wanted = _range_text(lo, hi, lo_open, hi_open)
    fix = f"pass {kind} {wanted}" if wanted != "finite" else f"pass a finite {kind.split()[1]}"
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise a.type_problem(kind, value, fix)
    if integer and not isinstance(value, numbers.Integral):
        raise a.type_problem("an integer", value, fix)
    x: Any
    if isinstance(value, numbers.Integral):
        x = int(value)
    else:
        try:
            x = float(value)
        except OverflowError:
            x = math.inf if value > 0 else -math.inf  # type: ignore[operator]
        if not math.isfinite(x):
            raise a.value_problem(f"must be a finite number, got {x!r}", fix)
        if isinstance(value, Fraction):
            x = value
    too_low = lo is not None and (x <= lo if lo_open else x < lo)
    too_high = hi is not None and (x >= hi if hi_open else x > hi)
    if too_low or too_high:
        raise a.value_problem(f"must be {wanted}, got {describe(value)}", fix)
    return x


def check_index(a: Arg, value: object, n: int, what: str = "index") -> int:
    """An integer ``0 <= value < n`` (a Python or numpy integer, not a bool)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise a.type_problem(f"an integer {what}", value)
    i = int(value)
    if not 0 <= i < n:
        bound = f"0 to {n - 1}" if n else "none (it is empty)"
        raise a.value_problem(f"is {i}, out of range (valid {what}es: {bound})")
    return i


def check_path(a: Arg, value: object) -> Path:
    """A file system path (``str`` or ``os.PathLike``; not ``bytes``, not empty)."""
    if isinstance(value, bytes) or not isinstance(value, str | os.PathLike):
        raise a.type_problem("a path (str or pathlib.Path)", value)
    path = Path(value)
    if not str(value):
        raise a.value_problem("is an empty path")
    return path


P = ParamSpec("P")
R = TypeVar("R")


def instance_of(
    name: str,
    types: type | tuple[type, ...],
    expected: str,
    hint: str | None = None,
    *,
    where: str | None = None,
) -> Callable[[Callable[P, R]], Callable[P, R]]:
    """Decorate a public function so that its parameter ``name`` is checked with
    :func:`check_instance` on every call (the signature, and its typing, are kept)."""

    def decorate(func: Callable[P, R]) -> Callable[P, R]:
        code = func.__code__
        position = code.co_varnames[: code.co_argcount + code.co_kwonlyargcount].index(name)
        label = where or f"sadsl.{func.__name__}"

        @functools.wraps(func)
        def checked(*args: P.args, **kwargs: P.kwargs) -> R:
            if position < len(args):
                check_instance(arg(label, name), args[position], types, expected, hint)
            elif name in kwargs:
                check_instance(arg(label, name), kwargs[name], types, expected, hint)
            return func(*args, **kwargs)

        return checked

    return decorate
