"""Compiled files on disk: the ``.npz`` sidecar, :func:`save`, :func:`load`, :func:`loads`.

The JSON layout is :mod:`sadsl.compile.layout`.  Reading a file recompiles its automaton
(validate.py), which needs the compiler that builds a :class:`CompiledSpec`; so the
record's file methods (``save``, ``load``, ``from_dict``, ``from_json``) are bound here,
when :mod:`sadsl.compile` is imported, instead of importing this module from the record.

Sidecar (``tables="npz"``): ``next`` and ``potential`` go to ``NAME.npz`` beside
``NAME.json`` (numpy's format, ``allow_pickle=False``; deflated; byte-stable), and the JSON
records ``"tables": {"file": "NAME.npz", "sha256": ...}`` in their place.  :func:`load`
reads both, refuses a sidecar whose hash differs (C012), and validates everything like
``CompiledSpec.from_dict`` (validate.py).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

import numpy as np

from ..errors import CompiledFileError, Diagnostic, InputError, SourceFile, Span
from ..support.arguments import arg, check_choice, check_instance, check_path
from ..support.inputs import read_input
from ..support.outputs import (
    atomic_write_bytes,
    atomic_write_text,
    check_not_input,
    is_stream,
    output_error,
    resolve_output,
)
from .fields import Problems
from .layout import dumps
from .limits import check_json_memory, check_table_memory
from .tables import CompiledSpec
from .validate import Tables, rebuild

__all__ = ["TABLE_FORMATS", "from_dict", "load", "loads", "npz_bytes", "save"]

TABLE_FORMATS = ("json", "npz")
TableFormat = Literal["json", "npz"]
_ARRAYS = ("next", "potential")
_STAMP = (1980, 1, 1, 0, 0, 0)  # zip entries carry a date; fix it so the bytes are stable


def _parse(text: str | bytes | bytearray, source: str) -> Any:
    """``json.loads``, with a positioned C001 error instead of its exceptions."""
    hint = "write it with sadsl compile, or CompiledSpec.to_json()"
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        span = Span(exc.lineno, exc.colno, exc.lineno, exc.colno + 1, SourceFile(source, exc.doc))
        diag = Diagnostic("error", "C001", f"not valid JSON: {exc.msg}", span, hint)
    except (ValueError, RecursionError) as exc:  # bad UTF-8, a 5,000-digit number, deep nesting
        reason = "nested too deeply" if isinstance(exc, RecursionError) else str(exc)
        diag = Diagnostic("error", "C001", f"not valid JSON: {reason}", None, hint)
    raise CompiledFileError([diag], source=source)


def loads(
    text: str | bytes | bytearray,
    source: str = "<compiled>",
    *,
    max_table_bytes: int | None = None,
) -> CompiledSpec:
    """Parse JSON text and :func:`~sadsl.compile.validate.rebuild` it (CompiledFileError)."""
    check_instance(
        arg("CompiledSpec.from_json", "text"), text, (str, bytes, bytearray), "JSON text"
    )
    return rebuild(_parse(text, source), source=source, max_table_bytes=max_table_bytes)


# -- the .npz sidecar ------------------------------------------------------------------------


def npz_bytes(arrays: Mapping[str, np.ndarray[Any, Any]]) -> bytes:
    """An ``.npz`` archive of ``arrays`` whose bytes depend only on the arrays."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, arr in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_STAMP)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            with zf.open(info, "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.ascontiguousarray(arr), allow_pickle=False)
    return buf.getvalue()


def _sidecar_path(json_path: Path) -> Path:
    side = (
        json_path.with_suffix(".npz")
        if json_path.suffix
        else json_path.with_name(json_path.name + ".npz")
    )
    if side == json_path:
        raise output_error(
            json_path,
            None,
            f"cannot write {json_path}: a compiled file with "
            "--tables npz needs a name that does not end in .npz",
            code="O007",
            hint="name it NAME.json: its tables go to NAME.npz",
        )
    return side


def save(
    compiled: CompiledSpec,
    path: str | os.PathLike[str],
    *,
    tables: TableFormat = "json",
    compact: bool = False,
    max_table_bytes: int | None = None,
) -> list[Path]:
    """Write ``compiled`` to ``path`` (and, with ``tables="npz"``, its sidecar); atomic.

    Dense tables written as JSON are estimated first (E605 above ``max_table_bytes``,
    default 2 GiB: about 160 bytes a cell).

    Returns the files written (the sidecar first: it is written before the JSON that
    names it, so a reader never finds a JSON without its tables).
    """
    check_instance(arg("CompiledSpec.save", "self"), compiled, CompiledSpec, "a CompiledSpec")
    target = check_path(arg("CompiledSpec.save", "path"), path)
    check_choice(arg("CompiledSpec.save", "tables"), tables, TABLE_FORMATS)
    check_instance(arg("CompiledSpec.save", "compact"), compact, bool, "True or False")
    check_not_input(target, resolve_output(target)[1])  # before the sidecar is written
    npz = tables == "npz" and compiled.dense
    if compiled.dense and not npz:
        assert compiled.next_table is not None
        shape = compiled.next_table.shape
        check_json_memory(shape[0], shape[1:], max_table_bytes)
    data = compiled.to_dict(tables=not npz)
    written = []
    if npz:
        if is_stream(target):
            raise output_error(
                target,
                None,
                f"cannot write {target}: --tables npz writes a "
                "sidecar file beside the JSON, so it needs a regular file",
                code="O007",
                hint="write to a file NAME.json (or drop --tables npz)",
            )
        side = _sidecar_path(resolve_output(target)[0])
        assert compiled.next_table is not None and compiled.potential is not None
        blob = npz_bytes({"next": compiled.next_table, "potential": compiled.potential})
        written.append(atomic_write_bytes(side, blob))
        data["tables"] = {"file": side.name, "sha256": hashlib.sha256(blob).hexdigest()}
    written.append(atomic_write_text(target, dumps(data, compact) + "\n"))
    return written


