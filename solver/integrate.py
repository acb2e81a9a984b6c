"""Fixed-step RK4 integration of a batch of cases in one numba call: the only integrator.

:func:`rk4_batch` advances B cases (B a multiple of :data:`~solver.dynamics.BLOCK`; each case its
own parameters and friction model; shared dt and step count) block by block; every block runs all
its steps before the next starts, so its working set stays in the first-level cache.
With ``threads`` > 1 it runs contiguous ranges of blocks on Python threads at once (the compiled loop
releases the GIL), the same machine code as on one thread.

Only the analysed channels (accelerations, from the first RK stage, i.e. at the step's own time)
are stored, for the steps of the analysis window, as ``channels[case, channel, step]``; per-bearing
friction-torque and ball-load statistics are accumulated on the fly. Full states are stored only
when asked. A case that diverges (non-finite state or runaway displacement) is marked with its
status and step and goes on being computed in its own lane, which never touches another case's.

The cage phase of each case is advanced by rotation: exact cos/sin of theta_0 + omega_c t every
:data:`ANCHOR_STEPS` steps, a rotation by omega_c dt / 2 per half step in between (no trigonometric
call in the vector loop).
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .dynamics import (
    BLOCK,
    F_SHAFT,
    F_WAV_FRESH,
    N_WS,
    SHAFT_ROWS,
    SPIN_ROWS,
    WS_AUX2,
    WS_BAD,
    WS_BS,
    WS_FLAGS,
    WS_K1,
    WS_K2,
    WS_K3,
    WS_K4,
    WS_P,
    WS_PH,
    WS_SH,
    WS_TMP,
    WS_Y,
    load_block,
    load_friction,
    load_waviness,
    rhs_block,
    waviness_rows,
)
from .jit import borrowed, inline_kernel, jit
from .layout import (
    AUX_QMAX_L,
    AUX_TORQUE_L,
    AUX_UNLOADED_L,
    N_AUX,
    N_DOF,
    N_HEADER,
    N_STATE,
    P_BALL_OFF,
    P_FRIC_CODE,
    P_FRIC_OFF,
    P_OMEGA,
    P_OMEGA_B,
    P_OMEGA_C,
    P_THETA0,
    P_Z,
)

# run_blocks releases the GIL, so that rk4_batch runs block ranges on Python threads at once
kernel_nogil = jit(nogil=True)

STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_RUNAWAY = 2

ANCHOR_STEPS = 64  # steps between exact evaluations of the cage phase (rotation error ~ 64 ulp at most)
FINITE_MAX = 1.7976931348623157e308  # largest float64: |x| <= it is false for inf and NaN

# per-bearing statistics of ``stats`` (B, 2, N_STATS)
ST_TORQUE_MEAN = 0  # running mean of the friction torque [N m]
ST_TORQUE_M2 = 1  # running sum of squared deviations from the mean [N^2 m^2] (Welford)
ST_TORQUE_MIN = 2
ST_TORQUE_MAX = 3
ST_QMAX = 4
ST_UNLOADED_SUM = 5
N_STATS = 6


@inline_kernel
def welford(mean, m2, count, m):
    """Welford's update of a running (mean, M2) with sample ``m``, the ``count``-th (from 1); variance =
    M2 / count (Welford 1962; Knuth, TAOCP vol. 2, 4.2.2). Does not cancel as E[M^2] - E[M]^2 does when
    the torque's fluctuation is small against its mean."""
    delta = m - mean
    mean += delta / count
    return mean, m2 + delta * (m - mean)


@inline_kernel
def accumulate_torque(stats, b, count, m):
    """:func:`welford` on bearing ``b``'s torque statistics ``stats`` (2, N_STATS) of one case."""
    stats[b, ST_TORQUE_MEAN], stats[b, ST_TORQUE_M2] = welford(
        stats[b, ST_TORQUE_MEAN], stats[b, ST_TORQUE_M2], count, m
    )


@inline_kernel
def _phase(ws, t, row):
    """cos and sin of every lane's cage phase theta_0 + omega_c t into rows ``row``, ``row + 1``."""
    for c in range(BLOCK):
        ph = ws[WS_P + P_THETA0, c] + ws[WS_P + P_OMEGA_C, c] * t
        ws[row, c] = math.cos(ph)
        ws[row + 1, c] = math.sin(ph)


