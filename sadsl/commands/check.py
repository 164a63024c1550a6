"""``sadsl check FILE...``: every problem of every file, or "ok"."""

from __future__ import annotations

import argparse
import json

from ..errors import Diagnostic, SadslError, render_diagnostic
from .common import (
    EXIT_ERRORS,
    EXIT_OK,
    EXIT_USAGE,
    UsageError,
    add_max_locations,
    err,
    formula_limits,
    read_spec_text,
)

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "check",
        help="check .sa spec files and .toml task files and report every problem",
        description="Check spec files and task files: every error and warning of every "
        "file, with its position and a hint.  A task file (.toml) is checked with the spec "
        "it names, its environment and its product.  Exit status 1 when a file has an error, "
        "2 when a file cannot be read (the other files are checked all the same).",
    )
    p.add_argument(
        "files", nargs="+", metavar="FILE", help="the .sa spec files and .toml task files"
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print the diagnostics as JSON on stdout instead of text on stderr",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing for files that pass")
    add_max_locations(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    with formula_limits(args):
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from ..checks import analyse
    from ..syntax import parse

    worst = EXIT_OK
    report: list[dict[str, object]] = []
    for path in args.files:
        diags: tuple[Diagnostic, ...]
        try:
            if path.endswith(".toml"):
                diags = task_diagnostics(path)
            else:
                try:
                    diags = analyse(parse(read_spec_text(path), path)).diagnostics
                except SadslError as exc:
                    diags = exc.diagnostics
        except UsageError as exc:  # unreadable: report it, check the other files
            worst = EXIT_USAGE
            if args.json:
                report.append({"file": path, "ok": False, "error": str(exc)})
            else:
                err(str(exc))
            continue
        errors = [d for d in diags if d.severity == "error"]
        warnings = [d for d in diags if d.severity == "warning"]
        if errors:
            worst = EXIT_ERRORS
        if args.json:
            report.append(
                {"file": path, "ok": not errors, "diagnostics": [d.to_dict() for d in diags]}
            )
            continue
        for d in diags:
            err(render_diagnostic(d, path) + "\n")
        if errors:
            err(f"{path}: {len(errors)} error(s), {len(warnings)} warning(s)")
        elif not args.quiet:
            extra = f" ({len(warnings)} warning(s))" if warnings else ""
            print(f"{path}: ok{extra}")
    if args.json:
        print(json.dumps(report, indent=2))
    return worst


def task_diagnostics(path: str) -> tuple[Diagnostic, ...]:
    """Every problem of a task file: its keys, the spec it names (its warnings too), the
    environment, and the product (a start that already accepts, tables too large)."""
    from ..checks import analyse
    from ..checks.stages import load
    from ..rl.product import build_product
    from ..rl.tasks import read_task

    try:
        task = read_task(path, load)
    except SadslError as exc:
        return exc.diagnostics
    spec_warnings = tuple(d for d in analyse(task.spec).diagnostics if d.severity == "warning")
    try:
        build_product(task)
    except SadslError as exc:
        return (*task.warnings, *spec_warnings, *exc.diagnostics)
    return (*task.warnings, *spec_warnings)
