"""Quasi-static features of many operating points at once (issue 12.4): what the static solver says
about each bearing at the operating point, computed for a whole batch of cases without a per-case
Python loop over the solver.

For each case the quasi-static state comes from the batched Newton of :mod:`solver.start_state`
(the kernel's own right-hand side at zero velocity, rotating loads removed). From it, per bearing
(left, right):

* ``n_loaded`` [-]: balls in contact (approach > 0) at the case's cage phase (ball 1 at theta_0);
* ``load_zone_deg`` [deg]: the loaded arc of the circle, the share of :data:`ZONE_ANGLES` equally
  spaced angles at which a ball would be in contact, times 360 (a continuous measure; 360 when the
  load zone spans the circle, which the axial preload keeps until the radial load wins);
* ``q_max`` [N]: the largest ball load;
* ``k_radial`` [N/m]: the bearing's radial stiffness along its radial load (u^T K u for the unit
  vector u of the radial ring force; the direction x when there is none), ``k_axial`` [N/m],
  ``k_tilt`` [N m/rad] (the mean of the two tilt stiffnesses about the bearing's own plane): the
  linearised stiffness matrix K = -dF/du (5 x 5, F the ring force (F_x, F_y, F_z, M_x, M_y) of
  :func:`solver.geometry.ball_contacts`, u the inner ring's displacement and tilts relative to its
  housing), by central differences with step :data:`REL_STEP` of the bearing's length scale;

and for the system:

* ``f_tilt`` [Hz]: the natural frequency |lambda| / 2 pi of the lowest underdamped mode whose
  kinetic energy is mostly rotor tilt (theta_x, theta_y), from the eigenvalues of the full 22 x 22
  state Jacobian at the quasi-static state (central differences of the batched right-hand side,
  the steps of :func:`solver.modes.jacobian`), i.e. :func:`solver.modes.modes` with one cage phase
  (``n_phases = 1``) and the friction model of the batch; gyroscopic coupling included (at speed the
  tilt pair splits; this is the backward, lower one);
* ``tilt_bpfo_ratio`` [-]: f_tilt / BPFO (BPFO = Z omega_c / 2 pi), where the tilting mode sits
  against the ball-pass excitation; NaN at standstill.

A case whose Newton does not converge is solved by :func:`solver.static.solve_system`
(Levenberg–Marquardt), as the simulation's start state is; one with no equilibrium gets NaN rows.
Units: SI, frequencies Hz, angles degrees.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .dynamics import BLOCK
from .geometry import ball_contacts
from .integrate import rhs_batch
from .jit import kernel
from .layout import (
    N_AUX,
    N_DOF,
    N_HEADER,
    N_STATE,
    P_A0,
    P_AL,
    P_AR,
    P_BALL_OFF,
    P_FRIC_OFF,
    P_FX,
    P_FY,
    P_FZ,
    P_IT,
    P_KB,
    P_KB13,
    P_MH,
    P_MR,
    P_OMEGA,
    P_OMEGA_C,
    P_RI,
    P_SR0,
    P_THETA0,
    P_Z,
    without_rotating_loads,
)

ZONE_ANGLES = 720  # angles over the circle at which the load zone is sampled [-] (0.5 deg resolution)
REL_STEP = 1e-5  # finite-difference step of the bearing stiffness, relative to its length scale [-]
# steps of the state Jacobian: those of solver.modes (relative step, velocity floor rate)
JAC_REL_STEP = 1e-5  # [-]
JAC_VELOCITY_RATE = 2e3  # [1/s]
TILT_DOFS = (3, 4)  # theta_x, theta_y in the state (solver.layout.DOF_NAMES)
REAL_TOL = 1e-9  # |Im lambda| / |lambda| below this: a real (overdamped) eigenvalue, as solver.modes

BEARING_FEATURES = ("n_loaded", "load_zone_deg", "q_max", "k_radial", "k_axial", "k_tilt")
SYSTEM_FEATURES = ("f_tilt", "tilt_bpfo_ratio")
FEATURE_UNITS = {
    "n_loaded": "-",
    "load_zone_deg": "deg",
    "q_max": "N",
    "k_radial": "N/m",
    "k_axial": "N/m",
    "k_tilt": "N m/rad",
    "f_tilt": "Hz",
    "tilt_bpfo_ratio": "-",
}


def feature_names() -> tuple[str, ...]:
    """Column names of :func:`static_features`, in order: each bearing feature ``_left`` then ``_right``,
    then the system features."""
    return tuple(f"{f}_{side}" for f in BEARING_FEATURES for side in ("left", "right")) + SYSTEM_FEATURES


@kernel
def bearing_forces(U, cos_t, sin_t, KB, KB13, SR0, A0, RI, F, Q):
    """Ring force F (B, 5) = (F_x, F_y, F_z, M_x, M_y) of one bearing (moments about its own plane) and
    ball loads Q (B, Z) for relative displacements U (B, 5) [m, rad] at ball angles ``cos_t, sin_t``
    (B, Z); per-case constants (B,): K_b, K_b^(1/3), A0 cos(alpha0), A0, R_i. The contact law is
    :func:`solver.geometry.ball_contacts` (hence :func:`solver.geometry.ball_load`)."""
    z = cos_t.shape[1]
    q13 = np.empty(z)
    ca = np.empty(z)
    sa = np.empty(z)
    for b in range(U.shape[0]):
        fx, fy, fz, mx, my, _, _, _, _, _ = ball_contacts(
            U[b, 0], U[b, 1], U[b, 2], U[b, 3], U[b, 4], 0.0,
            cos_t[b], sin_t[b], KB[b], KB13[b], SR0[b], A0[b], RI[b], Q[b], q13, ca, sa,
        )  # fmt: skip
        F[b, 0] = fx
        F[b, 1] = fy
        F[b, 2] = fz
        F[b, 3] = mx
        F[b, 4] = my


@dataclass(frozen=True)
class StaticFeatures:
    """Features of a batch of B cases: ``values`` (B, len(names)) in :func:`feature_names` order;
    ``state`` (B, 11) the quasi-static positions [m, rad]; ``residual`` (B,) relative residual;
    ``ok`` (B,) whether an equilibrium was found (False rows are NaN)."""

    values: np.ndarray
    state: np.ndarray
    residual: np.ndarray
    ok: np.ndarray

    @property
    def names(self) -> tuple[str, ...]:
        return feature_names()

    def column(self, name: str) -> np.ndarray:
        names = feature_names()
        if name not in names:
            raise KeyError(f"unknown static feature {name!r}; known: {list(names)}")
        return self.values[:, names.index(name)]


def relative_displacements(x: np.ndarray, P: np.ndarray, k: int) -> np.ndarray:
    """(B, 5) displacement (u_x, u_y, u_z) [m] and tilts (theta_x, theta_y) [rad] of bearing ``k`` (0 left,
    1 right) of the rotor against its housing: the dynamics' own kinematics (solver.dynamics.bearing_block)."""
    a = P[P_AL if k == 0 else P_AR]
    h = 5 + 3 * k
    return np.column_stack(
        [x[:, 0] + a * x[:, 4] - x[:, h], x[:, 1] - a * x[:, 3] - x[:, h + 1], x[:, 2] - x[:, h + 2], x[:, 3], x[:, 4]]
    )