@inline_kernel
def _shaft_phase(ws, t, row):
    """cos and sin of every lane's shaft angle Omega t into rows ``row``, ``row + 1`` (unbalance)."""
    for c in range(BLOCK):
        ph = ws[WS_P + P_OMEGA, c] * t
        ws[row, c] = math.cos(ph)
        ws[row + 1, c] = math.sin(ph)


@inline_kernel
def _spin_phase(ws, t, row):
    """cos and sin of every lane's ball spin angle omega_b t into rows ``row``, ``row + 1`` (ball waviness)."""
    for c in range(BLOCK):
        ph = ws[WS_P + P_OMEGA_B, c] * t
        ws[row, c] = math.cos(ph)
        ws[row + 1, c] = math.sin(ph)


@inline_kernel
def _rotate(ws, src, dst, rc):
    """Rows ``dst, dst + 1`` = the phase in rows ``src, src + 1`` advanced by the angle whose cos and sin
    are in rows ``rc, rc + 1`` (omega_c dt / 2 for the cage, Omega dt / 2 for the shaft)."""
    for c in range(BLOCK):
        a = ws[src, c]
        b = ws[src + 1, c]
        ws[dst, c] = a * ws[rc, c] - b * ws[rc + 1, c]
        ws[dst + 1, c] = b * ws[rc, c] + a * ws[rc + 1, c]


@inline_kernel
def _copy_rows(ws, src, dst, n):
    """Rows ``dst .. dst + n - 1`` = rows ``src .. src + n - 1``."""
    for i in range(n):
        for c in range(BLOCK):
            ws[dst + i, c] = ws[src + i, c]


@inline_kernel
def _stage(ws, dst, src, h, k):
    """Rows ``dst`` = ``y`` + h * rows ``k`` (an RK stage state)."""
    for i in range(N_STATE):
        for c in range(BLOCK):
            ws[dst + i, c] = ws[WS_Y + i, c] + h * ws[k + i, c]


