"""Reference path: the equations of motion written again in plain numpy, integrated with
``scipy.integrate.solve_ivp``. It shares only the parameter vector, the post-processing and the
friction-torque formulas (which have their own hand-computation tests) with the fast path; the
contact kinematics, forces, tractions, damping and equations of motion are independent code.
Used to cross-check the numba kernel and as the benchmark baseline.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from .api import SimulationResult, build_problem, summarise
from .ehl import FILM_LOAD_EXPONENT, FILM_X_EXPONENT, ROLLING_LOAD_EXPONENT
from .errors import SimulationDiverged
from .friction import FrictionSpec
from .friction.dispatch import friction_torque, friction_torque_contacts, friction_torque_rolling
from .friction.none import CODE as NO_FRICTION
from .integrate import N_STATS, ST_QMAX, ST_TORQUE_MAX, ST_TORQUE_MIN, ST_UNLOADED_SUM, accumulate_torque
from .layout import (
    CHANNEL_STATE_INDEX,
    N_DOF,
    N_STATE,
    P_A0,
    P_AF,
    P_AL,
    P_AR,
    P_BALL_OFF,
    P_BCF_A4O,
    P_BCF_A5O,
    P_BCF_FC,
    P_BCF_KI,
    P_BCF_KO,
    P_BCF_ON,
    P_BCF_RHO_I,
    P_BCF_RHO_O,
    P_BCF_TOL,
    P_CB,
    P_CH,
    P_EHL_CF,
    P_EHL_CFI,
    P_EHL_CFO,
    P_EHL_HF,
    P_EHL_HFI,
    P_EHL_HFO,
    P_EHL_XF,
    P_EHL_XFI,
    P_EHL_XFO,
    P_FRIC_CODE,
    P_FRIC_OFF,
    P_FX,
    P_FY,
    P_FZ,
    P_GX,
    P_GY,
    P_GZ,
    P_IT,
    P_IZ,
    P_KB,
    P_KH,
    P_M_IND,
    P_MH,
    P_MR,
    P_OMEGA,
    P_OMEGA_B,
    P_OMEGA_C,
    P_RC,
    P_RI,
    P_RR_ON,
    P_SHARING,
    P_SPLIT_A4,
    P_SPLIT_A5,
    P_SPLIT_ARI,
    P_SPLIT_ARO,
    P_SR0,
    P_THETA0,
    P_UNB_A,
    P_UNB_C,
    P_UNB_F,
    P_UNB_S,
    P_UNBC_C,
    P_UNBC_M,
    P_UNBC_S,
    P_WAV_OFF,
    P_Z,
)
from .params import OperatingPoint, RotorBearingSystem, SimulationSettings

REFERENCE_RTOL = 1e-6  # solve_ivp relative tolerance (issue: RK45, rtol 1e-6)
# The state integrated is the deviation eta = y - y0 from the initial (static) state, so that the
# tolerances apply to the vibration itself: at 50 N axial load the vibration displacements are of
# order 1e-14 m against a static deflection of 1e-6 m, far below what rtol = 1e-6 on y resolves.
REFERENCE_ATOL_POSITION = 1e-22  # [m, rad]
REFERENCE_ATOL_VELOCITY = 1e-19  # [m/s, rad/s]


def traction_forces(
    torque: float,
    q: np.ndarray,
    mode: float,
    m_ind: float = 0.0,
    a4: float = 0.0,
    a5: float = 0.0,
    q_o: np.ndarray | None = None,
    a4o: float = 0.0,
    a5o: float = 0.0,
    ar_i: float = 0.0,
    ar_o: float = 0.0,
) -> np.ndarray:
    """Per-ball traction torques T_j r_c [N m] (Z,) of a bearing with friction torque ``torque`` [N m] and
    ball loads ``q`` [N]: mode 0 "load" (T_j r_c = M Q_j / sum Q), 1 "uniform" (M / Z), 2 "split"
    (physics-spec-realism section 5.2: M_ind / Z + a4 Q_j^(4/3) + a5 Q_j^(5/3) + the rest of M by load,
    with (a4, a5) a model's own per-ball terms, zero for models shared by load). Sums to ``torque``.
    With the ball centrifugal force ``q`` are the inner-contact loads and ``q_o`` the outer ones; the part
    (a4o, a5o) of (a4, a5) that belongs to the outer contact then takes Q_o (spec 3.2). (ar_i, ar_o): the
    per-ball EHL rolling terms ar_i Q_i^e_R + ar_o Q_o^e_R of loaded contacts (spec 4.7, 5.2), in "split"."""
    z = q.size
    if mode > 1.5:
        if q_o is None:
            own = a4 * q ** (4.0 / 3.0) + a5 * q ** (5.0 / 3.0)
        else:
            own = (
                (a4 - a4o) * q ** (4.0 / 3.0)
                + (a5 - a5o) * q ** (5.0 / 3.0)
                + a4o * q_o ** (4.0 / 3.0)
                + a5o * q_o ** (5.0 / 3.0)
            )
        if ar_i != 0.0 or ar_o != 0.0:
            q_out = q if q_o is None else q_o
            own = own + ar_i * np.where(q > 0.0, q, 0.0) ** ROLLING_LOAD_EXPONENT
            own = own + ar_o * np.where(q_out > 0.0, q_out, 0.0) ** ROLLING_LOAD_EXPONENT
        return m_ind / z + own + (torque - m_ind - own.sum()) * q / q.sum()
    if mode > 0.5:
        return np.full(z, torque / z)
    return torque * q / q.sum()


def unbalance_force(t: float, p: np.ndarray) -> np.ndarray:
    """(F_x, F_y) [N] of the static unbalance at time ``t`` (physics-spec-realism 1.2), from the amplitude
    U Omega^2 and phase angle of ``p``: U Omega^2 (cos(Omega t + phi_u), sin(Omega t + phi_u))."""
    phi = p[P_OMEGA] * t + np.arctan2(p[P_UNB_S], p[P_UNB_C])
    return p[P_UNB_F] * np.array([np.cos(phi), np.sin(phi)])


def unbalance_moment(t: float, p: np.ndarray) -> np.ndarray:
    """(M_x, M_y) [N m] of the static unbalance in its plane a_u plus the couple unbalance at time ``t``."""
    f = unbalance_force(t, p)
    phi_c = p[P_OMEGA] * t + np.arctan2(p[P_UNBC_S], p[P_UNBC_C])
    m = p[P_UNBC_M]
    return np.array([-p[P_UNB_A] * f[1] - m * np.sin(phi_c), p[P_UNB_A] * f[0] + m * np.cos(phi_c)])


def ball_waviness_numpy(p: np.ndarray, bearing: int, z: int, t: float) -> np.ndarray:
    """The ball-waviness part of dD_j(t) [m] (Z,) of ``bearing`` at time ``t``: 2 sum_{p even} A^b_j,p
    cos(p omega_b t + phi) (physics-spec-realism 2.2), read from the ball part of the waviness block of ``p``
    (after the diameter deviations) and summed with cosines; zeros without it."""
    out = np.zeros(z)
    if p[P_WAV_OFF] < 0 or p[P_OMEGA_B] <= 0.0:
        return out
    base = int(p[P_FRIC_OFF] + p[P_WAV_OFF])
    bb = base + 4 + 2 * int(p[base : base + 4].sum()) + 2 * z
    n_q = p[bb : bb + 2].astype(int)
    start = bb + 2 + (0 if bearing == 0 else 2 * z * n_q[0])
    ab = p[start : start + 2 * z * n_q[bearing]].reshape(z, n_q[bearing], 2)
    spin = p[P_OMEGA_B] * t
    for q in range(n_q[bearing]):
        a, b = ab[:, q, 0], ab[:, q, 1]
        out += np.hypot(a, b) * np.cos(2 * (q + 1) * spin + np.arctan2(b, a))
    return out


def waviness_numpy(p: np.ndarray, bearing: int, theta: np.ndarray, t: float) -> np.ndarray:
    """w_i,j + w_o,j + dD_j [m] of the balls at angles ``theta`` (Z,) of ``bearing`` at time ``t``
    (physics-spec-realism 2.2), read from the waviness block of ``p`` and summed with cosines."""
    if p[P_WAV_OFF] < 0:
        return np.zeros_like(theta)
    base = int(p[P_FRIC_OFF] + p[P_WAV_OFF])
    orders = p[base : base + 4].astype(int)
    starts = base + 4 + 2 * np.r_[0, np.cumsum(orders)]
    shaft = p[P_OMEGA] * t
    w = p[starts[4] + bearing * theta.size : starts[4] + (bearing + 1) * theta.size].copy()
    for race, x in ((0, theta - shaft), (1, theta)):
        i = 2 * bearing + race
        ab = p[starts[i] : starts[i] + 2 * orders[i]].reshape(-1, 2)
        for q, (a, b) in enumerate(ab, start=1):
            w += np.hypot(a, b) * np.cos(q * x + np.arctan2(b, a))
    return w + ball_waviness_numpy(p, bearing, theta.size, t)


def waviness_parts_numpy(p: np.ndarray, bearing: int, theta: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(inner, outer) profile terms [m] (Z,) of the balls at angles ``theta`` of ``bearing`` at time ``t``:
    each race's waviness plus half the ball-diameter term (physics-spec-realism 2.2 with section 3)."""
    z = theta.size
    inner = np.zeros(z)
    outer = np.zeros(z)
    if p[P_WAV_OFF] < 0:
        return inner, outer
    base = int(p[P_FRIC_OFF] + p[P_WAV_OFF])
    orders = p[base : base + 4].astype(int)
    starts = base + 4 + 2 * np.r_[0, np.cumsum(orders)]
    half_dd = 0.5 * (p[starts[4] + bearing * z : starts[4] + (bearing + 1) * z] + ball_waviness_numpy(p, bearing, z, t))
    for race, x, w in ((0, theta - p[P_OMEGA] * t, inner), (1, theta, outer)):
        i = 2 * bearing + race
        ab = p[starts[i] : starts[i] + 2 * orders[i]].reshape(-1, 2)
        for q, (a, b) in enumerate(ab, start=1):
            w += np.hypot(a, b) * np.cos(q * x + np.arctan2(b, a))
    return inner + half_dd, outer + half_dd


BALL_MAX_NEWTON = 200  # Newton iterations of the reference's per-ball solve at most
BALL_MIN_STEP = 2.0**-30  # smallest backtracking factor [-]


def ball_equilibrium_numpy(
    s_r: np.ndarray, s_a: np.ndarray, w_i: np.ndarray, w_o: np.ndarray, p: np.ndarray
) -> tuple[np.ndarray, ...]:
    """The per-ball equilibrium of physics-spec-realism 3.2, written again for the reference: for every ball
    (arrays (Z,): inner-groove centre ``s_r, s_a`` [m] from the outer-groove centre, profile terms
    ``w_i, w_o`` [m]) the minimiser X of the convex V(X) = (2/5) K_o delta_o^2.5 + (2/5) K_i delta_i^2.5
    - F_c X_r, by Newton's method with a backtracking line search on the force residual (spec 3.2) from
    the ball halfway into the series approach on the line of centres, to a force residual below the
    packed tolerance.

    With the EHL film (``p[P_EHL_XF] > 0``; physics-spec-realism 4.3 "with section 3") each contact's load is
    the film law's, Q_c = K_c (Delta_c + h_c,c(Q_c))^1.5 (:func:`contact_law_numpy`, bisection), Delta_c
    not clamped, and the start measures the series approach from the lift-off points (+ h_f,i + h_f,o).

    Returns (Q_i, cos a_i, sin a_i, Q_o, cos a_o, sin a_o) (Z,) each."""
    fc, k_i, k_o = p[P_BCF_FC], p[P_BCF_KI], p[P_BCF_KO]
    rho_i, rho_o = p[P_BCF_RHO_I], p[P_BCF_RHO_O]
    if p[P_EHL_XF] > 0.0:
        return ball_equilibrium_film_numpy(s_r, s_a, w_i, w_o, p)
    s = np.stack([s_r, s_a], axis=1)
    dist = np.linalg.norm(s, axis=1)
    x = s / dist[:, None] * (rho_o - w_o + 0.5 * np.maximum(dist - rho_i - rho_o + w_i + w_o, 0.0))[:, None]
    x[:, 0] += (fc / k_o) ** (2.0 / 3.0)

    def parts(x):
        l_o = np.linalg.norm(x, axis=1)
        d = s - x
        l_i = np.linalg.norm(d, axis=1)
        e_o = np.clip(l_o - rho_o + w_o, 0.0, None)
        e_i = np.clip(l_i - rho_i + w_i, 0.0, None)
        return l_o, l_i, x / l_o[:, None], d / l_i[:, None], e_o, e_i

    def gradient(x):
        _, _, n_o, n_i, e_o, e_i = parts(x)
        g = (k_o * e_o**1.5)[:, None] * n_o - (k_i * e_i**1.5)[:, None] * n_i
        g[:, 0] -= fc
        return g

    eye = np.eye(2)
    for _ in range(BALL_MAX_NEWTON):
        g = gradient(x)
        if np.abs(g).max() < p[P_BCF_TOL]:
            break
        l_o, l_i, n_o, n_i, e_o, e_i = parts(x)
        h = np.zeros((x.shape[0], 2, 2))
        for n, length, e, k in ((n_o, l_o, e_o, k_o), (n_i, l_i, e_i, k_i)):
            nn = n[:, :, None] * n[:, None, :]
            h += (1.5 * k * np.sqrt(e))[:, None, None] * nn + (k * e**1.5 / length)[:, None, None] * (eye - nn)
        h += 1e-300 * eye  # both contacts open with F_c = 0: no step
        step = -np.linalg.solve(h, g[:, :, None])[:, :, 0]
        r0 = np.linalg.norm(g, axis=1)
        lam = np.ones(x.shape[0])
        while True:
            xn = x + lam[:, None] * step
            bad = np.linalg.norm(gradient(xn), axis=1) >= r0
            bad &= lam > BALL_MIN_STEP
            if not bad.any():
                break
            lam = np.where(bad, 0.5 * lam, lam)
        x = x + lam[:, None] * step
    _, _, n_o, n_i, e_o, e_i = parts(x)
    return k_i * e_i**1.5, n_i[:, 0], n_i[:, 1], k_o * e_o**1.5, n_o[:, 0], n_o[:, 1]


FILM_BISECTIONS = 80  # halvings of [x_f, Delta + h_f] (width <= h_f): far below the ulp of x


def contact_law_numpy(delta: np.ndarray, k: float, h_f: float, x_f: float) -> tuple[np.ndarray, np.ndarray]:
    """(Q [N], dQ/dDelta [N/m]) of one contact's film law Q = K x^1.5 at geometric approaches ``delta`` [m]
    (physics-spec-realism 4.3; written again for the reference): the root x of x - h_f (x/x_f)^-0.1005 = Delta
    by bisection for x >= x_f, x = max(Delta + h_f, 0) below; dQ/dDelta = 1.5 K x^0.5 / (1 + 0.1005 h/x)
    above the floor (h the film there), 1.5 K x^0.5 below."""
    e = FILM_X_EXPONENT
    below = delta + h_f <= x_f
    lo = np.full(delta.shape, x_f)
    hi = np.maximum(delta + h_f, x_f)
    for _ in range(FILM_BISECTIONS):
        mid = 0.5 * (lo + hi)
        short = mid - h_f * (mid / x_f) ** -e < delta
        lo = np.where(short, mid, lo)
        hi = np.where(short, hi, mid)
    above = 0.5 * (lo + hi)
    x = np.where(below, np.clip(delta + h_f, 0.0, None), above)
    h = h_f * (np.maximum(x, x_f) / x_f) ** -e
    dq = 1.5 * k * np.sqrt(x) / np.where(below, 1.0, 1.0 + e * h / np.maximum(x, 1e-300))
    return k * x**1.5, dq


def ball_equilibrium_film_numpy(
    s_r: np.ndarray, s_a: np.ndarray, w_i: np.ndarray, w_o: np.ndarray, p: np.ndarray
) -> tuple[np.ndarray, ...]:
    """:func:`ball_equilibrium_numpy` with the per-contact EHL film (physics-spec-realism 4.3 "with section
    3"): Newton on the ball centre X with the film laws' Q_c, dQ_c/dDelta_c in the gradient and the Hessian,
    backtracking on the force residual, from the ball on the line of centres with half the series approach
    measured from the lift-off points (A - A0 + w + h_f,i + h_f,o) at the outer contact, raised radially by
    (F_c/K_o)^(2/3)."""
    fc, k_i, k_o = p[P_BCF_FC], p[P_BCF_KI], p[P_BCF_KO]
    rho_i, rho_o = p[P_BCF_RHO_I], p[P_BCF_RHO_O]
    h_fi, x_fi, h_fo, x_fo = p[P_EHL_HFI], p[P_EHL_XFI], p[P_EHL_HFO], p[P_EHL_XFO]
    s = np.stack([s_r, s_a], axis=1)
    dist = np.linalg.norm(s, axis=1)
    lift = np.maximum(dist - rho_i - rho_o + w_i + w_o + h_fi + h_fo, 0.0)
    x = s / dist[:, None] * (rho_o - w_o - h_fo + 0.5 * lift)[:, None]
    x[:, 0] += (fc / k_o) ** (2.0 / 3.0)

    def parts(x):
        l_o = np.linalg.norm(x, axis=1)
        d = s - x
        l_i = np.linalg.norm(d, axis=1)
        q_o, dq_o = contact_law_numpy(l_o - rho_o + w_o, k_o, h_fo, x_fo)
        q_i, dq_i = contact_law_numpy(l_i - rho_i + w_i, k_i, h_fi, x_fi)
        return l_o, l_i, x / l_o[:, None], d / l_i[:, None], q_o, dq_o, q_i, dq_i

    def gradient(x):
        _, _, n_o, n_i, q_o, _, q_i, _ = parts(x)
        g = q_o[:, None] * n_o - q_i[:, None] * n_i
        g[:, 0] -= fc
        return g

    eye = np.eye(2)
    for _ in range(BALL_MAX_NEWTON):
        g = gradient(x)
        if np.abs(g).max() < p[P_BCF_TOL]:
            break
        l_o, l_i, n_o, n_i, q_o, dq_o, q_i, dq_i = parts(x)
        h = np.zeros((x.shape[0], 2, 2))
        for n, length, q, dq in ((n_o, l_o, q_o, dq_o), (n_i, l_i, q_i, dq_i)):
            nn = n[:, :, None] * n[:, None, :]
            h += dq[:, None, None] * nn + (q / length)[:, None, None] * (eye - nn)
        h += 1e-300 * eye
        step = -np.linalg.solve(h, g[:, :, None])[:, :, 0]
        r0 = np.linalg.norm(g, axis=1)
        lam = np.ones(x.shape[0])
        while True:
            xn = x + lam[:, None] * step
            bad = np.linalg.norm(gradient(xn), axis=1) >= r0
            bad &= lam > BALL_MIN_STEP
            if not bad.any():
                break
            lam = np.where(bad, 0.5 * lam, lam)
        x = x + lam[:, None] * step
    _, _, n_o, n_i, q_o, _, q_i, _ = parts(x)
    return q_i, n_i[:, 0], n_i[:, 1], q_o, n_o[:, 0], n_o[:, 1]


def ball_loads_numpy(approach: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Series ball loads Q [N] (Z,) at the approaches ``approach`` = A - A0 + waviness [m] (Z,): dry
    K_b max(delta, 0)^1.5, or with the EHL film (physics-spec-realism 4.3; p[P_EHL_XF] > 0) the root of
    x - h_f (x / x_f)^-0.1005 = delta by bisection above the floor (x >= x_f) and x = delta + h_f below it,
    Q = K_b x^1.5 (written again here, independent of solver.ehl's Newton)."""
    k = p[P_KB]
    x_f = p[P_EHL_XF]
    if x_f <= 0.0:
        return k * np.clip(approach, 0.0, None) ** 1.5
    h_f = p[P_EHL_HF]
    below = approach + h_f <= x_f
    lo = np.full(approach.shape, x_f)
    hi = np.maximum(approach + h_f, x_f)
    for _ in range(FILM_BISECTIONS):
        mid = 0.5 * (lo + hi)
        short = mid - h_f * (mid / x_f) ** -FILM_X_EXPONENT < approach
        lo = np.where(short, mid, lo)
        hi = np.where(short, hi, mid)
    x = np.where(below, np.clip(approach + h_f, 0.0, None), 0.5 * (lo + hi))
    return k * x**1.5


SQUEEZE_TIME_STEP = 1e-7  # [s] central difference in time of the approach, for the film damping's rate


def approaches_numpy(t: float, pos: np.ndarray, p: np.ndarray, bearing: int) -> np.ndarray:
    """A_j - A0 + waviness [m] (Z,) of the balls of ``bearing`` at time ``t`` and positions ``pos`` (11,)."""
    z = int(p[P_Z])
    off = int(p[P_BALL_OFF])
    theta = p[P_THETA0] + p[P_OMEGA_C] * t + np.arctan2(p[off + z : off + 2 * z], p[off : off + z])
    c, s = np.cos(theta), np.sin(theta)
    a = (p[P_AL], p[P_AR])[bearing]
    h = 5 + 3 * bearing
    x_r, y_r, z_r, thx, thy = pos[:5]
    s_r = p[P_SR0] + (x_r + a * thy - pos[h]) * c + (y_r - a * thx - pos[h + 1]) * s
    s_a = z_r - pos[h + 2] + p[P_RI] * (thx * s - thy * c)
    return np.hypot(s_r, s_a) - p[P_A0] + waviness_numpy(p, bearing, theta, t)


def approach_rates_numpy(t: float, y: np.ndarray, p: np.ndarray, bearing: int) -> np.ndarray:
    """d/dt (A_j - A0 + waviness) [m/s] (Z,) by a central difference in time along the state's velocity
    (orbit, ring motion and waviness together)."""
    eps = SQUEEZE_TIME_STEP
    pos, vel = y[:N_DOF], y[N_DOF:]
    return (
        approaches_numpy(t + eps, pos + eps * vel, p, bearing) - approaches_numpy(t - eps, pos - eps * vel, p, bearing)
    ) / (2.0 * eps)


def film_damping_numpy(t: float, y: np.ndarray, p: np.ndarray, bearing: int, q: np.ndarray) -> np.ndarray:
    """Squeeze-film damping force along each ball's normal [N] (Z,) (physics-spec-realism 4.6; 0 when off):
    c(Q) dDelta/dt for loaded balls, c = c_f (max(Q, Q_f)/Q_f)^0.067."""
    if p[P_EHL_CF] <= 0.0:
        return np.zeros_like(q)
    q_f = p[P_KB] * p[P_EHL_XF] ** 1.5
    c = p[P_EHL_CF] * (np.maximum(q, q_f) / q_f) ** FILM_LOAD_EXPONENT
    return np.where(q > 0.0, c * approach_rates_numpy(t, y, p, bearing), 0.0)


def ball_film_damping_numpy(
    t: float, y: np.ndarray, p: np.ndarray, bearing: int, q_i: np.ndarray, q_o: np.ndarray
) -> np.ndarray:
    """The same with the per-ball equilibrium (section 3): the damping force [N] (Z,) along the line of the groove
    centres, both contacts in series on their own loads, c = (1/c_i + 1/c_o)^-1 with c_c = c_c(Q_f)
    (max(Q_c, Q_f)/Q_f)^0.067 (Q_f = K_c x_f,c^1.5), on the rate of the ball's total approach; for balls with a
    loaded inner contact, and at least -Q_i."""
    if p[P_EHL_CFI] <= 0.0:
        return np.zeros_like(q_i)
    q_fi = p[P_BCF_KI] * p[P_EHL_XFI] ** 1.5
    q_fo = p[P_BCF_KO] * p[P_EHL_XFO] ** 1.5
    c_i = p[P_EHL_CFI] * (np.maximum(q_i, q_fi) / q_fi) ** FILM_LOAD_EXPONENT
    c_o = p[P_EHL_CFO] * (np.maximum(q_o, q_fo) / q_fo) ** FILM_LOAD_EXPONENT
    c = 1.0 / (1.0 / c_i + 1.0 / c_o)
    return np.where(q_i > 0.0, np.maximum(c * approach_rates_numpy(t, y, p, bearing), -q_i), 0.0)


def rhs_numpy(t: float, y: np.ndarray, p: np.ndarray):
    """dy/dt (22,) and per-bearing (torque [N m], max ball load [N], unloaded balls) at (t, y)."""
    z = int(p[P_Z])
    off = int(p[P_BALL_OFF])
    phi = np.arctan2(p[off + z : off + 2 * z], p[off : off + z])
    theta = p[P_THETA0] + p[P_OMEGA_C] * t + phi
    c, s = np.cos(theta), np.sin(theta)
    pos, vel = y[:N_DOF], y[N_DOF:]
    x_r, y_r, z_r, thx, thy = pos[:5]
    dy = np.empty(N_STATE)
    dy[:N_DOF] = vel
    total_f = np.zeros(3)
    total_m = np.zeros(2)
    info = []
    for k, a in enumerate((p[P_AL], p[P_AR])):
        h = 5 + 3 * k
        u = np.array([x_r + a * thy - pos[h], y_r - a * thx - pos[h + 1], z_r - pos[h + 2]])
        du = np.array([vel[0] + a * vel[4] - vel[h], vel[1] - a * vel[3] - vel[h + 1], vel[2] - vel[h + 2]])
        s_r = p[P_SR0] + u[0] * c + u[1] * s
        s_a = u[2] + p[P_RI] * (thx * s - thy * c)
        dist = np.hypot(s_r, s_a)  # A_j, the groove centres' distance
        centrifugal = p[P_BCF_ON] > 0.5
        if centrifugal:  # per-ball two-contact equilibrium (physics-spec-realism 3.2)
            w_i, w_o = waviness_parts_numpy(p, k, theta, t)
            q, cos_a, sin_a, q_o, cos_o, sin_o = ball_equilibrium_numpy(s_r, s_a, w_i, w_o, p)
            # housing force less the rotor's reaction: sum Q_o n_o - Q_i n_i, in x, y, z
            d_r = q_o * cos_o - q * cos_a
            housing_extra = np.array([(d_r * c).sum(), (d_r * s).sum(), (q_o * sin_o - q * sin_a).sum()])
            # film damping along the line of the groove centres, from ring to ring through the ball (spec 4.6)
            f_d = ball_film_damping_numpy(t, y, p, k, q, q_o)
            f_n = q
        else:
            q = ball_loads_numpy(dist - p[P_A0] + waviness_numpy(p, k, theta, t), p)
            cos_a, sin_a = s_r / dist, s_a / dist
            q_o = q
            housing_extra = np.zeros(3)
            f_n = np.where(q > 0.0, np.maximum(q + film_damping_numpy(t, y, p, k, q), 0.0), 0.0)
        f = np.stack([-f_n * cos_a * c, -f_n * cos_a * s, -f_n * sin_a])  # (3, Z) on the inner ring
        if centrifugal:
            f = f - np.stack([f_d * s_r / dist * c, f_d * s_r / dist * s, f_d * s_a / dist])
        arm = np.stack([p[P_RI] * c, p[P_RI] * s, np.full(z, a)])  # (3, Z) from the COG
        force = f.sum(axis=1)
        torque = 0.0
        if int(p[P_FRIC_CODE]) != NO_FRICTION and q.sum() > 0.0:
            f_r = float(np.hypot(force[0], force[1]))
            if p[P_RR_ON] > 0.5:  # EHL rolling resistance (physics-spec-realism 4.7): Q^e_R of the loaded contacts
                code, off = int(p[P_FRIC_CODE]), int(p[P_FRIC_OFF])
                qr_i = np.where(q > 0.0, np.abs(q) ** ROLLING_LOAD_EXPONENT, 0.0)
                qr_o = np.where(q_o > 0.0, np.abs(q_o) ** ROLLING_LOAD_EXPONENT, 0.0)
                args = (code, p, off, f_r, abs(float(force[2])), q, np.cbrt(q), q_o, np.cbrt(q_o), qr_i, qr_o)
                torque = friction_torque_rolling(*args)
            elif centrifugal:
                code, off = int(p[P_FRIC_CODE]), int(p[P_FRIC_OFF])
                f_a = abs(float(force[2]))
                torque = friction_torque_contacts(code, p, off, f_r, f_a, q, np.cbrt(q), q_o, np.cbrt(q_o))
            else:
                torque = friction_torque(
                    int(p[P_FRIC_CODE]), p, int(p[P_FRIC_OFF]), f_r, abs(float(force[2])), q, np.cbrt(q)
                )
            if p[P_OMEGA] > 0.0 and torque != 0.0:
                traction = (
                    traction_forces(
                        torque,
                        q,
                        p[P_SHARING],
                        p[P_M_IND],
                        p[P_SPLIT_A4],
                        p[P_SPLIT_A5],
                        q_o if centrifugal else None,
                        p[P_BCF_A4O],
                        p[P_BCF_A5O],
                        p[P_SPLIT_ARI],
                        p[P_SPLIT_ARO],
                    )
                    / p[P_RC]
                )
                f = f + np.stack([traction * s, -traction * c, np.zeros(z)])
        moment = np.cross(arm.T, f.T).sum(axis=0)[:2]
        force = f.sum(axis=1) - p[P_CB] * du
        moment = moment + np.array([a * p[P_CB] * du[1], -a * p[P_CB] * du[0]])
        total_f += force
        total_m += moment
        dy[N_DOF + h : N_DOF + h + 3] = (
            -force + housing_extra - p[P_KH] * pos[h : h + 3] - p[P_CH] * vel[h : h + 3]
        ) / p[P_MH]
        info.append((torque, float(q.max()), int((q <= 0.0).sum())))
    total_f[:2] += unbalance_force(t, p)
    total_m += unbalance_moment(t, p)
    ext = np.array([p[P_FX], p[P_FY], p[P_FZ]])
    gravity = p[P_MR] * np.array([p[P_GX], p[P_GY], p[P_GZ]])
    dy[N_DOF : N_DOF + 3] = (total_f + gravity + ext) / p[P_MR]
    gyro = p[P_IZ] * p[P_OMEGA]
    dy[N_DOF + 3] = (total_m[0] - gyro * vel[4] - p[P_AF] * p[P_FY]) / p[P_IT]
    dy[N_DOF + 4] = (total_m[1] + gyro * vel[3] + p[P_AF] * p[P_FX]) / p[P_IT]
    return dy, info


def simulate_reference(
    system: RotorBearingSystem,
    operating: OperatingPoint | None = None,
    friction: "str | FrictionSpec" = "none",
    settings: SimulationSettings | None = None,
    rtol: float = REFERENCE_RTOL,
    method: str = "RK45",
) -> SimulationResult:
    """:func:`solver.simulate` through ``solve_ivp`` (adaptive ``method``, tolerance ``rtol``), sampled
    at the same instants as the fast kernel. Much slower; for cross-checks and benchmarks."""
    operating = operating or OperatingPoint()
    settings = settings or SimulationSettings()
    p, bc, y0 = build_problem(system, operating, friction, settings)
    atol = np.r_[np.full(N_DOF, REFERENCE_ATOL_POSITION), np.full(N_DOF, REFERENCE_ATOL_VELOCITY)]
    t_eval = (settings.n_settle + np.arange(settings.n_window)) * settings.dt
    t0 = time.perf_counter()
    sol = solve_ivp(
        lambda t, eta: rhs_numpy(t, y0 + eta, p)[0],
        (0.0, t_eval[-1]),
        np.zeros_like(y0),
        method=method,
        t_eval=t_eval,
        rtol=rtol,
        atol=atol,
    )
    wall = time.perf_counter() - t0
    if sol.status != 0 or not np.all(np.isfinite(sol.y)) or np.abs(sol.y[:N_DOF]).max() > settings.max_displacement:
        raise SimulationDiverged(
            float(sol.t[-1]) if sol.t.size else 0.0, f"solve_ivp failed: {sol.message}", settings.max_displacement
        )
    n_w = t_eval.size
    channels = np.empty((n_w, CHANNEL_STATE_INDEX.size))
    stats = np.zeros((2, N_STATS))
    stats[:, ST_TORQUE_MIN] = np.inf
    stats[:, ST_TORQUE_MAX] = -np.inf
    for i in range(n_w):
        dy, info = rhs_numpy(t_eval[i], y0 + sol.y[:, i], p)
        channels[i] = dy[CHANNEL_STATE_INDEX]
        for b, (m, q_max, unloaded) in enumerate(info):
            accumulate_torque(stats, b, i + 1, m)
            stats[b, ST_TORQUE_MIN] = min(stats[b, ST_TORQUE_MIN], m)
            stats[b, ST_TORQUE_MAX] = max(stats[b, ST_TORQUE_MAX], m)
            stats[b, ST_QMAX] = max(stats[b, ST_QMAX], q_max)
            stats[b, ST_UNLOADED_SUM] += unloaded
    states = (y0[:, None] + sol.y).T.copy() if settings.store_signals else None
    return summarise(channels, stats, states, system, operating, bc, settings, wall)
