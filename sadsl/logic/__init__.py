"""Temporal formulas -> minimal symbolic automata, by progression and minimisation.

``translate_formula(formula, space, env)`` returns an explicit IR ``Automaton`` that
accepts a prefix exactly when every finite extension of it satisfies the formula
(docs/formulas.md); ``expand_spec(spec)`` replaces a formula body by that automaton.
The stages, one module each: :mod:`.alphabet` (atoms, letters), :mod:`.formula`
(hash-consed NNF nodes), :mod:`.residual` (canonical residuals, progression),
:mod:`.minimize` (acceptance, Hopcroft), :mod:`.guards` (guard simplification) and
:mod:`.translate` (the pipeline).
"""

from __future__ import annotations

from .limits import DEFAULT_MAX_LOCATIONS, location_limit
from .translate import expand_spec, translate_formula

__all__ = ["DEFAULT_MAX_LOCATIONS", "expand_spec", "location_limit", "translate_formula"]