@kernel_nogil
def run_blocks(
    blk0,
    blk1,
    t0,
    y0,
    P,
    FP,
    nf,
    codes,
    cphi,
    sphi,
    dt,
    n_steps,
    n_settle,
    max_disp,
    channel_index,
    channels,
    states,
    stats,
    status,
    stop,
    y_end,
    dy_out,
    aux_out,
):
    """Integrate the blocks ``blk0 .. blk1 - 1`` (cases ``blk * BLOCK ..``) of the batch from time ``t0`` [s],
    one after the other; see :func:`rk4_batch`. With ``dy_out`` (N_STATE, B) and ``aux_out`` (N_AUX, B) not
    empty it only evaluates the right-hand side at (t0, y0) into them (:func:`rhs_batch`).

    The one compiled function that holds the right-hand side (:func:`solver.dynamics.rhs_block`, inlined at
    one call site): :func:`rk4_batch` (one call, or one per thread) and :func:`rhs_batch` call it, so the
    right-hand side is compiled once and each is one dispatch from Python. numba's ``inline="always"``
    re-runs the callee's untyped passes and deep-copies its IR at every level of the inlining tree (numba
    issues #8989, #9204), which made the cold compile of each extra level or caller cost minutes; not being
    inlined costs nothing per step here (the hot loops are all inside, on the block's own workspace)."""
    deriv = dy_out.shape[1] > 0
    # borrowed views (solver.jit.borrowed): no atomic reference counting where the inlined helpers take them
    FP = borrowed(FP)
    codes = borrowed(codes)
    cphi = borrowed(cphi)
    sphi = borrowed(sphi)
    for blk in range(blk0, blk1):
        c0 = blk * BLOCK
        n_wav = waviness_rows(P, FP, nf, c0, cphi.shape[0])
        # + the per-ball rows (dynamics.WS_X) and the waviness rows (dynamics.WV_COUNT ...) of this block
        ws_owner = np.zeros((N_WS + 4 * cphi.shape[0] + n_wav, BLOCK))
        ws = borrowed(ws_owner)  # ws_owner stays alive to the end of the block: the final state is read from it
        load_block(ws, P, c0)
        load_friction(ws, FP, nf, codes, c0)
        if n_wav > 0:
            load_waviness(ws, FP, nf, c0, cphi.shape[0])
        half = 0.5 * dt
        p0, p_half, p1 = WS_PH, WS_PH + 2, WS_PH + 4  # phase rows at t, t + dt/2, t + dt
        for c in range(BLOCK):
            w = ws[WS_P + P_OMEGA_C, c] * half
            ws[WS_PH + 6, c] = math.cos(w)
            ws[WS_PH + 7, c] = math.sin(w)
            w = ws[WS_P + P_OMEGA, c] * half
            ws[WS_SH + 6, c] = math.cos(w)
            ws[WS_SH + 7, c] = math.sin(w)
            w = ws[WS_P + P_OMEGA_B, c] * half
            ws[WS_BS + 6, c] = math.cos(w)
            ws[WS_BS + 7, c] = math.sin(w)
            status[c0 + c] = STATUS_OK
            stop[c0 + c] = n_steps
            for b in range(2):
                stats[c0 + c, b, ST_TORQUE_MEAN] = 0.0
                stats[c0 + c, b, ST_TORQUE_M2] = 0.0
                stats[c0 + c, b, ST_TORQUE_MIN] = np.inf
                stats[c0 + c, b, ST_TORQUE_MAX] = -np.inf
                stats[c0 + c, b, ST_QMAX] = 0.0
                stats[c0 + c, b, ST_UNLOADED_SUM] = 0.0
        shaft = ws[WS_FLAGS + F_SHAFT, 0] > 0.0  # unbalance or waviness: advance the shaft angle too
        for i in range(N_STATE):
            for c in range(BLOCK):
                ws[WS_Y + i, c] = y0[i, c0 + c]
        store_states = states.shape[2] > 0
        n_failed = 0
        for n in range(n_steps):
            if n % ANCHOR_STEPS == 0:
                t = t0 + n * dt
                _phase(ws, t, p0)
                if shaft:
                    _shaft_phase(ws, t, p0 + SHAFT_ROWS)
                _spin_phase(ws, t, p0 + SPIN_ROWS)  # unconditional: omega_b = 0 without ball waviness
            for c in range(BLOCK):
                ws[WS_BAD, c] = 0.0
                ws[WS_BAD + 1, c] = 0.0
            # branch-free (& instead of "and"), so that the check vectorises; the lanes' status is looked at
            # only when some lane is flagged
            for i in range(N_DOF):
                for c in range(BLOCK):
                    x = ws[WS_Y + i, c]
                    finite = (abs(x) <= FINITE_MAX) & (abs(ws[WS_Y + N_DOF + i, c]) <= FINITE_MAX)
                    ws[WS_BAD, c] = max(ws[WS_BAD, c], 0.0 if finite else 1.0)
                    ws[WS_BAD + 1, c] = max(ws[WS_BAD + 1, c], 1.0 if abs(x) > max_disp else 0.0)
            flagged = 0.0
            for c in range(BLOCK):
                flagged = max(flagged, ws[WS_BAD, c] + ws[WS_BAD + 1, c])
            if flagged > 0.0:
                for c in range(BLOCK):
                    if status[c0 + c] == STATUS_OK and (ws[WS_BAD, c] > 0.0 or ws[WS_BAD + 1, c] > 0.0):
                        status[c0 + c] = STATUS_NONFINITE if ws[WS_BAD, c] > 0.0 else STATUS_RUNAWAY
                        stop[c0 + c] = n
                        n_failed += 1
            if n_failed == BLOCK and not deriv:
                break
            for stage in range(4):  # one call site of the inlined right-hand side (rhs_block's docstring says why)
                if stage == 0:
                    _copy_rows(ws, WS_Y, WS_TMP, N_STATE)
                elif stage == 1:
                    # the phases at t + dt/2 and t + dt, then the one at t + dt/2 into the rows rhs_block reads (p0)
                    _rotate(ws, p0, p_half, WS_PH + 6)
                    _rotate(ws, p_half, p1, WS_PH + 6)
                    _copy_rows(ws, p_half, p0, 2)
                    if shaft:
                        _rotate(ws, p0 + SHAFT_ROWS, p_half + SHAFT_ROWS, WS_SH + 6)
                        _rotate(ws, p_half + SHAFT_ROWS, p1 + SHAFT_ROWS, WS_SH + 6)
                        _copy_rows(ws, p_half + SHAFT_ROWS, p0 + SHAFT_ROWS, 2)
                    _rotate(ws, p0 + SPIN_ROWS, p_half + SPIN_ROWS, WS_BS + 6)
                    _rotate(ws, p_half + SPIN_ROWS, p1 + SPIN_ROWS, WS_BS + 6)
                    _copy_rows(ws, p_half + SPIN_ROWS, p0 + SPIN_ROWS, 2)
                    _stage(ws, WS_TMP, WS_Y, half, WS_K1)
                elif stage == 2:
                    _stage(ws, WS_TMP, WS_Y, half, WS_K2)
                else:
                    _stage(ws, WS_TMP, WS_Y, dt, WS_K3)
                    _copy_rows(ws, p1, p0, 2)
                    if shaft:
                        _copy_rows(ws, p1 + SHAFT_ROWS, p0 + SHAFT_ROWS, 2)
                    _copy_rows(ws, p1 + SPIN_ROWS, p0 + SPIN_ROWS, 2)
                # the race waviness terms depend on time only: new at stages 2 and 4 (t + dt/2, t + dt), and at
                # stage 1 where the phases were re-anchored (else stage 1's time is the previous stage 4's)
                fresh = 1.0 if (stage % 2 == 1 or (stage == 0 and n % ANCHOR_STEPS == 0)) else 0.0
                for c in range(BLOCK):
                    ws[WS_FLAGS + F_WAV_FRESH, c] = fresh
                rhs_block(ws, c0, FP, nf, codes, cphi, sphi)  # stage state WS_TMP -> WS_K4, aux WS_AUX2
                if deriv:
                    for i in range(N_STATE):
                        for c in range(BLOCK):
                            dy_out[i, c0 + c] = ws[WS_K4 + i, c]
                    for i in range(N_AUX):
                        for c in range(BLOCK):
                            aux_out[i, c0 + c] = ws[WS_AUX2 + i, c]
                    break
                # constant destinations: LLVM proves the rows apart and copies with vector moves (a destination
                # computed from the stage left the copy scalar, 5 % of a friction-free kernel's time)
                if stage == 0:
                    _copy_rows(ws, WS_K4, WS_K1, N_STATE)
                elif stage == 1:
                    _copy_rows(ws, WS_K4, WS_K2, N_STATE)
                elif stage == 2:
                    _copy_rows(ws, WS_K4, WS_K3, N_STATE)
                if stage == 0 and n >= n_settle:
                    row = n - n_settle
                    for ci in range(channel_index.shape[0]):
                        idx = WS_K1 + channel_index[ci]
                        for c in range(BLOCK):
                            channels[c0 + c, ci, row] = ws[idx, c]
                    if store_states:
                        for i in range(N_STATE):
                            for c in range(BLOCK):
                                states[c0 + c, i, row] = ws[WS_Y + i, c]
                    for b in range(2):
                        for c in range(BLOCK):
                            m = ws[WS_AUX2 + AUX_TORQUE_L + b, c]
                            e = c0 + c
                            stats[e, b, ST_TORQUE_MEAN], stats[e, b, ST_TORQUE_M2] = welford(
                                stats[e, b, ST_TORQUE_MEAN], stats[e, b, ST_TORQUE_M2], row + 1, m
                            )
                            stats[e, b, ST_TORQUE_MIN] = min(stats[e, b, ST_TORQUE_MIN], m)
                            stats[e, b, ST_TORQUE_MAX] = max(stats[e, b, ST_TORQUE_MAX], m)
                            stats[e, b, ST_QMAX] = max(stats[e, b, ST_QMAX], ws[WS_AUX2 + AUX_QMAX_L + b, c])
                            stats[e, b, ST_UNLOADED_SUM] += ws[WS_AUX2 + AUX_UNLOADED_L + b, c]
            if deriv:
                break  # derivative only: the first stage's right-hand side is all that was asked
            for i in range(N_STATE):
                for c in range(BLOCK):
                    ws[WS_Y + i, c] += (
                        dt
                        / 6.0
                        * (ws[WS_K1 + i, c] + 2.0 * ws[WS_K2 + i, c] + 2.0 * ws[WS_K3 + i, c] + ws[WS_K4 + i, c])
                    )
        for i in range(N_STATE):
            for c in range(BLOCK):
                y_end[i, c0 + c] = ws_owner[WS_Y + i, c]


