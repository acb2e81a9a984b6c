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

import functools
import math
from dataclasses import dataclass

import numpy as np

from .ehl import FILM_X_EXPONENT, film_approach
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


@functools.lru_cache(maxsize=256)
def bearing_constants(bearing: BearingGeometry, material: Material) -> BearingConstants:
    """Derive :class:`BearingConstants` from geometry and material (physics spec, section 3). Cached (frozen
    inputs, frozen result): every case of a sweep over operating points has the same bearing, and the two
    Hertz ellipticity root-finds cost 0.1 ms a case, half of a case's packing."""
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
    # int: the cache is keyed on equality, and a bearing given n_balls = 8.0 equals one given 8
    return BearingConstants(int(bearing.n_balls), a0, alpha0, gamma, r_i, r_c, inner, outer, k_b)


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


# --- ball centrifugal force and the per-ball two-contact equilibrium (physics-spec-realism section 3) ---
#
# Newton step counts of the per-ball solve: the most moves it makes; a lane whose force residual is already
# below the tolerance keeps its X, and the iteration ends at the first step that moves no X (the kernel
# tests that once per step over all the lanes of a block, outside the vectorised loop over the cases, and a
# lane that stopped recomputes the same numbers, so its result does not depend on its neighbours). Chosen
# by measurement (tests/test_ball_centrifugal.py::test_newton_counts_reach_the_tolerance and
# pipelines/benchmarks/batch_bench.py --ball-centrifugal): from the cold start of
# :func:`ball_cold_start` the residual falls below 1e-10 N within 17 steps over random ring positions
# (ball loads 0 .. 2 kN, F_c 0 .. 50 N); from the previous solution of the same ball in an RK4 run
# (warm start) within 3 steps along a ball's path through the load zone. But in RK stages 2-4 a ball crossing
# the edge of the load zone under a radial load needs more: with 4 warm moves (solver 1.7.3 and before) such
# balls were left unconverged at 1000 r/min and 300 N radial, and a run's RMS was 3e-3 off (dry and film;
# tests/test_ball_film.py::test_each_rk_step_equals_one_taken_with_cold_started_balls). 8 converge them (the
# same numbers as 40); the iteration ends when no ball moves, so converged balls cost no more.
BALL_NEWTON_COLD = 24  # Newton moves from the cold start at most [-]
BALL_NEWTON_WARM = 8  # Newton moves from the warm start (the ball's previous solution) at most [-]


@dataclass(frozen=True)
class BallEquilibriumConstants:
    """Constants of the per-ball equilibrium of one bearing at one speed (physics-spec-realism 3.2).

    ``force`` F_c = m_b d_m omega_c^2 / 2 [N]; ``k_inner``, ``k_outer`` K_i, K_o [N/m^1.5];
    ``rho_inner``, ``rho_outer`` rho_i = r_i - D_b/2, rho_o = r_o - D_b/2 [m]; ``outer_share``
    K_i^(2/3) / (K_i^(2/3) + K_o^(2/3)), the outer contact's share of the series approach [-];
    ``outer_rise`` (F_c / K_o)^(2/3) [m], the outer approach under F_c alone; ``ratio`` (K_o/K_i)^(2/3)
    [-] (the step limit of :func:`ball_newton_step`); ``tol`` [N].
    """

    force: float
    k_inner: float
    k_outer: float
    rho_inner: float
    rho_outer: float
    outer_share: float
    outer_rise: float
    ratio: float
    tol: float
    h_floor_inner: float = 0.0
    x_floor_inner: float = 0.0
    h_floor_outer: float = 0.0
    x_floor_outer: float = 0.0

    @property
    def film(self) -> bool:
        """Whether the per-contact EHL film is in the equilibrium (physics-spec-realism 4.3 "with section 3")."""
        return self.x_floor_inner > 0.0

    def as_tuple(self) -> tuple:
        """(F_c, K_i, K_o, rho_i, rho_o, share, rise, ratio, tol): the form :func:`ball_contacts_centrifugal` takes."""
        return (
            self.force,
            self.k_inner,
            self.k_outer,
            self.rho_inner,
            self.rho_outer,
            self.outer_share,
            self.outer_rise,
            self.ratio,
            self.tol,
        )

    def film_tuple(self) -> tuple:
        """(h_f,i, x_f,i, h_f,o, x_f,o) [m]: the per-contact film floors (:func:`solver.ehl.film_floor`), the
        form :func:`ball_contacts_centrifugal_film` takes; zeros without the film."""
        return (self.h_floor_inner, self.x_floor_inner, self.h_floor_outer, self.x_floor_outer)


