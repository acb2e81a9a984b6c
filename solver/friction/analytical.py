"""Analytical component friction model (paper Eqs. 9-13, after Liu et al., ref. [15]),
with the dimensionally consistent forms of the physics spec section 6. SI units, per ball j
with load Q_j at both its inner (i) and outer (o) contact; with the ball centrifugal force the inner
terms take Q_ij and the outer terms Q_oj (physics-spec-realism 3.2):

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

Option ``rolling_resistance_ehl`` (physics-spec-realism 4.7; off by default): the hydrodynamic rolling
force of each loaded contact, F_R,c = C_R,c Q_c^e_R (Goksem & Hargreaves 1978, line contact applied
strip-wise; C_R from :func:`solver.ehl.rolling_force_coefficient`, e_R = 0.341733), adds

    M_RH = sum_j (F_R,ij + F_R,oj) d_m / 2          (the moment arm of M_e; reported with it, "hysteresis")

and F_R,ij + F_R,oj to the ball-cage force F_cj (so mu_c omega_b D_b / (2 Omega) times it to M_c). It does not
depend on the film switch ``realism.ehl_film`` (the rolling force exists whether or not the film enters the
contact law). ``realism.rolling_resistance_ehl = 1`` turns it on from the system (parameter sets, datasets).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import ehl
from ..hertz import reduced_modulus
from ..jit import inline_kernel
from ..params import _Validated, param
from .base import FrictionModel, register

CODE = 3
HEATHCOTE_FACTOR = 0.08  # F_s = 0.08 mu_s Q (a/R)^2 (Harris & Kotzalas, differential slip)
DRAG_FORM_FACTOR = math.pi / 32.0  # F_D = (pi/32) C_d rho D_b^2 v^2 (sphere frontal area pi D_b^2/4, 1/8 rho v^2)


@dataclass(frozen=True)
class AnalyticalCoefficients(_Validated):
    """Constants of the analytical model (paper section 2.1.3 and physics spec section 6)."""

    _prefix = "friction.analytical."
    hysteresis: float = param(0.01, "-", 0, 1, doc="elastic hysteresis coefficient a_h (paper)")
    mu_slip: float = param(0.05, "-", 0, 1, doc="ball-race sliding friction coefficient mu_s")
    drag_coefficient: float = param(3.0, "-", 0, 100, doc="ball drag coefficient C_d (paper)")
    oil_fraction: float = param(
        0.1,
        "-",
        0,
        1,
        doc="oil volume fraction X in the cavity, rho_eff = X rho (assumption: X = 1 gives ~1 N m at 3000 r/min)",
    )
    mu_cage: float = param(0.1, "-", 0, 1, doc="ball-cage friction coefficient mu_c")
    rolling_resistance_ehl: int = param(
        0,
        "-",
        0,
        1,
        doc="1: EHL rolling resistance F_R = C_R Q^0.3417 per loaded contact, torque sum (F_R,i + F_R,o) d_m/2 and "
        "F_R,i + F_R,o in the ball-cage force (physics-spec-realism 4.7; Goksem & Hargreaves 1978); 0: off",
    )


@inline_kernel
def components(p, off, f_r, f_a, s4, s5, s4o, s5o, sr, sro):
    """(hysteresis, slip, cage, drag) torques [N m] from the contact-load sums ``s4`` = sum Q_i^(4/3),
    ``s5`` = sum Q_i^(5/3) at the inner and ``s4o``, ``s5o`` at the outer contacts [N^(4/3), N^(5/3)].

    With a = a* Q^(1/3), b = b* Q^(1/3) every per-contact force is a constant times Q^(4/3)
    (hysteresis) or Q^(5/3) (slip), so the sums over the balls need only these four sums.
    ``p[off:]`` (see :func:`block`): hysteresis torque and force factors of both contacts, slip torque
    and force factors of both contacts, cage factor, drag force per ball [N], drag torque [N m], number
    of balls Z, then the outer contact's part of the four factors, then the EHL rolling-resistance
    factors (C_R,i d_m/2, C_R,o d_m/2, C_R,i, C_R,o; 0 with the option off). Written as (both contacts) x
    inner sums + (outer part) x (outer - inner sums), so that with equal loads (no ball centrifugal force)
    the second term is an exact 0 and the torque is bit for bit the single-load form.

    ``sr``, ``sro`` = sum Q^e_R over the loaded inner / outer contacts [N^e_R] (physics-spec-realism 4.7):
    M_RH = C_R,i d_m/2 sr + C_R,o d_m/2 sro joins the hysteresis torque (the same arm d_m/2) and
    C_R,i sr + C_R,o sro the cage force. Only where a sum is nonzero: the callers without the option pass
    the constant 0.0, so that the branch folds away and their code is exactly the one without it.
    """
    d4 = s4o - s4
    d5 = s5o - s5
    m_e = p[off] * s4 + p[off + 8] * d4
    m_s = p[off + 2] * s5 + p[off + 10] * d5
    f_cage = (p[off + 1] * s4 + p[off + 3] * s5 + p[off + 7] * p[off + 5]) + (p[off + 9] * d4 + p[off + 11] * d5)
    m_c = p[off + 4] * f_cage
    if sr != 0.0 or sro != 0.0:  # EHL rolling resistance (physics-spec-realism 4.7)
        m_e = m_e + (p[off + 12] * sr + p[off + 13] * sro)
        m_c = m_c + p[off + 4] * (p[off + 14] * sr + p[off + 15] * sro)
    return m_e, m_s, m_c, p[off + 6]


def ball_drag_force(c: AnalyticalCoefficients, system, bc, speed_rpm: float) -> float:
    """F_D = (pi/32) C_d X rho D_b^2 (d_m omega_c)^2 [N] on one ball."""
    omega_c = 2.0 * math.pi * speed_rpm / 60.0 * bc.cage_ratio()
    v = system.bearing.pitch_diameter * omega_c
    rho_eff = c.oil_fraction * system.lubricant.density
    return DRAG_FORM_FACTOR * c.drag_coefficient * rho_eff * system.bearing.ball_diameter**2 * v * v


def rolling_resistance_on(c: AnalyticalCoefficients, system) -> bool:
    """Whether the EHL rolling resistance is on: the coefficient ``rolling_resistance_ehl`` or the system's
    ``realism.rolling_resistance_ehl`` (the switch a parameter set or a dataset carries)."""
    return bool(c.rolling_resistance_ehl) or bool(getattr(system.realism, "rolling_resistance_ehl", 0))


def rolling_force_coefficients(system, bc, speed_rpm: float) -> tuple[float, float]:
    """(C_R,i, C_R,o) [N / N^e_R] of the EHL rolling force F_R,c = C_R,c Q_c^e_R (physics-spec-realism 4.7,
    :func:`solver.ehl.rolling_force_coefficient`) of the inner and outer contact at ``speed_rpm`` [r/min]: the
    entrainment speed u = Omega d_m (1 - gamma^2)/4, the lubricant's eta0 and alpha, E' = E/(1 - nu^2), the
    contact's R_x and semi-axis a; phi_T = 1 (isothermal). 0 at zero speed."""
    omega = 2.0 * math.pi * speed_rpm / 60.0
    u = ehl.entrainment_speed(omega, system.bearing.pitch_diameter, bc.gamma)
    lub = system.lubricant
    e_red = reduced_modulus(system.material.youngs_modulus, system.material.poisson_ratio)
    args = (u, lub.dynamic_viscosity, lub.pressure_viscosity, e_red)
    return ehl.rolling_force_coefficient(bc.inner, *args), ehl.rolling_force_coefficient(bc.outer, *args)


