"""Quasi-static equilibrium: one bearing under given loads, and the whole rotor system.

Both use the shared contact kinematics of :mod:`solver.geometry` (the system path through the
dynamics right-hand side with zero velocities), so static and dynamic answers cannot disagree.
The equations are solved by Levenberg–Marquardt from a Stribeck-type initial guess, then
polished by Newton iterations with a central-difference Jacobian.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from .errors import EquilibriumError, ParameterError
from .geometry import (
    BALL_NEWTON_COLD,
    BearingConstants,
    ball_angles,
    ball_contacts_centrifugal,
    ball_contacts_centrifugal_film,
    ball_equilibrium_constants,
    bearing_constants,
    ring_contacts,
)
from .layout import N_DOF, N_STATE, masses
from .params import OperatingPoint, RotorBearingSystem, SimulationSettings, field_info

# The loads a bearing may be given are the operating point's external-force range [N]
# (solver.params.OperatingPoint.force_*), so the static and the dynamic solver accept the same inputs.
LOAD_BOUND = float(field_info(OperatingPoint(), "force_x")["hi"])
# Tilting moment bound [N m]: LOAD_BOUND on a 1 m lever (beyond any bearing of the parameter ranges).
MOMENT_BOUND = LOAD_BOUND * 1.0
# An equilibrium whose displacement (m) or tilt (rad) exceeds this is refused: the same guard, with the
# same default, as the dynamics' divergence check (solver.params.SimulationSettings.max_displacement).
MAX_DISPLACEMENT = SimulationSettings.__dataclass_fields__["max_displacement"].default

STRIBECK_FACTOR = 4.37  # Q_max ~ 4.37 F_r / Z for zero clearance (Stribeck); used for the initial guess only
RESIDUAL_TOL = 1e-11  # relative residual at which Newton polishing stops


@dataclass(frozen=True)
class BearingEquilibrium:
    """Equilibrium of one bearing: inner-ring displacement against the outer ring.

    ``displacement`` (u_x, u_y, u_z) [m]; ``tilt`` (theta_x, theta_y) [rad]; ``ball_angles`` (Z,)
    [rad]; ``ball_loads`` (Z,) [N] and ``contact_angles`` (Z,) [rad] at the inner contacts;
    ``residual`` relative force residual; ``outer_loads``, ``outer_contact_angles`` (Z,) [N, rad] at the
    outer contacts, which differ with the ball centrifugal force (physics-spec-realism 3; None: equal to
    the inner ones).
    """

    displacement: tuple
    tilt: tuple
    ball_angles: np.ndarray
    ball_loads: np.ndarray
    contact_angles: np.ndarray
    residual: float
    outer_loads: np.ndarray | None = None
    outer_contact_angles: np.ndarray | None = None

    @property
    def outer_ball_loads(self) -> np.ndarray:
        """Outer-contact loads (Z,) [N]."""
        return self.ball_loads if self.outer_loads is None else self.outer_loads

    @property
    def outer_angles(self) -> np.ndarray:
        """Outer-contact angles (Z,) [rad]."""
        return self.contact_angles if self.outer_contact_angles is None else self.outer_contact_angles

    @property
    def max_ball_load(self) -> float:
        return float(self.ball_loads.max())

    @property
    def n_loaded(self) -> int:
        return int((self.ball_loads > 0).sum())

    def to_dict(self) -> dict:
        return {
            "displacement_m": list(self.displacement),
            "tilt_rad": list(self.tilt),
            "ball_angles_deg": np.degrees(self.ball_angles).tolist(),
            "ball_loads_N": self.ball_loads.tolist(),
            "contact_angles_deg": np.degrees(self.contact_angles).tolist(),
            "outer_ball_loads_N": self.outer_ball_loads.tolist(),
            "outer_contact_angles_deg": np.degrees(self.outer_angles).tolist(),
            "max_ball_load_N": self.max_ball_load,
            "loaded_balls": self.n_loaded,
            "relative_residual": self.residual,
        }


def _contacts(x, bc: BearingConstants, cos_t, sin_t, bcf=None, outer=False, film=(0.0, 0.0)):
    """Ball loads, contact-angle cosines and sines (Z,) and the ring force (F_x, F_y, F_z, M_x, M_y)
    for the relative displacement ``x`` = (u_x, u_y, u_z, theta_x, theta_y) of a bearing at axial position 0.

    ``bcf``: the per-ball equilibrium's constants (:meth:`~solver.geometry.BallEquilibriumConstants.as_tuple`)
    when the ball centrifugal force is on (the loads and angles are then the inner contacts'; with
    ``outer`` also the outer loads, cosines and sines are returned after them), None for the series law;
    followed by :meth:`~solver.geometry.BallEquilibriumConstants.film_tuple` (13 values) with the EHL film
    inside the per-ball equilibrium (physics-spec-realism 4.3 "with section 3").
    ``film`` (h_f, x_f) [m]: the series-ball EHL floor (physics-spec-realism 4.3; x_f = 0: dry)."""
    z = cos_t.size
    q, q13, ca, sa = np.zeros(z), np.zeros(z), np.zeros(z), np.zeros(z)
    if bcf is None:
        out = ring_contacts(
            x[0],
            x[1],
            x[2],
            x[3],
            x[4],
            0.0,
            cos_t,
            sin_t,
            bc.stiffness,
            np.cbrt(bc.stiffness),
            bc.a0 * math.cos(bc.alpha0),
            bc.a0,
            bc.r_inner_centre,
            q,
            q13,
            ca,
            sa,
            float(film[0]),
            float(film[1]),
        )
        if outer:
            return q, ca, sa, np.array(out[:5]), q, ca, sa
        return q, ca, sa, np.array(out[:5])
    q_o, co, so = np.zeros(z), np.zeros(z), np.zeros(z)
    if len(bcf) == 13:
        out = ball_contacts_centrifugal_film(
            x[0],
            x[1],
            x[2],
            x[3],
            x[4],
            0.0,
            cos_t,
            sin_t,
            bc.a0 * math.cos(bc.alpha0),
            bc.r_inner_centre,
            tuple(bcf[:9]),
            tuple(bcf[9:]),
            BALL_NEWTON_COLD,
            q,
            q13,
            ca,
            sa,
            q_o,
            co,
            so,
        )
        if outer:
            return q, ca, sa, np.array(out[:5]), q_o, co, so
        return q, ca, sa, np.array(out[:5])
    out = ball_contacts_centrifugal(
        x[0],
        x[1],
        x[2],
        x[3],
        x[4],
        0.0,
        cos_t,
        sin_t,
        bc.a0 * math.cos(bc.alpha0),
        bc.r_inner_centre,
        bcf,
        BALL_NEWTON_COLD,
        q,
        q13,
        ca,
        sa,
        q_o,
        co,
        so,
    )
    if outer:
        return q, ca, sa, np.array(out[:5]), q_o, co, so
    return q, ca, sa, np.array(out[:5])


def bearing_film(system: RotorBearingSystem, bc: BearingConstants, speed_rpm: float) -> tuple[float, float]:
    """(h_f, x_f) [m] of the series-ball film law of ``system`` at ``speed_rpm`` [r/min]
    (physics-spec-realism section 4.3; (0, 0) with ``realism.ehl_film`` off): the kernel's header slots."""
    from .layout import P_EHL_HF, P_EHL_XF, film_slots

    slots = film_slots(system, bc, 2.0 * math.pi * speed_rpm / 60.0)
    return slots[P_EHL_HF], slots[P_EHL_XF]


