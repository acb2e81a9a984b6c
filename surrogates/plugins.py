"""A registry of plug-in classes by their ``name`` (one per plug-in point: derived features,
calibration groupings): register once, look up by name, an unknown name lists the known ones."""

from __future__ import annotations

from typing import Generic, TypeVar

T = TypeVar("T", bound=type)


class Registry(dict, Generic[T]):
    """{name: plug-in class}; ``what`` names the plug-in point in error messages."""

    def __init__(self, what: str):
        super().__init__()
        self.what = what

    def add(self, cls: T) -> T:
        """Class decorator: register ``cls`` under ``cls.name`` (another class of that name is an error)."""
        if cls.name in self and self[cls.name] is not cls:
            raise ValueError(f"{self.what} {cls.name!r} is already registered")
        self[cls.name] = cls
        return cls

    def lookup(self, name: str) -> T:
        """The class registered as ``name``; ValueError listing the known ones otherwise."""
        try:
            return self[name]
        except (KeyError, TypeError):
            raise ValueError(f"unknown {self.what} {name!r}; known: {list(self)}") from None