def block(coefficients: AnalyticalCoefficients, system, bc, speed_rpm: float) -> np.ndarray:
    c = coefficients
    b = system.bearing
    d_b, dm = b.ball_diameter, b.pitch_diameter
    r_ball = d_b / 2.0
    # per ball: F_h = hyst_force Q^(4/3), torque F_h dm/2 (paper Eq. 10)
    hyst_force = 2.0 * c.hysteresis * (bc.inner.b_coef + bc.outer.b_coef) / (3.0 * math.pi * r_ball)
    hyst_force_o = 2.0 * c.hysteresis * bc.outer.b_coef / (3.0 * math.pi * r_ball)  # the outer contact's part
    # per ball: F_s,i + F_s,o = slip_force Q^(5/3); torque F_s,i (dm - D_b)/2 + F_s,o (dm + D_b)/2
    si = HEATHCOTE_FACTOR * c.mu_slip * (bc.inner.a_coef / r_ball) ** 2
    so = HEATHCOTE_FACTOR * c.mu_slip * (bc.outer.a_coef / r_ball) ** 2
    f_drag = ball_drag_force(c, system, bc, speed_rpm)
    # omega_b D_b / (2 Omega) = (d_m / (2 D_b)) (1 - gamma^2) D_b / 2 = d_m (1 - gamma^2) / 4
    cage = dm * (1.0 - bc.gamma**2) / 4.0 * c.mu_cage
    # EHL rolling resistance (spec 4.7): F_R,c = C_R,c Q_c^e_R; torque arm d_m/2, and into the cage force
    c_ri, c_ro = rolling_force_coefficients(system, bc, speed_rpm) if rolling_resistance_on(c, system) else (0.0, 0.0)
    return np.array(
        [
            hyst_force * dm / 2.0,
            hyst_force,
            si * (dm - d_b) / 2.0 + so * (dm + d_b) / 2.0,
            si + so,
            cage,
            f_drag,
            b.n_balls * f_drag * dm / 2.0,
            float(b.n_balls),
            hyst_force_o * dm / 2.0,  # the outer contact's part of [0] .. [3] (its terms take Q_o)
            hyst_force_o,
            so * (dm + d_b) / 2.0,
            so,
            c_ri * dm / 2.0,  # EHL rolling resistance (0 when off): C_R,i d_m/2, C_R,o d_m/2 [N m / N^e_R]
            c_ro * dm / 2.0,
            c_ri,  # C_R,i, C_R,o [N / N^e_R] (cage force)
            c_ro,
        ]
    )


