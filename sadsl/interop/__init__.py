"""Interoperability with the automata ecosystem: HOA v1 (Hanoi Omega-Automata) in and out.

``to_hoa(compiled)`` writes a compiled spec as a deterministic, complete Büchi automaton;
``from_hoa(text, bindings, declarations)`` reads one back as a spec, every atomic proposition
bound to a predicate (docs/interop.md).  Inside a ``.sa`` file the same import is written
``automaton from "FILE.hoa" with a = PREDICATE, ...``; reading and checking the HOA file is
a front-end check (:mod:`sadsl.checks.hoa`), so this package only sits above it.  Loaded
lazily: ``import sadsl`` does not read these modules.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..support.lazy import lazy_attributes

if TYPE_CHECKING:
    from .hoa import expand_import, from_hoa, import_stub, to_hoa

__all__ = ["expand_import", "from_hoa", "import_stub", "to_hoa"]


__getattr__ = lazy_attributes(__name__, dict.fromkeys(__all__, "sadsl.interop.hoa"), globals())
