"""Helpers shared by the command modules: exit codes, reading inputs, messages."""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Callable

    from ..ir import Spec
    from ..rl.tasks import Task
    from ..rl.tasks.located import Override
    from ..support.values import Bounds

__all__ = [
    "EXIT_ERRORS",
    "EXIT_OK",
    "EXIT_TOOL",
    "EXIT_USAGE",
    "HelpFormatter",
    "UsageError",
    "add_choice",
    "add_max_locations",
    "add_option",
    "add_options",
    "add_overrides",
    "announce_directory",
    "bounded",
    "err",
    "formula_limits",
    "limited",
    "load_spec",
    "load_task_args",
    "parse_override",
    "read_spec_text",
    "task_path",
    "write_output",
]

EXIT_OK, EXIT_ERRORS, EXIT_USAGE, EXIT_TOOL = 0, 1, 2, 3


class UsageError(Exception):
    """A bad command line (unreadable file, bad option value): exit status 2."""


class HelpFormatter(argparse.HelpFormatter):
    """Appends ``(default: ...)`` to every option whose default means something.

    Unlike argparse's ``ArgumentDefaultsHelpFormatter`` it leaves out defaults of None,
    False and [] (flags, "not given", repeatable options), and help texts that already
    speak of their default.
    """

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        default = action.default
        if (
            "%(default)" in text
            or "default" in text.lower()  # the text says it already
            or default is None
            or default == []
            or default is False
            or default is argparse.SUPPRESS
            or default == ""
            or not (action.option_strings or action.nargs in ("?", "*"))
        ):
            return action.help
        return f"{text} (default: %(default)s)"


def _max_locations(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


#: The options several commands share: name -> (flags, add_argument keywords).  A command
#: takes one with :func:`add_option`, changing a keyword where its meaning differs (the
#: help text of ``-o`` names what is written).
_OPTIONS: dict[str, tuple[tuple[str, ...], dict[str, Any]]] = {
    "task": (("task",), {"metavar": "TASK", "help": "a task file, or a bundled task's name"}),
    "spec": (("spec",), {"metavar": "SPEC", "help": "the .sa file"}),
    "files": (("files",), {"nargs": "+", "metavar": "FILE"}),
    "output": (("-o", "--output"), {"metavar": "FILE", "help": "write here (default: stdout)"}),
    "json": (("--json",), {"action": "store_true", "help": "print JSON"}),
    "quiet": (("--quiet",), {"action": "store_true", "help": "no progress display"}),
    "metric": (
        ("--metric",),
        {
            "choices": ["l1", "linf"],
            "default": "l1",
            "help": "distance between valuations (default: l1, the paper's)",
        },
    ),
    "region_distance": (
        ("--region-distance",),
        {
            "choices": ["set", "hausdorff"],
            "default": "set",
            "help": "distance between guard regions for Phi_sym (default: set)",
        },
    ),
    "engine": (
        ("--engine",),
        {
            "choices": ["numba", "python"],
            "default": "numba",
            "help": "the learning engine (python: the reference, bit-identical and slower)",
        },
    ),
}


def add_option(
    p: argparse.ArgumentParser | argparse._ArgumentGroup,
    name: str,
    *flags: str,
    **changes: Any,
) -> None:
    """Add the shared option ``name`` to ``p`` (other ``flags`` or keywords where the
    command differs: ``add_option(p, "quiet", "-q", "--quiet", help=...)``)."""
    default_flags, keywords = _OPTIONS[name]
    p.add_argument(*(flags or default_flags), **{**keywords, **changes})


def add_choice(p: argparse.ArgumentParser, flag: str, choices: tuple[str, ...], help: str) -> None:
    """The option ``flag`` taking one of ``choices``, the first by default."""
    p.add_argument(flag, choices=list(choices), default=choices[0], help=help)


def add_options(p: argparse.ArgumentParser, *names: str) -> None:
    """Add the shared options ``names``, each as it is in the catalogue."""
    for name in names:
        add_option(p, name)


def limited(
    run: Callable[[argparse.Namespace], int],
) -> Callable[[argparse.Namespace], int]:
    """``run`` with ``--max-locations`` applied to every formula translation it makes."""

    def limited_run(args: argparse.Namespace) -> int:
        with formula_limits(args):
            return run(args)

    return limited_run


def write_output(output: str | None, text: str) -> None:
    """``text`` on stdout (``output`` None or ``-``), or written to ``output`` atomically."""
    if output in (None, "-"):
        sys.stdout.write(text)
        return
    from ..support.outputs import atomic_write_text

    announce_directory(output)
    atomic_write_text(output, text)


def add_max_locations(p: argparse.ArgumentParser) -> None:
    """The ``--max-locations N`` option: the size limit of the formula translation (E404)."""
    from ..logic.limits import DEFAULT_MAX_LOCATIONS

    p.add_argument(
        "--max-locations",
        type=_max_locations,
        default=DEFAULT_MAX_LOCATIONS,
        metavar="N",
        help="the largest automaton a formula may translate to, in locations (E404 beyond)",
    )


@contextmanager
def formula_limits(args: argparse.Namespace) -> Iterator[None]:
    """Apply ``--max-locations`` to every formula translation inside the block."""
    from ..logic.limits import location_limit

    with location_limit(getattr(args, "max_locations", None)):
        yield


def err(text: str) -> None:
    """Print a message to stderr, control characters escaped (a file name holding ESC
    must not drive the terminal; tabs stay, for the carets under a source line)."""
    from ..errors import visible

    print(visible(text, keep="\n\t"), file=sys.stderr)


def announce_directory(output: str | None) -> None:
    """Say so on stderr when writing ``-o output`` will create its directory (the writer
    creates missing directories; a typo in the path should not pass unnoticed)."""
    if output in (None, "-"):
        return
    parent = Path(output).parent
    if not parent.exists() and not parent.is_symlink():
        err(f"sadsl: {parent} does not exist: creating it for {output}")


def read_spec_text(path: str) -> str:
    from ..errors import InputError
    from ..support.inputs import read_input
    from ..syntax import decode_source

    try:
        data = read_input(path)
    except InputError:
        raise
    except OSError as exc:
        raise UsageError(f"sadsl: cannot read {path}: {exc.strerror or exc}") from None
    return decode_source(data, path)


def task_path(name_or_path: str) -> Path:
    """A task file: a path, or the name of a bundled task (reach, recurrence, ...); a name
    that is neither is a usage error."""
    from ..errors import TaskError
    from ..rl.tasks import find_task

    try:
        return find_task(name_or_path)
    except TaskError as exc:
        d = exc.diagnostics[0]
        raise UsageError(f"sadsl: {d.message} ({d.hint})") from None


def load_spec(path: str, *, check: bool = True) -> Spec:
    """Parse (and check) a spec file; SadslError propagates to the CLI's handler."""
    from ..checks.stages import parse

    return parse(read_spec_text(path), path, check=check)


def add_overrides(p: argparse.ArgumentParser) -> None:
    """The repeatable ``--set SECTION.KEY=VALUE`` option (a task-file key, validated as if
    it were in the file; VALUE is a TOML value, a bare word is a string)."""
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        dest="overrides",
        help="override a task-file key, e.g. --set env.slip=0.2 --set train.eval_every=50 "
        '(repeatable; VALUE is TOML: 0.2, true, "text", [1, 2]; a bare word is a string)',
    )


