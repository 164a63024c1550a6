"""sadsl: symbolic-automaton objectives for reinforcement learning.

The pipeline, one stage per subpackage::

    .sa text --syntax--> ir --checks--> compile (eta, Phi_sym, Phi, tables)
        --> render (Graphviz, heatmaps) / JSON and HOA export --> rl (grid worlds, Q-learning)

Heavy stages (numpy, matplotlib, ...) are imported on first use, so ``import sadsl`` and
``sadsl check`` stay light.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING, Any

from .api import check, format_spec, load, parse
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
from .notebook import run_html

if TYPE_CHECKING:
    from .api import load_task, make_task, solve
    from .compile import CompiledSpec, compile_spec
    from .experiments.run import RunRecord, train
    from .gym.exact import exact_acceptance, exact_evaluation
    from .interop import from_hoa, to_hoa
    from .render import plot_potential, render, save_figure, to_dot
    from .rl.envs import FiniteMDP, finite_mdp
    from .rl.methods import method_names
    from .rl.tasks import TrainConfig

__version__ = "0.1.0"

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
    "plot_potential",
    "render",
    "run_html",
    "save_figure",
    "solve",
    "to_dot",
    "to_hoa",
    "train",
]

# name -> module that defines it; loaded on first attribute access (PEP 562).  Some public
# names are also the names of subpackages (``sadsl.render`` the function, ``sadsl/render/``
# the package); see _Package for why the function always wins.
_LAZY = {
    "compile_spec": "sadsl.compile",
    "CompiledSpec": "sadsl.compile",
    "to_dot": "sadsl.render",
    "render": "sadsl.render",
    "plot_potential": "sadsl.render",
    "save_figure": "sadsl.render",
    "load_task": "sadsl.api",
    "make_task": "sadsl.api",
    "solve": "sadsl.api",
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


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'sadsl' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


class _Package(types.ModuleType):
    """The ``sadsl`` module, whose public names do not depend on what was imported first.

    Importing a subpackage binds it as an attribute of its parent package, so the first
    ``import sadsl.render`` (done by ``sadsl.to_dot``, by ``from sadsl.render import ...``
    or by sadsl itself) would replace the public function ``sadsl.render``.  This class
    ignores exactly that binding: a public name is never replaced by a module.  The
    subpackage stays importable (``from sadsl.render import to_dot``, ``sys.modules``).
    """

    def __setattr__(self, name: str, value: object) -> None:
        if name in _LAZY and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
