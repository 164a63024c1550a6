"""The paper's claims as data: a TOML file of comparisons, read and validated with positions.

The bundled file (``sadsl/experiments/analysis/claims.toml``) states each of the paper's claims
about its experiments as one comparison of methods (see that file's header for the
kinds); :mod:`.verdicts` decides each from the seed-level statistics.  Every problem of
a claims file is reported at once, at its line, as a :class:`~sadsl.errors.ClaimsError`
(codes R001-R006, docs/errors.md).
"""

from __future__ import annotations

import difflib
import re
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from ...errors import ClaimsError, Diagnostic, SourceFile, Span
from ...support.inputs import read_input
from ...support.tomls import loads as toml_loads
from .metrics import METRICS, THRESHOLDS

__all__ = ["KINDS", "Claim", "bundled_claims", "load_claims", "parse_claims"]

#: kind -> (does it name a second method b, the keys it reads besides task/text/source/kind/a)
KINDS: dict[str, tuple[bool, frozenset[str]]] = {
    "sooner": (False, frozenset({"level"})),
    "beats": (True, frozenset({"metric"})),
    "equal": (True, frozenset({"metric", "margin"})),
    "nothing": (False, frozenset({"below"})),
    "learns": (False, frozenset({"at_least"})),
    "less_stable": (True, frozenset()),
    "sooner_in": (False, frozenset({"level", "configuration", "baseline"})),
}
_DEFAULTS: dict[str, Any] = {
    "level": THRESHOLDS[-1],
    "metric": "final",
    "margin": 0.05,
    "below": 0.05,
    "at_least": 0.5,
}
_COMMON = frozenset({"task", "text", "source", "kind", "a", "b"})
_Add = Callable[[str, "int | None", "str | None", str, "str | None"], None]


@dataclass(frozen=True)
class Claim:
    """One claim of the paper about one task, as a comparison (see :data:`KINDS`)."""

    task: str
    text: str
    source: str  # FILE:LINE in the paper's source
    kind: str
    a: str
    b: str | None = None
    metric: str = "final"
    level: float = THRESHOLDS[-1]  # sooner: the fraction of p* to reach
    margin: float = 0.05  # equal: |mean difference| bound of the interval
    below: float = 0.05  # nothing: the mean final stays below below * p*
    at_least: float = 0.5  # learns: the mean final reaches at least at_least * p*
    configuration: str | None = None  # sooner_in: the configuration that should be sooner
    baseline: str | None = None  # sooner_in: the configuration it is compared with

    def comparison(self) -> str:
        """The comparison in words, e.g. ``symbolic beats lavaei (final)``."""
        match self.kind:
            case "sooner":
                return f"{self.a} reaches {self.level:g}·p* sooner than all others"
            case "beats":
                return f"{self.a} beats {self.b} ({self.metric})"
            case "equal":
                return f"{self.a} ≈ {self.b} ({self.metric}, ±{self.margin:g})"
            case "nothing":
                return f"{self.a} learns nothing (final < {self.below:g}·p*)"
            case "learns":
                return f"{self.a} learns (final ≥ {self.at_least:g}·p*)"
            case "sooner_in":
                return (
                    f"{self.a} reaches {self.level:g}·p* sooner in {self.configuration} "
                    f"than in {self.baseline}"
                )
            case _:
                return f"{self.a} varies more over seeds than {self.b} (final)"

    def to_dict(self) -> dict[str, Any]:
        """The claim's keys as a claims file writes them: the common ones, ``b`` when it
        names a second method, then its kind's own keys (sorted)."""
        keys = ["task", "text", "source", "kind", "a", *(["b"] if self.b is not None else [])]
        return {key: getattr(self, key) for key in [*keys, *sorted(KINDS[self.kind][1])]}


class _Where:
    """Line positions of the ``[[claim]]`` tables and their keys."""

    def __init__(self, name: str, text: str) -> None:
        self.source = SourceFile(name, text)
        self.starts = [
            i
            for i, line in enumerate(self.source.lines, start=1)
            if re.match(r"^\s*\[\[\s*claim\s*\]\]", line)
        ]

    def span(self, index: int | None, key: str | None = None) -> Span:
        if index is None or index >= len(self.starts):
            return Span(1, 1, 1, 2, self.source)
        first = self.starts[index]
        last = self.starts[index + 1] if index + 1 < len(self.starts) else 10**9
        for i in range(first, min(last, len(self.source.lines) + 1)):
            line = self.source.line(i) or ""
            m = re.match(rf"^\s*({re.escape(key)})\s*=", line) if key else None
            if m:
                return Span(i, m.start(1) + 1, i, m.end(1) + 1, self.source)
        text = self.source.line(first) or ""
        return Span(first, 1, first, len(text.rstrip()) + 1, self.source)


def _closest(word: str, choices: list[str]) -> str | None:
    near = difflib.get_close_matches(word, choices, n=1)
    return f"did you mean {near[0]!r}?" if near else None


