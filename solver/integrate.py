"""Fixed-step RK4 integration of :func:`solver.dynamics.rhs` in one numba loop.

Only the analysed channels (accelerations, from the first RK stage, i.e. at the step's own
time) are stored, for the steps of the analysis window; per-bearing friction-torque and
ball-load statistics are accumulated on the fly (the torque's mean and variance by Welford's
update, :func:`accumulate_torque`, which does not cancel as E[M^2] - E[M]^2 does when the torque's
fluctuation is small against its mean). Full states are stored only when asked.
"""

from __future__ import annotations

import math

import numpy as np

from .dynamics import rhs
from .jit import inline_kernel, kernel
from .layout import AUX_QMAX_L, AUX_TORQUE_L, AUX_UNLOADED_L, N_AUX, N_DOF, N_STATE, P_Z

STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_RUNAWAY = 2

# per-bearing statistics rows of ``stats`` (2, N_STATS)
ST_TORQUE_MEAN = 0    # running mean of the friction torque [N m]
ST_TORQUE_M2 = 1      # running sum of squared deviations from the mean [N^2 m^2] (Welford)
ST_TORQUE_MIN = 2
ST_TORQUE_MAX = 3
ST_QMAX = 4
ST_UNLOADED_SUM = 5
N_STATS = 6


@inline_kernel
def accumulate_torque(stats, b, count, m):
    """Welford's update of bearing ``b``'s torque mean and M2 in ``stats`` with sample ``m`` [N m],
    the ``count``-th (from 1). Variance = M2 / count (Welford 1962; Knuth, TAOCP vol. 2, 4.2.2)."""
    delta = m - stats[b, ST_TORQUE_MEAN]
    stats[b, ST_TORQUE_MEAN] += delta / count
    stats[b, ST_TORQUE_M2] += delta * (m - stats[b, ST_TORQUE_MEAN])


@kernel
def rk4_run(y0, p, dt, n_steps, n_settle, max_disp, channel_index, channels, states, stats):
    """Integrate from ``y0`` (22,) for ``n_steps`` steps of ``dt`` [s].

    For steps n >= n_settle, writes accelerations ``dy[channel_index]`` to ``channels[n - n_settle]``,
    states to ``states[n - n_settle]`` if ``states`` has rows, and accumulates ``stats`` (2, N_STATS).
    Returns (status, step at which it stopped, final state).
    """
    z = int(p[P_Z])
    y = y0.copy()
    tmp = np.empty(N_STATE)
    k1 = np.empty(N_STATE)
    k2 = np.empty(N_STATE)
    k3 = np.empty(N_STATE)
    k4 = np.empty(N_STATE)
    aux = np.zeros(N_AUX)
    scratch = np.zeros(N_AUX)
    cos_t, sin_t, q, q13, cos_a, sin_a = (np.empty(z), np.empty(z), np.empty(z), np.empty(z), np.empty(z),
                                          np.empty(z))
    store_states = states.shape[0] > 0
    for b in range(2):
        stats[b, ST_TORQUE_MEAN] = 0.0
        stats[b, ST_TORQUE_M2] = 0.0
        stats[b, ST_TORQUE_MIN] = np.inf
        stats[b, ST_TORQUE_MAX] = -np.inf
        stats[b, ST_QMAX] = 0.0
        stats[b, ST_UNLOADED_SUM] = 0.0
    half = 0.5 * dt
    for n in range(n_steps):
        for i in range(N_DOF):
            if not math.isfinite(y[i]) or not math.isfinite(y[N_DOF + i]):
                return STATUS_NONFINITE, n, y
            if abs(y[i]) > max_disp:
                return STATUS_RUNAWAY, n, y
        t = n * dt
        rhs(t, y, p, k1, aux, cos_t, sin_t, q, q13, cos_a, sin_a)
        if n >= n_settle:
            row = n - n_settle
            for c in range(channel_index.shape[0]):
                channels[row, c] = k1[channel_index[c]]
            if store_states:
                for i in range(N_STATE):
                    states[row, i] = y[i]
            for b in range(2):
                m = aux[AUX_TORQUE_L + b]
                accumulate_torque(stats, b, row + 1, m)
                if m < stats[b, ST_TORQUE_MIN]:
                    stats[b, ST_TORQUE_MIN] = m
                if m > stats[b, ST_TORQUE_MAX]:
                    stats[b, ST_TORQUE_MAX] = m
                if aux[AUX_QMAX_L + b] > stats[b, ST_QMAX]:
                    stats[b, ST_QMAX] = aux[AUX_QMAX_L + b]
                stats[b, ST_UNLOADED_SUM] += aux[AUX_UNLOADED_L + b]
        for i in range(N_STATE):
            tmp[i] = y[i] + half * k1[i]
        rhs(t + half, tmp, p, k2, scratch, cos_t, sin_t, q, q13, cos_a, sin_a)
        for i in range(N_STATE):
            tmp[i] = y[i] + half * k2[i]
        rhs(t + half, tmp, p, k3, scratch, cos_t, sin_t, q, q13, cos_a, sin_a)
        for i in range(N_STATE):
            tmp[i] = y[i] + dt * k3[i]
        rhs(t + dt, tmp, p, k4, scratch, cos_t, sin_t, q, q13, cos_a, sin_a)
        for i in range(N_STATE):
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return STATUS_OK, n_steps, y


@kernel
def evaluate_rhs(t, y, p):
    """Convenience wrapper: (dy (22,), aux (N_AUX,)) at (t, y)."""
    z = int(p[P_Z])
    dy = np.empty(N_STATE)
    aux = np.zeros(N_AUX)
    rhs(t, y, p, dy, aux, np.empty(z), np.empty(z), np.empty(z), np.empty(z), np.empty(z), np.empty(z))
    return dy, aux
