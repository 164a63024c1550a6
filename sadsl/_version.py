"""The version of sadsl, alone in a leaf so that no module imports the package root."""

__all__ = ["__version__"]

__version__ = "0.1.0"  # the one place: pyproject.toml reads it ([tool.hatch.version])
