"""sadsl: symbolic-automaton objectives for reinforcement learning.

The pipeline, one stage per subpackage::

    .sa text --syntax--> ir --checks--> compile (eta, Phi_sym, Phi, tables)
        --> render (Graphviz, heatmaps) / JSON and HOA export --> rl (grid worlds, Q-learning)

Heavy stages (numpy, matplotlib, ...) are imported on first use, so ``import sadsl`` and
``sadsl check`` stay light.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .api import check, load, parse
from .errors import (
    CompileError,
    Diagnostic,
    NotApplicableError,
    SadslError,
    Span,
    SpecError,
    SpecSyntaxError,
    TaskError,
)
from .ir import Spec
from .syntax import format_spec

if TYPE_CHECKING:
    from .compile import CompiledSpec, compile_spec
    from .interop import from_hoa, to_hoa
    from .render import plot_potential, render, save_figure, to_dot
    from .rl import load_task
    from .rl.solve import solve
    from .rl.train import RunRecord, train

__version__ = "0.1.0"

__all__ = [
    "CompileError",
    "CompiledSpec",
    "Diagnostic",
    "NotApplicableError",
    "RunRecord",
    "SadslError",
    "Span",
    "Spec",
    "SpecError",
    "SpecSyntaxError",
    "TaskError",
    "__version__",
    "check",
    "compile_spec",
    "format_spec",
    "from_hoa",
    "load",
    "load_task",
    "parse",
    "plot_potential",
    "render",
    "save_figure",
    "solve",
    "to_dot",
    "to_hoa",
    "train",
]

# name -> module that defines it; loaded on first attribute access (PEP 562).
_LAZY = {
    "compile_spec": "sadsl.compile",
    "CompiledSpec": "sadsl.compile",
    "to_dot": "sadsl.render",
    "render": "sadsl.render",
    "plot_potential": "sadsl.render",
    "save_figure": "sadsl.render",
    "load_task": "sadsl.rl",
    "train": "sadsl.rl.train",
    "RunRecord": "sadsl.rl.train",
    "solve": "sadsl.rl.solve",
    "to_hoa": "sadsl.interop",
    "from_hoa": "sadsl.interop",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'sadsl' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value
