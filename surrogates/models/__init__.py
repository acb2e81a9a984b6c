"""Surrogate architectures behind one interface (:class:`~surrogates.models.base.Surrogate`), by name."""

from .base import NotFittedError, Surrogate
from .ensemble import EnsembleSurrogate
from .gp import GPSurrogate
from .hgb import HGBSurrogate
from .mlp import MLPSurrogate
from .registry import available_architectures, get_architecture, make_model, register

__all__ = [
    "NotFittedError",
    "Surrogate",
    "available_architectures",
    "get_architecture",
    "make_model",
    "register",
    "MLPSurrogate",
    "EnsembleSurrogate",
    "GPSurrogate",
    "HGBSurrogate",
]