def _newton_polish(fun, x, scale, tol=RESIDUAL_TOL, max_iter=30):
    """Newton iterations on fun(x) with a central-difference Jacobian in scaled variables."""
    r = fun(x)
    for _ in range(max_iter):
        if np.linalg.norm(r) < tol:
            break
        n = x.size
        jac = np.empty((r.size, n))
        for i in range(n):
            h = 1e-7 * scale[i]
            xp, xm = x.copy(), x.copy()
            xp[i] += h
            xm[i] -= h
            jac[:, i] = (fun(xp) - fun(xm)) / (2 * h)
        step = np.linalg.lstsq(jac, -r, rcond=None)[0]
        lam = 1.0
        while lam > 1e-4:
            xn = x + lam * step
            rn = fun(xn)
            if np.linalg.norm(rn) < np.linalg.norm(r):
                x, r = xn, rn
                break
            lam *= 0.5
        else:
            break
    return x, float(np.linalg.norm(r))


def solve_bearing(
    system: RotorBearingSystem,
    radial_load: float = 0.0,
    axial_load: float = 0.0,
    moment: float = 0.0,
    theta0: float = 0.0,
    max_displacement: float = MAX_DISPLACEMENT,
    speed_rpm: float = 0.0,
) -> BearingEquilibrium:
    """Equilibrium of one bearing of ``system`` under loads applied to its inner ring.

    ``radial_load`` [N] acts along +x, ``axial_load`` [N] along +z (each within +-:data:`LOAD_BOUND`),
    the tilting ``moment`` [N m] about +y (within +-:data:`MOMENT_BOUND`); the outer ring is fixed.
    ``theta0`` [rad] places ball 1 (0: under the radial load). An equilibrium with a displacement, or a
    tilt times the pitch radius, beyond ``max_displacement`` [m] (default: the dynamics' divergence limit) raises
    :class:`EquilibriumError`: the bearing does not carry that load within its elastic contacts.
    ``speed_rpm`` [r/min]: the shaft speed, used by the speed-dependent realism options: the ball
    centrifugal force when ``system.realism.ball_centrifugal`` is on (physics-spec-realism 3: per-ball
    two-contact equilibrium, inner and outer loads and angles differ) and the EHL film of section 4 with
    ``realism.ehl_film``; 0: neither.
    """
    if not (math.isfinite(speed_rpm) and speed_rpm >= 0.0):
        raise ParameterError(f"speed_rpm = {speed_rpm!r} must be finite and >= 0 (r/min)")
    for name, value, bound, unit in (
        ("radial_load", radial_load, LOAD_BOUND, "N"),
        ("axial_load", axial_load, LOAD_BOUND, "N"),
        ("moment", moment, MOMENT_BOUND, "N m"),
    ):
        if not math.isfinite(value):
            raise ParameterError(f"{name} = {value!r} must be finite")
        if abs(value) > bound:
            raise ParameterError(f"{name} = {value:g} {unit} is out of range; allowed [{-bound:g}, {bound:g}] {unit}")
    bc = bearing_constants(system.bearing, system.material)
    bcf = None
    if system.realism.ball_centrifugal:
        k = ball_equilibrium_constants(system, bc, speed_rpm)
        bcf = k.as_tuple() + k.film_tuple() if k.film else k.as_tuple()
    film = bearing_film(system, bc, speed_rpm)
    if radial_load == 0 and axial_load == 0 and moment == 0:
        raise ParameterError(
            "radial_load, axial_load and moment are all 0: the unloaded bearing has "
            "no unique equilibrium inside its clearance"
        )
    th = ball_angles(system.bearing.n_balls, theta0)
    cos_t, sin_t = np.cos(th), np.sin(th)
    z = th.size
    load = np.array([radial_load, 0.0, axial_load, 0.0, moment])
    f_scale = max(abs(radial_load), abs(axial_load), abs(moment) / bc.r_inner_centre)

    def solve(applied, x0, length):
        def residual(x):
            r = _contacts(x, bc, cos_t, sin_t, bcf, film=film)[3] + applied
            r[3:] /= bc.r_inner_centre
            return r / f_scale

        scale = np.array([length, length, length, length / bc.r_inner_centre, length / bc.r_inner_centre])
        sol = least_squares(
            lambda s: residual(s * scale), x0 / scale, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=4000
        )
        return _newton_polish(residual, sol.x * scale, scale)

    x0, length = _bearing_guess(bc, radial_load, axial_load, moment, z)
    if moment:
        x0[4] = _tilt_guess(bc, x0, moment, cos_t, sin_t, bcf, film)
        length = max(length, abs(x0[4]) * bc.r_inner_centre)
    x, res = solve(load, x0, length)
    if not res < 1e-9 and moment and (radial_load or axial_load):
        # continuation: the moment alone (its own start above always converges), then the forces in
        # growing fractions, each step from the last answer; failing that, the forces alone, then the
        # moment. A large clearance lets a direct start fall into a local minimum.
        only_moment, only_forces = np.array([0, 0, 0, 0, 1.0]), np.array([1.0, 1, 1, 1, 0])
        for first, second in ((only_moment, only_forces), (only_forces, only_moment)):
            xs, ls = _bearing_guess(bc, *(load * first)[[0, 2, 4]], z)
            if first[4]:
                xs[4] = _tilt_guess(bc, xs, moment, cos_t, sin_t, bcf, film)
                ls = max(ls, abs(xs[4]) * bc.r_inner_centre)
            xs, rs = solve(load * first, xs, ls)
            done, step = 0.0, 1.0 / 8.0
            while rs < 1e-9 and done < 1.0 and step > 1e-3:
                frac = min(1.0, done + step)
                length = max(ls, float(np.abs(xs[:3]).max()), abs(xs[4]) * bc.r_inner_centre)
                xt, rt = solve(load * (first + frac * second), xs, length)
                if rt < 1e-9:
                    xs, rs, done, step = xt, rt, frac, 2.0 * step
                else:
                    step *= 0.5
            if done == 1.0:
                x, res = xs, rs
                break
    if not res < 1e-9:
        raise EquilibriumError(f"bearing equilibrium did not converge (relative residual {res:.3g})")
    # translations [m], and the tilts as the displacement they give at the pitch radius [m]
    worst = float(max(np.abs(x[:3]).max(), np.abs(x[3:]).max() * 0.5 * system.bearing.pitch_diameter))
    if not worst <= max_displacement:
        raise EquilibriumError(
            f"bearing equilibrium under F_r = {radial_load:g} N, F_a = {axial_load:g} N, M = {moment:g} N m "
            f"needs a ring displacement of {worst:.3g} m, beyond the limit {max_displacement:g} m "
            "(settings.max_displacement, the dynamics' divergence guard): more load than the bearing carries"
        )
    q, ca, sa, _, q_o, co, so = _contacts(x, bc, cos_t, sin_t, bcf, outer=True, film=film)
    if bcf is None:
        return BearingEquilibrium((x[0], x[1], x[2]), (x[3], x[4]), th, q, np.arctan2(sa, ca), res)
    return BearingEquilibrium((x[0], x[1], x[2]), (x[3], x[4]), th, q, np.arctan2(sa, ca), res, q_o, np.arctan2(so, co))


