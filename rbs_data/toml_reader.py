"""The common part of the validators of parsed TOML/YAML tables (sweep files in
``rbs_data.sweep_reader``, pipeline configs in ``pipelines.config_reader``): every error names the
source, the field, the value and the rule. The number, integer, boolean and name checks live here
once, so both file formats word their errors alike."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from .paths import name_problem


class TableReader:
    """Base of a validator reading one parsed file. ``error``: the ``ValueError`` subclass raised;
    ``allowed_word``: the word before the list of a table's keys in an unknown-key message."""

    error: type[ValueError] = ValueError
    allowed_word = "known"

    def __init__(self, source: str):
        self.source = source

    def fail(self, where: str, msg: str) -> ValueError:
        return self.error(f"{self.source}: {where} {msg}")

    def table(self, value: Any, where: str, allowed: tuple[str, ...]) -> Mapping[str, Any]:
        """``value`` itself when it is a table holding only keys in ``allowed`` (``where`` "": the top level)."""
        if not isinstance(value, Mapping):
            raise self.fail(where, f"= {value!r} must be a table")
        unknown = [k for k in value if k not in allowed]
        if unknown:
            prefix = f"{where}." if where else ""
            raise self.fail(f"{prefix}{unknown[0]}", f"is not a known key; {self.allowed_word}: {', '.join(allowed)}")
        return value

    def string(self, value: Any, where: str) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(where, f"= {value!r} must be a non-empty string")
        return value

    def name(self, value: Any, where: str) -> str:
        """A non-empty string that is safe as one path component (it names a directory)."""
        value = self.string(value, where)
        problem = name_problem(value)
        if problem:
            raise self.fail(where, f"= {value!r} {problem}")
        return value

    def integer(self, value: Any, where: str, lo: int, hi: int | None = None, optional: bool = False) -> int | None:
        """An integer (not a bool) in [lo, hi] (``hi`` None: no upper bound); None passes when ``optional``."""
        if value is None and optional:
            return None
        if isinstance(value, bool) or not isinstance(value, int) or value < lo or (hi is not None and value > hi):
            rng = f"in [{lo}, {hi}]" if hi is not None else f">= {lo}"
            raise self.fail(where, f"= {value!r} must be an integer {rng}")
        return value

    def number(
        self,
        value: Any,
        where: str,
        lo: float = -math.inf,
        hi: float = math.inf,
        open_lo: bool = False,
        open_hi: bool = False,
    ) -> float:
        """A finite number (int or float, not a bool) in the interval from ``lo`` to ``hi`` (each end
        open or closed); returned as float. Without bounds the rule reads "a finite number"."""
        ok = not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
        if ok:
            ok = (value > lo if open_lo else value >= lo) and (value < hi if open_hi else value <= hi)
        if not ok:
            if lo == -math.inf and hi == math.inf:
                raise self.fail(where, f"= {value!r} must be a finite number")
            rng = f"{'(' if open_lo else '['}{lo:g}, {hi:g}{')' if open_hi else ']'}"
            raise self.fail(where, f"= {value!r} must be a number in {rng}")
        return float(value)

    def boolean(self, value: Any, where: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(where, f"= {value!r} must be true or false")
        return value
