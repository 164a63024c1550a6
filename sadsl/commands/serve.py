"""``sadsl serve [SPEC_OR_TASK ...]``: a live playground in the browser: edit, check, draw,
train, export

Serve a playground for specs and task files on this machine (docs/playground.md): the files
named (or under the folders named) and the bundled specs can be opened, never written.
"""

from __future__ import annotations

import argparse

from .common import EXIT_OK, UsageError, err

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    paths = "the .sa and .toml files (or folders of them) the page may open"
    p.add_argument("paths", nargs="*", metavar="SPEC_OR_TASK", help=paths)
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="the address to listen on (anything but the loopback prints a warning)",
    )
    p.add_argument("--port", type=int, default=8765, help="the port (0: any free port)")
    p.add_argument("--open", action="store_true", help="open the page in a web browser")
    p.add_argument(
        "--time-limit",
        type=float,
        default=20.0,
        metavar="SECONDS",
        help="the longest a check, drawing or export may take",
    )
    p.add_argument(
        "--train-time-limit",
        type=float,
        default=600.0,
        metavar="SECONDS",
        help="the longest a training run may take",
    )
    p.add_argument(
        "--memory-limit",
        default="2G",
        metavar="SIZE",
        help="the address space of each worker, e.g. 512M or 4G",
    )
    p.add_argument(
        "--max-body", default="2M", metavar="SIZE", help="the largest request body accepted"
    )
    p.add_argument("--verbose", action="store_true", help="log every request on stderr")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..support.arguments import Arg
    from ..support.sizes import parse_size

    try:
        memory = parse_size(Arg("--memory-limit"), args.memory_limit)
        max_body = parse_size(Arg("--max-body"), args.max_body)
    except (TypeError, ValueError) as exc:
        raise UsageError(f"sadsl serve: {exc}") from None
    for text in args.paths:
        path = Path(text)
        if not path.exists() or not (path.is_dir() or path.suffix in (".sa", ".toml")):
            raise UsageError(f"sadsl serve: {text} is not a .sa or .toml file, nor a folder")
    if args.time_limit <= 0 or args.train_time_limit <= 0:
        raise UsageError("sadsl serve: the time limits must be positive")
    if not 0 <= args.port <= 65535:
        raise UsageError(f"sadsl serve: --port {args.port} is not a port number")
    from ..serve import Limits, make_server, serve

    limits = Limits(args.time_limit, memory, args.train_time_limit)
    try:
        server = make_server(
            args.paths,
            host=args.host,
            port=args.port,
            limits=limits,
            max_body=max_body,
            quiet=not args.verbose,
        )
    except OSError as exc:
        raise UsageError(f"sadsl serve: cannot listen on {args.host}:{args.port}: {exc}") from None
    try:
        serve(server, open_browser=args.open)
    except KeyboardInterrupt:
        err("sadsl serve: stopped")
    return EXIT_OK