def _bearing_guess(bc: BearingConstants, f_r, f_a, moment, z):
    """Initial displacement from Stribeck's load share and the clearance geometry."""
    s_r0 = bc.a0 * math.cos(bc.alpha0)
    q_r = STRIBECK_FACTOR * abs(f_r) / z
    delta_r = (q_r / bc.stiffness) ** (2.0 / 3.0)
    ux = math.copysign(bc.radial_gap + delta_r, f_r) if f_r else 0.0
    uz = 0.0
    if f_a:
        sin_a = max(math.sin(bc.alpha0), 0.05)
        delta_a = (abs(f_a) / (z * sin_a) / bc.stiffness) ** (2.0 / 3.0)
        uz = math.copysign(math.sqrt(max((bc.a0 + delta_a) ** 2 - s_r0**2, 0.0)), f_a)
    length = max(abs(ux), abs(uz), bc.radial_gap, 1e-7)
    tilt = 0.0
    if moment:
        tilt = math.copysign(length / bc.r_inner_centre, moment)
    return np.array([ux, 0.0, uz, 0.0, tilt]), length


def _tilt_guess(bc: BearingConstants, x0, moment, cos_t, sin_t, bcf=None, film=(0.0, 0.0), max_doublings=60):
    """Starting tilt theta_y [rad] under ``moment`` [N m]: the tilt at which the contact model's own moment,
    with the translations of ``x0`` held, balances it (bisection; the moment grows monotonically with the
    tilt). Inside the clearance no ball touches and no moment builds up, so a tilt scaled from the radial
    play alone (the former guess, A0 (1 - cos alpha0) / R_i) leaves the solver with a zero Jacobian: the
    free tilt is A0 sin(alpha0) / R_i, and more under a moment. Falls back to that free tilt if the moment
    is not reached."""

    def excess(tilt):
        """|moment| less the restoring moment of the balls at tilt ``tilt`` (> 0: not reached yet)."""
        x = x0.copy()
        x[4] = math.copysign(tilt, moment)
        return abs(moment) + math.copysign(1.0, moment) * _contacts(x, bc, cos_t, sin_t, bcf, film=film)[3][4]

    free = bc.a0 * math.sin(bc.alpha0) / bc.r_inner_centre
    lo, hi = 0.0, max(free, 1e-9)
    for _ in range(max_doublings):
        if excess(hi) <= 0.0:
            break
        lo, hi = hi, 2.0 * hi
    else:
        return math.copysign(max(free, 1e-9), moment)
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if excess(mid) > 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-12 * hi:
            break
    return math.copysign(0.5 * (lo + hi), moment)


