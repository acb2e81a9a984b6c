"""Quasi-static start states of a batch of cases, by Newton's method over all cases at once.

The residual is the batched right-hand side (:func:`solver.integrate.rhs_batch`, the kernel's own
contact, friction and force code) at zero velocities: the generalised forces on the 11 bodies,
moments divided by R_i, relative to the load scale, as in :func:`solver.static.solve_system`. Each
Newton step takes the central-difference Jacobian of every case from 22 batched evaluations (one kernel
call), solves the B small systems with one batched ``numpy.linalg.solve`` and backtracks per case until
the residual falls. A case stops at :data:`NEWTON_TOL`, or once it is below :data:`FLOOR_TOL` and a step
no longer reduces its residual by :data:`FLOOR_FACTOR`: it has reached the rounding floor of the
residual (about 1e-13 here; measured on the fast preset's mixed batches, the iteration went on for 25
more iterations of 1e-15 improvements after the 6 quadratic ones, 80 % of the start state's time).
A case that does not reach :data:`ACCEPT_TOL` is handed to the scipy solver of :mod:`solver.static`
(Levenberg–Marquardt), so the batch path fails only where that one fails.
"""

from __future__ import annotations

import math

import numpy as np

from .dynamics import BLOCK
from .integrate import rhs_batch
from .layout import (
    N_AUX,
    N_DOF,
    N_STATE,
    P_AF,
    P_AL,
    P_AR,
    P_FX,
    P_FY,
    P_FZ,
    P_GX,
    P_GY,
    P_GZ,
    P_IT,
    P_KH,
    P_MH,
    P_MR,
    P_RI,
)

STRIBECK_FACTOR = 4.37  # Q_max ~ 4.37 F_r / Z for zero clearance (Stribeck); initial guess only
NEWTON_TOL = 1e-13  # relative residual at which a case stops iterating [-]
ACCEPT_TOL = 1e-9  # relative residual a start state must reach (as solver.static) [-]
MAX_NEWTON = 60  # Newton iterations at most
FD_STEP = 1e-7  # central-difference step, relative to the variable's scale [-]
MIN_STEP = 1e-4  # smallest backtracking factor [-]
FLOOR_FACTOR = 0.5  # below FLOOR_TOL, a step that reduces the residual by less than this factor ends the case [-]
FLOOR_TOL = 1e-11  # relative residual under which a case may be at its rounding floor (measured ~1e-13) [-]


class BatchResidual:
    """Residuals (..., B, 11) of the packed batch ``P`` (N_HEADER, Bp), ``FP``, ``codes`` at positions
    x (..., B, 11), zero velocities, time 0.

    Positions with leading axes (m, B, 11), such as the 22 of a central-difference Jacobian, are evaluated in
    one kernel call over m copies of the batch side by side (each with its own padding lanes): a lane's
    numbers do not depend on the other lanes of its call (solver.batch), so they equal m calls of (B, 11),
    without m - 1 of the per-call costs (the Python wrapper and each block's workspace set-up were about half
    of a 64-case call: 54 us against 29 us a copy in one call of 22)."""

    def __init__(self, P, FP, nf, codes, cphi, sphi, n_cases):
        self.P, self.FP, self.nf, self.codes, self.cphi, self.sphi = P, FP, nf, codes, cphi, sphi
        self.n = n_cases
        bp = P.shape[1]
        self.bp = bp
        P = P[:, :n_cases]
        self.m = np.stack([P[P_MR]] * 3 + [P[P_IT]] * 2 + [P[P_MH]] * 6, axis=1)  # (B, 11)
        ext = np.stack([P[P_FX] + P[P_MR] * P[P_GX], P[P_FY] + P[P_MR] * P[P_GY], P[P_FZ] + P[P_MR] * P[P_GZ]], axis=1)
        self.f_scale = np.maximum(np.abs(ext).max(axis=1), 1e-3)
        self.r_i = P[P_RI]
        self._copies: dict[int, tuple] = {}  # number of copies -> (P, FP, codes, y, dy, aux) of that many

    def _buffers(self, copies: int) -> tuple:
        if copies not in self._copies:
            lanes = copies * self.bp
            self._copies[copies] = (
                np.tile(self.P, (1, copies)),
                np.tile(self.FP, copies),  # lane-major: copy j's lanes after copy j - 1's
                np.tile(self.codes, copies),
                np.zeros((N_STATE, lanes)),
                np.empty((N_STATE, lanes)),
                np.zeros((N_AUX, lanes)),
            )
        return self._copies[copies]

    def __call__(self, x: np.ndarray) -> np.ndarray:
        n, bp = self.n, self.bp
        xs = x.reshape((-1, n, N_DOF))
        P, FP, codes, y, dy, aux = self._buffers(xs.shape[0])
        for j in range(xs.shape[0]):
            y[:N_DOF, j * bp : j * bp + n] = xs[j].T
            y[:N_DOF, j * bp + n : (j + 1) * bp] = xs[j, -1:].T  # padding lanes repeat the copy's last case
        rhs_batch(0.0, y, P, FP, self.nf, codes, self.cphi, self.sphi, dy, aux)
        acc = dy[N_DOF:].reshape(N_DOF, xs.shape[0], bp)[:, :, :n].transpose(1, 2, 0)  # (copies, B, 11)
        r = acc * self.m
        r[..., 3:5] /= self.r_i[:, None]
        return (r / self.f_scale[:, None]).reshape(x.shape)