_BARE = re.compile(r"[A-Za-z_][A-Za-z0-9_.-]*")


def _toml_value(text: str) -> object:
    """The TOML value ``text`` (``0.2``, ``true``, ``"s"``, ``[1, 2]``); a bare word that
    is not TOML (``gridworld``) is that string; None if it is neither."""
    import tomllib

    from ..support.tomls import loads

    try:
        return loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text if _BARE.fullmatch(text) else None


def parse_override(text: str, *, key: str | None = None, option: str = "--set") -> Override:
    """One ``--set KEY=VALUE`` (or, with ``key``, the value of a shorthand flag such as
    ``--horizon N``); a malformed one is a usage error naming the argument."""
    from ..rl.tasks.located import Override

    if key is None:
        name, eq, raw = text.partition("=")
        name, raw = name.strip(), raw.strip()
        if not eq or not name:
            raise UsageError(
                f"sadsl: {option} {text}: expected SECTION.KEY=VALUE (e.g. env.slip=0.2)"
            )
        origin = f"{option} {text}"
    else:
        name, raw, origin = key, text.strip(), f"{option} {text}"
    value = _toml_value(raw)
    if value is None:
        raise UsageError(
            f"sadsl: {origin}: {raw!r} is not a value: write a number (0.2), true or false, "
            'a string ("text"), a list ([1, 2]) or a table ({ start = 1.0 })'
        )
    try:
        return Override(name, value, origin)
    except ValueError as exc:
        raise UsageError(f"sadsl: {origin}: {exc}") from None


def check_once(overrides: list[Override]) -> list[Override]:
    """``overrides`` unchanged, unless a key is set twice (a usage error)."""
    keys = [f"{o.section}.{o.key}" for o in overrides]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise UsageError(f"sadsl: {', '.join(twice)} is set twice on the command line")
    return overrides


def load_task_args(
    args: argparse.Namespace, shorthands: dict[str, tuple[str, str]] | None = None
) -> Task:
    """The task of ``args.task`` with ``--set`` (and the ``shorthands``: attribute ->
    (option, SECTION.KEY), e.g. ``{"horizon": ("--horizon", "env.horizon")}``) applied;
    its warnings are printed on stderr."""
    from ..errors import render_diagnostic
    from ..rl.tasks.loading import load_task

    given = [parse_override(t) for t in getattr(args, "overrides", [])]
    for attr, (option, key) in (shorthands or {}).items():
        value = getattr(args, attr, None)
        if value is not None:
            given.append(parse_override(str(value), key=key, option=option))
    check_once(given)
    task = load_task(task_path(args.task), given)
    for d in task.warnings:
        err(render_diagnostic(d))
    return task


def bounded(bounds: Bounds) -> Callable[[str], Any]:
    """An argparse ``type``: the option's text as a number within ``bounds`` (the checks
    and messages of task files, :mod:`sadsl.support.values`)."""

    def parse(text: str) -> Any:
        from ..errors import SadslError
        from ..support.arguments import Arg

        value = _toml_value(text.strip())
        try:
            return bounds.check(Arg("the value"), value if value is not None else text)
        except SadslError as exc:
            d = exc.diagnostics[0]
            raise argparse.ArgumentTypeError(d.message.removeprefix("the value ")) from None

    return parse