@dataclass(frozen=True)
class SystemEquilibrium:
    """Static equilibrium of the rotor system: ``q`` (11,) displacements [m, rad] in the DOF order of
    :mod:`solver.layout`, ``residual`` relative to the load scale, and per-bearing ball loads (2, Z) [N]."""

    q: np.ndarray
    residual: float
    ball_loads: np.ndarray = field(repr=False)

    def state(self) -> np.ndarray:
        """State vector (22,) with zero velocities."""
        y = np.zeros(N_STATE)
        y[:N_DOF] = self.q
        return y


def solve_system(p: np.ndarray, bc: BearingConstants, t: float = 0.0) -> SystemEquilibrium:
    """Static equilibrium of the system packed in ``p`` (zero velocities, ball positions at time ``t``).

    Friction tractions at the imposed speed are included, so this is the equilibrium the
    dynamics start from; so is the ball centrifugal force at the run's speed when packed (the residual
    is the kernel's right-hand side; the ball loads returned are then the inner contacts').
    """
    from .integrate import evaluate_rhs
    from .layout import (
        P_AF,
        P_AL,
        P_AR,
        P_EHL_HF,
        P_EHL_XF,
        P_FX,
        P_FY,
        P_FZ,
        P_GX,
        P_GY,
        P_GZ,
        P_KH,
        P_MR,
        P_OMEGA_C,
        P_THETA0,
    )

    m = masses(p)
    mr = p[P_MR]
    ext = np.array([p[P_FX] + mr * p[P_GX], p[P_FY] + mr * p[P_GY], p[P_FZ] + mr * p[P_GZ]])
    f_scale = max(np.abs(ext).max(), 1e-3)

    def residual(x):
        y = np.zeros(N_STATE)
        y[:N_DOF] = x
        dy, _ = evaluate_rhs(t, y, p)
        r = dy[N_DOF:] * m
        r[3:5] /= bc.r_inner_centre
        return r / f_scale

    a_l, a_r, a_f = p[P_AL], p[P_AR], p[P_AF]
    kh = p[P_KH]
    x0 = np.zeros(N_DOF)
    u = []
    for k in range(2):
        # simple-support reactions on the rotor (bearings carry no moment): R_L + R_R + ext = 0 and
        # a_L R_L + a_R R_R + a_F F = 0; the axial load is shared equally
        r_right = (a_l * ext[:2] - a_f * np.array([p[P_FX], p[P_FY]])) / (a_r - a_l)
        reaction = r_right if k == 1 else -ext[:2] - r_right
        fa = ext[2] / 2.0
        f_r = float(np.hypot(*reaction))
        guess = _bearing_guess(bc, f_r, fa, 0.0, bc.n_balls)[0]
        direction = -reaction / f_r if f_r > 0 else np.zeros(2)
        u.append((guess[0] * direction[0], guess[0] * direction[1], guess[2]))
        x0[5 + 3 * k : 8 + 3 * k] = -np.array([reaction[0], reaction[1], -fa]) / kh
    # rotor from ring displacements: x_r + a theta_y = u_x + x_h ; y_r - a theta_x = u_y + y_h
    mat = np.array([[1.0, a_l], [1.0, a_r]])
    bx = np.array([u[0][0] + x0[5], u[1][0] + x0[8]])
    by = np.array([u[0][1] + x0[6], u[1][1] + x0[9]])
    x0[0], x0[4] = np.linalg.solve(mat, bx)
    yr, mth = np.linalg.solve(mat, by)
    x0[1], x0[3] = yr, -mth
    x0[2] = 0.5 * (u[0][2] + x0[7] + u[1][2] + x0[10])

    length = max(np.abs(x0[:3]).max(), bc.radial_gap, 1e-7)
    scale = np.full(N_DOF, length)
    scale[3:5] = length / bc.r_inner_centre
    sol = least_squares(
        lambda s: residual(s * scale), x0 / scale, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=20000
    )
    x, res = _newton_polish(residual, sol.x * scale, scale)
    if not res < 1e-9:
        raise EquilibriumError(f"system equilibrium did not converge (relative residual {res:.3g})")
    y = np.zeros(N_STATE)
    y[:N_DOF] = x
    loads = np.zeros((2, bc.n_balls))
    th = ball_angles(bc.n_balls, p[P_THETA0]) + p[P_OMEGA_C] * t
    cos_t, sin_t = np.cos(th), np.sin(th)
    for k, a in enumerate((a_l, a_r)):
        h = 5 + 3 * k
        rel = np.array([x[0] + a * x[4] - x[h], x[1] - a * x[3] - x[h + 1], x[2] - x[h + 2], x[3], x[4]])
        loads[k] = _contacts(rel, bc, cos_t, sin_t, _packed_bcf(p), film=(p[P_EHL_HF], p[P_EHL_XF]))[0]
    return SystemEquilibrium(x, res, loads)


def _packed_bcf(p: np.ndarray):
    """The per-ball equilibrium's constants packed in ``p`` (as ``BallEquilibriumConstants.as_tuple``, followed
    by its ``film_tuple`` with the EHL film on), or None when the ball centrifugal force is off there."""
    from .layout import (
        P_BCF_FC,
        P_BCF_KI,
        P_BCF_KO,
        P_BCF_ON,
        P_BCF_RATIO,
        P_BCF_RHO_I,
        P_BCF_RHO_O,
        P_BCF_RISE,
        P_BCF_SHARE,
        P_BCF_TOL,
        P_EHL_HFI,
        P_EHL_HFO,
        P_EHL_XF,
        P_EHL_XFI,
        P_EHL_XFO,
    )

    if not p[P_BCF_ON] > 0.5:
        return None
    slots = (P_BCF_FC, P_BCF_KI, P_BCF_KO, P_BCF_RHO_I, P_BCF_RHO_O, P_BCF_SHARE, P_BCF_RISE, P_BCF_RATIO, P_BCF_TOL)
    if p[P_EHL_XF] > 0.0:
        slots += (P_EHL_HFI, P_EHL_XFI, P_EHL_HFO, P_EHL_XFO)
    return tuple(float(p[s]) for s in slots)