def initial_guess(
    P: np.ndarray, radial_gap: np.ndarray, a0: np.ndarray, alpha0: np.ndarray, stiffness: np.ndarray, n_balls: int
) -> tuple[np.ndarray, np.ndarray]:
    """Start of the Newton iteration for each case (B, 11), and the length scale (B,) [m]: simple-support
    reactions shared by the bearings, Stribeck's load share inside the clearance, housings on their springs."""
    b = P.shape[1]
    mr = P[P_MR]
    ext = np.stack([P[P_FX] + mr * P[P_GX], P[P_FY] + mr * P[P_GY], P[P_FZ] + mr * P[P_GZ]])  # (3, B)
    a_l, a_r, a_f, kh = P[P_AL], P[P_AR], P[P_AF], P[P_KH]
    x0 = np.zeros((b, N_DOF))
    s_r0 = a0 * np.cos(alpha0)
    r_right = (a_l * ext[:2] - a_f * np.stack([P[P_FX], P[P_FY]])) / (a_r - a_l)  # (2, B)
    u = []
    for k in range(2):
        reaction = r_right if k == 1 else -ext[:2] - r_right
        fa = ext[2] / 2.0
        f_r = np.hypot(reaction[0], reaction[1])
        q_r = STRIBECK_FACTOR * f_r / n_balls
        ux = np.where(f_r > 0, radial_gap + (q_r / stiffness) ** (2.0 / 3.0), 0.0)
        sin_a = np.maximum(np.sin(alpha0), 0.05)
        delta_a = (np.abs(fa) / (n_balls * sin_a) / stiffness) ** (2.0 / 3.0)
        uz = np.where(fa != 0, np.copysign(np.sqrt(np.maximum((a0 + delta_a) ** 2 - s_r0**2, 0.0)), fa), 0.0)
        safe = np.where(f_r > 0, f_r, 1.0)
        dx = np.where(f_r > 0, -reaction[0] / safe, 0.0)
        dy = np.where(f_r > 0, -reaction[1] / safe, 0.0)
        u.append((ux * dx, ux * dy, uz))
        x0[:, 5 + 3 * k] = -reaction[0] / kh
        x0[:, 6 + 3 * k] = -reaction[1] / kh
        x0[:, 7 + 3 * k] = fa / kh
    # rotor from ring displacements: x_r + a theta_y = u_x + x_h ; y_r - a theta_x = u_y + y_h
    det = a_r - a_l
    bx0, bx1 = u[0][0] + x0[:, 5], u[1][0] + x0[:, 8]
    by0, by1 = u[0][1] + x0[:, 6], u[1][1] + x0[:, 9]
    x0[:, 0] = (a_r * bx0 - a_l * bx1) / det
    x0[:, 4] = (bx1 - bx0) / det
    x0[:, 1] = (a_r * by0 - a_l * by1) / det
    x0[:, 3] = -(by1 - by0) / det
    x0[:, 2] = 0.5 * (u[0][2] + x0[:, 7] + u[1][2] + x0[:, 10])
    length = np.maximum(np.maximum(np.abs(x0[:, :3]).max(axis=1), radial_gap), 1e-7)
    return x0, length


