"""Surrogate architectures behind one interface (:class:`~surrogates.models.base.Surrogate`), by name."""

from .base import NotFittedError, Surrogate
from .registry import available_architectures, get_architecture, make_model, register
from .mlp import MLPSurrogate
from .ensemble import EnsembleSurrogate
from .gp import GPSurrogate
from .hgb import HGBSurrogate

__all__ = ["NotFittedError", "Surrogate", "available_architectures", "get_architecture", "make_model", "register",
           "MLPSurrogate", "EnsembleSurrogate", "GPSurrogate", "HGBSurrogate"]
