"""Positioned problems in untrusted plain data: the collector and the checks of one field.

:class:`Problems` collects every problem, each at its JSON path (``edges[3].phi_sym``),
and raises them together as one :class:`~sadsl.errors.CompiledFileError`; the functions
check a field's keys, type, text, location name or nested-list table and record what is
wrong (codes C003-C009: docs/errors.md).
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from itertools import chain
from typing import Any

from ..errors import CompiledFileError, Diagnostic, SadslError
from ..support.arguments import Arg, check_number, describe
from ..support.text import text_problem

__all__ = ["Problems", "check_keys", "location", "nested_table", "string", "typed"]


class Problems:
    """Collects positioned problems and raises them together as one CompiledFileError."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.items: list[tuple[str, Diagnostic]] = []

    def add(
        self,
        field: str,
        code: str,
        message: str,
        hint: str | None = None,
        notes: tuple[str, ...] = (),
    ) -> None:
        self.items.append((field, Diagnostic("error", code, message, None, hint, notes)))

    def error(self) -> CompiledFileError:
        return CompiledFileError(
            [d for _f, d in self.items],
            fields=tuple(f for f, _d in self.items),
            source=self.source,
        )

    def raise_if_any(self) -> None:
        if self.items:
            raise self.error()

    def number(self, field: str, value: object, **bounds: Any) -> float | None:
        """A finite number (NaN and +-inf refused), or None after recording the problem."""
        name = field.rsplit(".", 1)[-1]
        try:
            return float(
                check_number(Arg(name, type_code="C005", value_code="C006"), value, **bounds)
            )
        except SadslError as exc:
            self.items.append((field, exc.diagnostics[0]))
            return None


def check_keys(
    p: Problems,
    where: str,
    obj: Mapping[Any, Any],
    required: tuple[str, ...],
    optional: tuple[str, ...] = (),
) -> None:
    """Record each unknown key (C004, with the closest known one) and each missing one (C003)."""
    known = required + optional
    for key in obj:
        if key not in known:
            close = difflib.get_close_matches(str(key), known, n=1)
            hint = f"did you mean {close[0]!r}?" if close else f"known keys: {', '.join(known)}"
            p.add(_join(where, str(key)), "C004", f"unknown key {key!r}", hint)
    for key in required:
        if key not in obj:
            p.add(
                _join(where, key),
                "C003",
                f"the required key {key!r} is missing",
                "recompile the spec with sadsl compile",
            )


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def string(p: Problems, field: str, value: object, *, empty: bool = True) -> str | None:
    """``value`` if it is one line of printable text (non-empty unless ``empty``), else None."""
    if not isinstance(value, str):
        p.add(field, "C005", f"must be a string, got {describe(value)}")
        return None
    problem = text_problem(value) or (None if empty or value else "is empty")
    if problem:
        p.add(
            field,
            "C007",
            f"{field.rsplit('.', 1)[-1]} {problem}",
            "names and predicates are one line of printable text",
        )
        return None
    return value


def typed(p: Problems, field: str, value: object, kind: type, what: str) -> bool:
    """Whether ``value`` is a ``kind`` (never a bool); else record C005 naming ``what``."""
    if isinstance(value, bool) or not isinstance(value, kind):
        p.add(field, "C005", f"must be {what}, got {describe(value)}")
        return False
    return True


def location(p: Problems, field: str, value: object, names: set[str]) -> None:
    """Record C006 unless ``value`` is one of the location ``names``."""
    text = string(p, field, value)
    if text is not None and text not in names:
        close = difflib.get_close_matches(text, sorted(names), n=1)
        hint = f"did you mean {close[0]!r}?" if close else "use a name listed in 'locations'"
        p.add(field, "C006", f"names no location: {text!r}", hint)


def nested_table(
    p: Problems, field: str, value: object, shape: tuple[int, ...], integer: bool
) -> list[Any] | None:
    """The numbers of a nested-list table of ``shape``, flat, in C order (or None)."""
    level: list[Any] = [value]
    for depth, n in enumerate(shape):
        for flat_index, item in enumerate(level):
            if not isinstance(item, list) or len(item) != n:
                where = field + _index(flat_index, shape[:depth])
                got = f"{len(item)} entries" if isinstance(item, list) else describe(item)
                p.add(
                    where,
                    "C009",
                    f"must be a list of {n} entries (axis {depth} of shape "
                    f"{list(shape)}), got {got}",
                )
                return None
        level = list(chain.from_iterable(level))
    allowed = (int,) if integer else (int, float)
    if not set(map(type, level)) <= set(allowed):
        i = next(i for i, x in enumerate(level) if type(x) not in allowed)
        what = "an integer" if integer else "a number"
        p.add(field + _index(i, shape), "C005", f"must be {what}, got {describe(level[i])}")
        return None
    return level


def _index(flat: int, shape: tuple[int, ...]) -> str:
    out = []
    for n in reversed(shape):
        flat, r = divmod(flat, n)
        out.append(r)
    return "".join(f"[{i}]" for i in reversed(out))