def parse_claims(
    text: str, filename: str = "<claims>", *, methods: frozenset[str] | None = None
) -> tuple[Claim, ...]:
    """Validate claims TOML text; ``methods`` are the known method names (unchecked if None)."""
    where = _Where(filename, text)
    diags: list[Diagnostic] = []

    def add(code: str, index: int | None, key: str | None, msg: str, hint: str | None) -> None:
        diags.append(Diagnostic("error", code, msg, where.span(index, key), hint))

    try:
        data = toml_loads(text)
    except tomllib.TOMLDecodeError as exc:
        line, col = getattr(exc, "lineno", 1), getattr(exc, "colno", 1)
        span = Span(line, col, line, col + 1, where.source)
        raise ClaimsError(
            [Diagnostic("error", "R001", f"not valid TOML: {exc.args[0]}", span, None)]
        ) from None
    for key in data:
        if key != "claim":
            hint = "a claims file holds [[claim]] tables"
            add("R002", None, None, f"unknown table {key!r}", hint)
    tables = data.get("claim", [])
    if not isinstance(tables, list):
        add("R004", None, None, "'claim' must be an array of tables", "write [[claim]]")
        tables = []
    claims = []
    for i, table in enumerate(tables):
        claim = _claim(table, i, add, methods)
        if claim is not None:
            claims.append(claim)
    if diags:
        raise ClaimsError(diags)
    return tuple(claims)


def _claim(
    table: dict[str, Any], i: int, add: _Add, methods: frozenset[str] | None
) -> Claim | None:
    problems: list[str] = []

    def bad(code: str, key: str | None, msg: str, hint: str | None = None) -> None:
        problems.append(code)
        add(code, i, key, f"claim {i + 1}: {msg}", hint)

    kind = table.get("kind")
    if "kind" not in table:
        bad("R003", None, "missing key 'kind'", "one of " + ", ".join(KINDS))
    elif kind not in KINDS:
        bad("R005", "kind", f"unknown kind {kind!r}", _closest(str(kind), list(KINDS)))
    pair, extra = KINDS.get(str(kind), (False, frozenset()))
    allowed = (_COMMON - ({"b"} if not pair and kind in KINDS else set())) | extra
    for key in table:
        if key not in allowed:
            hint = _closest(key, sorted(allowed)) or (
                f"{kind!r} reads {', '.join(sorted(allowed))}" if kind in KINDS else None
            )
            bad("R002", key, f"unknown key {key!r}", hint)
    required = ["task", "text", "source", "a", *(["b"] if pair else [])]
    if kind == "sooner_in":
        required += ["configuration", "baseline"]
    for key in required:
        if key not in table:
            bad("R003", None, f"missing key {key!r}", None)
        elif not isinstance(table[key], str) or not table[key]:
            bad("R004", key, f"{key!r} must be a non-empty string", None)
    source = table.get("source")
    if isinstance(source, str) and source and not re.fullmatch(r"[^:\s]+:[1-9][0-9]*", source):
        bad("R006", "source", f"source {source!r} is not FILE:LINE", "e.g. paper.tex:968")
    for key in ("a", "b"):
        name = table.get(key)
        if methods is not None and isinstance(name, str) and name and name not in methods:
            bad("R005", key, f"unknown method {name!r}", _closest(name, sorted(methods)))
    if pair and table.get("a") is not None and table.get("a") == table.get("b"):
        bad("R005", "b", "a claim compares two different methods", None)
    values = {k: table.get(k, v) for k, v in _DEFAULTS.items()}
    if values["metric"] not in METRICS:
        hint = "one of " + ", ".join(METRICS)
        bad("R005", "metric", f"unknown metric {values['metric']!r}", hint)
    for key in ("level", "margin", "below", "at_least"):
        v = values[key]
        if isinstance(v, bool) or not isinstance(v, int | float):
            bad("R004", key, f"{key!r} must be a number", None)
        elif not 0 < v <= 1:
            bad("R005", key, f"{key!r} must lie in (0, 1], got {v}", None)
    if kind == "sooner_in" and table.get("configuration") == table.get("baseline"):
        bad("R005", "baseline", "a claim compares two different configurations", None)
    if kind in ("sooner", "sooner_in") and values["level"] not in THRESHOLDS:
        hint = "the report measures the episodes to " + " and ".join(
            f"{x:g}·p*" for x in THRESHOLDS
        )
        bad("R005", "level", f"'level' must be one of {list(THRESHOLDS)}", hint)
    if problems:
        return None
    return Claim(
        task=table["task"],
        text=table["text"],
        source=table["source"],
        kind=str(kind),
        a=table["a"],
        b=table.get("b"),
        metric=str(values["metric"]),
        level=float(values["level"]),
        margin=float(values["margin"]),
        below=float(values["below"]),
        at_least=float(values["at_least"]),
        configuration=table.get("configuration"),
        baseline=table.get("baseline"),
    )


def load_claims(path: str | Path, *, methods: frozenset[str] | None = None) -> tuple[Claim, ...]:
    """Read and validate a claims file (:class:`ClaimsError` lists every problem)."""
    p = Path(path)
    try:
        text = read_input(p).decode("utf-8-sig")
    except OSError as exc:
        raise ClaimsError.single(
            "R001", f"cannot read claims file {path}: {exc.strerror or exc}"
        ) from None
    except UnicodeDecodeError:
        raise ClaimsError.single("R001", f"claims file {path} is not UTF-8 text") from None
    return parse_claims(text, str(path), methods=methods)


def bundled_claims() -> tuple[Claim, ...]:
    """The paper's claims shipped with sadsl (``sadsl/experiments/analysis/claims.toml``)."""
    from ...rl.methods import method_names

    text = resources.files(__package__).joinpath("claims.toml").read_text(encoding="utf-8")
    return parse_claims(text, "claims.toml", methods=frozenset(method_names()))
