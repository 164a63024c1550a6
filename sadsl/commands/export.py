"""``sadsl export SPEC [--plain]``: write a spec's automaton for other tools (HOA v1, e.g. for Spot)

Write the compiled automaton of a spec (or of a task file's spec) in the Hanoi
Omega-Automata format (docs/interop.md), for Spot, Owl and other tools.
"""

from __future__ import annotations

import argparse

from .common import EXIT_OK, add_choice, add_option, load_spec, task_path, write_output

__all__ = ["add_arguments", "run"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    spec = "the .sa spec file to export, or a task file (.toml) or a bundled task's name"
    add_option(p, "spec", help=spec)
    hoa = "a deterministic, complete Büchi automaton in the Hanoi Omega-Automata format"
    add_choice(p, "--format", ("hoa",), f"hoa: {hoa} (the only format)")
    p.add_argument(
        "--plain",
        action="store_true",
        help="leave out the sadsl-vars and sadsl-regions headers, for parsers that reject "
        "headers they do not know (sadsl import then needs the declarations written by hand)",
    )
    add_option(p, "output")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..compile import compile_spec
    from ..interop import to_hoa

    named = Path(args.spec)
    bundled = not named.exists() and named.suffix == "" and "/" not in args.spec
    if not (args.spec.endswith(".toml") or bundled):  # a spec (a device is refused: I001)
        spec = load_spec(args.spec)
    else:  # a task file or a bundled task: its spec
        from ..rl.tasks.loading import load_task

        spec = load_task(task_path(args.spec)).spec
    text = to_hoa(compile_spec(spec, dense=False), plain=args.plain)
    write_output(args.output, text)
    return EXIT_OK
