"""The CLI's commands, one module each: ``add_arguments(parser)`` and ``run(args) -> int``;
the module's docstring is the command's help (its first line after ``sadsl NAME``: the
one-line help; the paragraph after it: the description).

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