def _bearing(U, ct, st, P):
    b, z = ct.shape
    F = np.empty((b, 5))
    Q = np.empty((b, z))
    bearing_forces(U, ct, st, P[P_KB], P[P_KB13], P[P_SR0], P[P_A0], P[P_RI], F, Q)
    return F, Q


def bearing_features(U: np.ndarray, P: np.ndarray, cphi: np.ndarray, sphi: np.ndarray) -> np.ndarray:
    """(B, 6) :data:`BEARING_FEATURES` of one bearing at relative displacements U (B, 5), the header
    columns P (N_HEADER, B) and the ball offsets (Z,)."""
    b = U.shape[0]
    th0 = P[P_THETA0]
    ct = np.cos(th0)[:, None] * cphi[None, :] - np.sin(th0)[:, None] * sphi[None, :]
    st = np.sin(th0)[:, None] * cphi[None, :] + np.cos(th0)[:, None] * sphi[None, :]
    F, Q = _bearing(U, ct, st, P)
    grid = 2.0 * np.pi * np.arange(ZONE_ANGLES) / ZONE_ANGLES
    gc = np.ascontiguousarray(np.broadcast_to(np.cos(grid), (b, ZONE_ANGLES)))
    gs = np.ascontiguousarray(np.broadcast_to(np.sin(grid), (b, ZONE_ANGLES)))
    _, Qz = _bearing(U, gc, gs, P)
    # stiffness: central differences of the ring force over the 5 relative coordinates
    length = np.maximum(np.abs(U[:, :3]).max(axis=1), P[P_A0] - P[P_SR0])  # [m]; the radial play as a floor
    steps = REL_STEP * np.column_stack([length] * 3 + [length / P[P_RI]] * 2)
    K = np.empty((b, 5, 5))
    for i in range(5):
        up, um = U.copy(), U.copy()
        up[:, i] += steps[:, i]
        um[:, i] -= steps[:, i]
        K[:, :, i] = -(_bearing(up, ct, st, P)[0] - _bearing(um, ct, st, P)[0]) / (2.0 * steps[:, i])[:, None]
    fr = np.hypot(F[:, 0], F[:, 1])
    ux = np.where(fr > 0, F[:, 0] / np.where(fr > 0, fr, 1.0), 1.0)
    uy = np.where(fr > 0, F[:, 1] / np.where(fr > 0, fr, 1.0), 0.0)
    k_r = ux * ux * K[:, 0, 0] + ux * uy * (K[:, 0, 1] + K[:, 1, 0]) + uy * uy * K[:, 1, 1]
    return np.column_stack(
        [
            (Q > 0).sum(axis=1).astype(np.float64),
            360.0 * (Qz > 0).mean(axis=1),
            Q.max(axis=1),
            k_r,
            K[:, 2, 2],
            0.5 * (K[:, 3, 3] + K[:, 4, 4]),
        ]
    )