def load_independent(blk: np.ndarray) -> float:
    """M_d + (omega_b D_b / (2 Omega)) mu_c Z F_D [N m]: the ball drag and the drag part of the cage term
    (physics-spec-realism section 5.2)."""
    return blk[6] + blk[4] * (blk[7] * blk[5])


def split_powers(blk: np.ndarray) -> tuple[float, float]:
    """(a4, a5): each ball's hysteresis, slip and their cage terms are a4 Q_j^(4/3) + a5 Q_j^(5/3) [N m]
    (physics-spec-realism section 5.2: under "split" every ball keeps its own terms)."""
    return blk[0] + blk[4] * blk[1], blk[2] + blk[4] * blk[3]


def split_powers_outer(blk: np.ndarray) -> tuple[float, float]:
    """The outer contact's part of :func:`split_powers` [N m / N^(4/3), N m / N^(5/3)] (with the ball
    centrifugal force those terms take Q_o, physics-spec-realism 3.2)."""
    return blk[8] + blk[4] * blk[9], blk[10] + blk[4] * blk[11]


def rolling(blk: np.ndarray) -> tuple[float, float]:
    """(C_R,i, C_R,o) [N / N^e_R] of the EHL rolling force from the block ((0, 0) with the option off or at
    zero speed): the kernel sums Q^e_R over the loaded contacts only where one is nonzero (spec 4.7)."""
    return blk[14], blk[15]


def split_rolling(blk: np.ndarray) -> tuple[float, float]:
    """(a_R,i, a_R,o) [N m / N^e_R]: each ball's EHL rolling terms (F_R,ij + F_R,oj) d_m/2 +
    (omega_b D_b / (2 Omega)) mu_c (F_R,ij + F_R,oj) = a_R,i Q_ij^e_R + a_R,o Q_oj^e_R under "split" sharing
    (physics-spec-realism 5.2, the terms of 4.7)."""
    return blk[12] + blk[4] * blk[14], blk[13] + blk[4] * blk[15]


MODEL = register(
    FrictionModel(
        "analytical",
        CODE,
        AnalyticalCoefficients,
        block,
        ("hysteresis", "slip", "cage", "drag"),
        components,
        doc="analytical component model (hysteresis, slip, cage, drag)",
        needs_ball_loads=True,
        load_independent=load_independent,
        split_powers=split_powers,
        split_powers_outer=split_powers_outer,
        rolling=rolling,
        split_rolling=split_rolling,
    )
)