def _problem(source: str, field: str, code: str, message: str, hint: str) -> CompiledFileError:
    p = Problems(source)
    p.add(field, code, message, hint)
    return p.error()


def _read_sidecar(json_path: Path, record: Mapping[str, Any], shape: list[int]) -> Tables:
    source = str(json_path)
    name = record.get("file")
    hint = "keep NAME.npz beside NAME.json (recompile with sadsl compile --tables npz)"
    if not isinstance(name, str) or name in ("", ".", "..") or any(c in name for c in "/\\\0"):
        raise _problem(
            source,
            "tables.file",
            "C011",
            f"the sidecar must be a file name beside the JSON, got {name!r}",
            hint,
        )
    side = Path(os.path.realpath(json_path)).parent / name
    try:
        blob = read_input(side)
    except InputError:
        raise
    except OSError as exc:
        raise _problem(
            source,
            "tables.file",
            "C011",
            f"cannot read the sidecar {side}: {exc.strerror or exc}",
            hint,
        ) from None
    if hashlib.sha256(blob).hexdigest() != record.get("sha256"):
        raise _problem(
            source,
            "tables.sha256",
            "C012",
            f"the sidecar {side} is not the one this file was written with (its sha256 differs)",
            "copy the matching .npz, or recompile the spec",
        )
    cells = 1
    for n in shape:
        cells *= n
    try:
        with zipfile.ZipFile(io.BytesIO(blob)) as zf:
            names = sorted(zf.namelist())
            if names != [f"{a}.npy" for a in _ARRAYS]:
                raise ValueError(f"it holds {names}, not next.npy and potential.npy")
            out = []
            for a in _ARRAYS:
                if zf.getinfo(f"{a}.npy").file_size > cells * 8 + 4096:  # no zip bombs
                    raise ValueError(f"{a}.npy is larger than the shape {shape} allows")
                with zf.open(f"{a}.npy") as fh:
                    out.append(np.lib.format.read_array(fh, allow_pickle=False))
    except Exception as exc:  # untrusted bytes: zipfile, zlib and numpy raise many kinds
        raise _problem(
            source,
            "tables.file",
            "C011",
            f"the sidecar {side} is not a valid table archive: {exc}",
            hint,
        ) from None
    return out[0], out[1]


def load(path: str | os.PathLike[str], *, max_table_bytes: int | None = None) -> CompiledSpec:
    """Read a compiled file written by :func:`save` (or ``sadsl compile``), and its sidecar.

    Everything is validated (validate.py); problems raise CompiledFileError naming the file
    and the JSON path.
    """
    p = check_path(arg("CompiledSpec.load", "path"), path)
    source = str(p)
    try:
        blob = read_input(p)
    except InputError:
        raise
    except OSError as exc:
        raise _problem(
            source, "", "C001", f"cannot read {p}: {exc.strerror or exc}", "check the path"
        ) from None
    data = _parse(blob, source)
    tables = None
    if isinstance(data, Mapping) and isinstance(data.get("tables"), Mapping):
        shape = data.get("shape")
        if isinstance(shape, list) and shape and all(type(n) is int and n > 0 for n in shape):
            check_table_memory(shape[0], shape[1:], max_table_bytes)  # before inflating it
            tables = _read_sidecar(p, data["tables"], shape)
    return rebuild(data, source=source, tables=tables, max_table_bytes=max_table_bytes)


def from_dict(data: Mapping[str, Any], *, max_table_bytes: int | None = None) -> CompiledSpec:
    """Rebuild from :meth:`CompiledSpec.to_dict` output, checking every field
    (CompiledFileError): the guards are re-parsed and re-checked and every number is
    recomputed and compared (validate.py); a problem is reported at its JSON path
    (``edges[3].phi_sym``)."""
    return rebuild(data, max_table_bytes=max_table_bytes)


CompiledSpec.save = save
CompiledSpec.load = staticmethod(load)
CompiledSpec.from_dict = staticmethod(from_dict)
CompiledSpec.from_json = staticmethod(loads)
