"""Surrogate architectures by name: ``make_model("mlp", hidden=(64, 64))``."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

_REGISTRY: dict[str, type] = {}


def register(name: str) -> Callable[[type], type]:
    """Class decorator: make an architecture available under ``name``."""

    def deco(cls: type) -> type:
        if name in _REGISTRY and _REGISTRY[name] is not cls:
            raise ValueError(f"architecture {name!r} is already registered ({_REGISTRY[name].__name__})")
        cls.architecture = name
        _REGISTRY[name] = cls
        return cls

    return deco


def available_architectures() -> tuple[str, ...]:
    """Names of the registered architectures."""
    _load_builtin()
    return tuple(_REGISTRY)


def get_architecture(name: str) -> type:
    """The class registered as ``name``; KeyError listing the known names otherwise."""
    _load_builtin()
    try:
        return _REGISTRY[name]
    except KeyError:
        raise KeyError(f"unknown surrogate architecture {name!r}; known: {list(_REGISTRY)}") from None


def make_model(name: str, **params: Any):
    """A new, unfitted model of architecture ``name``; an unknown parameter names the valid ones."""
    cls = get_architecture(name)
    valid = cls._get_param_names()
    unknown = sorted(set(params) - set(valid))
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} for the {name!r} model; valid: {valid}")
    return cls(**params)


def _load_builtin() -> None:
    from . import distilled, ensemble, gp, hgb, mlp  # noqa: F401 - registration side effect
