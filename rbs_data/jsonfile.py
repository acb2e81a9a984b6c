"""Small files written atomically and JSON read with errors that name the file.

:func:`write_text_atomic` writes a hidden temporary in the same directory, flushes and fsyncs it,
renames it over the target (``os.replace``, atomic) and fsyncs the directory, the same way the
Parquet part files are committed: a reader sees the old file or the new one, never a torn one, and
the new one survives a power cut once the call returns. :func:`read_json_object` reads a JSON object
and raises :class:`CorruptFileError` (a ``ValueError``) naming the file and what is wrong with it.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

TMP_SUFFIX = ".tmp"


class CorruptFileError(ValueError):
    """A file of a dataset, model or pipeline output exists but cannot be read; the message names it."""


def fsync_dir(path: "str | os.PathLike") -> None:
    """fsync a directory (so a rename inside it is durable); a no-op where the OS does not allow it."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_bytes_atomic(data: bytes, path: "str | os.PathLike") -> None:
    """Write ``data`` to ``path`` via a hidden fsynced temporary and an atomic rename."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}{TMP_SUFFIX}")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    fsync_dir(path.parent)


def write_text_atomic(text: str, path: "str | os.PathLike") -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically and durably (see :func:`write_bytes_atomic`)."""
    write_bytes_atomic(text.encode("utf-8"), path)


def write_json_atomic(obj: Any, path: "str | os.PathLike", **dumps_kwargs: Any) -> None:
    """``json.dumps(obj)`` written to ``path`` atomically and durably (NaN refused: strict JSON)."""
    dumps_kwargs.setdefault("allow_nan", False)
    write_text_atomic(json.dumps(obj, **dumps_kwargs) + "\n", path)


def read_json_object(path: "str | os.PathLike", what: str = "JSON file") -> dict:
    """The JSON object stored in ``path``; :class:`CorruptFileError` for an empty, unreadable or
    non-JSON file, or one holding something other than an object. ``what`` names the file's role."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except IsADirectoryError:
        raise CorruptFileError(f"{path}: the {what} is a directory, not a file") from None
    if not raw.strip():
        raise CorruptFileError(f"{path}: the {what} is empty ({len(raw)} bytes)")
    try:
        value = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise CorruptFileError(f"{path}: the {what} is not UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise CorruptFileError(
            f"{path}: the {what} is not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"
        ) from None
    if not isinstance(value, dict):
        raise CorruptFileError(f"{path}: the {what} holds a JSON {type(value).__name__}, expected an object")
    return value
