"""The bundled specs and task files (the paper's four tasks and the examples), wherever
sadsl is installed: the copy packed into the wheel, or ``specs/`` of a source tree."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from ...errors import TaskError

__all__ = ["PAPER_TASKS", "bundled_tasks", "find_task", "specs_dir"]

PAPER_TASKS = ("reach", "recurrence", "sequential", "branching")


def specs_dir() -> Path:
    """``specs/`` of the source tree (editable installs) or the copy packed into the wheel."""
    packaged = Path(str(resources.files("sadsl").joinpath("specs")))
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[3] / "specs"


def bundled_tasks() -> list[str]:
    """The names of the bundled task files, the paper's four first."""
    names = sorted(p.stem for p in specs_dir().glob("*.toml"))
    return [n for n in PAPER_TASKS if n in names] + [n for n in names if n not in PAPER_TASKS]


def find_task(name_or_path: str | Path) -> Path:
    """A task file: an existing path, else ``NAME`` or ``NAME.toml`` among the bundled ones.

    Raises :class:`~sadsl.errors.TaskError` (T001) naming the bundled tasks otherwise.
    """
    path = Path(name_or_path)
    if path.is_file():
        return path
    if path.parent == Path(".") and path.suffix in ("", ".toml"):
        candidate = specs_dir() / f"{path.stem}.toml"
        if candidate.is_file():
            return candidate
    hint = "give a path to a .toml file, or a bundled task: " + ", ".join(bundled_tasks())
    if not path.is_absolute() and path.parent != Path("."):
        hint = f"a relative path is read from the working directory {Path.cwd()}; " + hint
        if (specs_dir() / path.name).is_file():
            hint += f" (the bundled {path.stem!r} is found by its name alone)"
    raise TaskError.single("T001", f"no task file {str(name_or_path)!r}", None, hint)
