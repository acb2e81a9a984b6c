"""Palmgren's empirical friction torque (Harris & Kotzalas, Rolling Bearing Analysis, 5th ed.,
vol. 1, ch. 9; Palmgren, Ball and Roller Bearing Engineering, 1959; paper Eqs. 1-3).

In the formula's own units (N mm, r/min, mm^2/s, mm):

    M  = M0 + M1
    M0 = 1e-7 f0 (nu n)^(2/3) d_m^3       if nu n >= 2000
       = 160e-7 f0 d_m^3                  otherwise
    M1 = f1 P1 d_m,  f1 = z (P_s / C0)^y
    P_s = max(0.6 F_r + 0.5 F_a, F_r),  P1 = max(0.9 F_a cot(alpha0) - 0.1 F_r, F_r)

The paper prints cos(alpha) in P1; Harris's form, cot(alpha), is used (physics spec section 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..jit import inline_kernel
from ..params import _Validated, param
from ..vmath import vpow
from .base import FrictionModel, register

CODE = 1
NU_N_THRESHOLD = 2000.0  # [mm^2/s * r/min] boundary of the two M0 branches (Harris)
M0_LOW_SPEED_FACTOR = 160e-7  # [-] coefficient of the low nu*n branch (Harris)
M0_FACTOR = 1e-7  # [-] coefficient of the (nu n)^(2/3) branch (Harris)
NMM_TO_NM = 1e-3


@dataclass(frozen=True)
class PalmgrenCoefficients(_Validated):
    """Palmgren constants for a deep-groove ball bearing, oil lubrication."""

    _prefix = "friction.palmgren."
    f0: float = param(1.5, "-", 0, 100, doc="lubrication factor f0 (paper, ref. [38]: oil)")
    z: float = param(0.0005, "-", 0, 1, doc="f1 = z (P_s/C0)^y, deep-groove ball bearing (Harris)")
    y: float = param(0.55, "-", 0, 5, doc="f1 exponent (Harris)")


@inline_kernel
def components(p, off, f_r, f_a, s4, s5, s4o, s5o, sr, sro):
    """(M0, M1, 0, 0) [N m]; ``p[off:]`` = M0 [N mm], z, y, d_m [mm], C0 [N], cot(alpha0).

    Branch-free (selects, :func:`solver.vmath.vpow`), so that the batched kernel's loop over cases
    calling it vectorises; f1 = 0 at zero load."""
    m0 = p[off]
    zc = p[off + 1]
    yc = p[off + 2]
    dm = p[off + 3]
    c0 = p[off + 4]
    cot_a0 = p[off + 5]
    p_s = max(0.6 * f_r + 0.5 * f_a, f_r)
    f1 = zc * vpow(p_s / c0, yc)
    p1_axial = max(0.9 * f_a * cot_a0 - 0.1 * f_r, f_r)
    p1 = p1_axial if f_a > 0.0 else f_r
    m1 = f1 * p1 * dm
    return m0 * NMM_TO_NM, m1 * NMM_TO_NM, 0.0, 0.0


def load_independent_torque(f0: float, nu_mm2s: float, n_rpm: float, dm_mm: float) -> float:
    """M0 [N mm] for kinematic viscosity [mm^2/s], speed [r/min] and pitch diameter [mm]."""
    nu_n = nu_mm2s * n_rpm
    if nu_n >= NU_N_THRESHOLD:
        return M0_FACTOR * f0 * nu_n ** (2.0 / 3.0) * dm_mm**3
    return M0_LOW_SPEED_FACTOR * f0 * dm_mm**3


def block(coefficients: PalmgrenCoefficients, system, bc, speed_rpm: float) -> np.ndarray:
    if bc.alpha0 <= 0.0:
        raise ParameterError(
            "friction model 'palmgren' needs a free contact angle alpha0 > 0 for P1 = 0.9 F_a cot(alpha0) - "
            "0.1 F_r: bearing.diametral_clearance = 0 gives alpha0 = 0"
        )
    c = coefficients
    dm_mm = system.bearing.pitch_diameter * 1e3  # m -> mm
    nu_mm2s = system.lubricant.kinematic_viscosity * 1e6  # m^2/s -> mm^2/s
    return np.array(
        [
            load_independent_torque(c.f0, nu_mm2s, speed_rpm, dm_mm),
            c.z,
            c.y,
            dm_mm,
            system.bearing.static_load_rating,
            1.0 / math.tan(bc.alpha0),
        ]
    )


def load_independent(blk: np.ndarray) -> float:
    """M0 [N m] (physics-spec-realism section 5.2: Palmgren's M_ind = M0)."""
    return blk[0] * NMM_TO_NM


MODEL = register(
    FrictionModel(
        "palmgren",
        CODE,
        PalmgrenCoefficients,
        block,
        ("load_independent", "load_dependent", "unused2", "unused3"),
        components,
        doc="Palmgren M0 + M1 (Harris)",
        label="Palmgren",
        load_independent=load_independent,
    )
)
