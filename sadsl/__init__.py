"""sadsl: symbolic-automaton objectives for reinforcement learning.

The pipeline, one stage per subpackage::

    .sa text --syntax--> ir --checks--> compile (eta, Phi_sym, Phi, tables)
        --> render (Graphviz, heatmaps) / JSON and HOA export --> rl (grid worlds, Q-learning)

This module is the public API and nothing else: each name is defined where its stage
lives and re-exported here.  Heavy stages (numpy, matplotlib, ...) are imported on first
use (PEP 562), so ``import sadsl`` and ``sadsl check`` stay light.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ._version import __version__
from .checks.stages import check, format_spec, load, parse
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
from .render import notebook as _notebook  # noqa: F401  (registers the notebook displays)
from .support.lazy import lazy_attributes

if TYPE_CHECKING:
    from .compile import CompiledSpec, compile_spec
    from .experiments.run import RunRecord, train
    from .gym.exact import exact_acceptance, exact_evaluation
    from .interop import from_hoa, to_hoa
    from .render import draw, plot_potential, save_figure, to_dot
    from .rl.envs import FiniteMDP, finite_mdp
    from .rl.methods import method_names
    from .rl.solving import solve
    from .rl.tasks import TrainConfig
    from .rl.tasks.loading import load_task, make_task, parse_task

__all__ = [
    "CompileError",
    "CompiledSpec",
    "Diagnostic",
    "FiniteMDP",
    "NotApplicableError",
    "RunRecord",
    "SadslError",
    "Span",
    "Spec",
    "SpecError",
    "SpecSyntaxError",
    "TaskError",
    "TrainConfig",
    "__version__",
    "check",
    "compile_spec",
    "draw",
    "exact_acceptance",
    "exact_evaluation",
    "finite_mdp",
    "format_spec",
    "from_hoa",
    "load",
    "load_task",
    "make_task",
    "method_names",
    "parse",
    "parse_task",
    "plot_potential",
    "save_figure",
    "solve",
    "to_dot",
    "to_hoa",
    "train",
]

# name -> module that defines it; loaded on first attribute access (PEP 562)
_LAZY = {
    "compile_spec": "sadsl.compile",
    "CompiledSpec": "sadsl.compile",
    "to_dot": "sadsl.render",
    "draw": "sadsl.render",
    "plot_potential": "sadsl.render",
    "save_figure": "sadsl.render",
    "load_task": "sadsl.rl.tasks.loading",
    "make_task": "sadsl.rl.tasks.loading",
    "parse_task": "sadsl.rl.tasks.loading",
    "solve": "sadsl.rl.solving",
    "train": "sadsl.experiments.run",
    "RunRecord": "sadsl.experiments.run",
    "FiniteMDP": "sadsl.rl.envs",
    "finite_mdp": "sadsl.rl.envs",
    "method_names": "sadsl.rl.methods",
    "TrainConfig": "sadsl.rl.tasks",
    "to_hoa": "sadsl.interop",
    "exact_acceptance": "sadsl.gym.exact",
    "exact_evaluation": "sadsl.gym.exact",
    "from_hoa": "sadsl.interop",
}

__getattr__ = lazy_attributes(__name__, _LAZY, globals())