def ball_mass(bearing: BearingGeometry, density: float) -> float:
    """m_b = rho_b pi D_b^3 / 6 [kg] for ball density ``density`` [kg/m^3]."""
    return density * math.pi * bearing.ball_diameter**3 / 6.0


def centrifugal_force(bearing: BearingGeometry, bc: BearingConstants, density: float, speed_rpm: float) -> float:
    """F_c = m_b d_m omega_c^2 / 2 [N] of one ball orbiting with the cage at ``speed_rpm`` [r/min]
    (omega_c kinematic, from alpha0; physics-spec-realism 3.1)."""
    omega_c = 2.0 * math.pi * speed_rpm / 60.0 * bc.cage_ratio()
    return 0.5 * ball_mass(bearing, density) * bearing.pitch_diameter * omega_c * omega_c


def ball_equilibrium_constants(system, bc: BearingConstants, speed_rpm: float) -> BallEquilibriumConstants:
    """:class:`BallEquilibriumConstants` of ``system``'s bearing at ``speed_rpm`` [r/min] (F_c from
    ``system.realism.ball_density``, whether or not the switch is on).

    With ``system.realism.ehl_film`` on, also the per-contact film floors (h_f,c = h_c,c(Q_f), x_f,c =
    (Q_f/K_c)^(2/3); the kernel's header slots ``P_EHL_HFI`` .. ``P_EHL_XFO``, physics-spec-realism 4.3 "with
    section 3"), and ``outer_rise`` is then the film law's: the outer approach under F_c alone is
    Delta_o(F_c) = (F_c/K_o)^(2/3) - h_c,o(F_c), and ``outer_rise`` = Delta_o(F_c) + h_f,o (the offset
    :func:`ball_start` adds to the outer-contact approach measured from its lift-off at -h_f,o)."""
    b = system.bearing
    fc = centrifugal_force(b, bc, system.realism.ball_density, speed_rpm)
    ki, ko = bc.inner.stiffness, bc.outer.stiffness
    wi, wo = ki ** (2.0 / 3.0), ko ** (2.0 / 3.0)
    rise = (fc / ko) ** (2.0 / 3.0)
    film = (0.0, 0.0, 0.0, 0.0)
    if system.realism.ehl_film:
        from .layout import P_EHL_HFI, P_EHL_HFO, P_EHL_XFI, P_EHL_XFO, film_slots

        slots = film_slots(system, bc, 2.0 * math.pi * speed_rpm / 60.0)
        film = (slots[P_EHL_HFI], slots[P_EHL_XFI], slots[P_EHL_HFO], slots[P_EHL_XFO])
        h_fo, x_fo = film[2], film[3]
        rise += h_fo - h_fo * (max(rise, x_fo) / x_fo) ** -FILM_X_EXPONENT  # + h_f,o - h_c,o(F_c)
    return BallEquilibriumConstants(
        fc,
        ki,
        ko,
        b.inner_groove_radius - 0.5 * b.ball_diameter,
        b.outer_groove_radius - 0.5 * b.ball_diameter,
        wi / (wi + wo),
        rise,
        wo / wi,
        system.realism.ball_newton_tol,
        *film,
    )


