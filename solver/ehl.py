"""EHL oil film at the ball–race contacts (physics-spec-realism section 4), as pure functions.

Film thickness, Hamrock & Dowson (1977, Part III: fully flooded, isothermal point contacts; ASME
J. Lubr. Technol. 99(2), 264-275), per contact c with load Q [N], entrainment speed u [m/s], reduced
modulus E' = E / (1 - nu^2) [Pa], rolling-direction radius R_x [m] and the exact ellipticity k of
:mod:`solver.hertz`:

    U = eta0 u / (E' R_x),  G = alpha E',  W = Q / (E' R_x^2)                    (dimensionless)
    h_c   = R_x 2.69 U^0.67 G^0.53 W^-0.067 (1 - 0.61 e^(-0.73 k))               (central film)
    h_min = R_x 3.63 U^0.68 G^0.49 W^-0.073 (1 - e^(-0.68 k))                    (minimum film)

with u = Omega d_m (1 - gamma^2) / 4, the mean of the two surface speeds relative to the contact, the
same at the inner and the outer contact. Lambda = h_min / sigma (sigma the composite RMS roughness).

How the film enters the contact (spec 4.3): the Hertzian approach is the geometric approach plus the
central film, Q = K (Delta + h(Q))^1.5, with h(Q) = phi_film C_c max(Q, Q_f)^-0.067 (the film frozen
below the load floor Q_f). In x = (Q/K)^(2/3):

    x >= x_f:  x - h_f (x / x_f)^-0.1005 = Delta,   below:  x = Delta + h_f,

where h_f = h(Q_f), x_f = (Q_f/K)^(2/3) and 0.1005 = 1.5 x 0.067. For the series ball (no centrifugal
force) K = K_b and h_f = h_c,i(Q_f) + h_c,o(Q_f) (both films scale as Q^-0.067); with the per-ball
equilibrium of spec section 3, K = K_c and h_f = h_c,c(Q_f) per contact. :func:`film_load` solves it
in the kernels.

Also here: the squeeze-film damping coefficient (spec 4.6; Hamrock, Schmid & Jacobson 2004) and the
EHL rolling force (spec 4.7; Goksem & Hargreaves 1978), each written as a constant times a power of
the contact load so that a kernel or the analytical friction model can evaluate them per ball.

Units: SI throughout (m, N, Pa, Pa s, m^2/N, m/s, N s/m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .hertz import ContactConstants
from .jit import inline_kernel
from .vmath import vexp, vpow

# --- Hamrock & Dowson (1977, Part III), fully flooded isothermal point contact: curve-fit constants ----
HD_CENTRAL_COEF = 2.69  # h_c / R_x prefactor [-]
HD_CENTRAL_U = 0.67  # exponent of U in h_c
HD_CENTRAL_G = 0.53  # exponent of G in h_c
HD_CENTRAL_W = -0.067  # exponent of W in h_c
HD_CENTRAL_K_AMP = 0.61  # ellipticity factor 1 - 0.61 e^(-0.73 k)
HD_CENTRAL_K_RATE = 0.73
HD_MIN_COEF = 3.63  # h_min / R_x prefactor [-]
HD_MIN_U = 0.68
HD_MIN_G = 0.49
HD_MIN_W = -0.073
HD_MIN_K_RATE = 0.68  # ellipticity factor 1 - e^(-0.68 k)

FILM_LOAD_EXPONENT = -HD_CENTRAL_W  # h_c proportional to Q^-0.067
FILM_X_EXPONENT = 1.5 * FILM_LOAD_EXPONENT  # h_c proportional to x^-0.1005, x = (Q/K)^(2/3)

# film_approach: third-order Householder steps on ln x from the upper bound x = max(Delta + h_f, x_f), a
# fixed count (no data-dependent loop trip, so that a loop over cases calling it vectorises). Measured
# (tests/test_ehl.py::test_film_load_step_count, and a scan over h_f <= 100 um, Q_f in [1, 10] N,
# K in [K_b/3, 3 K_b], Delta from the floor to +200 um): the worst relative error of Q after n steps is
# 4.2, 2.8e-2, 5.6e-10, 7.7e-15 for n = 1 .. 4 (h_f <= 25 um: 3.5e-1, 4.3e-5, 5.8e-15, 6.5e-15); 4 steps
# reach 1e-12 everywhere in that range (Newton's method needs 5 steps and one more power for that).
FILM_STEPS = 4
FILM_X_EXPONENT_2 = FILM_X_EXPONENT * FILM_X_EXPONENT
FILM_X_EXPONENT_3 = FILM_X_EXPONENT_2 * FILM_X_EXPONENT

# --- Goksem & Hargreaves (1978), hydrodynamic rolling force of a line contact, applied strip-wise -------
GH_COEF = 4.318  # F_R = phi_T (4.318 / alpha) (G U)^0.658 W_l^0.0126 R_x l
GH_GU = 0.658  # exponent of G U
GH_WL = 0.0126  # exponent of the line-load parameter W_l = Q / (E' R_x l)
# with l = 2 a = 2 a_coef Q^(1/3): F_R proportional to Q^(0.0126 + (1 - 0.0126)/3)
ROLLING_LOAD_EXPONENT = GH_WL + (1.0 - GH_WL) / 3.0  # e_R = 0.341733 [-]
ROLLING_EXCESS = ROLLING_LOAD_EXPONENT - 1.0 / 3.0  # e_R - 1/3 = (2/3) 0.0126: Q^e_R = Q^(1/3) Q^0.0084

# --- squeeze film of a rigid elliptic-paraboloid gap (Hamrock, Schmid & Jacobson 2004) ----------------
SQUEEZE_COEF = 6.0 * math.pi  # c = 6 pi eta0 R_x^1.5 R_y^0.5 / h


def entrainment_speed(omega: float, pitch_diameter: float, gamma: float) -> float:
    """EHL entrainment (mean rolling) speed u = Omega d_m (1 - gamma^2) / 4 [m/s] (spec section 0, 4.2),
    the same at the inner and the outer contact; ``omega`` [rad/s], ``pitch_diameter`` d_m [m],
    ``gamma`` = D_b cos(alpha0) / d_m [-]. 4.8326 m/s for liu2021 at 3000 r/min."""
    return omega * pitch_diameter * (1.0 - gamma * gamma) / 4.0


def dimensionless_groups(
    load: float, speed: float, viscosity: float, pressure_viscosity: float, e_reduced: float, r_x: float
) -> tuple[float, float, float]:
    """Hamrock–Dowson speed, material and load parameters (U, G, W) [-] of one contact: U = eta0 u /
    (E' R_x), G = alpha E', W = Q / (E' R_x^2). ``load`` Q [N], ``speed`` u [m/s], ``viscosity`` eta0
    [Pa s], ``pressure_viscosity`` alpha [m^2/N], ``e_reduced`` E' [Pa], ``r_x`` R_x [m]."""
    return (
        viscosity * speed / (e_reduced * r_x),
        pressure_viscosity * e_reduced,
        load / (e_reduced * r_x * r_x),
    )


def central_film(
    load: float,
    speed: float,
    viscosity: float,
    pressure_viscosity: float,
    e_reduced: float,
    r_x: float,
    kappa: float,
) -> float:
    """Central film thickness h_c [m] (Hamrock & Dowson 1977, Part III, eq. for H_c), arguments as in
    :func:`dimensionless_groups` plus the ellipticity ``kappa`` [-]. 0 at zero speed."""
    u, g, w = dimensionless_groups(load, speed, viscosity, pressure_viscosity, e_reduced, r_x)
    shape = 1.0 - HD_CENTRAL_K_AMP * math.exp(-HD_CENTRAL_K_RATE * kappa)
    return r_x * HD_CENTRAL_COEF * u**HD_CENTRAL_U * g**HD_CENTRAL_G * w**HD_CENTRAL_W * shape


def minimum_film(
    load: float,
    speed: float,
    viscosity: float,
    pressure_viscosity: float,
    e_reduced: float,
    r_x: float,
    kappa: float,
) -> float:
    """Minimum film thickness h_min [m] (Hamrock & Dowson 1977, Part III, eq. for H_min), arguments as
    in :func:`central_film`. 0 at zero speed."""
    u, g, w = dimensionless_groups(load, speed, viscosity, pressure_viscosity, e_reduced, r_x)
    shape = 1.0 - math.exp(-HD_MIN_K_RATE * kappa)
    return r_x * HD_MIN_COEF * u**HD_MIN_U * g**HD_MIN_G * w**HD_MIN_W * shape


def lubricant_parameter(h_min: float, roughness: float) -> float:
    """Lambda = h_min / sigma [-] (``roughness`` sigma, the composite RMS roughness [m]); Lambda > 3 is
    full-film lubrication (Hamrock & Dowson 1977; Esfahanian & Hamrock 1991)."""
    return h_min / roughness


def film_coefficient(
    contact: ContactConstants,
    speed: float,
    viscosity: float,
    pressure_viscosity: float,
    e_reduced: float,
    scale: float = 1.0,
) -> float:
    """C_c [m N^0.067] with h_c(Q) = C_c Q^-0.067 for one contact (``contact`` from
    :func:`solver.hertz.contact_constants`: R_x and the exact kappa), including the film scale
    ``scale`` phi_film [-] (spec 4.4); 0 at zero speed (then the film law is the dry one exactly)."""
    return scale * central_film(1.0, speed, viscosity, pressure_viscosity, e_reduced, contact.r_x, contact.kappa)


def film_floor(film_coefs: float, stiffness: float, floor_load: float) -> tuple[float, float]:
    """(h_f [m], x_f [m]) of a film law: h_f = film at the floor load Q_f, x_f = (Q_f/K)^(2/3).

    ``film_coefs``: C_c of the contact, or C_i + C_o for the series ball (both films scale as
    Q^-0.067); ``stiffness`` K [N/m^1.5] (K_c, or K_b for the series ball); ``floor_load`` Q_f > 0 [N]."""
    return film_coefs * floor_load**-FILM_LOAD_EXPONENT, (floor_load / stiffness) ** (2.0 / 3.0)


@inline_kernel
def film_start(delta, h_f, x_f):
    """Start of :func:`film_approach`'s iteration: (x, h) = (max(Delta + h_f, x_f), h_f (x/x_f)^-0.1005) [m],
    an upper bound of the root and the film there."""
    x = max(delta + h_f, x_f)
    return x, h_f * vpow(x / x_f, -FILM_X_EXPONENT)


@inline_kernel
def film_step(x, h, delta, h_f, x_f):
    """One third-order Householder step of :func:`film_approach` on u = ln x for F(u) = x - h - Delta
    (x = e^u, h = h_f (x/x_f)^-e, e = 0.1005), whose derivatives are algebraic: F_1 = x + e h,
    F_2 = x - e^2 h, F_3 = x + e^3 h; the step s = (6 F F_1^2 - 3 F^2 F_2) / (6 F_1^3 - 6 F F_1 F_2 + F^2 F_3),
    x <- x e^-s, h <- h e^(e s), kept in x >= x_f (with h <= h_f: the same point of the film law), where the
    root above the floor lies."""
    e = FILM_X_EXPONENT
    f = x - h - delta
    f1 = x + e * h
    f2 = x - FILM_X_EXPONENT_2 * h
    f3 = x + FILM_X_EXPONENT_3 * h
    s = (6.0 * f * f1 * f1 - 3.0 * f * f * f2) / (6.0 * f1 * f1 * f1 - 6.0 * f * f1 * f2 + f * f * f3)
    return max(x * vexp(-s), x_f), min(h * vexp(e * s), h_f)


@inline_kernel
def film_finish(x, h, delta, h_f, x_f):
    """End of :func:`film_approach`: the floor's branch selected, (x [m], h [m], s [-])."""
    below = delta + h_f <= x_f
    soft = 1.0 / (1.0 + FILM_X_EXPONENT * h / x)
    return (max(delta + h_f, 0.0) if below else x), (h_f if below else h), (1.0 if below else soft)


@inline_kernel
def film_approach(delta, h_f, x_f):
    """Hertzian approach and film of the film law (spec 4.3): (x [m], h [m], s [-]) with x = (Q/K)^(2/3) >= 0,
    h the central film at that load (h_f below the floor) and s = 1 / (1 + 0.1005 h/x) above the floor, 1
    below it, so that dQ/dDelta = 1.5 K x^0.5 s.

    ``delta`` the geometric approach Delta [m] (positive = overlap; not clamped), ``h_f`` the film at the
    floor load [m], ``x_f`` = (Q_f/K)^(2/3) [m] (> 0). Solves x - h_f (x/x_f)^-0.1005 = Delta for x >= x_f,
    else x = Delta + h_f (constant film below the floor, x = 0 for Delta <= -h_f).

    Method: :data:`FILM_STEPS` = 4 third-order Householder steps on ln x (:func:`film_step`) from the upper
    bound max(Delta + h_f, x_f) (:func:`film_start`), written out (no loop), then the floor's branch
    (:func:`film_finish`); 1e-12 relative in Q over h_f <= 100 um (measured, see :data:`FILM_STEPS`).
    Branch-free, only :mod:`solver.vmath` functions: a loop over cases calling it vectorises when its trip
    count is not a compile-time constant (LLVM unrolls a constant 8-trip loop and leaves it scalar). The
    batched kernel runs the same three functions stage by stage over all balls, for throughput.

    With ``h_f = 0`` (zero speed) x = max(Delta, 0) exactly (every step is an exact no-op)."""
    x, h = film_start(delta, h_f, x_f)
    x, h = film_step(x, h, delta, h_f, x_f)
    x, h = film_step(x, h, delta, h_f, x_f)
    x, h = film_step(x, h, delta, h_f, x_f)
    x, h = film_step(x, h, delta, h_f, x_f)
    return film_finish(x, h, delta, h_f, x_f)


@inline_kernel
def film_load(delta, k, h_f, x_f):
    """Contact load with the EHL film and its load floor (spec 4.3): (Q [N], dQ/dDelta [N/m]).

    ``delta`` the geometric approach Delta [m] (positive = overlap; not clamped), ``k`` the Hertz constant
    K [N/m^1.5] (K_b for the series ball, K_c per contact), ``h_f`` the film at the floor load [m]
    (h_c,i(Q_f) + h_c,o(Q_f) for the series ball), ``x_f`` = (Q_f/K)^(2/3) [m] (> 0). Returns
    Q = K x^1.5 and dQ/dDelta = 1.5 K x^0.5 / (1 + 0.1005 h/x) (1.5 K x^0.5 below the floor) with x from
    :func:`film_approach` (4 fixed Householder steps, 1e-12 relative).

    With ``h_f = 0`` (zero speed): Q = K Delta sqrt(Delta) for Delta > 0, else 0, the dry law of
    :func:`solver.geometry.ball_load` exactly.
    """
    x, h, soft = film_approach(delta, h_f, x_f)
    root = math.sqrt(x)
    return k * x * root, 1.5 * k * root * soft


def film_potential(delta: float, k: float, h_f: float, x_f: float) -> float:
    """Closed-form contact potential Pi(Delta) = integral of Q dDelta [J] of the law of :func:`film_load`
    (Pi = 0 at lift-off), for the finite-difference check Q = dPi/dDelta (spec 4.3).

    Below the floor Pi = (2/5) K (Delta + h_f)^2.5. Above it, with Delta = x - G x^-e (G = h_f x_f^e,
    e = 0.1005), dDelta = (1 + e G x^(-e-1)) dx and Pi = K [(2/5) x^2.5 + (e / (1.5 - e)) G x^(1.5 - e)]
    + const, the constant making Pi continuous at x = x_f."""
    e = FILM_X_EXPONENT
    if delta + h_f <= x_f:
        return 0.4 * k * max(delta + h_f, 0.0) ** 2.5
    lo, hi = x_f, delta + h_f  # the root lies in [x_f, Delta + h_f]: bisect (no shared code with film_load)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid - h_f * (mid / x_f) ** -e < delta:
            lo = mid
        else:
            hi = mid
    x = 0.5 * (lo + hi)
    g = h_f * x_f**e

    def above(xx):
        return k * (0.4 * xx**2.5 + e / (1.5 - e) * g * xx ** (1.5 - e))

    return above(x) - above(x_f) + 0.4 * k * x_f**2.5


def squeeze_coefficient(contact: ContactConstants, viscosity: float, film_coef: float) -> float:
    """D_c [N s/m / N^0.067] with the squeeze-film damping c_c = D_c max(Q, Q_f)^0.067 of one contact
    (spec 4.6: c_c = 6 pi eta0 R_x^1.5 R_y^0.5 / h_c; rigid, isoviscous elliptic-paraboloid gap, strip
    integration; Hamrock, Schmid & Jacobson 2004). ``film_coef`` C_c of :func:`film_coefficient`; 0 when
    there is no film (zero speed)."""
    if film_coef <= 0.0:
        return 0.0
    return SQUEEZE_COEF * viscosity * contact.r_x**1.5 * contact.r_y**0.5 / film_coef


def series_squeeze_coefficient(d_inner: float, d_outer: float) -> float:
    """D of the ball's two contacts in series, c = (1/c_i + 1/c_o)^-1 = D Q^0.067 [N s/m / N^0.067]
    (spec 4.6; 0 when either is 0)."""
    if d_inner <= 0.0 or d_outer <= 0.0:
        return 0.0
    return 1.0 / (1.0 / d_inner + 1.0 / d_outer)


def rolling_force_coefficient(
    contact: ContactConstants,
    speed: float,
    viscosity: float,
    pressure_viscosity: float,
    e_reduced: float,
    thermal_factor: float = 1.0,
) -> float:
    """C_R [N / N^e_R] with the EHL rolling force F_R,c = C_R Q^e_R of a loaded contact,
    e_R = :data:`ROLLING_LOAD_EXPONENT` = 0.0126 + (1 - 0.0126)/3 = 0.34173 (spec 4.7).

    Goksem & Hargreaves (1978), line contact applied strip-wise across the contact width l = 2a
    (a = a_coef Q^(1/3) the semi-axis across the rolling direction): F_R = phi_T (4.318/alpha) (G U)^0.658
    W_l^0.0126 R_x l, W_l = Q/(E' R_x l); G U = alpha eta0 u / R_x. ``thermal_factor`` phi_T [-] (1 unless
    the Murch–Wilson factor of spec 4.5 is used). 0 at zero speed. The rolling force acts only at loaded
    contacts: F_R = C_R Q^e_R for Q > 0, 0 for Q = 0."""
    gu = pressure_viscosity * viscosity * speed / contact.r_x
    l_coef = 2.0 * contact.a_coef  # l = l_coef Q^(1/3)
    return (
        thermal_factor
        * (GH_COEF / pressure_viscosity)
        * gu**GH_GU
        * (e_reduced * contact.r_x) ** -GH_WL
        * contact.r_x
        * l_coef ** (1.0 - GH_WL)
    )


def rolling_force(load: float, coefficient: float) -> float:
    """F_R = C_R Q^e_R [N] for Q > 0, 0 otherwise (``coefficient`` from :func:`rolling_force_coefficient`)."""
    return coefficient * load**ROLLING_LOAD_EXPONENT if load > 0.0 else 0.0


@dataclass(frozen=True)
class SeriesFilm:
    """Film constants of one bearing's series ball at one speed (spec 4.3, 4.6, 4.7), SI units.

    ``coef_inner``, ``coef_outer`` C_i, C_o [m N^0.067] (h_c,c = C_c Q^-0.067); ``h_floor`` h_f =
    (C_i + C_o) Q_f^-0.067 [m]; ``x_floor`` x_f = (Q_f/K_b)^(2/3) [m]; ``stiffness`` K_b [N/m^1.5];
    ``squeeze`` D of the series damping c = D max(Q, Q_f)^0.067 [N s/m / N^0.067]; ``rolling_inner``,
    ``rolling_outer`` C_R of each contact [N / N^0.34173]; ``floor_load`` Q_f [N]."""

    coef_inner: float
    coef_outer: float
    h_floor: float
    x_floor: float
    stiffness: float
    squeeze: float
    rolling_inner: float
    rolling_outer: float
    floor_load: float

    def load(self, delta: float) -> tuple[float, float]:
        """(Q [N], dQ/dDelta [N/m]) of the series ball at approach ``delta`` [m] (:func:`film_load`)."""
        q, dq = film_load(float(delta), self.stiffness, self.h_floor, self.x_floor)
        return float(q), float(dq)

    def films(self, load: float) -> tuple[float, float]:
        """(h_c,i, h_c,o) [m] at ball load ``load`` [N] with the floor: C_c max(Q, Q_f)^-0.067."""
        q = max(load, self.floor_load) ** -FILM_LOAD_EXPONENT
        return self.coef_inner * q, self.coef_outer * q

    def damping(self, load: float) -> float:
        """Series squeeze damping c [N s/m] of a ball carrying ``load`` [N] (0 when unloaded)."""
        return self.squeeze * max(load, self.floor_load) ** FILM_LOAD_EXPONENT if load > 0.0 else 0.0


def series_film(
    bc,
    e_reduced: float,
    omega: float,
    pitch_diameter: float,
    viscosity: float,
    pressure_viscosity: float,
    floor_load: float,
    scale: float = 1.0,
) -> SeriesFilm:
    """:class:`SeriesFilm` of a bearing (``bc`` :class:`solver.geometry.BearingConstants`) at shaft speed
    ``omega`` [rad/s]: entrainment speed, film coefficients of both contacts (with ``scale`` phi_film),
    the floor (``floor_load`` Q_f [N]), squeeze and rolling coefficients."""
    u = entrainment_speed(omega, pitch_diameter, bc.gamma)
    args = (u, viscosity, pressure_viscosity, e_reduced)
    c_i = film_coefficient(bc.inner, *args, scale)
    c_o = film_coefficient(bc.outer, *args, scale)
    h_f, x_f = film_floor(c_i + c_o, bc.stiffness, floor_load)
    squeeze = series_squeeze_coefficient(
        squeeze_coefficient(bc.inner, viscosity, c_i), squeeze_coefficient(bc.outer, viscosity, c_o)
    )
    return SeriesFilm(
        c_i,
        c_o,
        h_f,
        x_f,
        bc.stiffness,
        squeeze,
        rolling_force_coefficient(bc.inner, *args),
        rolling_force_coefficient(bc.outer, *args),
        floor_load,
    )
