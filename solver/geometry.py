"""Bearing kinematics shared by the quasi-static solver and the dynamics.

:class:`BearingConstants` holds the derived geometry (free contact angle, curvature-centre
radius, Hertz constants, characteristic frequency ratios). The numba function :func:`ball_load` is
the only place where a ring displacement becomes a ball load (the contact law; :func:`ball_load_film` with
the EHL film of physics-spec-realism section 4); :func:`ball_contacts`
sums it over the balls of one bearing into the ring's resultant force and moment for the
quasi-static solver, and the batched dynamics (:mod:`solver.dynamics`) call it per ball and case, so
the paths cannot disagree (physics spec, section 3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .ehl import film_approach
from .hertz import ContactConstants, combined_stiffness, contact_constants, reduced_modulus
from .jit import inline_kernel
from .params import BearingGeometry, Material


@dataclass(frozen=True)
class BearingConstants:
    """Derived constants of a deep-groove ball bearing (SI units).

    Attributes
    ----------
    a0 : float            A0 = r_i + r_o - D_b, unloaded curvature-centre distance [m]
    alpha0 : float        free contact angle acos(1 - P_d / (2 A0)) [rad]
    gamma : float         D_b cos(alpha0) / d_m [-]
    r_inner_centre : float R_i = d_m/2 + (r_i - D_b/2) cos(alpha0), inner groove curvature-centre radius [m]
    r_contact : float     r_c = (d_m - D_b cos(alpha0)) / 2, inner-race contact radius [m]
    inner, outer : ContactConstants  Hertz constants of the inner and outer contact
    stiffness : float     K_b, series ball stiffness [N/m^1.5]
    """

    n_balls: int
    a0: float
    alpha0: float
    gamma: float
    r_inner_centre: float
    r_contact: float
    inner: ContactConstants
    outer: ContactConstants
    stiffness: float

    @property
    def radial_gap(self) -> float:
        """Radial play of one ball at zero displacement, A0 (1 - cos alpha0) = P_d / 2 [m]."""
        return self.a0 * (1.0 - math.cos(self.alpha0))

    def cage_ratio(self) -> float:
        """omega_cage / Omega = (1 - gamma) / 2 (outer ring fixed)."""
        return 0.5 * (1.0 - self.gamma)

    def characteristic_frequencies(self, speed_rpm: float) -> dict[str, float]:
        """Shaft, cage, BPFO, BPFI and ball-spin frequencies [Hz] at ``speed_rpm`` [r/min]."""
        f_s = speed_rpm / 60.0
        f_c = f_s * self.cage_ratio()
        return {
            "f_shaft": f_s,
            "f_cage": f_c,
            "f_bpfo": self.n_balls * f_c,
            "f_bpfi": self.n_balls * (f_s - f_c),
            "f_ball_spin": f_s * (1.0 - self.gamma**2) / (2.0 * self.gamma) * math.cos(self.alpha0)
            if self.gamma > 0
            else 0.0,
        }


def bearing_constants(bearing: BearingGeometry, material: Material) -> BearingConstants:
    """Derive :class:`BearingConstants` from geometry and material (physics spec, section 3)."""
    d_b, d_m = bearing.ball_diameter, bearing.pitch_diameter
    a0 = bearing.inner_groove_radius + bearing.outer_groove_radius - d_b
    alpha0 = math.acos(1.0 - bearing.diametral_clearance / (2.0 * a0))
    gamma = d_b * math.cos(alpha0) / d_m
    r_i = d_m / 2.0 + (bearing.inner_groove_radius - d_b / 2.0) * math.cos(alpha0)
    r_c = (d_m - d_b * math.cos(alpha0)) / 2.0
    e_red = reduced_modulus(material.youngs_modulus, material.poisson_ratio)
    inner = contact_constants(
        d_b * (1.0 - gamma) / 2.0, bearing.inner_groove_radius * d_b / (2.0 * bearing.inner_groove_radius - d_b), e_red
    )
    outer = contact_constants(
        d_b * (1.0 + gamma) / 2.0, bearing.outer_groove_radius * d_b / (2.0 * bearing.outer_groove_radius - d_b), e_red
    )
    k_b = combined_stiffness(inner.stiffness, outer.stiffness)
    return BearingConstants(bearing.n_balls, a0, alpha0, gamma, r_i, r_c, inner, outer, k_b)


def ball_angles(n_balls: int, theta0: float = 0.0) -> np.ndarray:
    """Angular positions theta_j = theta0 + 2 pi j / Z of the balls at cage angle 0 [rad], shape (Z,)."""
    return theta0 + 2.0 * np.pi * np.arange(n_balls) / n_balls


@inline_kernel
def ball_load(c, s, ux, uy, uz, thx, thy, s_r0, a0, r_i, stiffness, k13):
    """The contact law of one ball: the only place where a ring displacement becomes a ball load.

    Ball at angle t (``c`` = cos t, ``s`` = sin t); inner-ring displacement ``ux, uy, uz`` [m] and tilts
    ``thx, thy`` [rad] relative to the outer ring; ``s_r0`` = A0 cos(alpha0), ``a0`` = A0, ``r_i`` = R_i
    [m]; ``stiffness`` K_b [N/m^1.5] and ``k13`` its cube root. Branch-free (``max``/``sqrt`` only) so
    that a loop over balls or over cases that calls it vectorises.

    Returns (Q [N], Q^(1/3) [N^(1/3)], cos a, sin a of the contact angle, approach delta [m]).
    """
    s_r = s_r0 + ux * c + uy * s
    s_a = uz + r_i * (thx * s - thy * c)
    dist = math.sqrt(s_r * s_r + s_a * s_a)
    inv = 1.0 / dist
    delta = max(dist - a0, 0.0)
    root = math.sqrt(delta)
    return stiffness * delta * root, k13 * root, s_r * inv, s_a * inv, delta


@inline_kernel
def ball_load_offset(c, s, ux, uy, uz, thx, thy, s_r0, a0, r_i, stiffness, k13, extra):
    """:func:`ball_load` with ``extra`` [m] added to the approach (waviness and ball-diameter terms,
    physics-spec-realism section 2.2): delta = A - A0 + extra, contact angle unchanged."""
    s_r = s_r0 + ux * c + uy * s
    s_a = uz + r_i * (thx * s - thy * c)
    dist = math.sqrt(s_r * s_r + s_a * s_a)
    inv = 1.0 / dist
    delta = max(dist - a0 + extra, 0.0)
    root = math.sqrt(delta)
    return stiffness * delta * root, k13 * root, s_r * inv, s_a * inv, delta


@inline_kernel
def ball_load_film(c, s, ux, uy, uz, thx, thy, s_r0, a0, r_i, stiffness, k13, extra, h_f, x_f):
    """:func:`ball_load_offset` with the EHL film of the series ball (physics-spec-realism section 4.3):
    (Q/K_b)^(2/3) = A - A0 + extra + h_c,i(Q) + h_c,o(Q), the film frozen below the load floor; ``h_f`` =
    h_c,i(Q_f) + h_c,o(Q_f) [m], ``x_f`` = (Q_f/K_b)^(2/3) [m] > 0 (:func:`solver.ehl.film_approach`).
    Contact angle unchanged. With ``h_f = 0`` the dry law of :func:`ball_load_offset` exactly.

    Returns (Q [N], Q^(1/3), cos a, sin a, Hertzian approach x = (Q/K_b)^(2/3) [m] (0: unloaded),
    film h_c,i + h_c,o at that load [m])."""
    s_r = s_r0 + ux * c + uy * s
    s_a = uz + r_i * (thx * s - thy * c)
    dist = math.sqrt(s_r * s_r + s_a * s_a)
    inv = 1.0 / dist
    x, h, soft = film_approach(dist - a0 + extra, h_f, x_f)
    root = math.sqrt(x)
    return stiffness * x * root, k13 * root, s_r * inv, s_a * inv, x, h


@inline_kernel
def ball_contacts(ux, uy, uz, thx, thy, axial_pos, cos_t, sin_t, stiffness, k13, s_r0, a0, r_i, q, q13, cos_a, sin_a):
    """:func:`ring_contacts` of the dry contact law (no film)."""
    return ring_contacts(
        ux, uy, uz, thx, thy, axial_pos, cos_t, sin_t, stiffness, k13, s_r0, a0, r_i, q, q13, cos_a, sin_a, 0.0, 0.0
    )


@inline_kernel
def ring_contacts(
    ux, uy, uz, thx, thy, axial_pos, cos_t, sin_t, stiffness, k13, s_r0, a0, r_i, q, q13, cos_a, sin_a, h_f, x_f
):
    """Ball loads of one bearing and their resultant on the inner ring, in one pass over the balls.

    Inputs: inner-ring displacement ``ux, uy, uz`` [m] and tilts ``thx, thy`` [rad] relative to the
    outer ring; ``axial_pos`` [m], the axial position of the bearing about which moments are taken
    (0 for a bearing on its own); ``cos_t, sin_t`` (Z,) the ball angles; ``stiffness`` K_b
    [N/m^1.5] and ``k13`` its cube root; ``s_r0`` = A0 cos(alpha0), ``a0`` = A0, ``r_i`` = R_i [m].

    Writes (Z,) arrays: ``q`` ball loads [N], ``q13`` = q^(1/3) [N^(1/3)], ``cos_a``, ``sin_a`` of the
    contact angles. Ball j pushes the ring with f_j = -Q_j (cos a cos t, cos a sin t, sin a) at
    r_j = (R_i cos t, R_i sin t, axial_pos). The contact law is :func:`ball_load` (``x_f = 0``: dry) or,
    with the EHL film (``x_f`` > 0, ``h_f`` [m]: the series-ball floor of :mod:`solver.ehl`),
    :func:`ball_load_film`, the same functions the batched dynamics (:mod:`solver.dynamics`) call.

    Returns (F_x, F_y, F_z [N], M_x, M_y [N m], sum q [N], max q [N], unloaded count,
    sum q cos t, sum q sin t [N]).
    """
    fx = 0.0
    fy = 0.0
    fz = 0.0
    mx = 0.0
    my = 0.0
    total = 0.0
    q_max = 0.0
    unloaded = 0
    sqc = 0.0
    sqs = 0.0
    for j in range(cos_t.shape[0]):
        c = cos_t[j]
        s = sin_t[j]
        if x_f > 0.0:
            load, root13, ca, sa, delta, h = ball_load_film(
                c, s, ux, uy, uz, thx, thy, s_r0, a0, r_i, stiffness, k13, 0.0, h_f, x_f
            )
        else:
            load, root13, ca, sa, delta = ball_load(c, s, ux, uy, uz, thx, thy, s_r0, a0, r_i, stiffness, k13)
        cos_a[j] = ca
        sin_a[j] = sa
        q[j] = load
        q13[j] = root13
        total += load
        q_max = max(q_max, load)
        unloaded += delta <= 0.0
        fr = load * ca
        fzj = -load * sa
        fx -= fr * c
        fy -= fr * s
        fz += fzj
        mx += r_i * s * fzj + axial_pos * fr * s
        my -= axial_pos * fr * c + r_i * c * fzj
        sqc += load * c
        sqs += load * s
    return fx, fy, fz, mx, my, total, q_max, unloaded, sqc, sqs
