"""``sadsl check FILE...``: check .sa spec files and .toml task files and report every problem

Check spec files and task files: every error and warning of every file, with its position
and a hint. A task file (.toml) is checked with the spec it names, its environment and its
product. Exit status 1 when a file has an error, 2 when a file cannot be read (the other
files are checked all the same).
"""

from __future__ import annotations

import argparse
import json

from ..errors import Diagnostic, SadslError, render_diagnostic
from . import common

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    common.add_option(p, "files", help="the .sa spec files and .toml task files")
    common.add_option(
        p, "json", help="print the diagnostics as JSON on stdout instead of text on stderr"
    )
    common.add_option(p, "quiet", "-q", "--quiet", help="print nothing for files that pass")
    common.add_max_locations(p)


@common.limited
def run(args: argparse.Namespace) -> int:
    from ..checks import analyse
    from ..syntax import parse

    worst = common.EXIT_OK
    report: list[dict[str, object]] = []
    for path in args.files:
        diags: tuple[Diagnostic, ...]
        try:
            if path.endswith(".toml"):
                diags = task_diagnostics(path)
            else:
                try:
                    diags = analyse(parse(common.read_spec_text(path), path)).diagnostics
                except SadslError as exc:
                    diags = exc.diagnostics
        except common.UsageError as exc:  # unreadable: report it, check the other files
            worst = common.EXIT_USAGE
            if args.json:
                report.append({"file": path, "ok": False, "error": str(exc)})
            else:
                common.err(str(exc))
            continue
        errors = [d for d in diags if d.severity == "error"]
        warnings = [d for d in diags if d.severity == "warning"]
        if errors:
            worst = common.EXIT_ERRORS
        if args.json:
            report.append(
                {"file": path, "ok": not errors, "diagnostics": [d.to_dict() for d in diags]}
            )
            continue
        for d in diags:
            common.err(render_diagnostic(d, path) + "\n")
        if errors:
            common.err(f"{path}: {len(errors)} error(s), {len(warnings)} warning(s)")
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
    from ..rl.methods import methods
    from ..rl.product import build_product
    from ..rl.tasks import read_task

    try:
        task = read_task(path, load, methods=methods())
    except SadslError as exc:
        return exc.diagnostics
    spec_warnings = tuple(d for d in analyse(task.spec).diagnostics if d.severity == "warning")
    try:
        build_product(task)
    except SadslError as exc:
        return (*task.warnings, *spec_warnings, *exc.diagnostics)
    return (*task.warnings, *spec_warnings)