@inline_kernel
def ball_start(s_r, s_a, w_i, w_o, rho_i, rho_o, share, rise, x_r, x_a, warm):
    """Starting point X = (X_r, X_a) [m] of the per-ball Newton, from the outer-groove centre.

    ``s_r, s_a`` [m] the inner-groove centre; ``w_i``, ``w_o`` [m] profile terms added to the inner and
    outer approach (waviness, half the ball-diameter deviation); ``x_r, x_a`` [m] the ball's previous
    solution, used when ``warm`` and its outer contact is closed. Where the inner contact is open at
    X_open = (rho_o - w_o + (F_c/K_o)^(2/3), 0), X_open is the exact solution (spec 3.2: Q_o = F_c,
    alpha_o = 0, Q_i = 0) and is taken whatever the previous solution (a ball leaving the load zone
    would otherwise approach the kink of Q_i = K_i delta_i^1.5 only linearly). Otherwise the cold start
    is the ball on the line of centres with the series approach shared as in the two-spring series
    (exact for F_c = 0), the outer approach raised by (F_c/K_o)^(2/3). Branch-free."""
    xr_open = rho_o - w_o + rise
    di_open = math.sqrt((s_r - xr_open) * (s_r - xr_open) + s_a * s_a) - rho_i + w_i
    dist = math.sqrt(s_r * s_r + s_a * s_a)
    series = dist - rho_i - rho_o + w_i + w_o
    length = rho_o - w_o + max(series, 0.0) * share + rise
    open_inner = di_open <= 0.0
    reach = rho_o - w_o  # the outer contact is closed where |X| > reach (compared squared: no square root)
    use_prev = warm and (x_r * x_r + x_a * x_a > reach * reach or reach < 0.0)
    cold_r = s_r / dist * length
    cold_a = s_a / dist * length
    x_r = xr_open if open_inner else (x_r if use_prev else cold_r)
    x_a = 0.0 if open_inner else (x_a if use_prev else cold_a)
    return x_r, x_a


@inline_kernel
def ball_contact_state(s_r, s_a, x_r, x_a, w_i, w_o, k_i, k_o, rho_i, rho_o):
    """Both contacts of a ball with its centre at X = (``x_r``, ``x_a``) [m] from the outer-groove centre.

    Returns (Q_i, delta_i, n_i,r, n_i,a, L_i, Q_o, delta_o, n_o,r, n_o,a, L_o): loads [N], approaches
    (clipped at 0) [m], unit normals (n_i from the ball to the inner-groove centre, n_o from the outer-groove
    centre to the ball) and centre distances [m] (physics-spec-realism 3.2). Branch-free."""
    l_o = math.sqrt(x_r * x_r + x_a * x_a)
    d_r = s_r - x_r
    d_a = s_a - x_a
    l_i = math.sqrt(d_r * d_r + d_a * d_a)
    del_o = max(l_o - rho_o + w_o, 0.0)
    del_i = max(l_i - rho_i + w_i, 0.0)
    inv_o = 1.0 / l_o
    inv_i = 1.0 / l_i
    return (
        k_i * del_i * math.sqrt(del_i),
        del_i,
        d_r * inv_i,
        d_a * inv_i,
        l_i,
        k_o * del_o * math.sqrt(del_o),
        del_o,
        x_r * inv_o,
        x_a * inv_o,
        l_o,
    )


@inline_kernel
def step_scale(move, det, rise_det, room):
    """The factor that turns det(H) times the Newton step into the step taken by :func:`ball_newton_step`:
    1/det where the step keeps the inner approach's predicted rise (rise_det / det) within ``room`` [m],
    else room / rise_det (the step shortened to that rise), 0 where the lane does not move. One division:
    the two of 1/det and then room / rise lay one after the other on the step's critical path.
    min(1, room / rise) of the step limit is room / rise exactly where rise > room and rise > 0 (det > 0)."""
    cut = move and rise_det > 0.0 and rise_det > room * det
    top = room if cut else (1.0 if move else 0.0)
    bottom = rise_det if cut else (det if move else 1.0)
    return top / bottom