def newton_batch(fun: BatchResidual, x0: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Newton iterations with a central-difference Jacobian and per-case backtracking on every case of
    the batch at once. ``x0`` (B, 11), ``scale`` (B, 11). Returns (x (B, 11), relative residual norm (B,))."""
    x = x0.copy()
    r = fun(x)
    res = np.linalg.norm(r, axis=1)
    n = x.shape[1]
    active = res >= NEWTON_TOL
    for _ in range(MAX_NEWTON):
        if not active.any():
            break
        # the 2n displaced positions (x + h e_i, x - h e_i) in one evaluation
        h = FD_STEP * scale  # (B, n)
        xs = np.repeat(x[None], 2 * n, axis=0)
        for i in range(n):
            xs[2 * i, :, i] += h[:, i]
            xs[2 * i + 1, :, i] -= h[:, i]
        rs = fun(xs)
        jac = np.empty((x.shape[0], n, n))
        for i in range(n):
            jac[:, :, i] = (rs[2 * i] - rs[2 * i + 1]) / (2.0 * h[:, i, None])
        # solve in scaled variables (columns of very different size: metres and radians)
        js = jac * scale[:, None, :]
        ok = np.isfinite(js).all(axis=(1, 2)) & active
        step = np.zeros_like(x)
        if ok.any():
            try:
                step[ok] = np.linalg.solve(js[ok], -r[ok][:, :, None])[:, :, 0] * scale[ok]
            except np.linalg.LinAlgError:
                # one singular Jacobian: every case on its own, least squares only where singular
                # (so that no case's step depends on another case of the batch)
                for k in np.nonzero(ok)[0]:
                    try:
                        step[k] = np.linalg.solve(js[k], -r[k]) * scale[k]
                    except np.linalg.LinAlgError:
                        step[k] = np.linalg.lstsq(js[k], -r[k], rcond=None)[0] * scale[k]
        lam = np.where(ok, 1.0, 0.0)
        res_before = res.copy()
        pending = ok.copy()
        improved = np.zeros(x.shape[0], dtype=bool)
        while pending.any():
            xn = x + lam[:, None] * step
            rn = fun(np.where(pending[:, None], xn, x))
            resn = np.linalg.norm(rn, axis=1)
            better = pending & (resn < res)
            x[better], r[better], res[better] = xn[better], rn[better], resn[better]
            improved |= better
            pending &= ~better
            lam = np.where(pending, lam * 0.5, lam)
            pending &= lam >= MIN_STEP
        # not below ACCEPT_TOL: a backtracked step of the quadratic phase can fall short of halving the residual
        at_floor = (res < FLOOR_TOL) & (res > FLOOR_FACTOR * res_before)
        active &= improved & (res >= NEWTON_TOL) & ~at_floor
    return x, res


def solve_start_states(
    P: np.ndarray,
    FP: np.ndarray,
    nf: int,
    codes: np.ndarray,
    cphi: np.ndarray,
    sphi: np.ndarray,
    n_cases: int,
    bcs: list,
) -> tuple[np.ndarray, np.ndarray]:
    """Static equilibria (B, 11) of the first ``n_cases`` cases of a packed batch (padded to BLOCK) and
    their relative residuals (B,); ``bcs`` the cases' :class:`~solver.geometry.BearingConstants`."""
    if P.shape[1] % BLOCK:
        raise ValueError(f"a packed batch holds a multiple of {BLOCK} lanes, got {P.shape[1]}")
    fun = BatchResidual(P, FP, nf, codes, cphi, sphi, n_cases)
    gap = np.array([bc.radial_gap for bc in bcs])
    x0, length = initial_guess(
        P[:, :n_cases],
        gap,
        np.array([bc.a0 for bc in bcs]),
        np.array([bc.alpha0 for bc in bcs]),
        np.array([bc.stiffness for bc in bcs]),
        bcs[0].n_balls,
    )
    scale = np.repeat(length[:, None], N_DOF, axis=1)
    scale[:, 3:5] = (length / np.array([bc.r_inner_centre for bc in bcs]))[:, None]
    x, res = newton_batch(fun, x0, scale)
    return x, np.where(np.isfinite(res), res, math.inf)
