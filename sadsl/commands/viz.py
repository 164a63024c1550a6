"""``sadsl viz SPEC -o OUT``: draw a spec's automaton (Graphviz) or its potential (heatmaps)

Draw the compiled automaton, or with --potential one heatmap of Phi(s, q) per location (two
int variables). svg/png/pdf automata need Graphviz.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import SadslError, render_diagnostic
from . import common

if TYPE_CHECKING:
    from ..compile import CompiledSpec

__all__ = ["add_arguments", "run"]

_AUTOMATON = (".dot", ".svg", ".png", ".pdf")
_FIGURE = (".svg", ".png", ".pdf")


def add_arguments(p: argparse.ArgumentParser) -> None:
    common.add_option(p, "spec", help="the .sa file to draw")
    out = "OUT.dot, .svg, .png or .pdf (default: the DOT text on stdout)"
    common.add_option(p, "output", metavar="OUT", help=out)
    p.add_argument(
        "--annotate",
        metavar="WHAT",
        default="",
        help="comma-separated: eta (per location), phi_sym (per edge) (default: none)",
    )
    layout = (
        "full: one node per location; compact: one column per eta level, edges coloured by "
        "guard; auto: compact above 40 locations (default: auto)"
    )
    common.add_choice(p, "--layout", ("auto", "full", "compact"), layout)
    p.add_argument(
        "--potential", action="store_true", help="draw Phi(s, q) heatmaps instead (png, svg, pdf)"
    )
    p.add_argument("--task", metavar="TASK.toml", help="with --potential: draw its walls and start")
    p.add_argument(
        "--locations",
        metavar="Q,...",
        help="with --potential: these panels only (default: every location but the sinks)",
    )
    p.add_argument(
        "--axes",
        metavar="ROW,COL",
        help="with --potential: the two variables of the plane drawn (default: the first two)",
    )
    p.add_argument(
        "--at",
        metavar="VAR=VALUE,...",
        help="with --potential: the values of the other variables "
        "(default with --task: the task's start state)",
    )
    common.add_options(p, "metric", "region_distance")
    common.add_max_locations(p)


def _names(text: str | None) -> list[str]:
    return [t.strip() for t in (text or "").split(",") if t.strip()]


def _check_output(args: argparse.Namespace) -> None:
    out = args.output
    if args.potential:
        if out in (None, "-"):
            raise common.UsageError("sadsl viz: --potential needs -o OUT.png (or .svg, .pdf)")
        if Path(out).suffix.lower() not in _FIGURE:
            raise common.UsageError(
                f"sadsl viz: cannot write heatmaps to {out} (use .png, .svg or .pdf)"
            )
    else:
        if args.task or args.locations or args.axes or args.at:
            raise common.UsageError(
                "sadsl viz: --task, --locations, --axes and --at go with --potential"
            )
        if out not in (None, "-") and Path(out).suffix.lower() not in _AUTOMATON:
            raise common.UsageError(
                f"sadsl viz: cannot write an automaton to {out} (use .dot, .svg, .png or .pdf)"
            )
    unknown = sorted(set(_names(args.annotate)) - {"eta", "phi_sym"})
    if unknown:
        raise common.UsageError(
            f"sadsl viz: unknown --annotate value(s) {', '.join(unknown)} (use eta, phi_sym)"
        )


def run(args: argparse.Namespace) -> int:
    from ..compile import compile_spec

    _check_output(args)
    with common.formula_limits(args):
        spec = common.load_spec(args.spec, check=False)  # compile_spec checks it (once)
        compiled = compile_spec(spec, metric=args.metric, region_distance=args.region_distance)
    walls = start = None
    axes, at = _plane_args(args)
    if args.task:
        walls, start, at = _task_cells(args.task, compiled, axes, at)
    try:
        if args.potential:
            return _potential(args, compiled, walls, start, axes, at)
        return _automaton(args, compiled)
    except SadslError as exc:
        from ..errors import OutputError
        from ..render import GraphvizMissingError, MatplotlibMissingError

        if isinstance(exc, OutputError):
            raise  # the CLI reports it with its path (exit 2)
        if isinstance(exc, GraphvizMissingError):
            wrote = f"; wrote {exc.dot_path} instead" if exc.dot_path else ""
            common.err(
                f"sadsl viz: Graphviz 'dot' is not on PATH{wrote} "
                "(install it: apt-get install graphviz, or brew install graphviz)"
            )
            return common.EXIT_TOOL
        if isinstance(exc, MatplotlibMissingError):
            common.err(
                "sadsl viz: heatmaps need matplotlib (install it: pip install 'sadsl[plot]')"
            )
            return common.EXIT_TOOL
        for d in exc.diagnostics:
            common.err(render_diagnostic(d, args.spec))
        return common.EXIT_ERRORS


def _plane_args(args: argparse.Namespace) -> tuple[list[str] | None, dict[str, int]]:
    axes = _names(args.axes) or None
    at: dict[str, int] = {}
    for item in _names(args.at):
        name, eq, value = item.partition("=")
        try:
            if not eq:
                raise ValueError
            at[name.strip()] = int(value)
        except ValueError:
            raise common.UsageError(f"sadsl viz: --at wants VAR=INTEGER, got {item!r}") from None
    return axes, at


def _task_cells(
    path: str, compiled: CompiledSpec, axes: list[str] | None, at: dict[str, int]
) -> tuple[list[tuple[int, int]], tuple[int, int], dict[str, int]]:
    """The cells of the task's environment that no episode can enter (walls) and its
    start, as (row, column) values on the plane drawn, and the values off the plane
    (``at``, completed with the start state's)."""
    import numpy as np

    from ..render.plane import plane_axes
    from ..rl.tasks import label_problems
    from ..rl.tasks.loading import load_task

    task = load_task(common.task_path(path))
    problems = label_problems(compiled, task.mdp)
    if problems:
        raise common.UsageError(
            f"sadsl viz: {path} does not fit this spec: {problems[0][1]} ({problems[0][2]})"
        )
    mdp = task.mdp
    names = [v.name for v in compiled.space.variables]
    points = mdp.labels[:, [mdp.label_names.index(n) for n in names]].astype(np.int64)
    first = points[int(mdp.start_states[0])]
    row, col = plane_axes(compiled, axes)
    off = [i for i in range(len(names)) if i not in (row, col)]
    values = {names[i]: at.get(names[i], int(first[i])) for i in off}
    on_plane = np.ones(len(points), dtype=bool)
    for i in off:
        on_plane &= points[:, i] == values[names[i]]
    unreachable = points[~mdp.reachable & on_plane][:, [row, col]]
    walls = sorted({(int(a), int(b)) for a, b in unreachable.tolist()})
    return walls, (int(first[row]), int(first[col])), values


def _automaton(args: argparse.Namespace, compiled: CompiledSpec) -> int:
    from ..render import draw, to_dot

    annotate = _names(args.annotate)
    if args.output in (None, "-"):
        sys.stdout.write(to_dot(compiled, annotate=annotate, layout=args.layout))
    else:
        common.announce_directory(args.output)
        draw(compiled, args.output, annotate=annotate, layout=args.layout)
    return common.EXIT_OK


def _potential(
    args: argparse.Namespace,
    compiled: CompiledSpec,
    walls: list[tuple[int, int]] | None,
    start: tuple[int, int] | None,
    axes: list[str] | None,
    at: dict[str, int],
) -> int:
    from ..render import plot_potential, save_figure

    locations = _names(args.locations) or None
    try:
        fig = plot_potential(
            compiled, walls=walls, start=start, locations=locations, axes=axes, at=at
        )
    except ValueError as exc:
        raise common.UsageError(f"sadsl viz: {exc}") from None
    common.announce_directory(args.output)
    save_figure(fig, args.output)
    return common.EXIT_OK