def rk4_batch(
    y0,
    P,
    FP,
    nf,
    codes,
    cphi,
    sphi,
    dt,
    n_steps,
    n_settle,
    max_disp,
    channel_index,
    channels,
    states,
    stats,
    status,
    stop,
    y_end,
    threads=1,
):
    """Integrate B cases from ``y0`` (N_STATE, B) for ``n_steps`` steps of ``dt`` [s].

    ``P`` (N_HEADER, B), ``FP`` (B * nf,), ``codes`` (B,), ``cphi, sphi`` (Z,): see
    :mod:`solver.dynamics`. For steps n >= n_settle, writes accelerations ``dy[channel_index]`` to
    ``channels[:, :, n - n_settle]`` (B, n_channels, n_window), states to ``states`` (B, N_STATE,
    n_window) if its last axis is not empty, and accumulates ``stats`` (B, 2, N_STATS). Writes each
    case's ``status`` (B,), the step ``stop`` (B,) at which it diverged (n_steps if it did not) and its
    final state ``y_end`` (N_STATE, B). B must be a multiple of BLOCK.

    ``threads`` > 1: the blocks split into that many contiguous ranges (at most one per block), each run by
    a Python thread of its own at the same time (:func:`run_blocks` releases the GIL; every lane writes only
    its own cases). The same compiled function as one thread, so the same numbers case by case and nothing
    more to compile: a numba ``parallel=True`` caller recompiled the whole right-hand side (180 s).
    """
    n_blk = P.shape[1] // BLOCK
    args = (0.0, y0, P, FP, nf, codes, cphi, sphi, dt, n_steps, n_settle, max_disp, channel_index, channels)
    args += (states, stats, status, stop, y_end, _NO_DY, _NO_AUX)
    n_thr = max(1, min(threads, n_blk))
    if n_thr == 1:
        run_blocks(0, n_blk, *args)
        return
    bounds = [n_blk * k // n_thr for k in range(n_thr + 1)]
    with ThreadPoolExecutor(max_workers=n_thr) as pool:
        runs = [pool.submit(run_blocks, b0, b1, *args) for b0, b1 in zip(bounds[:-1], bounds[1:])]
        for run in runs:
            run.result()


def rhs_batch(t, Y, P, FP, nf, codes, cphi, sphi, dy, aux):
    """dy/dt (N_STATE, B) and aux (N_AUX, B) of every case of a batch at time ``t`` [s] and states ``Y``
    (N_STATE, B), written into ``dy`` and ``aux`` (C-contiguous float64). The packed batch as
    :func:`rk4_batch`'s; :func:`run_blocks` in its derivative-only mode."""
    if not (dy.flags.c_contiguous and aux.flags.c_contiguous and dy.dtype == np.float64 == aux.dtype):
        raise ValueError("rhs_batch: dy and aux must be C-contiguous float64 arrays")
    b = P.shape[1]
    args = [np.require(a, np.float64, ("C", "W")) for a in (Y, P, FP)]
    codes = np.require(codes, np.int64, ("C", "W"))
    cphi, sphi = (np.require(a, np.float64, ("C", "W")) for a in (cphi, sphi))
    chan = np.empty((b, 0, 0))
    stats = np.empty((b, 2, N_STATS))
    status = np.empty(b, dtype=np.int64)
    stop = np.empty(b, dtype=np.int64)
    y_end = np.empty((N_STATE, b))
    run_blocks(
        0,
        b // BLOCK,
        float(t),
        args[0],
        args[1],
        args[2],
        int(nf),
        codes,
        cphi,
        sphi,
        1.0,
        1,
        1,
        np.inf,
        _NO_CHANNELS,
        chan,
        chan,
        stats,
        status,
        stop,
        y_end,
        dy,
        aux,
    )


_NO_CHANNELS = np.empty(0, dtype=np.int64)  # rhs_batch records no channel
_NO_DY = np.empty((N_STATE, 0))  # rk4_batch: not the derivative-only mode
_NO_AUX = np.empty((N_AUX, 0))


def evaluate_rhs(t, y, p):
    """dy/dt (22,) and aux (N_AUX,) of the single case packed in ``p`` at (t, y): the batched
    right-hand side with one case in every lane."""
    z = int(p[P_Z])
    off = int(p[P_BALL_OFF])
    foff = int(p[P_FRIC_OFF])
    nf = max(p.shape[0] - foff, 1)
    P = np.repeat(np.asarray(p[:N_HEADER], dtype=np.float64)[:, None], BLOCK, axis=1)
    Y = np.repeat(np.asarray(y, dtype=np.float64)[:N_STATE, None], BLOCK, axis=1)
    FP = np.zeros((BLOCK, nf))
    FP[:, : p.shape[0] - foff] = p[foff:]
    codes = np.full(BLOCK, int(p[P_FRIC_CODE]), dtype=np.int64)
    dy = np.empty((N_STATE, BLOCK))
    aux = np.zeros((N_AUX, BLOCK))
    rhs_batch(t, Y, P, FP.ravel(), nf, codes, p[off : off + z].copy(), p[off + z : off + 2 * z].copy(), dy, aux)
    return dy[:, 0].copy(), aux[:, 0].copy()
