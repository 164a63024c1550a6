"""The playground's own diagnostics (codes P0xx): what a request or a worker got wrong.

Every failure the server reports reaches the page as a diagnostic of this family (or as
the spec's and task file's own diagnostics), never as a traceback; docs/errors.md lists
the codes.
"""

from __future__ import annotations

from ..errors import Diagnostic

__all__ = ["CODES", "Problem", "problem"]

# code -> (HTTP status, hint)
CODES: dict[str, tuple[int, str]] = {
    "P001": (413, "send a smaller request (the limit is set with sadsl serve --max-body)"),
    "P002": (400, "send a JSON object with the fields the endpoint reads (docs/playground.md)"),
    "P003": (404, "open one of the files listed in the page (those named to sadsl serve)"),
    "P004": (403, "use the page the server serves; requests from other sites are refused"),
    "P005": (200, "simplify the spec, or raise the limit with sadsl serve --time-limit"),
    "P006": (200, "simplify the spec, or raise the limit with sadsl serve --memory-limit"),
    "P007": (200, "try again; the server's console has the worker's message"),
    "P008": (404, "the endpoints are listed in docs/playground.md"),
    "P009": (500, "the server's console has the details; please report it"),
    "P010": (503, "wait for the running jobs (or trainings) to finish, or stop one"),
}


class Problem(Exception):
    """A request the server refuses, as a P0xx diagnostic with its HTTP status."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.diagnostic = problem(code, message)
        self.status = CODES[code][0]


def problem(code: str, message: str) -> Diagnostic:
    """The diagnostic ``code`` (a key of :data:`CODES`) with its hint."""
    return Diagnostic("error", code, message, None, CODES[code][1])
