"""Names that become path components, and paths that must stay inside their directory.

Every name a user gives (sweep, pipeline config, model, registered model) ends up as a directory or
file name. :func:`check_name` admits a single, visible path component only: no separators, no ``.``
or ``..``, no leading dot, at most :data:`MAX_NAME_LENGTH` characters. :func:`inside` joins parts onto a
root and refuses a result that resolves outside it (a symlink or a ``..`` smuggled in through a file).
:func:`remove_tree` removes a directory only where it is a direct child of the directory the caller
created it in.
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

MAX_NAME_LENGTH = 100
_SAFE_NAME_RE = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.\-]*$")
NAME_RULE = (
    f"may only hold letters, digits, '_', '-' and '.' (1-{MAX_NAME_LENGTH} of them, one path "
    "component, not starting with '.' or '-')"
)


class UnsafePathError(ValueError):
    """A path built from user input would leave the directory it belongs to."""


def name_problem(value: str) -> "str | None":
    """Why ``value`` is not a safe name, or None when it is."""
    if not isinstance(value, str):
        return f"must be a string that {NAME_RULE}"
    if not value or len(value) > MAX_NAME_LENGTH or not _SAFE_NAME_RE.match(value):
        return NAME_RULE
    return None


def check_name(value: str, where: str) -> str:
    """``value`` if it is a safe single path component; otherwise ValueError naming ``where``."""
    problem = name_problem(value)
    if problem:
        raise ValueError(f"{where} = {value!r} {problem}")
    return value


def inside(root: "str | os.PathLike", *parts: "str | os.PathLike") -> Path:
    """``root / parts...``, resolved, refused with :class:`UnsafePathError` unless it lies inside ``root``."""
    base = Path(root).resolve()
    target = base.joinpath(*parts).resolve()
    if target != base and base not in target.parents:
        joined = os.path.join(*map(os.fspath, parts)) if parts else ""
        raise UnsafePathError(f"{joined!r} resolves to {os.fspath(target)!r}, outside {os.fspath(base)!r}")
    return target


def remove_tree(path: "str | os.PathLike", parent: "str | os.PathLike") -> None:
    """Remove the directory ``path`` if it exists and is a direct child of ``parent`` (and not a link).

    Anything else is refused with :class:`UnsafePathError`: callers remove only what they created."""
    p = Path(path)
    if not p.exists() and not p.is_symlink():
        return
    if p.is_symlink() or Path(parent).resolve() != p.resolve().parent or p.name in ("", ".", ".."):
        raise UnsafePathError(
            f"refusing to remove {os.fspath(p)!r}: not a directory created under {os.fspath(parent)!r}"
        )
    shutil.rmtree(p)