@inline_kernel
def ball_newton_step(s_r, s_a, x_r, x_a, w_i, w_o, fc, k_i, k_o, rho_i, rho_o, ratio, tol):
    """One Newton step on the ball centre X [m] of the per-ball equilibrium (physics-spec-realism 3.2):
    the gradient of V(X) = (2/5) K_o delta_o^2.5 + (2/5) K_i delta_i^2.5 - F_c X_r,
    g = Q_o n_o - Q_i n_i - (F_c, 0), and its 2x2 Hessian
    H = sum_c [Q_c' n_c n_c^T + (Q_c / L_c)(I - n_c n_c^T)].

    Step limit (in place of the spec's backtracking, which would make the trip count data-dependent):
    the step is shortened so that the inner approach it predicts does not exceed its present value (if
    positive) plus ``ratio`` delta_o, ``ratio`` = (K_o/K_i)^(2/3), i.e. the inner approach under the
    outer contact's present load, which bounds the solution's (Q_i < Q_o for F_c > 0). Without it a ball
    whose inner contact has just opened sees only the outer contact's soft transverse stiffness
    Q_o/L_o, steps far into the inner race and comes back only linearly (the kink of delta^1.5).
    A lane whose residual |g| is below ``tol`` [N], or whose Hessian is singular (both contacts open,
    F_c = 0), keeps X. Branch-free.

    Returns (X_r, X_a, |g| [N], then the contact state at the input X, laid out as :func:`ball_contact_state`
    with sqrt(delta_c) after each delta_c: Q_i, delta_i, sqrt(delta_i), n_i,r, n_i,a, L_i, Q_o, delta_o,
    sqrt(delta_o), n_o,r, n_o,a, L_o), so that an iteration which stops once X no longer moves has the state
    at its solution without evaluating it again (:func:`ball_equilibrium`)."""
    l_o = math.sqrt(x_r * x_r + x_a * x_a)
    d_r = s_r - x_r
    d_a = s_a - x_a
    l_i = math.sqrt(d_r * d_r + d_a * d_a)
    raw_i = l_i - rho_i + w_i
    del_o = max(l_o - rho_o + w_o, 0.0)
    del_i = max(raw_i, 0.0)
    inv = 1.0 / (l_o * l_i)  # one division for both
    inv_o = l_i * inv
    inv_i = l_o * inv
    no_r = x_r * inv_o
    no_a = x_a * inv_o
    ni_r = d_r * inv_i
    ni_a = d_a * inv_i
    root_o = math.sqrt(del_o)
    root_i = math.sqrt(del_i)
    q_o = k_o * del_o * root_o
    q_i = k_i * del_i * root_i
    g_r = q_o * no_r - q_i * ni_r - fc
    g_a = q_o * no_a - q_i * ni_a
    qp_o = 1.5 * k_o * root_o
    qp_i = 1.5 * k_i * root_i
    t_o = q_o * inv_o
    t_i = q_i * inv_i
    h_rr = (qp_o - t_o) * no_r * no_r + (qp_i - t_i) * ni_r * ni_r + t_o + t_i
    h_ra = (qp_o - t_o) * no_r * no_a + (qp_i - t_i) * ni_r * ni_a
    h_aa = (qp_o - t_o) * no_a * no_a + (qp_i - t_i) * ni_a * ni_a + t_o + t_i
    det = h_rr * h_aa - h_ra * h_ra
    res2 = g_r * g_r + g_a * g_a
    move = det > 0.0 and res2 >= tol * tol
    n_r = -(h_aa * g_r - h_ra * g_a)  # det H times the Newton step [N^2 m^-1]
    n_a = -(h_rr * g_a - h_ra * g_r)
    rise_det = -(ni_r * n_r + ni_a * n_a)  # det H times the predicted change of the inner approach
    room = del_i + ratio * del_o - raw_i  # allowed rise [m], > 0 while the outer contact is loaded
    scale = step_scale(move, det, rise_det, room)
    return (
        x_r + scale * n_r,
        x_a + scale * n_a,
        math.sqrt(res2),
        q_i,
        del_i,
        root_i,
        ni_r,
        ni_a,
        l_i,
        q_o,
        del_o,
        root_o,
        no_r,
        no_a,
        l_o,
    )


