"""No bearing friction: the reference case of the paper ("without friction")."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..jit import inline_kernel
from .base import FrictionModel, register

CODE = 0


@dataclass(frozen=True)
class NoFrictionCoefficients:
    """The model has no constants."""


@inline_kernel
def components(p, off, f_r, f_a, s4, s5, s4o, s5o, sr, sro):
    return 0.0, 0.0, 0.0, 0.0


def block(coefficients, system, bc, speed_rpm: float) -> np.ndarray:
    return np.zeros(0)


MODEL = register(
    FrictionModel(
        "none",
        CODE,
        NoFrictionCoefficients,
        block,
        ("zero", "unused1", "unused2", "unused3"),
        components,
        doc="no friction",
        label="no friction",
    )
)