def state_jacobians(x, P, FP, nf, codes, cphi, sphi) -> np.ndarray:
    """(B, 22, 22) state Jacobians d(dy/dt)/dy at positions x (B, 11), zero velocities, t = 0, of the
    packed batch (``P`` (N_HEADER, Bp) padded to BLOCK lanes; B <= Bp); the steps of solver.modes.jacobian."""
    b, bp = x.shape[0], P.shape[1]
    y = np.zeros((N_STATE, bp))
    y[:N_DOF, :b] = x.T
    y[:N_DOF, b:] = x[-1:].T
    length = np.maximum(np.maximum(np.abs(y[:3]).max(axis=0), np.abs(y[5:N_DOF]).max(axis=0)), 1e-9)  # (Bp,)
    floor = np.repeat(length[None, :], N_STATE, axis=0)
    floor[3:5] = length / P[P_RI]
    floor[N_DOF:] = floor[:N_DOF] * JAC_VELOCITY_RATE
    h = JAC_REL_STEP * np.maximum(np.abs(y), floor)
    dp, dm = np.empty((N_STATE, bp)), np.empty((N_STATE, bp))
    aux = np.zeros((N_AUX, bp))
    jac = np.empty((b, N_STATE, N_STATE))
    for i in range(N_STATE):
        yp, ym = y.copy(), y.copy()
        yp[i] += h[i]
        ym[i] -= h[i]
        rhs_batch(0.0, yp, P, FP, nf, codes, cphi, sphi, dp, aux)
        rhs_batch(0.0, ym, P, FP, nf, codes, cphi, sphi, dm, aux)
        jac[:, :, i] = ((dp - dm) / (yp[i] - ym[i]))[:, :b].T
    return jac


def tilt_frequencies(jac: np.ndarray, P: np.ndarray) -> np.ndarray:
    """(B,) natural frequency [Hz] of the lowest underdamped mode of each Jacobian (B, 22, 22) whose
    dominant DOF by modal kinetic energy (as solver.modes) is a rotor tilt; NaN where there is none."""
    lam, vec = np.linalg.eig(jac)
    shapes = vec[:, :N_DOF, :]  # (B, 11, 22)
    b = jac.shape[0]
    m = np.stack([P[P_MR, :b]] * 3 + [P[P_IT, :b]] * 2 + [P[P_MH, :b]] * 6, axis=1)  # solver.layout.masses
    energy = m[:, :, None] * np.abs(shapes) ** 2
    dominant = np.argmax(energy, axis=1)  # (B, 22)
    mag = np.abs(lam)
    under = (lam.imag > 0) & (np.abs(lam.imag) > REAL_TOL * np.maximum(mag, 1e-300))
    tilt = np.isin(dominant, TILT_DOFS) & under
    wn = np.where(tilt, mag, np.inf).min(axis=1)
    return np.where(np.isfinite(wn), wn / (2.0 * math.pi), np.nan)