@inline_kernel
def ball_newton_iterate(
    s_r, s_a, w_i, w_o, fc, k_i, k_o, rho_i, rho_o, ratio, tol, h_fi, x_fi, h_fo, x_fo, x_r, x_a, n_steps, film
):
    """The iteration of :func:`ball_equilibrium` (``film`` False: :func:`ball_newton_step`, the film arguments
    unused) and :func:`ball_equilibrium_film` (True: :func:`ball_newton_step_film`) from the start X = (``x_r``,
    ``x_a``) [m]: up to ``n_steps`` + 1 steps, ending at the first that moves X no more. Returns what they
    return."""
    res = q_i = del_i = ni_r = ni_a = l_i = q_o = del_o = no_r = no_a = l_o = 0.0
    for _ in range(n_steps + 1):
        if film:
            x_r1, x_a1, res, q_i, del_i, _, ni_r, ni_a, l_i, q_o, del_o, _, no_r, no_a, l_o = ball_newton_step_film(
                s_r, s_a, x_r, x_a, w_i, w_o, fc, k_i, k_o, rho_i, rho_o, ratio, tol, h_fi, x_fi, h_fo, x_fo
            )
        else:
            x_r1, x_a1, res, q_i, del_i, _, ni_r, ni_a, l_i, q_o, del_o, _, no_r, no_a, l_o = ball_newton_step(
                s_r, s_a, x_r, x_a, w_i, w_o, fc, k_i, k_o, rho_i, rho_o, ratio, tol
            )
        still = x_r1 == x_r and x_a1 == x_a
        x_r, x_a = x_r1, x_a1
        if still:
            break
    return x_r, x_a, res, (q_i, del_i, ni_r, ni_a, l_i, q_o, del_o, no_r, no_a, l_o)


@inline_kernel
def ball_equilibrium(s_r, s_a, w_i, w_o, fc, k_i, k_o, rho_i, rho_o, share, rise, ratio, tol, x_r, x_a, warm, n_steps):
    """The per-ball equilibrium of physics-spec-realism 3.2 for one ball: up to ``n_steps`` + 1 Newton steps
    (:func:`ball_newton_step`) from :func:`ball_start` (the previous solution ``x_r, x_a`` when ``warm``),
    ending at the first step that moves X no more (every later step would repeat it). The batched
    dynamics iterate the same way with the case loop inside the step loop (solver.dynamics.centrifugal_loop).

    Returns (X_r, X_a [m], |g| [N] and the contact state (as :func:`ball_contact_state`) at the last step's
    input X: the solution when the iteration ended by itself; after ``n_steps`` + 1 steps, the point of
    ``n_steps`` moves (X then holds one move more)."""
    x_r, x_a = ball_start(s_r, s_a, w_i, w_o, rho_i, rho_o, share, rise, x_r, x_a, warm)
    return ball_newton_iterate(
        s_r, s_a, w_i, w_o, fc, k_i, k_o, rho_i, rho_o, ratio, tol, 0.0, 1.0, 0.0, 1.0, x_r, x_a, n_steps, False
    )


@inline_kernel
def ball_contacts_centrifugal(
    ux, uy, uz, thx, thy, axial_pos, cos_t, sin_t, s_r0, r_i, bcf, n_steps, q, q13, cos_a, sin_a, q_o, cos_o, sin_o
):
    """:func:`ball_contacts` with the ball centrifugal force: each ball's two-contact equilibrium
    (:func:`ball_equilibrium`, the functions the batched dynamics call, from the cold start with
    up to ``n_steps`` Newton moves). ``bcf`` = (F_c, K_i, K_o, rho_i, rho_o, share, rise, ratio, tol) as in
    :class:`BallEquilibriumConstants` (a tuple of floats).

    Writes the inner-contact ``q``, ``q13``, ``cos_a``, ``sin_a`` (Z,) as :func:`ball_contacts` does, and
    the outer-contact loads ``q_o`` [N] and angle cosines and sines ``cos_o``, ``sin_o`` (Z,). The ring
    takes the inner contacts, f_j = -Q_ij (cos a_ij cos t, cos a_ij sin t, sin a_ij) at
    r_j = (R_i cos t, R_i sin t, axial_pos) (physics-spec-realism 3.2). Returns what :func:`ball_contacts`
    returns (inner-contact sums)."""
    fc, k_i, k_o, rho_i, rho_o, share, rise, ratio, tol = bcf
    k13 = k_i ** (1.0 / 3.0)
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
        s_r = s_r0 + ux * c + uy * s
        s_a = uz + r_i * (thx * s - thy * c)
        _, _, _, state = ball_equilibrium(
            s_r, s_a, 0.0, 0.0, fc, k_i, k_o, rho_i, rho_o, share, rise, ratio, tol, 0.0, 0.0, False, n_steps
        )
        load, delta, ca, sa, _, load_o, _, co, so, _ = state
        cos_a[j] = ca
        sin_a[j] = sa
        q[j] = load
        q13[j] = k13 * math.sqrt(delta)
        q_o[j] = load_o
        cos_o[j] = co
        sin_o[j] = so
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


