"""Imported once, by the workers' fork server: sadsl's stages loaded and the parser built.

Every job is forked from that server, so it starts with all of this done (about a second
of imports and a quarter of a second of building the LALR tables, saved on each keystroke).
"""

from __future__ import annotations

from ..checks import analyse
from ..compile import compile_spec
from ..experiments import run
from ..interop import to_hoa
from ..render import draw
from ..rl import tasks
from ..syntax import format_source, parse
from . import heat, jobs, training

__all__: list[str] = []

_WARM = "spec warm\nvar x : int [0, 3]\nregion A = x >= 2\nformula F A\n"

analyse(parse(_WARM, "<warm-up>"))
compile_spec(parse(_WARM, "<warm-up>"))
format_source(_WARM, "<warm-up>")
_LOADED = (run, to_hoa, draw, tasks, heat, jobs, training)