def static_features(
    P: np.ndarray, FP: np.ndarray, nf: int, codes: np.ndarray, cphi: np.ndarray, sphi: np.ndarray, bcs: Sequence
) -> StaticFeatures:
    """Features of the B = len(bcs) cases of a packed batch of one ball count (``P`` (N_HEADER, Bp) with
    Bp a multiple of BLOCK, the rest padding; see :class:`solver.batch.PackedBatch`); ``bcs`` their
    :class:`~solver.geometry.BearingConstants`. Rotating loads are removed here."""
    from .errors import EquilibriumError
    from .start_state import ACCEPT_TOL, solve_start_states
    from .static import solve_system

    n = len(bcs)
    P = without_rotating_loads(P)
    x, res = solve_start_states(P, FP, nf, codes, cphi, sphi, n, list(bcs))
    ok = res < ACCEPT_TOL
    for i in np.nonzero(~ok)[0]:
        # the flat vector of case i (header | ball cos | ball sin | friction block, solver.layout)
        p = np.concatenate([P[:, i], cphi, sphi, FP.reshape(P.shape[1], nf)[i]])
        p[P_BALL_OFF] = N_HEADER
        p[P_FRIC_OFF] = N_HEADER + 2 * cphi.size
        try:
            eq = solve_system(p, bcs[i])
            x[i], res[i], ok[i] = eq.q, eq.residual, True
        except EquilibriumError:
            x[i] = 0.0
    Pn = P[:, :n]
    blocks = [bearing_features(relative_displacements(x, Pn, k), Pn, cphi, sphi) for k in (0, 1)]
    per_bearing = np.stack(blocks, axis=2).reshape(n, -1)  # feature-major: f_left, f_right, ...
    f_tilt = tilt_frequencies(state_jacobians(x, P, FP, nf, codes, cphi, sphi), Pn)
    bpfo = Pn[P_Z] * Pn[P_OMEGA_C] / (2.0 * math.pi)
    ratio = np.where(bpfo > 0, f_tilt / np.where(bpfo > 0, bpfo, 1.0), np.nan)
    values = np.column_stack([per_bearing, f_tilt, ratio])
    values[~ok] = np.nan
    return StaticFeatures(values, x, res, ok)


def static_features_of(cases: Sequence) -> StaticFeatures:
    """:func:`static_features` of prepared cases (:class:`solver.batch.Prepared`) of one ball count."""
    from .batch import pack_batch

    batch = pack_batch(cases)
    return static_features(batch.P, batch.FP, batch.nf, batch.codes, batch.cphi, batch.sphi, [c.bc for c in cases])


def operating_batch(base, speed_rpm, force_x, force_y, force_z):
    """A packed batch (:class:`solver.batch.PackedBatch`) of the prepared case ``base`` at B operating
    points (arrays (B,): speed [r/min], external loads [N]) without preparing each: the header slots of
    the operating point are set column-wise as :func:`solver.layout.pack` sets them (F_z plus the
    system's axial preload, Omega, Omega_c = Omega (1 - gamma) / 2). The friction block is the base
    case's (its speed-dependent coefficients, if any, stay those of the base speed; the quasi-static
    state does not depend on them). Rotating (unbalance) loads are dropped: they are not static."""
    from .batch import PackedBatch

    arrays = (np.asarray(v, dtype=np.float64) for v in (speed_rpm, force_x, force_y, force_z))
    speed, fx, fy, fz = np.broadcast_arrays(*arrays)
    n = speed.size
    bp = max(-(-n // BLOCK) * BLOCK, BLOCK)
    idx = np.minimum(np.arange(bp), n - 1)
    p0 = without_rotating_loads(base.p)
    P = np.repeat(p0[:N_HEADER, None], bp, axis=1)
    preload = p0[P_FZ] - base.operating.force_z
    omega = speed.ravel()[idx] * (2.0 * math.pi / 60.0)
    P[P_FX] = fx.ravel()[idx]
    P[P_FY] = fy.ravel()[idx]
    P[P_FZ] = fz.ravel()[idx] + preload
    P[P_OMEGA] = omega
    P[P_OMEGA_C] = omega * base.bc.cage_ratio()
    blk = base.friction_block
    nf = max(1, blk.size)
    FP = np.zeros((bp, nf))
    FP[:, : blk.size] = blk
    off = int(p0[P_BALL_OFF])
    z = base.z
    codes = np.full(bp, base.code, dtype=np.int64)
    return PackedBatch(P, FP.reshape(-1), nf, codes, p0[off : off + z].copy(), p0[off + z : off + 2 * z].copy(), n)


def operating_features(base, speed_rpm, force_x, force_y, force_z) -> StaticFeatures:
    """:func:`static_features` of the prepared case ``base`` at the operating points given by arrays (B,)
    (see :func:`operating_batch`)."""
    batch = operating_batch(base, speed_rpm, force_x, force_y, force_z)
    return static_features(batch.P, batch.FP, batch.nf, batch.codes, batch.cphi, batch.sphi, [base.bc] * batch.n)


__all__ = [
    "BLOCK",
    "BEARING_FEATURES",
    "FEATURE_UNITS",
    "SYSTEM_FEATURES",
    "StaticFeatures",
    "feature_names",
    "operating_batch",
    "operating_features",
    "static_features",
    "static_features_of",
]
