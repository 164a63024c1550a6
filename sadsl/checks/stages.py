"""The front end's public stages: parse, load, check, format_spec (text -> IR -> diagnostics).

Arguments are checked at this boundary (sadsl/support/arguments.py): a wrong type raises
:class:`~sadsl.errors.ArgumentTypeError` (a ``TypeError``, code C090), never an
``AttributeError`` from deep inside.
"""

from __future__ import annotations

import os

from ..errors import Diagnostic, SpecError
from ..ir import Spec
from ..support.arguments import arg, check_instance, check_path, instance_of
from ..support.inputs import read_input
from ..syntax import decode_source
from ..syntax import format_spec as _format_spec
from ..syntax import parse as _parse_syntax
from . import analyse

__all__ = ["check", "format_spec", "load", "parse"]

_NEED_SPEC = "parse one first: sadsl.load(path) or sadsl.parse(text)"


def parse(text: str, filename: str = "<input>", *, check: bool = True) -> Spec:
    """Parse spec text into IR.

    Raises :class:`~sadsl.errors.SpecSyntaxError` on malformed text and, unless
    ``check=False``, :class:`~sadsl.errors.SpecError` listing every semantic error.
    """
    hint = "decode bytes first (text.decode('utf-8')), or use sadsl.load(path)"
    check_instance(arg("sadsl.parse", "text"), text, str, "a str", hint)
    check_instance(arg("sadsl.parse", "filename"), filename, str, "a str")
    check_instance(arg("sadsl.parse", "check"), check, bool, "True or False")
    spec = _parse_syntax(text, filename)
    if check:
        errors = [d for d in analyse(spec).diagnostics if d.severity == "error"]
        if errors:
            raise SpecError(errors)
    return spec


def load(path: str | os.PathLike[str], *, check: bool = True) -> Spec:
    """Read, parse and (unless ``check=False``) check a ``.sa`` file."""
    p = check_path(arg("sadsl.load", "path"), path)
    return parse(decode_source(read_input(p), str(path)), str(path), check=check)


@instance_of("spec", Spec, "a Spec", _NEED_SPEC)
def check(spec: Spec) -> tuple[Diagnostic, ...]:
    """Every diagnostic (errors and warnings) of a parsed spec, sorted by position."""
    return analyse(spec).diagnostics


format_spec = instance_of("spec", Spec, "a Spec", _NEED_SPEC, where="sadsl.format_spec")(
    _format_spec
)
