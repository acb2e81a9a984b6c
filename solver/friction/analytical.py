"""Analytical component friction model (paper Eqs. 9-13, after Liu et al., ref. [15]),
with the dimensionally consistent forms of the physics spec section 6. SI units, per ball j
with load Q_j at both its inner (i) and outer (o) contact (no ball centrifugal force):

    M   = M_e + M_s + M_c + M_d
    M_e = sum_j (2 a_h Q_j b_ij / (3 pi R) + 2 a_h Q_j b_oj / (3 pi R)) d_m / 2
          elastic hysteresis; R = D_b/2, b the semi-axis along the rolling direction (paper Eq. 10)
    M_s = sum_j (F_s,ij (d_m - D_b)/2 + F_s,oj (d_m + D_b)/2),  F_s = 0.08 mu_s Q (a/R)^2
          Heathcote differential slip, a the semi-axis across the rolling direction
          (Harris & Kotzalas; replaces the inconsistent Eq. 11)
    M_d = Z F_D d_m / 2,  F_D = (pi/32) C_d rho_eff D_b^2 (d_m omega_c)^2,  rho_eff = X rho
          viscous drag on the balls (Harris & Kotzalas; replaces the roller form of Eq. 13)
    M_c = omega_b D_b sum_j mu_c F_cj / (2 Omega),  omega_b / Omega = (d_m / (2 D_b)) (1 - gamma^2)
          ball-cage friction (paper Eq. 12); F_cj = F_D + hysteresis and slip forces of ball j
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ..jit import kernel

from ..params import param, _Validated
from .base import FrictionModel, register

CODE = 3
HEATHCOTE_FACTOR = 0.08   # F_s = 0.08 mu_s Q (a/R)^2 (Harris & Kotzalas, differential slip)
DRAG_FORM_FACTOR = math.pi / 32.0   # F_D = (pi/32) C_d rho D_b^2 v^2 (sphere frontal area pi D_b^2/4, 1/8 rho v^2)


@dataclass(frozen=True)
class AnalyticalCoefficients(_Validated):
    """Constants of the analytical model (paper section 2.1.3 and physics spec section 6)."""

    _prefix = "friction.analytical."
    hysteresis: float = param(0.01, "-", 0, 1, doc="elastic hysteresis coefficient a_h (paper)")
    mu_slip: float = param(0.05, "-", 0, 1, doc="ball-race sliding friction coefficient mu_s")
    drag_coefficient: float = param(3.0, "-", 0, 100, doc="ball drag coefficient C_d (paper)")
    oil_fraction: float = param(0.1, "-", 0, 1, doc="oil volume fraction X in the cavity, rho_eff = X rho "
                                                    "(assumption: X = 1 gives ~1 N m at 3000 r/min)")
    mu_cage: float = param(0.1, "-", 0, 1, doc="ball-cage friction coefficient mu_c")


@kernel
def components(p, off, f_r, f_a, q):
    """(hysteresis, slip, cage, drag) torques [N m]; ball loads ``q`` (Z,) [N]; constants in ``p[off:]``
    (see :func:`block`): a_h, mu_s, mu_c, D_b, d_m [m], gamma, semi-axis coefficients, F_D [N]."""
    a_h = p[off]
    mu_s = p[off + 1]
    mu_c = p[off + 2]
    d_b = p[off + 3]
    dm = p[off + 4]
    gamma = p[off + 5]
    ac_i = p[off + 6]
    bc_i = p[off + 7]
    ac_o = p[off + 8]
    bc_o = p[off + 9]
    f_drag = p[off + 10]
    r_ball = 0.5 * d_b
    z = q.shape[0]
    m_e = 0.0
    m_s = 0.0
    f_cage = 0.0
    hyst_factor = 2.0 * a_h / (3.0 * math.pi * r_ball)
    for j in range(z):
        qj = q[j]
        if qj > 0.0:
            q13 = np.cbrt(qj)
            f_h = hyst_factor * qj * (bc_i + bc_o) * q13
            ai = ac_i * q13 / r_ball
            ao = ac_o * q13 / r_ball
            fs_i = HEATHCOTE_FACTOR * mu_s * qj * ai * ai
            fs_o = HEATHCOTE_FACTOR * mu_s * qj * ao * ao
            m_e += f_h * 0.5 * dm
            m_s += fs_i * 0.5 * (dm - d_b) + fs_o * 0.5 * (dm + d_b)
            f_cage += f_h + fs_i + fs_o
    f_cage += z * f_drag
    m_d = z * f_drag * 0.5 * dm
    # omega_b D_b / (2 Omega) = (d_m / (2 D_b)) (1 - gamma^2) D_b / 2 = d_m (1 - gamma^2) / 4
    m_c = dm * (1.0 - gamma * gamma) * 0.25 * mu_c * f_cage
    return m_e, m_s, m_c, m_d


def ball_drag_force(c: AnalyticalCoefficients, system, bc, speed_rpm: float) -> float:
    """F_D = (pi/32) C_d X rho D_b^2 (d_m omega_c)^2 [N] on one ball."""
    omega_c = 2.0 * math.pi * speed_rpm / 60.0 * bc.cage_ratio()
    v = system.bearing.pitch_diameter * omega_c
    rho_eff = c.oil_fraction * system.lubricant.density
    return DRAG_FORM_FACTOR * c.drag_coefficient * rho_eff * system.bearing.ball_diameter ** 2 * v * v


def block(coefficients: AnalyticalCoefficients, system, bc, speed_rpm: float) -> np.ndarray:
    c = coefficients
    b = system.bearing
    return np.array([c.hysteresis, c.mu_slip, c.mu_cage, b.ball_diameter, b.pitch_diameter, bc.gamma,
                     bc.inner.a_coef, bc.inner.b_coef, bc.outer.a_coef, bc.outer.b_coef,
                     ball_drag_force(c, system, bc, speed_rpm)])


MODEL = register(FrictionModel("analytical", CODE, AnalyticalCoefficients, block,
                               ("hysteresis", "slip", "cage", "drag"), components,
                               doc="analytical component model (hysteresis, slip, cage, drag)",
                               needs_ball_loads=True))
