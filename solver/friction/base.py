"""The friction-model plug-in interface and its registry.

A friction model turns the instantaneous loads of one bearing into a friction torque
M_f [N m]. Each model is one module holding

* a frozen ``Coefficients`` dataclass (its empirical constants, each cited),
* a numba function ``components(p, off, f_r, f_a, s4, s5) -> (c0, c1, c2, c3)`` reading its constants
  from ``p[off:]`` and returning its torque components [N m] for radial and axial bearing load
  ``f_r``, ``f_a`` [N] and the ball-load sums ``s4`` = sum Q_j^(4/3), ``s5`` = sum Q_j^(5/3) over the
  balls (scalars, so that the batched dynamics call it per case without per-ball arrays),
* a :class:`FrictionModel` instance registered here by name.

The dynamics call the numba function through :func:`solver.friction.dispatch.friction_components`
by the model's integer code (numba cannot call through a Python registry in the inner loop).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import UnknownNameError


@dataclass(frozen=True)
class FrictionModel:
    """One registered friction model.

    ``block(coefficients, system, bearing_constants, speed_rpm) -> np.ndarray`` packs the model's
    constants, converted to the units its formulas use, and every factor that depends on speed
    and geometry only (constant during a run) into the float64 block the kernel reads.
    ``component_names`` label the four values returned by the kernel.
    """

    name: str
    code: int
    coefficients_type: type
    block: Callable[..., np.ndarray]
    component_names: tuple[str, str, str, str]
    kernel: Callable
    doc: str = ""
    needs_ball_loads: bool = False

    def default_coefficients(self):
        return self.coefficients_type()


_REGISTRY: dict[str, FrictionModel] = {}


def register(model: FrictionModel) -> FrictionModel:
    if model.name in _REGISTRY:
        raise ValueError(f"friction model {model.name!r} is already registered")
    if any(m.code == model.code for m in _REGISTRY.values()):
        raise ValueError(f"friction model code {model.code} is already taken")
    _REGISTRY[model.name] = model
    return model


def get_model(name: str) -> FrictionModel:
    """The registered model called ``name``; an unknown name lists the known ones."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise UnknownNameError(
            f"unknown friction model {name!r}; known: {', '.join(available_models())}") from None


def available_models() -> tuple[str, ...]:
    """Registered model names in code order."""
    return tuple(m.name for m in sorted(_REGISTRY.values(), key=lambda m: m.code))
