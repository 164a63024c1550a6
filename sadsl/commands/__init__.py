"""The CLI's commands, one module each: ``add_parser(sub)`` and ``run(args) -> int``.

Command modules import their stage inside ``run``, so building the parser (and
``sadsl --help``) loads neither numpy nor any optional package.
"""

COMMANDS = (
    "check",
    "fmt",
    "compile",
    "export",
    "viz",
    "solve",
    "train",
    "bench",
    "experiment",
    "schema",
    "serve",
)

__all__ = ["COMMANDS"]
