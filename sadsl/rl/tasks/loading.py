"""The public task loaders: load_task, parse_task, make_task (task files -> tasks).

Arguments are checked at this boundary (sadsl/support/arguments.py).  Task files name a
spec; :func:`load_task` reads it with the front end's :func:`~sadsl.checks.stages.load`,
passed down as the spec loader, so the RL layer never parses spec text itself.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...checks.stages import load
from ...ir import Spec
from ...support.arguments import arg, check_instance, check_path

if TYPE_CHECKING:
    from ..envs import FiniteMDP
    from . import Task, TrainConfig
    from .located import Override

__all__ = ["load_task", "make_task", "parse_task"]


def load_task(task: str | Path, overrides: Mapping[str, Any] | Iterable[Override] = ()) -> Task:
    """Load a task file (a path, or the name of a bundled task such as ``"reach"``).

    A relative path is relative to the working directory (``os.getcwd()``), not to the
    package: ``load_task("specs/reach.toml")`` works from a checkout's root only, while
    ``load_task("reach")`` finds the bundled task from anywhere.  Paths inside the task
    file (its ``spec``) are relative to the task file.

    ``overrides`` replace keys of the file, e.g. ``{"env.slip": 0.2, "train.episodes": 50}``
    (validated as if they were in the file).  Raises :class:`~sadsl.errors.TaskError`
    listing every problem, positioned in the file (or at the override).
    """
    from ..methods import methods
    from . import find_task, read_task

    path = check_path(arg("sadsl.load_task", "task"), task)
    return read_task(find_task(path), load, _overrides(overrides), methods=methods())


def _overrides(given: object) -> tuple[Override, ...]:
    from .located import Override

    a = arg("sadsl.load_task", "overrides")
    example = 'e.g. {"env.slip": 0.2, "train.episodes": 50}'
    if isinstance(given, Mapping):
        out = []
        for key, value in given.items():
            check_instance(a, key, str, "a mapping with SECTION.KEY strings as keys", example)
            try:
                out.append(Override(key, value))
            except ValueError:
                raise a.value_problem(f"has the key {key!r}, not SECTION.KEY", example) from None
        return tuple(out)
    if isinstance(given, str | bytes) or not isinstance(given, Iterable):
        raise a.type_problem("a mapping (or Override objects)", given, example)
    items = tuple(given)
    for o in items:
        check_instance(a, o, Override, "a mapping (or Override objects)", example)
    return items


def parse_task(text: str, filename: str = "<task>", *, base: str | Path | None = None) -> Task:
    """Validate task-file text; the spec path is relative to ``base``."""
    from ..methods import methods
    from . import parse_task as _parse_task

    check_instance(arg("sadsl.parse_task", "text"), text, str, "a str")
    check_instance(arg("sadsl.parse_task", "filename"), filename, str, "a str")
    if base is not None:
        check_path(arg("sadsl.parse_task", "base"), base)
    return _parse_task(
        text,
        filename,
        base=Path(base) if base is not None else None,
        load_spec=load,
        methods=methods(),
    )


def make_task(
    spec: Spec | str | Path,
    mdp: FiniteMDP,
    horizon: int,
    *,
    train: TrainConfig | None = None,
    name: str = "task",
    **options: Any,
) -> Task:
    """A task from a spec (a parsed :class:`Spec` or a ``.sa`` path) and any finite MDP
    (:func:`sadsl.finite_mdp`); ``options``: ``metric``, ``region_distance``."""
    from . import make_task as _make_task

    parsed = (
        spec if isinstance(spec, Spec) else load(check_path(arg("sadsl.make_task", "spec"), spec))
    )
    return _make_task(parsed, mdp, horizon, train=train, name=name, **options)
