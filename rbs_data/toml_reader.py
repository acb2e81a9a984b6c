"""The common part of the validators of parsed TOML/YAML tables (sweep files here, pipeline configs
in ``pipelines.config``): every error names the source, the field, the value and the rule."""

from __future__ import annotations

from typing import Any, Mapping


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
