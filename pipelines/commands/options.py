"""Parameter types shared by the ``rbs`` commands, checked once where the command line is parsed.

Each is a typer ``parser=``: a value it refuses raises :class:`typer.BadParameter`, which typer turns
into a usage error naming the option (``Invalid value for '--set': ...``, exit code 2).

* :class:`Assignment` - ``KEY=VALUE`` (``--set``, ``--param``, ``--fixed``, ``--member``), the one parser
  of every repeatable assignment flag; :func:`assignments` collects the pairs into a dict.
* :func:`finite_float` - a float that is neither ``inf`` nor ``nan``; :func:`fraction` - a level in (0, 1).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterable
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import typer

_KEY_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


def _finite(value: Any) -> bool:
    """True unless ``value`` holds a non-finite float (searched through lists and dicts)."""
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, (list, tuple)):
        return all(_finite(v) for v in value)
    if isinstance(value, dict):
        return all(_finite(v) for v in value.values())
    return True


class Assignment:
    """``KEY=VALUE`` -> ``(key, value)``.

    ``values="number"``: VALUE must be a finite number (an int where it is written as one);
    ``values="json"``: VALUE is read as JSON where it parses (numbers, lists, true/false) and kept as a
    string otherwise. KEY is a dotted name (``bearing.diametral_clearance``, ``max_epochs``).
    """

    def __init__(self, values: str = "number"):
        if values not in ("number", "json"):
            raise ValueError(f"values = {values!r}: expected 'number' or 'json'")
        self.values = values
        self.__name__ = "KEY=VALUE"  # typer shows a parser's name in some messages

    def __call__(self, text: Any) -> tuple[str, Any]:
        if isinstance(text, tuple):  # typer may hand back an already parsed default
            return text
        key, sep, raw = str(text).partition("=")
        key = key.strip()
        if not sep:
            raise typer.BadParameter(f"{text!r} must look like KEY=VALUE")
        if not _KEY_RE.match(key):
            raise typer.BadParameter(f"{text!r}: KEY {key!r} must be a dotted name of letters, digits and '_'")
        raw = raw.strip()
        if self.values == "number":
            try:
                value: Any = int(raw) if re.fullmatch(r"[+-]?\d+", raw) else float(raw)
            except ValueError:
                raise typer.BadParameter(f"{text!r}: {raw!r} is not a number") from None
        else:
            try:
                value = json.loads(raw)
            except json.JSONDecodeError:
                value = raw
        if not _finite(value):
            raise typer.BadParameter(f"{text!r}: {raw!r} is not a finite number")
        return key, value


NUMBER_ASSIGNMENT = Assignment("number")
JSON_ASSIGNMENT = Assignment("json")


def assignments(pairs: "Iterable[tuple[str, Any]] | None", flag: str) -> dict[str, Any]:
    """The ``(key, value)`` pairs of a repeatable assignment flag as a dict; a key given twice is refused."""
    out: dict[str, Any] = {}
    for key, value in pairs or []:
        if key in out:
            raise typer.BadParameter(f"{key} is given twice", param_hint=f"'{flag}'")
        out[key] = value
    return out


def finite_float(text: Any) -> float:
    """A finite float (``inf``, ``nan`` and non-numbers refused)."""
    if isinstance(text, float):
        value = text
    else:
        try:
            value = float(str(text).strip())
        except ValueError:
            raise typer.BadParameter(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise typer.BadParameter(f"{text!r} is not a finite number")
    return value


def fraction(text: Any) -> float:
    """A level strictly between 0 and 1 (e.g. 0.9 for a 90 % interval)."""
    value = finite_float(text)
    if not 0.0 < value < 1.0:
        raise typer.BadParameter(f"{text!r} must lie strictly between 0 and 1 (e.g. 0.9)")
    return value


FLOAT = {"parser": finite_float, "metavar": "FLOAT"}
LEVEL = {"parser": fraction, "metavar": "LEVEL"}
NUMBER_KV = {"parser": NUMBER_ASSIGNMENT, "metavar": "KEY=VALUE"}
JSON_KV = {"parser": JSON_ASSIGNMENT, "metavar": "KEY=VALUE"}


@contextmanager
def no_new_empty_dirs(path: "str | Path"):
    """Run the body; if it fails, remove the directories it created on the way to ``path`` that are
    still empty (a command that fails validation leaves no ``--out`` directory behind)."""
    p = Path(path).absolute()
    created = [d for d in [p, *p.parents] if not d.exists()]  # deepest first
    try:
        yield
    except BaseException:
        for d in created:
            try:
                d.rmdir()  # an empty directory only: nothing with content is touched
            except OSError:
                break
        raise