# --- the EHL film inside the per-ball equilibrium (physics-spec-realism 4.3, "with section 3") ----------
#
# Each contact separately: Q_c = K_c (Delta_c + h_c,c(Q_c))^1.5 with the film frozen below the load floor
# (solver.ehl.film_approach with K = K_c, h_f = h_c,c(Q_f), x_f = (Q_f/K_c)^(2/3)), Delta_c the contact's
# geometric approach, NOT clamped: a contact carries load down to Delta_c = -h_f,c. The equilibrium is
# still the minimum of a convex potential V(X) = Pi_o(Delta_o) + Pi_i(Delta_i) - F_c X_r (Pi_c' = Q_c >= 0
# increasing, Delta_c convex in X), so its solution is unique. Film arguments: ``h_fi, x_fi, h_fo, x_fo``
# [m] (x_f,c > 0; with h_f,c = 0, zero speed, the dry law exactly). The same fixed step counts
# (BALL_NEWTON_COLD / BALL_NEWTON_WARM) serve (tests/test_ball_film.py::test_newton_counts_reach_the_tolerance).


@inline_kernel
def ball_contact_state_film(s_r, s_a, x_r, x_a, w_i, w_o, k_i, k_o, rho_i, rho_o, h_fi, x_fi, h_fo, x_fo):
    """:func:`ball_contact_state` with the per-contact EHL film: (Q_i, x_i, n_i,r, n_i,a, L_i, Q_o, x_o, n_o,r,
    n_o,a, L_o), x_c = (Q_c/K_c)^(2/3) the Hertzian approach [m] (0: unloaded) in place of the clipped
    geometric approach (so that Q_c^(1/3) = K_c^(1/3) sqrt(x_c) as there). Branch-free."""
    l_o = math.sqrt(x_r * x_r + x_a * x_a)
    d_r = s_r - x_r
    d_a = s_a - x_a
    l_i = math.sqrt(d_r * d_r + d_a * d_a)
    x_o, _, _ = film_approach(l_o - rho_o + w_o, h_fo, x_fo)
    x_i, _, _ = film_approach(l_i - rho_i + w_i, h_fi, x_fi)
    inv_o = 1.0 / l_o
    inv_i = 1.0 / l_i
    return (
        k_i * x_i * math.sqrt(x_i),
        x_i,
        d_r * inv_i,
        d_a * inv_i,
        l_i,
        k_o * x_o * math.sqrt(x_o),
        x_o,
        x_r * inv_o,
        x_a * inv_o,
        l_o,
    )


FLOOR_OVERSHOOT = 0.1  # fraction of a step's predicted path below a contact's film floor point that it keeps [-]


@inline_kernel
def floor_cut(delta, change, x_f, h_f):
    """Step factor (<= 1) of :func:`ball_newton_step_film` for one contact: 1, unless the step's predicted change
    ``change`` [m] of the geometric approach ``delta`` [m] takes it from above the film law's floor point
    Delta_f = ``x_f`` - ``h_f`` [m] to below it, where the film ``h_f`` [m] is not 0; then the factor that
    ends the predicted approach :data:`FLOOR_OVERSHOOT` of the way from the floor point to the full step's
    (physics-spec-realism 4.3 with 3.2; the spec's backtracking, which this replaces, would make the trip
    count data-dependent).

    Why: above the floor the law is softer (dQ/dDelta divided by 1 + 0.1005 h/x: 3.5 at the 6308's inner floor
    at 6000 r/min), so a Newton step from above the floor to a root below it overshoots by up to that factor,
    to an open or nearly open contact, and the step from there (the outer contact's soft transverse stiffness,
    cut only by the step limit) returns above the floor. A ball at 2 kN radial and 6000 r/min cycled so
    through every step, 5 N off (Q_i 5.7 against 1.3 N). Without a film (h_f = 0) the law has no kink and no
    step is cut, so the dry limit stays exact. Stopped just below the floor point, the step lands
    on the root's side of the floor, where the law is the constant-film Hertz law down to the root; as the law
    is convex, Newton goes on from the root's upper side without crossing again."""
    kink = x_f - h_f
    cross = h_f > 0.0 and delta > kink and delta + change < kink
    return FLOOR_OVERSHOOT + (1.0 - FLOOR_OVERSHOOT) * (kink - delta) / change if cross else 1.0


