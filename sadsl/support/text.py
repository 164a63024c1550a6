"""What a name may be, and messages that show every character: one definition for all.

A name (a variable, region, location or atomic proposition; quoted names may hold any
other character) is non-empty and has no control character: the checker refuses others
(E111) and the compiled-file loader applies the same rule (C007), so the compiler never
writes a file its own loader rejects.  Messages show such characters escaped
(:func:`sadsl.errors.visible`, on the same :data:`~sadsl.errors.CONTROL_CATEGORIES`), so
that a name holding ESC cannot drive the terminal.

>>> name_problem("a\\tb")
"contains the control character '\\\\t'"
>>> name_problem("")
'is empty'
"""

from __future__ import annotations

import unicodedata

from ..errors import CONTROL_CATEGORIES

__all__ = ["name_problem", "text_problem"]


def text_problem(text: str) -> str | None:
    """Why ``text`` is not one line of printable text (a control character), or None."""
    for ch in text:
        if unicodedata.category(ch) in CONTROL_CATEGORIES:
            return f"contains the control character {ch!r}"
    return None


def name_problem(name: str) -> str | None:
    """Why ``name`` is not a name (empty, or a control character in it), or None."""
    return "is empty" if not name else text_problem(name)
