"""The public functions that join stages: parse, load, check, format_spec, and the task
loaders (text -> IR -> diagnostics; task files -> tasks).

Arguments are checked at this boundary (sadsl/support/arguments.py): a wrong type raises
:class:`~sadsl.errors.ArgumentTypeError` (a ``TypeError``, code C090), never an
``AttributeError`` from deep inside.  Task files name a spec; :func:`load_task` reads it
with :func:`load`, so the RL layer never parses spec text itself.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .checks import analyse
from .errors import Diagnostic, SpecError
from .ir import Spec
from .support.arguments import arg, check_instance, check_path, instance_of
from .support.inputs import read_input
from .syntax import decode_source
from .syntax import format_spec as _format_spec
from .syntax import parse as _parse_syntax

if TYPE_CHECKING:
    from .rl.envs import FiniteMDP
    from .rl.learners import Solution
    from .rl.tasks import Task, TrainConfig
    from .rl.tasks.located import Override

__all__ = [
    "check",
    "format_spec",
    "load",
    "load_task",
    "make_task",
    "parse",
    "parse_task",
    "solve",
]

_NEED_SPEC = "parse one first: sadsl.load(path) or sadsl.parse(text)"


def parse(text: str, filename: str = "<input>", *, check: bool = True) -> Spec:
    """Parse spec text into IR.

    Raises :class:`~sadsl.errors.SpecSyntaxError` on malformed text and, unless
    ``check=False``, :class:`~sadsl.errors.SpecError` listing every semantic error.
    """
    hint = "decode bytes first (text.decode('utf-8')), or use sadsl.load(path)"
    check_instance(arg("sadsl.parse", "text"), text, str, "a str", hint)
    check_instance(arg("sadsl.parse", "filename"), filename, str, "a str")
    check_instance(arg("sadsl.parse", "check"), check, bool, "True or False")
    spec = _parse_syntax(text, filename)
    if check:
        errors = [d for d in analyse(spec).diagnostics if d.severity == "error"]
        if errors:
            raise SpecError(errors)
    return spec


def load(path: str | os.PathLike[str], *, check: bool = True) -> Spec:
    """Read, parse and (unless ``check=False``) check a ``.sa`` file."""
    p = check_path(arg("sadsl.load", "path"), path)
    return parse(decode_source(read_input(p), str(path)), str(path), check=check)


@instance_of("spec", Spec, "a Spec", _NEED_SPEC)
def check(spec: Spec) -> tuple[Diagnostic, ...]:
    """Every diagnostic (errors and warnings) of a parsed spec, sorted by position."""
    return analyse(spec).diagnostics


format_spec = instance_of("spec", Spec, "a Spec", _NEED_SPEC, where="sadsl.format_spec")(
    _format_spec
)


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
    from .rl.methods import methods
    from .rl.tasks import find_task, read_task

    path = check_path(arg("sadsl.load_task", "task"), task)
    return read_task(find_task(path), load, _overrides(overrides), methods=methods())


def _overrides(given: object) -> tuple[Override, ...]:
    from .rl.tasks.located import Override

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
    from .rl.methods import methods
    from .rl.tasks import parse_task as _parse_task

    check_instance(arg("sadsl.parse_task", "text"), text, str, "a str")
    check_instance(arg("sadsl.parse_task", "filename"), filename, str, "a str")
    if base is not None:
        check_path(arg("sadsl.parse_task", "base"), base)
    return _parse_task(
        text, filename, base=Path(base) if base is not None else None, load_spec=load,
        methods=methods(),
    )  # fmt: skip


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
    from .rl.tasks import make_task as _make_task

    parsed = (
        spec if isinstance(spec, Spec) else load(check_path(arg("sadsl.make_task", "spec"), spec))
    )
    return _make_task(parsed, mdp, horizon, train=train, name=name, **options)


def solve(task: Task | str | Path) -> Solution:
    """p* and the optimal first action(s) of a task (a :class:`Task`, a task file or name)."""
    from .rl.learners import solve_product
    from .rl.product import build_product
    from .rl.tasks import Task

    what = "a Task, a task file or a bundled task's name"
    check_instance(arg("sadsl.solve", "task"), task, (Task, str, os.PathLike), what)
    loaded = task if isinstance(task, Task) else load_task(task)
    return solve_product(build_product(loaded))