@inline_kernel
def ball_newton_step_film(s_r, s_a, x_r, x_a, w_i, w_o, fc, k_i, k_o, rho_i, rho_o, ratio, tol, h_fi, x_fi, h_fo, x_fo):
    """:func:`ball_newton_step` with the per-contact EHL film (physics-spec-realism 4.3): Q_c and
    Q_c' = dQ_c/dDelta_c = 1.5 K_c x_c^0.5 / (1 + 0.1005 h_c/x_c) of the film law in the gradient
    g = Q_o n_o - Q_i n_i - (F_c, 0) and the Hessian H = sum_c [Q_c' n_c n_c^T + (Q_c/L_c)(I - n_c n_c^T)].

    Step limit as in :func:`ball_newton_step`, on the inner approach measured from its lift-off,
    e_i = Delta_i + h_f,i: the predicted e_i may not exceed max(e_i, 0) plus the e_i at which the inner
    contact would carry the outer contact's present load Q_o, ratio x_o + h_f,i - h_c,i(Q_o), with
    h_c,i(Q_o) = h_c,o (h_f,i / h_f,o) (both films scale as max(Q, Q_f)^-0.067); and a step down across either
    contact's floor point is stopped just below it (:func:`floor_cut`). With the films 0 this is the dry limit
    exactly. Returns what :func:`ball_newton_step` returns, the Hertzian approaches x_c in place
    of delta_c (as :func:`ball_contact_state_film`). Branch-free."""
    l_o = math.sqrt(x_r * x_r + x_a * x_a)
    d_r = s_r - x_r
    d_a = s_a - x_a
    l_i = math.sqrt(d_r * d_r + d_a * d_a)
    del_i = l_i - rho_i + w_i  # geometric approaches, not clamped [m]
    raw_i = del_i + h_fi  # e_i: the inner approach from its lift-off [m]
    x_o, h_o, soft_o = film_approach(l_o - rho_o + w_o, h_fo, x_fo)
    x_i, _, soft_i = film_approach(del_i, h_fi, x_fi)
    inv = 1.0 / (l_o * l_i)  # one division for both
    inv_o = l_i * inv
    inv_i = l_o * inv
    no_r = x_r * inv_o
    no_a = x_a * inv_o
    ni_r = d_r * inv_i
    ni_a = d_a * inv_i
    root_o = math.sqrt(x_o)
    root_i = math.sqrt(x_i)
    q_o = k_o * x_o * root_o
    q_i = k_i * x_i * root_i
    g_r = q_o * no_r - q_i * ni_r - fc
    g_a = q_o * no_a - q_i * ni_a
    qp_o = 1.5 * k_o * root_o * soft_o
    qp_i = 1.5 * k_i * root_i * soft_i
    t_o = q_o * inv_o
    t_i = q_i * inv_i
    h_rr = (qp_o - t_o) * no_r * no_r + (qp_i - t_i) * ni_r * ni_r + t_o + t_i
    h_ra = (qp_o - t_o) * no_r * no_a + (qp_i - t_i) * ni_r * ni_a
    h_aa = (qp_o - t_o) * no_a * no_a + (qp_i - t_i) * ni_a * ni_a + t_o + t_i
    det = h_rr * h_aa - h_ra * h_ra
    res2 = g_r * g_r + g_a * g_a
    move = det > 0.0 and res2 >= tol * tol
    inv_det = 1.0 / det if move else 0.0
    p_r = -(h_aa * g_r - h_ra * g_a) * inv_det
    p_a = -(h_rr * g_a - h_ra * g_r) * inv_det
    rise = -(ni_r * p_r + ni_a * p_a)  # predicted change of the inner approach [m]
    film_i = h_o * h_fi / h_fo if h_fo > 0.0 else 0.0  # h_c,i at the load Q_o [m]
    room = max(raw_i, 0.0) + ratio * x_o + (h_fi - film_i) - raw_i  # allowed rise [m]
    lam = min(1.0, room / rise) if rise > room else 1.0
    # a step down across a contact's floor point stops FLOOR_OVERSHOOT of the way past it (the law's kink)
    lam = min(lam, floor_cut(del_i, rise, x_fi, h_fi))
    lam = min(lam, floor_cut(l_o - rho_o + w_o, no_r * p_r + no_a * p_a, x_fo, h_fo))
    return (
        x_r + lam * p_r,
        x_a + lam * p_a,
        math.sqrt(res2),
        q_i,
        x_i,
        root_i,
        ni_r,
        ni_a,
        l_i,
        q_o,
        x_o,
        root_o,
        no_r,
        no_a,
        l_o,
    )


