"""Text <-> IR: the Lark parser, the tree transformer, the printer and the formatter."""

from .formatter import format_source, format_spec
from .layout import Layout
from .parser import decode_source, load, parse, parse_with_layout
from .printer import format_expr, format_guard, format_name, format_number

__all__ = [
    "Layout",
    "decode_source",
    "format_expr",
    "format_guard",
    "format_name",
    "format_number",
    "format_source",
    "format_spec",
    "load",
    "parse",
    "parse_with_layout",
]
