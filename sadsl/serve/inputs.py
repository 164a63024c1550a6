"""The page's inputs, from a job's payload: its spec text checked, its task file built.

The task file's spec path is only looked at, never read: the editor's text is the spec.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import Diagnostic, SadslError

if TYPE_CHECKING:
    from ..ir import Spec
    from ..rl.tasks import Task

__all__ = ["build_task", "dicts", "has_task", "parse_spec", "spec_diagnostics"]

JSON = dict[str, Any]


def dicts(diags: tuple[Diagnostic, ...] | list[Diagnostic]) -> list[dict[str, object]]:
    """Diagnostics as the page reads them (:meth:`Diagnostic.to_dict`)."""
    return [d.to_dict() for d in diags]


def spec_diagnostics(payload: JSON) -> tuple[Spec | None, tuple[Diagnostic, ...]]:
    """(the spec if it has no errors, every diagnostic of it), as ``sadsl check``."""
    from ..checks import analyse
    from ..syntax import parse

    try:
        spec = parse(payload["spec"], payload["spec_name"])
    except SadslError as exc:
        return None, exc.diagnostics
    diags = analyse(spec).diagnostics
    return (None if any(d.severity == "error" for d in diags) else spec), diags


def parse_spec(payload: JSON) -> Spec:
    """The page's spec, checked; a :class:`SadslError` listing its errors otherwise."""
    from ..errors import SpecError

    spec, diags = spec_diagnostics(payload)
    if spec is None:
        raise SpecError([d for d in diags if d.severity == "error"])
    return spec


def build_task(payload: JSON, spec: Spec) -> Task:
    """The page's task file with the page's spec in place of the file it names (the file
    named is only looked at, never read: the editor's text is the spec)."""
    from ..rl.methods import methods
    from ..rl.tasks import parse_task

    return parse_task(
        payload["task"],
        payload["task_name"],
        base=Path(payload["task_base"]),
        load_spec=lambda _path: spec,
        methods=methods(),
    )


def has_task(payload: JSON) -> bool:
    """Whether the page has a task file open."""
    return isinstance(payload.get("task"), str)
