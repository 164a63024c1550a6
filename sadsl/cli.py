"""The ``sadsl`` command line: parse arguments, call the public API, print, return a code.

Exit codes: 0 ok (warnings allowed), 1 errors in a spec, task or compiled file, 2 usage
errors and files that cannot be written (OutputError, Oxxx), 3 a rendering tool (Graphviz
``dot``) is missing, 130 interrupted (Ctrl-C), and 141 (128 + SIGPIPE, what the shell
reports for a tool stopped by a closed pipe) when the reader of standard output went
away, e.g. ``sadsl ... | head -3``: the command then stops quietly, without a message.
Messages go to stderr.
Each command lives in ``sadsl.commands.<name>`` and imports its stage lazily, so
``sadsl --help`` loads no numpy.
"""

from __future__ import annotations

import argparse
import importlib
import os
import stat
import sys
from collections.abc import Sequence

from .commands import COMMANDS
from .commands.common import EXIT_ERRORS, EXIT_USAGE, HelpFormatter, UsageError, err
from .errors import Diagnostic, InputError, OutputError, SadslError, render_diagnostic

__all__ = ["EXIT_PIPE", "OUT_OF_MEMORY", "build_parser", "main"]

EXIT_PIPE = 141

#: What a command that runs out of memory prints (exit status 1), instead of a traceback.
OUT_OF_MEMORY = Diagnostic(
    "error",
    "E503",
    "sadsl ran out of memory: an allocation failed although the estimates of the tables "
    "and the runs were within their limits",
    None,
    "free memory, shrink the domains or the horizon, or write the tables with "
    "--tables npz; the limits are in docs/limits.md",
)


def build_parser() -> argparse.ArgumentParser:
    from ._version import __version__

    parser = argparse.ArgumentParser(
        prog="sadsl",
        description="Symbolic-automaton objectives for reinforcement learning.",
        epilog="Run 'sadsl COMMAND --help' for the options of a command.",
        formatter_class=HelpFormatter,
    )
    parser.add_argument(
        "-V",
        "--version",
        action="version",
        version=f"sadsl {__version__}",
        help="print the version and exit",
    )
    sub = parser.add_subparsers(
        dest="command", metavar="COMMAND", help="the command to run", parser_class=_Parser
    )
    for name in COMMANDS:
        module = importlib.import_module(f"sadsl.commands.{name}")
        # the module's docstring is the help: "``sadsl NAME ...``: HELP", then DESCRIPTION
        summary, _, description = (module.__doc__ or "").partition("\n\n")
        p = sub.add_parser(name, help=summary.partition("``: ")[2], description=description)
        module.add_arguments(p)
        p.set_defaults(func=module.run)
    return parser


class _Parser(argparse.ArgumentParser):
    """A command's parser: its ``--help`` shows the defaults (see HelpFormatter)."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]


def main(argv: Sequence[str] | None = None) -> int:
    try:
        return _main(argv)
    except BrokenPipeError as exc:
        if _stdout_closed():
            return _quiet_pipe_exit()
        err(f"sadsl: cannot write or read: {exc.strerror or exc}")
        return EXIT_USAGE


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        sys.stdout.flush()
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USAGE
    from .support.inputs import track_inputs

    try:
        with track_inputs():
            code = int(args.func(args))
        # Flush here, so that a closed pipe is noticed now and not at interpreter exit.
        sys.stdout.flush()
        return code
    except BrokenPipeError:
        raise
    except UsageError as exc:
        err(str(exc))
        return EXIT_USAGE
    except (OutputError, InputError) as exc:  # a file cannot be written or read: named
        err(str(exc))
        return EXIT_USAGE
    except SadslError as exc:
        err(str(exc))
        return EXIT_ERRORS
    except MemoryError:  # what no estimate foresaw (another process took the memory, ...)
        err(render_diagnostic(OUT_OF_MEMORY))
        return EXIT_ERRORS
    except OSError as exc:  # anything else the OS refused: name every path it names
        paths = [str(p) for p in (exc.filename, exc.filename2) if p]
        where = f" {' -> '.join(paths)}" if paths else ""
        err(f"sadsl: cannot write or read{where}: {exc.strerror or exc}")
        return EXIT_USAGE
    except KeyboardInterrupt:
        err("sadsl: interrupted")
        return 130


def _stdout_closed() -> bool:
    """Whether standard output is a pipe or socket whose reader has gone."""
    try:
        fd = sys.stdout.fileno()
        mode = os.fstat(fd).st_mode
    except (AttributeError, OSError, ValueError):  # replaced (tests) or already closed
        return False
    if not (stat.S_ISFIFO(mode) or stat.S_ISSOCK(mode)):
        return False
    try:
        import select

        poller = select.poll()
        poller.register(fd, select.POLLOUT)
        events = poller.poll(0)
    except (AttributeError, OSError):  # no poll() on this platform: trust the pipe
        return True
    return any(ev & (select.POLLERR | select.POLLHUP) for _, ev in events)


def _quiet_pipe_exit() -> int:
    """Point stdout at the null device (the final flush must not fail again) and stop."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (AttributeError, OSError, ValueError):  # pragma: no cover - best effort
        pass
    return EXIT_PIPE
