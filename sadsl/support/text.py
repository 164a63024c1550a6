"""What a name may be, and messages that show every character: one definition for all.

A name (a variable, region, location or atomic proposition; quoted names may hold any
other character) is non-empty and has no control character: the checker refuses others
(E111) and the compiled-file loader applies the same rule (C007), so the compiler never
writes a file its own loader rejects.  :func:`visible` escapes control characters in the
text of a message, so that a name holding ESC cannot drive the terminal.

>>> name_problem("a\\tb")
"contains the control character '\\\\t'"
>>> name_problem("")
'is empty'
>>> visible("x\\x1b[31m")
'x\\\\x1b[31m'
"""

from __future__ import annotations

import unicodedata

__all__ = ["name_problem", "text_problem", "visible"]

_CONTROL = ("Cc", "Zl", "Zp")


def text_problem(text: str) -> str | None:
    """Why ``text`` is not one line of printable text (a control character), or None."""
    for ch in text:
        if unicodedata.category(ch) in _CONTROL:
            return f"contains the control character {ch!r}"
    return None


def name_problem(name: str) -> str | None:
    """Why ``name`` is not a name (empty, or a control character in it), or None."""
    return "is empty" if not name else text_problem(name)


def visible(text: str, keep: str = "\n") -> str:
    """``text`` with each control character but those in ``keep`` (the line break)
    written as an escape."""
    if text.isprintable():
        return text
    return "".join(
        ch if ch in keep or unicodedata.category(ch) not in _CONTROL else repr(ch)[1:-1]
        for ch in text
    )