@inline_kernel
def ball_equilibrium_film(
    s_r,
    s_a,
    w_i,
    w_o,
    fc,
    k_i,
    k_o,
    rho_i,
    rho_o,
    share,
    rise,
    ratio,
    tol,
    h_fi,
    x_fi,
    h_fo,
    x_fo,
    x_r,
    x_a,
    warm,
    n_steps,
):
    """:func:`ball_equilibrium` with the per-contact EHL film: ``n_steps`` :func:`ball_newton_step_film` from
    :func:`ball_start` on the approaches measured from the lift-off points (profile terms ``w_c + h_f,c``;
    ``rise`` the film law's, :func:`ball_equilibrium_constants`): the open-inner exact solution
    X = (rho_o - w_o + Delta_o(F_c), 0), and the cold start sharing the series approach from the lift-off,
    A - A0 + w + h_f,i + h_f,o, as the two springs of constant films do (exact below the floors).

    Returns what :func:`ball_equilibrium` returns, the state that of :func:`ball_contact_state_film`."""
    x_r, x_a = ball_start(s_r, s_a, w_i + h_fi, w_o + h_fo, rho_i, rho_o, share, rise, x_r, x_a, warm)
    return ball_newton_iterate(
        s_r, s_a, w_i, w_o, fc, k_i, k_o, rho_i, rho_o, ratio, tol, h_fi, x_fi, h_fo, x_fo, x_r, x_a, n_steps, True
    )


@inline_kernel
def ball_contacts_centrifugal_film(
    ux,
    uy,
    uz,
    thx,
    thy,
    axial_pos,
    cos_t,
    sin_t,
    s_r0,
    r_i,
    bcf,
    film,
    n_steps,
    q,
    q13,
    cos_a,
    sin_a,
    q_o,
    cos_o,
    sin_o,
):
    """:func:`ball_contacts_centrifugal` with the per-contact EHL film (:func:`ball_equilibrium_film`);
    ``film`` = (h_f,i, x_f,i, h_f,o, x_f,o) [m] (:meth:`BallEquilibriumConstants.film_tuple`), ``bcf`` with the
    film law's ``rise``. Same outputs (inner-contact sums; ``q13`` = K_i^(1/3) sqrt(x_i) = Q_i^(1/3))."""
    fc, k_i, k_o, rho_i, rho_o, share, rise, ratio, tol = bcf
    h_fi, x_fi, h_fo, x_fo = film
    k13 = k_i ** (1.0 / 3.0)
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
        s_r = s_r0 + ux * c + uy * s
        s_a = uz + r_i * (thx * s - thy * c)
        _, _, _, state = ball_equilibrium_film(
            s_r,
            s_a,
            0.0,
            0.0,
            fc,
            k_i,
            k_o,
            rho_i,
            rho_o,
            share,
            rise,
            ratio,
            tol,
            h_fi,
            x_fi,
            h_fo,
            x_fo,
            0.0,
            0.0,
            False,
            n_steps,
        )
        load, x_h, ca, sa, _, load_o, _, co, so, _ = state
        cos_a[j] = ca
        sin_a[j] = sa
        q[j] = load
        q13[j] = k13 * math.sqrt(x_h)
        q_o[j] = load_o
        cos_o[j] = co
        sin_o[j] = so
        total += load
        q_max = max(q_max, load)
        unloaded += x_h <= 0.0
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
