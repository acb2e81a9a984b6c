"""SKF four-component friction model (SKF Rolling bearings catalogue, section "Friction",
deep-groove ball bearings; paper Eqs. 4-8, corrected as in the physics spec section 6).

In the catalogue's units (N mm, r/min, mm^2/s, mm, loads in N):

    M = phi_ish phi_rs M_rr + M_sl + M_seal + M_drag
    M_rr = G_rr (nu n)^0.6,  M_sl = G_sl mu_sl
    F_a = 0: G_rr = R1 d_m^1.96 F_r^0.54,  G_sl = S1 d_m^-0.26 F_r^(5/3)
    F_a > 0: alpha_F = 24.6 (F_a/C0)^0.24 [deg]
             G_rr = R1 d_m^1.96 (F_r + R2 F_a / sin alpha_F)^0.54
             G_sl = S1 d_m^-0.145 (F_r^5 + S2 d_m^1.5 F_a^4 / sin alpha_F)^(1/3)
    phi_ish = 1 / (1 + 1.84e-9 (n d_m)^1.28 nu^0.64)
    phi_rs  = 1 / exp(K_rs nu n (d + D) sqrt(K_z / (2 (D - d))))
    M_seal  = K_s1 d_s^beta + K_s2
    M_drag  = 0.4 V_M K_ball d_m^5 n^2,  K_ball = i_rw K_z (d + D) / (D - d) 1e-12

The catalogue's G_sl changes its d_m exponent between the two branches, so the torque jumps as
F_a crosses 0; in the dynamics F_a is never exactly zero and the F_a > 0 branch applies.
The paper's Eq. 8 is the roller-bearing drag form; the ball form above is used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..jit import inline_kernel
from ..params import _Validated, param
from ..vmath import vpow, vsin
from .base import FrictionModel, register

CODE = 2
NMM_TO_NM = 1e-3
ISH_FACTOR = 1.84e-9  # inlet shear heating reduction constant (SKF)
ISH_SPEED_EXP = 1.28
ISH_VISC_EXP = 0.64
ROLLING_EXP = 0.6  # M_rr = G_rr (nu n)^0.6
ROLLING_LOAD_EXP = 0.54  # G_rr = R1 d_m^1.96 (F_r + R2 F_a / sin alpha_F)^0.54 (SKF)
BLEND_FACTOR = 2.6e-8  # phi_bl = 1/exp(2.6e-8 (n nu)^1.4 d_m) (SKF)
BLEND_EXP = 1.4
DRAG_FACTOR = 0.4  # M_drag = 0.4 V_M K_ball d_m^5 n^2 (SKF, ball bearings)
K_BALL_SCALE = 1e-12
ALPHA_F_DEG = 24.6  # alpha_F = 24.6 (F_a/C0)^0.24 deg (SKF, deep-groove ball)
ALPHA_F_EXP = 0.24
MU_MODES = ("constant", "blend")


@dataclass(frozen=True)
class SKFCoefficients(_Validated):
    """SKF constants, deep-groove ball bearings of series 63 (SKF catalogue tables)."""

    _prefix = "friction.skf."
    r1: float = param(3.7e-7, "-", 0, 1, doc="R1, series 63")
    r2: float = param(1.7, "-", 0, 100, doc="R2, series 63")
    s1: float = param(2.84e-3, "-", 0, 1, doc="S1, series 63")
    s2: float = param(92.8, "-", 0, 1e4, doc="S2, series 63")
    k_rs: float = param(3e-8, "-", 0, 1e-3, doc="replenishment/starvation constant, oil bath (SKF)")
    k_z: float = param(3.1, "-", 0, 100, doc="bearing-type geometry constant, deep-groove ball (SKF)")
    mu_mode: str = param(
        "constant",
        "",
        choices=MU_MODES,
        doc="'constant': mu_sl as given (paper); 'blend': phi_bl mu_bl + (1-phi_bl) mu_ehl",
    )
    mu_sl: float = param(0.02, "-", 0, 1, doc="sliding friction coefficient (paper's value)")
    mu_bl: float = param(0.15, "-", 0, 1, doc="boundary-film friction coefficient (SKF)")
    mu_ehl: float = param(0.05, "-", 0, 1, doc="full-film friction coefficient (SKF)")
    v_m: float = param(5e-5, "-", 0, 1, doc="drag loss factor V_M (paper's value)")
    i_rw: float = param(1.0, "-", 0, 10, doc="number of ball rows")
    k_s1: float = param(0.0, "-", 0, 10, doc="seal constant K_s1 (0: open bearing)")
    k_s2: float = param(0.0, "N mm", 0, 1e4, doc="seal constant K_s2 (0: open bearing)")
    seal_beta: float = param(0.0, "-", 0, 5, doc="seal exponent beta")
    seal_diameter: float = param(0.0, "m", 0, 10, doc="seal counterface diameter d_s")


@inline_kernel
def components(p, off, f_r, f_a, s4, s5, s4o, s5o, sr, sro):
    """(rolling, sliding, seal, drag) torques [N m] for loads ``f_r``, ``f_a`` [N].

    ``p[off:]`` (see :func:`block`): R1 d_m^1.96, R2, S1 d_m^-0.26, S1 d_m^-0.145, S2 d_m^1.5, C0 [N],
    phi_ish phi_rs (nu n)^0.6, mu_sl, M_seal [N mm], M_drag [N mm]. Branch-free (both load cases are
    formed and one is selected; powers and sine by :mod:`solver.vmath`), so that the batched
    kernel's loop over cases calling it vectorises. alpha_F stays in the range of
    :func:`~solver.vmath.vsin` (alpha_F <= 90 deg) for F_a <= 223 C0.
    """
    rr_geom = p[off]
    r2 = p[off + 1]
    sl_geom0 = p[off + 2]
    sl_geom1 = p[off + 3]
    s2_geom = p[off + 4]
    c0 = p[off + 5]
    rolling_speed = p[off + 6]
    mu = p[off + 7]
    m_seal = p[off + 8]
    m_drag = p[off + 9]
    axial = f_a > 0.0
    sin_af = vsin(ALPHA_F_DEG * vpow(f_a / c0, ALPHA_F_EXP) * (math.pi / 180.0))
    fa2 = f_a * f_a
    fr2 = f_r * f_r
    rr_load = f_r + r2 * f_a / sin_af if axial else f_r
    g_rr = rr_geom * vpow(rr_load, ROLLING_LOAD_EXP)
    sl_load = fr2 * fr2 * f_r + s2_geom * fa2 * fa2 / sin_af if axial else fr2
    root = vpow(sl_load, 1.0 / 3.0)
    g_sl = sl_geom1 * root if axial else sl_geom0 * f_r * root
    return rolling_speed * g_rr * NMM_TO_NM, g_sl * mu * NMM_TO_NM, m_seal * NMM_TO_NM, m_drag * NMM_TO_NM


def speed_factors(c: SKFCoefficients, nu: float, n: float, dm: float, d: float, dd: float):
    """(phi_ish, phi_rs, mu_sl, M_drag [N mm]) at kinematic viscosity ``nu`` [mm^2/s], speed ``n``
    [r/min], pitch, bore and outside diameters [mm]."""
    phi_ish = 1.0 / (1.0 + ISH_FACTOR * (n * dm) ** ISH_SPEED_EXP * nu**ISH_VISC_EXP)
    phi_rs = 1.0 / math.exp(c.k_rs * nu * n * (d + dd) * math.sqrt(c.k_z / (2.0 * (dd - d))))
    if c.mu_mode == "blend":
        phi_bl = 1.0 / math.exp(BLEND_FACTOR * (n * nu) ** BLEND_EXP * dm)
        mu = phi_bl * c.mu_bl + (1.0 - phi_bl) * c.mu_ehl
    else:
        mu = c.mu_sl
    k_ball = c.i_rw * c.k_z * (d + dd) / (dd - d) * K_BALL_SCALE
    m_drag = DRAG_FACTOR * c.v_m * k_ball * dm**5 * n * n
    return phi_ish, phi_rs, mu, m_drag


def block(coefficients: SKFCoefficients, system, bc, speed_rpm: float) -> np.ndarray:
    c = coefficients
    b = system.bearing
    nu = system.lubricant.kinematic_viscosity * 1e6  # m^2/s -> mm^2/s
    dm, d, dd = b.pitch_diameter * 1e3, b.bore * 1e3, b.outside_diameter * 1e3  # m -> mm
    phi_ish, phi_rs, mu, m_drag = speed_factors(c, nu, speed_rpm, dm, d, dd)
    m_seal = c.k_s1 * (c.seal_diameter * 1e3) ** c.seal_beta + c.k_s2 if (c.k_s1 > 0 or c.k_s2 > 0) else 0.0
    return np.array(
        [
            c.r1 * dm**1.96,
            c.r2,
            c.s1 * dm**-0.26,
            c.s1 * dm**-0.145,
            c.s2 * dm**1.5,
            b.static_load_rating,
            phi_ish * phi_rs * (nu * speed_rpm) ** ROLLING_EXP,
            mu,
            m_seal,
            m_drag,
        ]
    )


def load_independent(blk: np.ndarray) -> float:
    """M_drag + M_seal [N m] (physics-spec-realism section 5.2)."""
    return blk[8] * NMM_TO_NM + blk[9] * NMM_TO_NM


MODEL = register(
    FrictionModel(
        "skf",
        CODE,
        SKFCoefficients,
        block,
        ("rolling", "sliding", "seal", "drag"),
        components,
        doc="SKF four-component model",
        label="SKF",
        load_independent=load_independent,
    )
)
