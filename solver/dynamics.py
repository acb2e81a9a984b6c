"""The 11-DOF equations of motion (physics spec section 4) for a block of cases, as numba code.

One kernel serves every case: a block holds :data:`BLOCK` cases side by side (structure of arrays,
the case index ``c`` last and innermost in every loop), and :func:`rhs_block` evaluates the
right-hand side of all of them at once. Loops over the cases are branch-free (``max``/``sqrt`` and
selects), so LLVM vectorises them across the cases; the loop over the balls is outside them. A
single simulation is a block with one real case (the other lanes repeat it and are discarded).

Layout (all float64 unless said):

* state ``y`` (N_STATE, BLOCK): row i is state component i of :mod:`solver.layout` for every case;
* parameters ``P`` (N_HEADER, B): column c is the header of case c's flat vector ``p``
  (:func:`solver.layout.pack`), so ``P[P_KB, c]`` is case c's ball stiffness; the block starting at
  case ``c0`` reads columns ``c0 .. c0 + BLOCK - 1``;
* friction constants ``FP`` (B * nf,): case c's friction block (``p[P_FRIC_OFF:]``) at
  ``FP[c * nf:]`` (the friction kernels' ``(p, off)`` convention), friction model codes ``codes`` (B,);
* ball offsets ``cphi, sphi`` (Z,): cos and sin of 2 pi j / Z, shared by the cases of a batch (a
  batch holds one ball count);
* cage phase ``cc, ss`` (BLOCK,): cos and sin of theta_0 + omega_c t of each case at the time of the
  evaluation (the integrator advances them by rotation, see :mod:`solver.integrate`).

Outputs: ``dy`` (N_STATE, BLOCK); ``aux`` (N_AUX, BLOCK) per-bearing friction torque, maximum ball
load and number of unloaded balls; ``acc`` (N_ACC, BLOCK) is scratch. No allocation.

Where later options enter (issue 10): waviness and ball-diameter terms add to the approach inside
:func:`solver.geometry.ball_load` (per ball and case, from per-case amplitude/phase rows of ``P``);
the film changes that contact law (the film loops of :func:`bearing_block`, from the stages of
:func:`solver.ehl.film_approach`, the law :func:`solver.geometry.ball_load_film` gives the static solvers);
the per-ball centrifugal equilibrium replaces it by a fixed number
of Newton steps per ball (no data-dependent loop trip count, so the case loop still vectorises);
unbalance adds rotating forces to the rotor rows at the end of :func:`rhs_block`, from the same
cage-style rotation of the shaft angle; the analytical friction model's EHL rolling resistance
(physics-spec-realism 4.7) adds the sums of Q^e_R over the loaded contacts to the contact loops
(rows ``A_SR``, ``A_SRO``; block flag ``F_ROLLING``) and, under "split", its per-ball terms.
"""

from __future__ import annotations

import math

import numpy as np
from numba import uint64

from .ehl import FILM_STEPS, FILM_X_EXPONENT, ROLLING_EXCESS, film_finish, film_start, film_step
from .friction.dispatch import MODELS as FRICTION_MODELS
from .friction.dispatch import UNKNOWN_TORQUE, friction_torque_sums, registry_tag
from .friction.none import CODE as NO_FRICTION
from .geometry import (
    BALL_NEWTON_COLD,
    BALL_NEWTON_WARM,
    ball_load,
    ball_load_offset,
    ball_newton_step,
    ball_newton_step_film,
    ball_start,
)
from .jit import inline_kernel, jit, kernel
from .layout import (
    AUX_QMAX_L,
    AUX_TORQUE_L,
    AUX_UNLOADED_L,
    N_AUX,
    N_DOF,
    N_HEADER,
    N_STATE,
    P_A0,
    P_AF,
    P_AL,
    P_AR,
    P_BCF_A4O,
    P_BCF_A5O,
    P_BCF_FC,
    P_BCF_KI,
    P_BCF_KI13,
    P_BCF_KO,
    P_BCF_KO13,
    P_BCF_ON,
    P_BCF_RATIO,
    P_BCF_RHO_I,
    P_BCF_RHO_O,
    P_BCF_RISE,
    P_BCF_SHARE,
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
    P_FX,
    P_FY,
    P_FZ,
    P_GX,
    P_GY,
    P_GZ,
    P_IT,
    P_IZ,
    P_KB,
    P_KB13,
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
    P_UNB_A,
    P_UNB_C,
    P_UNB_F,
    P_UNB_S,
    P_UNBC_C,
    P_UNBC_M,
    P_UNBC_S,
    P_WAV_OFF,
)
from .params import BearingGeometry, field_info
from .vmath import flat_view, lane_view, vpow, vpow_third

BLOCK = 8  # cases per block: one AVX-512 register of float64 (measured in pipelines/benchmarks/batch_bench.py)

# Rows of the block's workspace ``ws`` (N_WS, BLOCK). Everything a block touches in its time loop
# lives in this one array, so that LLVM sees one base pointer with constant row offsets, proves the
# rows independent and vectorises the case loops (separate arrays may alias as far as it knows).
WS_P = 0  # N_HEADER rows: the block's columns of P, copied once
WS_ACC = N_HEADER  # N_ACC rows of scratch, below
A_UX, A_UY, A_UZ = 0, 1, 2  # inner-ring displacement relative to the housing [m]
A_FX, A_FY, A_FZ, A_MX, A_MY = 3, 4, 5, 6, 7  # bearing force and moment on the rotor [N, N m]
A_TOTAL, A_QMAX, A_UNLOADED = 8, 9, 10  # sum and max of the ball loads [N], unloaded balls
A_SQC, A_SQS = 11, 12  # sum Q cos t, sum Q sin t [N]
A_SC, A_SS = 13, 14  # sum cos t, sum sin t over all balls
A_S4, A_S5 = 15, 16  # sum Q^(4/3), sum Q^(5/3) (analytical friction)
A_RFX, A_RFY, A_RFZ, A_RMX, A_RMY = 17, 18, 19, 20, 21  # rotor force sums over both bearings
A_TORQUE = 22  # friction torque of the bearing [N m]
A_S4C, A_S4S, A_S5C, A_S5S = 23, 24, 25, 26  # sum Q^(4/3) cos t, sin t, Q^(5/3) cos t, sin t ("split" sharing
# of a model with per-ball torque terms; evaluated only then)
A_W = 27  # waviness and ball-diameter terms of the current ball [m]
A_WD = 28  # their time derivative [m/s] (film damping only)
A_VX, A_VY, A_VZ = 29, 30, 31  # inner-ring velocity relative to the housing [m/s] (film damping only)
A_WO = 32  # the outer-contact part of A_W: outer-race waviness + half the ball-diameter terms [m]
# ball centrifugal force (physics-spec-realism section 3), rows used only in a block with the option on
A_GR, A_GA = 33, 34  # s_r, s_a of the current ball: inner-groove centre from the outer-groove centre [m]
A_S4O, A_S5O = 35, 36  # outer-contact sums of Q_o^(4/3), Q_o^(5/3) (analytical friction)
A_DHX, A_DHY, A_DHZ = 37, 38, 39  # sum of Q_o n_o - Q_i n_i over the balls: housing force less the rotor's [N]
A_OWN, A_OWNC, A_OWNS = 40, 41, 42  # "split": outer-contact correction of the per-ball torque terms, its
# sums times cos t, sin t [N m]
A_SR, A_SRO = 43, 44  # sums of Q^e_R over the loaded inner / outer contacts for the EHL rolling resistance
# (physics-spec-realism 4.7): summed in the contact loops only in a block with the option (F_ROLLING), else 0;
# A_SRO by the centrifugal loop only (the series contact has Q_o = Q_i: its lanes read A_SR for both)
A_CT, A_ST, A_XR, A_XA, A_ARM = 45, 46, 47, 48, 49  # the current ball's cos t, sin t, its X_r, X_a [m] and the
# bearing's axial position [m], copied to fixed rows so that the centrifugal loops index only constant rows
# (a runtime row index carries numba's negative-index wraparound, which stops LLVM vectorising the loop)
C_SHIFT = 50 - A_FX  # the centrifugal loop sums into rows A_FX + C_SHIFT .. A_S5S + C_SHIFT, then a lane with
# the option takes them over the series loop's (a lane without it keeps the series loop's bit for bit)
A_SRC, A_SRS = A_S5S + C_SHIFT + 1, A_S5S + C_SHIFT + 2  # "split" with the EHL rolling resistance: sum over the
# balls of their own rolling terms (a_R,i Q_i^e_R + a_R,o Q_o^e_R) cos t, sin t [N m] (physics-spec-realism 5.2)
A_SR_CF, A_SRC_CF, A_SRS_CF = A_SRS + 1, A_SRS + 2, A_SRS + 3  # the centrifugal loop's own A_SR, A_SRC, A_SRS,
# taken over by its lanes after it
# the contact state of the current ball at the last Newton step's input X (centrifugal_loop): Q_i, sqrt(delta_i),
# cos alpha_i, sin alpha_i, then the same of the outer contact (the film: sqrt of the Hertzian approaches)
A_BQI, A_BRI, A_BCI, A_BSI = A_SRS_CF + 1, A_SRS_CF + 2, A_SRS_CF + 3, A_SRS_CF + 4
A_BQO, A_BRO, A_BCO, A_BSO = A_SRS_CF + 5, A_SRS_CF + 6, A_SRS_CF + 7, A_SRS_CF + 8
B2 = A_BSO + 1 - A_W  # the per-ball rows of the second ball of a pair (centrifugal_loop): row r + B2 for each of
# A_W, A_WO, A_GR, A_GA, A_CT, A_ST, A_XR, A_XA, A_BQI .. A_BSO (the rows between are not used in that copy)
N_ACC = A_BSO + 1 + B2
WS_Y = WS_ACC + N_ACC  # state (N_STATE rows)
WS_TMP = WS_Y + N_STATE  # RK stage state
WS_K1 = WS_TMP + N_STATE  # RK stage derivatives k1 .. k4
WS_K2 = WS_K1 + N_STATE
WS_K3 = WS_K2 + N_STATE
WS_K4 = WS_K3 + N_STATE
WS_AUX = WS_K4 + N_STATE  # aux outputs of the first stage (N_AUX rows)
WS_AUX2 = WS_AUX + N_AUX  # aux outputs of the other stages (discarded)
WS_PH = WS_AUX2 + N_AUX  # cos, sin of the cage phase: at t, t + dt/2, t + dt, and of omega_c dt/2
WS_BAD = WS_PH + 8  # divergence flags: non-finite, runaway
WS_SH = WS_BAD + 2  # cos, sin of the shaft angle Omega t, laid out as the cage phase rows
SHAFT_ROWS = WS_SH - WS_PH  # shaft rows = cage-phase rows + SHAFT_ROWS
WS_BS = WS_SH + 8  # cos, sin of the ball spin angle omega_b t (ball waviness), laid out as the cage phase rows
SPIN_ROWS = WS_BS - WS_PH  # spin rows = cage-phase rows + SPIN_ROWS
WS_FLAGS = WS_BS + 8  # block-wide switches (same value in every lane), below
F_UNBALANCE = 0  # some lane of the block has an unbalance: evaluate the rotating forces
F_SPLIT_POWER = 1  # some lane shares per-ball Q^(4/3), Q^(5/3) torque terms ("split", analytical)
F_SPLIT = 2  # some lane uses "split" sharing
F_WAVINESS = 3  # some lane has waviness / ball-diameter terms
F_SHAFT = 4  # the shaft angle is needed (unbalance or inner-race waviness)
F_FILM = 5  # some lane has the EHL film (physics-spec-realism section 4): the film copy of the contact loop
F_FILM_DAMP = 6  # some lane has the film's squeeze damping (section 4.6), inside the film loop
F_CENTRIFUGAL = 7  # some lane has the ball centrifugal force: per-ball equilibrium (physics-spec-realism 3)
F_BALL_WARM = 8  # the per-ball solutions in the rows from WS_X hold this block's previous evaluation
F_SPIN = 9  # some lane has ball waviness: the spin angle is advanced and the ball terms evaluated
F_ROLLING = 10  # some lane has the EHL rolling resistance (physics-spec-realism 4.7): sum Q^e_R in the contact loops
F_WAV_FRESH = 11  # this evaluation's time differs from the previous one's: recompute the race waviness terms
F_ALL_CF = 12  # every lane has the ball centrifugal force: skip the series contact loops (no lane keeps their sums)
N_FLAGS = 13
WS_FILM = WS_FLAGS + N_FLAGS  # EHL film, per ball j: rows WS_FILM + FILM_ROWS j + FR_*, for up to MAX_BALLS balls
FR_DELTA, FR_X, FR_H, FR_RATE = 0, 1, 2, 3  # approach Delta, iterate x, film h [m], waviness rate [m/s]
FILM_ROWS = 4
MAX_BALLS = int(field_info(BearingGeometry(), "n_balls")["hi"])
# Friction constants of the block's lanes (:func:`load_friction`), one row per constant: constant i of lane c
# at ``ws[WS_FRIC + i, c]``, a friction kernel's ``p[off + i]`` with p = vmath.lane_view of ``ws`` flattened
# (from WS_FRIC * BLOCK + c, every BLOCK) and off = 0. Read there rather than from ``FP``, so that the friction
# loops touch one array at constant offsets, and row-major so that lane c + 1's constant lies next to lane c's:
# LLVM loads it as one vector. Lane-major (c * FRICTION_CONSTANTS + i, solver 1.7.5 and before), AVX2's cost
# model priced those loads as gathers and left the SKF and the rolling analytical loops scalar.
FRICTION_CONSTANTS = 16  # friction constants per case the kernel holds at most (solver.batch.prepare checks)
WS_FRIC = WS_FILM + FILM_ROWS * MAX_BALLS
WS_CODE = WS_FRIC + FRICTION_CONSTANTS  # FRICTION_CONSTANTS * BLOCK values = FRICTION_CONSTANTS rows of BLOCK
# (row WS_CODE: each lane's friction model code, as a float64, so that the loops read no second array)
N_WS = WS_CODE + 1
# Per-ball equilibrium positions X = (X_r, X_a) [m] of the ball centrifugal option, 2 rows per ball and
# bearing: bearing k, ball j at rows WS_X + 2 (k Z + j), + 1. They are algebraic unknowns kept between
# right-hand-side calls only as Newton warm starts (physics-spec-realism 3.2, 6); the workspace holds
# N_WS + 4 Z rows (:func:`workspace_rows`).
WS_X = N_WS
# Race waviness and ball diameters of the block's lanes (physics-spec-realism section 2.2), lane-major, in
# rows from WS_WAV = N_WS + 4 Z, only in a block with a lane with waviness (:func:`waviness_rows`):
#   WV_COUNT + r: the block's highest order of race r (0 left inner, 1 left outer, 2 right inner, 3 right
#       outer), the same value in every lane; a lane with fewer orders (or no waviness) has zero coefficients
#       above its own, so its sum is its own terms followed by exact zeros;
#   WV_TOT + 2 k Z + j, + Z: ball j's w_i,j + w_o,j + dD_j and the outer contact's share w_o,j + dD_j / 2 [m]
#       in bearing k at the time of the last evaluation that computed them (:func:`waviness_all`; they
#       depend on time only, and the RK stages 2 and 3, and a step's stage 1 and the previous step's stage 4,
#       share their time);
#   WV_TOT + 4 Z + k Z + j: ball j's diameter deviation dD_j0 in bearing k [m];
#   WV_TOT + 6 Z + 2 m, + 1: scratch of :func:`waviness_all`, Re and Im of a race's D_m, m = 0 .. Z - 1; then
#       4 rows: e^{i x_0} and its powers (Re, Im);
#   then the coefficients: a_p, b_p of race r, orders p = 1 .. the block's highest, rows 2 (p - 1),
#       2 (p - 1) + 1 of the race's rows, the races one after the other.
WV_COUNT = 0
WV_TOT = 4  # rows below: offsets from WS_WAV = N_WS + 4 Z
WV_COEF_BASE = 8  # the coefficients start at WS_WAV + WV_COEF_BASE + 8 Z


def workspace_rows(n_balls: int) -> int:
    """Rows of a block's workspace for ``n_balls`` balls per bearing, without the waviness rows."""
    return N_WS + 4 * n_balls


@inline_kernel
def row_offset(r):
    """Where row ``r`` of a block's workspace starts in its flat view (``vmath.flat_view``), as an unsigned
    offset. For a row chosen at runtime (the phase or state rows passed in, a ball's rows, a loop's row): a
    signed index there carries numba's negative-index wraparound, which varies with the lane and keeps the lane
    loop from vectorising; ``wf[row_offset(r) + uint64(c)]`` has none."""
    return uint64(r * BLOCK)


@inline_kernel
def load_block(ws, P, c0):
    """Copy the block's parameter columns ``P[:, c0:c0 + BLOCK]`` into its workspace."""
    for i in range(N_HEADER):
        for c in range(BLOCK):
            ws[WS_P + i, c] = P[i, c0 + c]
    unb = 0.0
    for c in range(BLOCK):
        unb = max(unb, 1.0 if (ws[WS_P + P_UNB_F, c] != 0.0 or ws[WS_P + P_UNBC_M, c] != 0.0) else 0.0)
    pw = 0.0
    for c in range(BLOCK):
        pw = max(pw, 1.0 if (ws[WS_P + P_SPLIT_A4, c] != 0.0 or ws[WS_P + P_SPLIT_A5, c] != 0.0) else 0.0)
    split = 0.0
    for c in range(BLOCK):
        split = max(split, 1.0 if ws[WS_P + P_SHARING, c] > 1.5 else 0.0)
    wav = 0.0
    for c in range(BLOCK):
        wav = max(wav, 1.0 if ws[WS_P + P_WAV_OFF, c] >= 0.0 else 0.0)
    cf = 0.0
    for c in range(BLOCK):
        cf = max(cf, 1.0 if ws[WS_P + P_BCF_ON, c] > 0.5 else 0.0)
    all_cf = 1.0
    for c in range(BLOCK):
        all_cf = min(all_cf, 1.0 if ws[WS_P + P_BCF_ON, c] > 0.5 else 0.0)
    for c in range(BLOCK):
        ws[WS_FLAGS + F_CENTRIFUGAL, c] = cf
        ws[WS_FLAGS + F_ALL_CF, c] = all_cf
        ws[WS_FLAGS + F_BALL_WARM, c] = 0.0
    film = 0.0
    for c in range(BLOCK):
        film = max(film, 1.0 if ws[WS_P + P_EHL_XF, c] > 0.0 else 0.0)
    damp = 0.0
    for c in range(BLOCK):
        damp = max(damp, 1.0 if ws[WS_P + P_EHL_CF, c] > 0.0 else 0.0)
    spin = 0.0
    for c in range(BLOCK):
        spin = max(spin, 1.0 if ws[WS_P + P_OMEGA_B, c] > 0.0 else 0.0)
    for c in range(BLOCK):
        ws[WS_FLAGS + F_SPIN, c] = spin
    rr = 0.0
    for c in range(BLOCK):
        rr = max(rr, 1.0 if ws[WS_P + P_RR_ON, c] > 0.5 else 0.0)
    for c in range(BLOCK):
        ws[WS_FLAGS + F_ROLLING, c] = rr
        ws[WS_FLAGS + F_FILM, c] = film
        ws[WS_FLAGS + F_FILM_DAMP, c] = damp
        ws[WS_FLAGS + F_WAVINESS, c] = wav
        ws[WS_FLAGS + F_SHAFT, c] = max(unb, wav)
        ws[WS_FLAGS + F_UNBALANCE, c] = unb
        ws[WS_FLAGS + F_SPLIT_POWER, c] = pw
        ws[WS_FLAGS + F_SPLIT, c] = split


def option_signature(p) -> tuple:
    """The options of the case packed in ``p`` (its header, :func:`solver.layout.pack`) that select the loop
    copies of a block (the flags :func:`load_block` sets when some lane has them): unbalance, "split" per-ball
    powers, "split" sharing, waviness, ball centrifugal force, film, film damping, ball waviness, EHL rolling
    sums. :func:`solver.batch.simulate_batch` puts only cases of one signature in a block: a lane without an
    option computed in the loop copy of a neighbour's option gets its numbers at the rounding level apart from
    its own loop's (fast-math code generation of another loop), so its numbers would depend on its batch.
    The price: a batch that mixes signatures runs a partly empty block per signature (e.g. a speed sweep with
    unbalance that includes 0 r/min, where U Omega^2 = 0 switches the unbalance off)."""
    return (
        p[P_UNB_F] != 0.0 or p[P_UNBC_M] != 0.0,
        p[P_SPLIT_A4] != 0.0 or p[P_SPLIT_A5] != 0.0,
        p[P_SHARING] > 1.5,
        p[P_WAV_OFF] >= 0.0,
        p[P_BCF_ON] > 0.5,
        p[P_EHL_XF] > 0.0,
        p[P_EHL_CF] > 0.0,
        p[P_OMEGA_B] > 0.0,
        p[P_RR_ON] > 0.5,
    )


@inline_kernel
def load_friction(ws, FP, nf, codes, c0):
    """Copy the friction constants of the block's lanes (the first FRICTION_CONSTANTS of each lane's
    ``FP`` block, zero beyond ``nf``) into the ``WS_FRIC`` rows (layout above), their codes into ``WS_CODE``."""
    for c in range(BLOCK):
        ws[WS_CODE, c] = float(codes[c0 + c])
        for i in range(FRICTION_CONSTANTS):
            ws[WS_FRIC + i, c] = FP[(c0 + c) * nf + i] if i < nf else 0.0


@inline_kernel
def waviness_rows(P, FP, nf, c0, z):
    """Rows the waviness region of the block at ``c0`` needs (0 when no lane has waviness): 8 + 8 Z + twice
    the sum over the races of the block's highest order."""
    q = np.zeros(4, dtype=np.int64)
    any_wavy = False
    for c in range(BLOCK):
        w_off = P[P_WAV_OFF, c0 + c]
        if w_off >= 0.0:
            any_wavy = True
            base = (c0 + c) * nf + int(w_off)
            for r in range(4):
                q[r] = max(q[r], int(FP[base + r]))
    if not any_wavy:
        return 0
    return WV_COEF_BASE + 8 * z + 2 * (q[0] + q[1] + q[2] + q[3])


@kernel
def load_waviness(ws, FP, nf, c0, z):
    """Copy the race waviness coefficients and ball-diameter deviations of the block's lanes from their
    ``FP`` blocks (layout in :mod:`solver.waviness`) into the waviness rows (layout above); the rows were
    zeroed at allocation. Called once per block, only when :func:`waviness_rows` gave rows."""
    w0 = N_WS + 4 * z
    for c in range(BLOCK):
        w_off = ws[WS_P + P_WAV_OFF, c]
        if w_off >= 0.0:
            base = (c0 + c) * nf + int(w_off)
            for r in range(4):
                ws[w0 + WV_COUNT + r, 0] = max(ws[w0 + WV_COUNT + r, 0], FP[base + r])
    for r in range(4):
        for c in range(BLOCK):
            ws[w0 + WV_COUNT + r, c] = ws[w0 + WV_COUNT + r, 0]
    dd0 = w0 + WV_TOT + 4 * z
    coef = w0 + WV_COEF_BASE + 8 * z
    for c in range(BLOCK):
        w_off = ws[WS_P + P_WAV_OFF, c]
        if w_off >= 0.0:
            base = (c0 + c) * nf + int(w_off)
            src = base + 4
            dst = coef
            for r in range(4):
                n_own = int(FP[base + r])
                for q in range(n_own):
                    ws[dst + 2 * q, c] = FP[src + 2 * q]
                    ws[dst + 2 * q + 1, c] = FP[src + 2 * q + 1]
                src += 2 * n_own
                dst += 2 * int(ws[w0 + WV_COUNT + r, 0])
            for i in range(2 * z):
                ws[dd0 + i, c] = FP[src + i]


@inline_kernel
def race_dft(wf, row, n, z, d0, x0):
    """D_m = sum over the orders p = m (mod Z) of (a_p + i b_p) e^{i p x_0} [m], m = 0 .. Z - 1, of one race for
    every lane, into the scratch rows from ``d0`` (Re at d0 + 2 m, Im the row after); coefficient rows from
    ``row`` of the flat workspace ``wf`` (a_p at row + 2 (p - 1), b_p the row after), e^{i x_0} in rows ``x0``,
    ``x0 + 1``; the powers run in rows ``x0 + 2``, ``x0 + 3``. With the balls at x_j = x_0 + 2 pi j / Z, ball j's
    sum over the orders is then Re sum_m D_m e^{2 pi i m j / Z} (:func:`race_balls`): the powers of e^{i x_0}
    once per race instead of once per ball, and each ball's sum a short one of independent terms (the powers'
    chain of dependent multiplications per ball was the bottleneck). Row indices are unsigned (no
    negative-index wraparound in the address arithmetic)."""
    for i in range(2 * z):
        for c in range(BLOCK):
            wf[uint64((d0 + i) * BLOCK + c)] = 0.0
    for c in range(BLOCK):
        wf[uint64((x0 + 2) * BLOCK + c)] = wf[uint64(x0 * BLOCK + c)]
        wf[uint64((x0 + 3) * BLOCK + c)] = wf[uint64((x0 + 1) * BLOCK + c)]
    m = 1 % z
    for p in range(n):
        ra = uint64((row + 2 * p) * BLOCK)
        rd = uint64((d0 + 2 * m) * BLOCK)
        for c in range(BLOCK):
            xr = wf[uint64(x0 * BLOCK + c)]
            xi = wf[uint64((x0 + 1) * BLOCK + c)]
            e_r = wf[uint64((x0 + 2) * BLOCK + c)]
            e_i = wf[uint64((x0 + 3) * BLOCK + c)]
            a = wf[ra + uint64(c)]
            b = wf[ra + uint64(BLOCK + c)]
            wf[rd + uint64(c)] += a * e_r - b * e_i
            wf[rd + uint64(BLOCK + c)] += a * e_i + b * e_r
            wf[uint64((x0 + 2) * BLOCK + c)] = e_r * xr - e_i * xi
            wf[uint64((x0 + 3) * BLOCK + c)] = e_i * xr + e_r * xi
        m = m + 1 if m + 1 < z else 0


@inline_kernel
def race_balls(wf, n, z, d0, cphi, sphi, out):
    """Every ball's sum over the orders of the race whose D_m :func:`race_dft` left in the rows from ``d0``, Re
    sum_m D_m e^{2 pi i m j / Z} with e^{2 pi i k / Z} = (cphi[k], sphi[k]) (the balls' angles at cage angle 0),
    added to row ``out + j`` of every lane for ball j [m]. Only the residues that an order reaches (all Z when
    n >= Z), in the order m = 1, 2, .., Z - 1, 0 for every ball. The residues are the outer loop and the balls
    the inner one: consecutive lane loops add into different rows, so that none waits for the store of the one
    before (with the balls outer, each ball's Z lane loops added into one row in turn, a chain of store-to-load
    forwarding: 1.8x the time; each row receives the same additions in the same order either way)."""
    m = 1 % z
    for _ in range(min(n, z)):
        rd = uint64((d0 + 2 * m) * BLOCK)
        for j in range(z):
            kk = (m * j) % z
            tr = cphi[kk]
            ti = sphi[kk]
            ro = uint64((out + j) * BLOCK)
            for c in range(BLOCK):
                wf[ro + uint64(c)] += wf[rd + uint64(c)] * tr - wf[rd + uint64(BLOCK + c)] * ti
        m = m + 1 if m + 1 < z else 0


@kernel
def waviness_all(k, ws, ph, cphi, sphi):
    """w_i,j + w_o,j + dD_j into row ``WV_TOT + 2 k Z + j`` and w_o,j + dD_j / 2 into the row Z further [m] for
    every ball j of bearing ``k`` and every lane (physics-spec-realism section 2.2): sums of a_p Re(e^{ipx}) -
    b_p Im(e^{ipx}) over the orders, x = theta_j (outer race) and theta_j - Omega t (inner race, shaft rows
    ``ph + SHAFT_ROWS``), from the lane-major coefficient rows :func:`load_waviness` filled. The balls sit at
    theta_j = theta_0 + 2 pi j / Z (cage phase rows ``ph``), so each race's sums over the balls are a Z-point
    discrete Fourier transform of the orders folded modulo Z (:func:`race_dft`, :func:`race_balls`): for
    liu2021_realistic (orders to 10, Z = 8) 8 terms per ball, independent of one another, in place of 10
    powers in a dependent chain per ball (solver 1.7.2 and before, lane by lane). Evaluated twice per RK step,
    not four times: the terms depend on time only, see ``F_WAV_FRESH``."""
    wf = flat_view(ws)
    z = cphi.shape[0]
    w0 = N_WS + 4 * z
    tot = w0 + WV_TOT + 2 * k * z
    dd = w0 + WV_TOT + 4 * z + k * z
    d0 = w0 + WV_TOT + 6 * z
    x0 = d0 + 2 * z
    q_in = int(wf[(w0 + WV_COUNT + 2 * k) * BLOCK])
    q_out = int(wf[(w0 + WV_COUNT + 2 * k + 1) * BLOCK])
    o_in = w0 + WV_COEF_BASE + 8 * z
    if k == 1:
        o_in += 2 * (int(wf[(w0 + WV_COUNT) * BLOCK]) + int(wf[(w0 + WV_COUNT + 1) * BLOCK]))
    o_out = o_in + 2 * q_in
    # the outer race, x_0 the cage phase; its sums first into the outer-share rows
    r_c = row_offset(ph)
    r_s = row_offset(ph + 1)
    r_sc = row_offset(ph + SHAFT_ROWS)
    r_ss = row_offset(ph + SHAFT_ROWS + 1)
    for c in range(BLOCK):
        wf[uint64(x0 * BLOCK + c)] = wf[r_c + uint64(c)]
        wf[uint64((x0 + 1) * BLOCK + c)] = wf[r_s + uint64(c)]
    race_dft(wf, o_out, q_out, z, d0, x0)
    for j in range(z):
        for c in range(BLOCK):
            wf[uint64((tot + z + j) * BLOCK + c)] = 0.0
    race_balls(wf, q_out, z, d0, cphi, sphi, tot + z)
    # the inner race, x_0 = cage phase - Omega t
    for c in range(BLOCK):
        ct = wf[r_c + uint64(c)]
        st = wf[r_s + uint64(c)]
        cs = wf[r_sc + uint64(c)]
        sn = wf[r_ss + uint64(c)]
        wf[uint64(x0 * BLOCK + c)] = ct * cs + st * sn
        wf[uint64((x0 + 1) * BLOCK + c)] = st * cs - ct * sn
    race_dft(wf, o_in, q_in, z, d0, x0)
    for j in range(z):
        for c in range(BLOCK):
            wf[uint64((tot + j) * BLOCK + c)] = wf[uint64((tot + z + j) * BLOCK + c)]
    race_balls(wf, q_in, z, d0, cphi, sphi, tot)
    for j in range(z):
        for c in range(BLOCK):
            outer = wf[uint64((tot + z + j) * BLOCK + c)]
            d = wf[uint64((dd + j) * BLOCK + c)]
            wf[uint64((tot + j) * BLOCK + c)] += d
            wf[uint64((tot + z + j) * BLOCK + c)] = outer + 0.5 * d


@inline_kernel
def waviness_take(ws, k, j, z, split=False):
    """Ball ``j``'s terms of :func:`waviness_all` in bearing ``k`` into row ``A_W`` (and its outer share into
    ``A_WO`` with ``split``, a literal), where the contact loops read them."""
    wf = flat_view(ws)
    src = row_offset(N_WS + 4 * z + WV_TOT + 2 * k * z + j)
    src_o = row_offset(N_WS + 4 * z + WV_TOT + 2 * k * z + j + z)
    for c in range(BLOCK):
        wf[(WS_ACC + A_W) * BLOCK + c] = wf[src + uint64(c)]
        if split:
            wf[(WS_ACC + A_WO) * BLOCK + c] = wf[src_o + uint64(c)]


@inline_kernel
def waviness_rates(k, j, ws, ph, c0, FP, nf, cpj, spj):
    """d/dt of the race and diameter terms of :func:`waviness_all` [m/s] of ball ``j`` of bearing ``k`` for
    every lane into row ``A_WD``
    (film damping, physics-spec-realism 4.6): a_p Re(e^{ipx}) - b_p Im(e^{ipx}) has the x-derivative
    -p (a_p Im(e^{ipx}) + b_p Re(e^{ipx})), times dx/dt = omega_c (outer race, x = theta_j) or omega_c - Omega
    (inner race, x = theta_j - Omega t); the ball-diameter deviations are constant. 0 without waviness."""
    for c in range(BLOCK):
        w_off = ws[WS_P + P_WAV_OFF, c]
        total = 0.0
        if w_off >= 0.0:
            base = (c0 + c) * nf + int(w_off)
            p_li = int(FP[base])
            p_lo = int(FP[base + 1])
            p_ri = int(FP[base + 2])
            p_ro = int(FP[base + 3])
            if k == 0:
                o_in, n_in = base + 4, p_li
                o_out, n_out = base + 4 + 2 * p_li, p_lo
            else:
                o_in, n_in = base + 4 + 2 * (p_li + p_lo), p_ri
                o_out, n_out = base + 4 + 2 * (p_li + p_lo + p_ri), p_ro
            ct = ws[ph, c] * cpj - ws[ph + 1, c] * spj
            st = ws[ph + 1, c] * cpj + ws[ph, c] * spj
            zr = ct
            zi = st
            d_out = 0.0
            for q in range(n_out):
                d_out -= (q + 1.0) * (FP[o_out + 2 * q] * zi + FP[o_out + 2 * q + 1] * zr)
                zr, zi = zr * ct - zi * st, zi * ct + zr * st
            cs = ws[ph + SHAFT_ROWS, c]
            sn = ws[ph + SHAFT_ROWS + 1, c]
            xr = ct * cs + st * sn
            xi = st * cs - ct * sn
            zr = xr
            zi = xi
            d_in = 0.0
            for q in range(n_in):
                d_in -= (q + 1.0) * (FP[o_in + 2 * q] * zi + FP[o_in + 2 * q + 1] * zr)
                zr, zi = zr * xr - zi * xi, zi * xr + zr * xi
            w_c = ws[WS_P + P_OMEGA_C, c]
            total = d_out * w_c + d_in * (w_c - ws[WS_P + P_OMEGA, c])
        ws[WS_ACC + A_WD, c] = total


@kernel
def ball_waviness_terms(k, j, ws, ph, c0, FP, nf, z, split, rates):
    """Add the ball-waviness part of dD_j(t) (physics-spec-realism 2.2: 2 sum_{p even} A^b_j,p
    cos(p omega_b t + phi)) of ball ``j`` of bearing ``k`` to row ``A_W`` (and half of it to ``A_WO`` with
    ``split``, the outer contact's share with the per-ball equilibrium); with ``rates`` (film damping) add its
    time derivative to row ``A_WD`` instead. Called after :func:`waviness_take` / :func:`waviness_rates`, only
    in blocks with the flag ``F_SPIN`` (``split``, ``rates`` booleans; it returns at once without it).
    Powers of e^{i 2 omega_b t} from the spin rows ``ph + SPIN_ROWS`` (block layout in :mod:`solver.waviness`).
    Not inlined (a test of the flag around an inlined body at its four call sites, in each of the RK step's
    eight bearing evaluations, made the integrator's compile take over 20 CPU minutes and 11 GB); its callers
    test the flag before the call (called per ball without it, the call's overhead cost about 0.25 us per case
    and step in every block with race waviness)."""
    if ws[WS_FLAGS + F_SPIN, 0] <= 0.0:
        return
    for c in range(BLOCK):
        w_off = ws[WS_P + P_WAV_OFF, c]
        total = 0.0
        if w_off >= 0.0:
            base = (c0 + c) * nf + int(w_off)
            n_race = int(FP[base]) + int(FP[base + 1]) + int(FP[base + 2]) + int(FP[base + 3])
            bb = base + 4 + 2 * n_race + 2 * z
            n_l = int(FP[bb])
            n_q = n_l if k == 0 else int(FP[bb + 1])
            o = bb + 2 + 2 * n_q * j + (0 if k == 0 else 2 * z * n_l)
            cs = ws[ph + SPIN_ROWS, c]
            sn = ws[ph + SPIN_ROWS + 1, c]
            er = cs * cs - sn * sn  # e^{i 2 omega_b t}
            ei = 2.0 * cs * sn
            zr = er
            zi = ei
            for q in range(n_q):
                if rates:
                    total -= (2.0 * q + 2.0) * (FP[o + 2 * q] * zi + FP[o + 2 * q + 1] * zr)
                else:
                    total += FP[o + 2 * q] * zr - FP[o + 2 * q + 1] * zi
                zr, zi = zr * er - zi * ei, zi * er + zr * ei
            if rates:
                total *= ws[WS_P + P_OMEGA_B, c]
        if rates:
            ws[WS_ACC + A_WD, c] += total
        else:
            ws[WS_ACC + A_W, c] += total
            if split:
                ws[WS_ACC + A_WO, c] += 0.5 * total


@inline_kernel
def friction_lanes(wsf, model, rolling):
    """Friction torque [N m] of model ``model`` (a literal code) for every lane of the block, from the
    bearing's contact resultant (rows ``A_FX .. A_FZ``) and ball-load sums (inner ``A_S4``, ``A_S5``; outer
    ``A_S4O``, ``A_S5O`` with the ball centrifugal force; EHL rolling sums ``A_SR``, ``A_SRO`` when
    ``rolling``, a literal: without it the constant 0.0, so that the rolling terms of the friction law fold
    away and the loop is exactly the one without the option), stored into row ``A_TORQUE`` of the lanes
    whose code is ``model`` (the other lanes keep theirs). ``wsf``: the block's workspace flattened (row r,
    lane c at ``r * BLOCK + c``); the constants are read from its ``WS_FRIC`` rows.

    The one friction call of the dynamics. ``model`` is a constant where :func:`friction_block` calls
    this, so the dispatch's if-chain folds away, and every access is at a constant offset from one
    pointer, so the loop over the lanes is straight-line code that LLVM vectorises (the laws are
    branch-free, :mod:`solver.vmath`)."""
    fx = (WS_ACC + A_FX) * BLOCK
    fy = (WS_ACC + A_FY) * BLOCK
    fz = (WS_ACC + A_FZ) * BLOCK
    s4 = (WS_ACC + A_S4) * BLOCK
    s5 = (WS_ACC + A_S5) * BLOCK
    s4_o = (WS_ACC + A_S4O) * BLOCK
    s5_o = (WS_ACC + A_S5O) * BLOCK
    sr = (WS_ACC + A_SR) * BLOCK
    sro = (WS_ACC + A_SRO) * BLOCK
    bcf = (WS_P + P_BCF_ON) * BLOCK
    out = (WS_ACC + A_TORQUE) * BLOCK
    code = WS_CODE * BLOCK
    for c in range(BLOCK):
        f_r = math.sqrt(wsf[fx + c] * wsf[fx + c] + wsf[fy + c] * wsf[fy + c])
        s4c = wsf[s4 + c]
        s5c = wsf[s5 + c]
        # outer-contact sums: their own in a lane with the ball centrifugal force, else the inner ones
        on = wsf[bcf + c] > 0.5
        s4o = wsf[s4_o + c] if on else s4c
        s5o = wsf[s5_o + c] if on else s5c
        src = wsf[sr + c] if rolling else 0.0
        sroc = (wsf[sro + c] if on else src) if rolling else 0.0
        torque = friction_torque_sums(
            model,
            lane_view(wsf, WS_FRIC * BLOCK + c, BLOCK, FRICTION_CONSTANTS),
            0,
            f_r,
            abs(wsf[fz + c]),
            s4c,
            s5c,
            s4o,
            s5o,
            src,
            sroc,
        )
        wsf[out + c] = torque if wsf[code + c] == model else wsf[out + c]


# friction_block's lane loops are bound by the latency of the friction laws' dependent chains (powers, sine,
# divisions); interleaved twice, the two 4-lane halves of a block run side by side on AVX2 (SKF case 13 % faster,
# docs/solver.md "Fifteenth session"); lanes keep the same operations, so a case's numbers do not depend on its lane
FRICTION_VECTOR_INTERLEAVE = 2


def friction_block_source(models) -> str:
    """Python source of :func:`friction_block` over the registered ``models`` (generated, so that a
    registered model cannot lack its loop)."""
    active = [int(m.code) for m in models if int(m.code) != NO_FRICTION]
    rolling = {int(m.code) for m in models if m.rolling is not None}  # models that use the EHL rolling sums

    def call(k):
        if k not in rolling:
            return [f"    if has_{k}:", f"        friction_lanes(wsf, {k}, False)"]
        return [
            f"    if has_{k}:",
            "        if rolling:",
            f"            friction_lanes(wsf, {k}, True)",
            "        else:",
            f"            friction_lanes(wsf, {k}, False)",
        ]

    lines = [
        "def friction_block(ws, c0, FP, nf, codes):",
        f"    {FRICTION_BLOCK_DOC!r}",
        "    acc = WS_ACC",
        "    rolling = ws[WS_FLAGS + F_ROLLING, 0] > 0.0",
        *[f"    has_{k} = False" for k in active],
        "    wsf = flat_view(ws)",
        "    out = (acc + A_TORQUE) * BLOCK",
        "    total = (acc + A_TOTAL) * BLOCK",
        "    for c in range(BLOCK):",
        "        code = codes[c0 + c]",
        "        wsf[out + c] = UNKNOWN_TORQUE",
        *[f"        has_{k} = has_{k} | (code == {k})" for k in active],
        *[line for k in active for line in call(k)],
        "    for c in range(BLOCK):",
        "        on = (codes[c0 + c] != NO_FRICTION) & (wsf[total + c] > 0.0)",
        "        wsf[out + c] = wsf[out + c] if on else 0.0",
    ]
    return "\n".join(lines) + "\n"


FRICTION_BLOCK_DOC = """Friction torque [N m] of every case of the block into row ``A_TORQUE``; zero without
    friction or without load, NaN for a code without a dispatch branch (the run then fails).

    One loop per friction model present in the block (:func:`friction_lanes` at that model's code,
    on the workspace flattened: a 2-D argument's row length is not known to LLVM, so it could not
    prove the rows apart and left the loops scalar),
    each over all the lanes and kept only in the lanes of that model: a block of one model (batches are
    sorted by model, so nearly every block) runs one vectorised loop; a mixed block runs the loop of each
    of its models (for a model with EHL rolling sums, the loop with them in a block that has the option,
    F_ROLLING, else the loop without). A lane's torque comes from the same compiled loop whatever its
    neighbours' models, so
    a case's numbers do not depend on its batch (tests/test_batch.py checks it bit for bit). Generated
    from the registry (:func:`friction_block_source`). Not inlined: one compiled copy of every friction
    law serves the 8 calls of an RK step (inlining them multiplied the compile time by ten)."""


def _generate_friction_block():
    namespace = {
        "WS_ACC": WS_ACC,
        "A_TORQUE": A_TORQUE,
        "A_TOTAL": A_TOTAL,
        "BLOCK": BLOCK,
        "WS_FLAGS": WS_FLAGS,
        "F_ROLLING": F_ROLLING,
        "flat_view": flat_view,
        "NO_FRICTION": NO_FRICTION,
        "UNKNOWN_TORQUE": UNKNOWN_TORQUE,
        "friction_lanes": friction_lanes,
        "__name__": __name__,
    }
    exec(compile(friction_block_source(FRICTION_MODELS), __file__, "exec"), namespace)  # source generated above
    func = namespace["friction_block"]
    func.__module__ = __name__
    return jit(cache_tag=registry_tag(FRICTION_MODELS), vector_interleave=FRICTION_VECTOR_INTERLEAVE)(func)


friction_block = _generate_friction_block()


@inline_kernel
def add_ring_force(wf, cs, c, f_n, ca, sa, ct, st, r_i, a):
    """Add the force ``f_n`` [N] on the rotor along (``ca``, ``sa``) (radial, axial) at the inner-groove centre of
    a ball at angle (``ct``, ``st``), radius ``r_i`` and axial position ``a`` [m] to the bearing's force and
    moment rows from ``cs`` of lane ``c`` of the flat workspace ``wf`` (the centrifugal loop's contact and damping
    forces; :func:`add_ball` writes the same for the series contact)."""
    fr = f_n * ca
    fzj = -f_n * sa
    wf[(cs + A_FX) * BLOCK + c] -= fr * ct
    wf[(cs + A_FY) * BLOCK + c] -= fr * st
    wf[(cs + A_FZ) * BLOCK + c] += fzj
    wf[(cs + A_MX) * BLOCK + c] += r_i * st * fzj + a * fr * st
    wf[(cs + A_MY) * BLOCK + c] -= a * fr * ct + r_i * ct * fzj


@inline_kernel
def centrifugal_ball_start(k, j, o, ws, wf, y, ph, c0, FP, nf, cphi, sphi, wavy, warm, film, damp):
    """Ball ``j`` of bearing ``k`` in :func:`centrifugal_loop`, into the per-ball rows ``o`` above the first
    ball's (0 or ``B2``): its waviness terms (``A_W``, ``A_WO``; with ``damp``, the film damping, their rate
    ``A_WD``), cos t, sin t, its inner-groove centre (``A_GR``, ``A_GA``) and its Newton start X (``A_XR``,
    ``A_XA``; solver.geometry.ball_start from its previous solution in the rows from ``WS_X`` when ``warm``).
    ``wf`` is the flat view of ``ws``. The waviness terms pass through the first ball's rows, so the second
    ball of a pair is set up first."""
    acc = WS_ACC
    z = cphi.shape[0]
    cpj = cphi[j]
    spj = sphi[j]
    xrow = WS_X + 2 * (k * z + j)
    if wavy:
        waviness_take(ws, k, j, z, True)
        if ws[WS_FLAGS + F_SPIN, 0] > 0.0:
            ball_waviness_terms(k, j, ws, ph, c0, FP, nf, z, True, False)
        if damp:  # d/dt of the ball's total waviness and diameter terms (race and ball), for its approach rate
            ball_waviness_rates(k, j, ws, ph, c0, FP, nf, z, cpj, spj)
        if o != 0:
            for c in range(BLOCK):
                wf[(acc + A_W + o) * BLOCK + c] = wf[(acc + A_W) * BLOCK + c]
                wf[(acc + A_WO + o) * BLOCK + c] = wf[(acc + A_WO) * BLOCK + c]
            if damp:
                for c in range(BLOCK):
                    wf[(acc + A_WD + o) * BLOCK + c] = wf[(acc + A_WD) * BLOCK + c]
    else:
        for c in range(BLOCK):
            wf[(acc + A_W + o) * BLOCK + c] = 0.0
            wf[(acc + A_WO + o) * BLOCK + c] = 0.0
        if damp:
            for c in range(BLOCK):
                wf[(acc + A_WD + o) * BLOCK + c] = 0.0
    # the rows this ball reads at runtime offsets (phase, tilts, its X), copied to fixed rows once; the loops
    # below then vectorise over the cases
    r_c = row_offset(ph)
    r_s = row_offset(ph + 1)
    r_tx = row_offset(y + 3)
    r_ty = row_offset(y + 4)
    r_xr = row_offset(xrow)
    r_xa = row_offset(xrow + 1)
    for c in range(BLOCK):
        cu = uint64(c)
        ct = wf[r_c + cu] * cpj - wf[r_s + cu] * spj
        st = wf[r_s + cu] * cpj + wf[r_c + cu] * spj
        wf[(acc + A_CT + o) * BLOCK + c] = ct
        wf[(acc + A_ST + o) * BLOCK + c] = st
        tilt = wf[r_tx + cu] * st - wf[r_ty + cu] * ct
        wf[(acc + A_GA + o) * BLOCK + c] = wf[(acc + A_UZ) * BLOCK + c] + wf[(WS_P + P_RI) * BLOCK + c] * tilt
        wf[(acc + A_XR + o) * BLOCK + c] = wf[r_xr + cu]
        wf[(acc + A_XA + o) * BLOCK + c] = wf[r_xa + cu]
    for c in range(BLOCK):
        ux = wf[(acc + A_UX) * BLOCK + c]
        uy = wf[(acc + A_UY) * BLOCK + c]
        ct = wf[(acc + A_CT + o) * BLOCK + c]
        st = wf[(acc + A_ST + o) * BLOCK + c]
        s_r = wf[(WS_P + P_SR0) * BLOCK + c] + ux * ct + uy * st
        wf[(acc + A_GR + o) * BLOCK + c] = s_r
        w_o = wf[(acc + A_WO + o) * BLOCK + c]
        w_i = wf[(acc + A_W + o) * BLOCK + c] - w_o
        if film:  # the approaches measured from the lift-off points, Delta_c + h_f,c
            w_i += wf[(WS_P + P_EHL_HFI) * BLOCK + c]
            w_o += wf[(WS_P + P_EHL_HFO) * BLOCK + c]
        x_r, x_a = ball_start(
            s_r,
            wf[(acc + A_GA + o) * BLOCK + c],
            w_i,
            w_o,
            wf[(WS_P + P_BCF_RHO_I) * BLOCK + c],
            wf[(WS_P + P_BCF_RHO_O) * BLOCK + c],
            wf[(WS_P + P_BCF_SHARE) * BLOCK + c],
            wf[(WS_P + P_BCF_RISE) * BLOCK + c],
            wf[(acc + A_XR + o) * BLOCK + c],
            wf[(acc + A_XA + o) * BLOCK + c],
            warm,
        )
        wf[(acc + A_XR + o) * BLOCK + c] = x_r
        wf[(acc + A_XA + o) * BLOCK + c] = x_a


@inline_kernel
def centrifugal_newton_lane(wf, c, o, film):
    """One Newton step (solver.geometry.ball_newton_step, or ball_newton_step_film with ``film``) of lane ``c``
    of the ball in the per-ball rows ``o`` of :func:`centrifugal_loop`: X in ``A_XR``, ``A_XA`` moved, the
    contact state at the step's input X into ``A_BQI .. A_BSO``. Returns 1.0 if X moved, else 0.0."""
    acc = WS_ACC
    w_o = wf[(acc + A_WO + o) * BLOCK + c]
    x_r0 = wf[(acc + A_XR + o) * BLOCK + c]
    x_a0 = wf[(acc + A_XA + o) * BLOCK + c]
    s_r = wf[(acc + A_GR + o) * BLOCK + c]
    s_a = wf[(acc + A_GA + o) * BLOCK + c]
    w_i = wf[(acc + A_W + o) * BLOCK + c] - w_o
    fc = wf[(WS_P + P_BCF_FC) * BLOCK + c]
    k_i = wf[(WS_P + P_BCF_KI) * BLOCK + c]
    k_o = wf[(WS_P + P_BCF_KO) * BLOCK + c]
    rho_i = wf[(WS_P + P_BCF_RHO_I) * BLOCK + c]
    rho_o = wf[(WS_P + P_BCF_RHO_O) * BLOCK + c]
    ratio = wf[(WS_P + P_BCF_RATIO) * BLOCK + c]
    tol = wf[(WS_P + P_BCF_TOL) * BLOCK + c]
    if film:
        x_fi = wf[(WS_P + P_EHL_XFI) * BLOCK + c]
        x_fo = wf[(WS_P + P_EHL_XFO) * BLOCK + c]
        x_r, x_a, _, qi, _, ri, cai, sai, _, qo, _, ro, cao, sao, _ = ball_newton_step_film(
            s_r,
            s_a,
            x_r0,
            x_a0,
            w_i,
            w_o,
            fc,
            k_i,
            k_o,
            rho_i,
            rho_o,
            ratio,
            tol,
            wf[(WS_P + P_EHL_HFI) * BLOCK + c],
            x_fi if x_fi > 0.0 else 1.0,
            wf[(WS_P + P_EHL_HFO) * BLOCK + c],
            x_fo if x_fo > 0.0 else 1.0,
        )
    else:
        x_r, x_a, _, qi, _, ri, cai, sai, _, qo, _, ro, cao, sao, _ = ball_newton_step(
            s_r, s_a, x_r0, x_a0, w_i, w_o, fc, k_i, k_o, rho_i, rho_o, ratio, tol
        )
    wf[(acc + A_XR + o) * BLOCK + c] = x_r
    wf[(acc + A_XA + o) * BLOCK + c] = x_a
    wf[(acc + A_BQI + o) * BLOCK + c] = qi
    wf[(acc + A_BRI + o) * BLOCK + c] = ri
    wf[(acc + A_BCI + o) * BLOCK + c] = cai
    wf[(acc + A_BSI + o) * BLOCK + c] = sai
    wf[(acc + A_BQO + o) * BLOCK + c] = qo
    wf[(acc + A_BRO + o) * BLOCK + c] = ro
    wf[(acc + A_BCO + o) * BLOCK + c] = cao
    wf[(acc + A_BSO + o) * BLOCK + c] = sao
    return 1.0 if (x_r != x_r0 or x_a != x_a0) else 0.0


@inline_kernel
def centrifugal_ball_sums(k, j, o, wf, cs, z, power_split, rolling):
    """Ball ``j``'s contact state in the per-ball rows ``o`` (0 or ``B2``) of :func:`centrifugal_loop` (flat
    workspace ``wf``) added to the bearing's sums (rows from ``cs`` = WS_ACC + C_SHIFT, and the rows of the
    option), its EHL rolling sums with ``rolling``, and its solution X stored for the next evaluation's warm
    start (rows from ``WS_X``)."""
    acc = WS_ACC
    xrow = WS_X + 2 * (k * z + j)
    for c in range(BLOCK):
        a = wf[(acc + A_ARM) * BLOCK + c]
        r_i = wf[(WS_P + P_RI) * BLOCK + c]
        ct = wf[(acc + A_CT + o) * BLOCK + c]
        st = wf[(acc + A_ST + o) * BLOCK + c]
        qi = wf[(acc + A_BQI + o) * BLOCK + c]
        cai = wf[(acc + A_BCI + o) * BLOCK + c]
        sai = wf[(acc + A_BSI + o) * BLOCK + c]
        qo = wf[(acc + A_BQO + o) * BLOCK + c]
        cao = wf[(acc + A_BCO + o) * BLOCK + c]
        sao = wf[(acc + A_BSO + o) * BLOCK + c]
        ri = wf[(acc + A_BRI + o) * BLOCK + c]  # sqrt of the approach (film: of the Hertzian one, (Q/K)^(2/3))
        qi13 = wf[(WS_P + P_BCF_KI13) * BLOCK + c] * ri
        qo13 = wf[(WS_P + P_BCF_KO13) * BLOCK + c] * wf[(acc + A_BRO + o) * BLOCK + c]
        add_ring_force(wf, cs, c, qi, cai, sai, ct, st, r_i, a)
        wf[(cs + A_TOTAL) * BLOCK + c] += qi
        wf[(cs + A_QMAX) * BLOCK + c] = max(wf[(cs + A_QMAX) * BLOCK + c], qi)
        wf[(cs + A_UNLOADED) * BLOCK + c] += 1.0 if ri <= 0.0 else 0.0
        wf[(cs + A_SQC) * BLOCK + c] += qi * ct
        wf[(cs + A_SQS) * BLOCK + c] += qi * st
        wf[(cs + A_SC) * BLOCK + c] += ct
        wf[(cs + A_SS) * BLOCK + c] += st
        w = qi * qi13
        wf[(cs + A_S4) * BLOCK + c] += w
        wf[(cs + A_S5) * BLOCK + c] += w * qi13
        wo4 = qo * qo13
        wf[(acc + A_S4O) * BLOCK + c] += wo4
        wf[(acc + A_S5O) * BLOCK + c] += wo4 * qo13
        d_r = qo * cao - qi * cai  # Q_o n_o - Q_i n_i: F_c radially at equilibrium
        wf[(acc + A_DHX) * BLOCK + c] += d_r * ct
        wf[(acc + A_DHY) * BLOCK + c] += d_r * st
        wf[(acc + A_DHZ) * BLOCK + c] += qo * sao - qi * sai
    if power_split:
        # "split" sharing with per-ball terms: inner terms take Q_i, outer terms Q_o. A loop of its own (the same
        # arithmetic as in the loop above): tested inside that loop, the flag turned every load and store of the
        # sums into masked ones (vmaskmovpd), whose stores the next ball's loads of the same rows wait on
        for c in range(BLOCK):
            ct = wf[(acc + A_CT + o) * BLOCK + c]
            st = wf[(acc + A_ST + o) * BLOCK + c]
            qi = wf[(acc + A_BQI + o) * BLOCK + c]
            qo = wf[(acc + A_BQO + o) * BLOCK + c]
            qi13 = wf[(WS_P + P_BCF_KI13) * BLOCK + c] * wf[(acc + A_BRI + o) * BLOCK + c]
            qo13 = wf[(WS_P + P_BCF_KO13) * BLOCK + c] * wf[(acc + A_BRO + o) * BLOCK + c]
            w = qi * qi13
            wo4 = qo * qo13
            wf[(cs + A_S4C) * BLOCK + c] += w * ct
            wf[(cs + A_S4S) * BLOCK + c] += w * st
            wf[(cs + A_S5C) * BLOCK + c] += w * qi13 * ct
            wf[(cs + A_S5S) * BLOCK + c] += w * qi13 * st
            a4o = wf[(WS_P + P_BCF_A4O) * BLOCK + c]
            own = a4o * (wo4 - w) + wf[(WS_P + P_BCF_A5O) * BLOCK + c] * (wo4 * qo13 - w * qi13)
            wf[(acc + A_OWN) * BLOCK + c] += own
            wf[(acc + A_OWNC) * BLOCK + c] += own * ct
            wf[(acc + A_OWNS) * BLOCK + c] += own * st
    if rolling:
        # the EHL rolling sums (physics-spec-realism 4.7) from the same state: Q_i^e_R into A_SR_CF (taken over
        # A_SR by these lanes in bearing_block), Q_o^e_R into A_SRO, and under "split" the ball's own terms
        # a_R,i Q_i^e_R + a_R,o Q_o^e_R times cos t, sin t into A_SRC_CF, A_SRS_CF
        # (the "split" rows summed in every block with the option, unread without "split" sharing: a test of the
        # flag inside the loop makes its loads and stores masked ones, as above)
        for c in range(BLOCK):
            qi13 = wf[(WS_P + P_BCF_KI13) * BLOCK + c] * wf[(acc + A_BRI + o) * BLOCK + c]
            qo13 = wf[(WS_P + P_BCF_KO13) * BLOCK + c] * wf[(acc + A_BRO + o) * BLOCK + c]
            qri = vpow_third(wf[(acc + A_BQI + o) * BLOCK + c], qi13, ROLLING_EXCESS)
            qro = vpow_third(wf[(acc + A_BQO + o) * BLOCK + c], qo13, ROLLING_EXCESS)
            wf[(acc + A_SR_CF) * BLOCK + c] += qri
            wf[(acc + A_SRO) * BLOCK + c] += qro
            own_r = wf[(WS_P + P_SPLIT_ARI) * BLOCK + c] * qri + wf[(WS_P + P_SPLIT_ARO) * BLOCK + c] * qro
            wf[(acc + A_SRC_CF) * BLOCK + c] += own_r * wf[(acc + A_CT + o) * BLOCK + c]
            wf[(acc + A_SRS_CF) * BLOCK + c] += own_r * wf[(acc + A_ST + o) * BLOCK + c]
    r_xr = row_offset(xrow)
    r_xa = row_offset(xrow + 1)
    for c in range(BLOCK):
        wf[r_xr + uint64(c)] = wf[(acc + A_XR + o) * BLOCK + c]
        wf[r_xa + uint64(c)] = wf[(acc + A_XA + o) * BLOCK + c]


SQUEEZE_X_EXPONENT = FILM_X_EXPONENT  # c_c proportional to 1/h_c = x_c^0.1005 / (h_f,c x_f,c^0.1005) above the floor


@kernel
def ball_waviness_rates(k, j, ws, ph, c0, FP, nf, z, cpj, spj):
    """:func:`waviness_rates`, and with ball waviness (``F_SPIN``) the ball terms' rate, of ball ``j`` of
    bearing ``k`` into row ``A_WD``: the film damping's waviness rate in :func:`centrifugal_loop`. Not inlined
    (one compiled copy for the per-ball start's two call sites; the integrator's compile time)."""
    waviness_rates(k, j, ws, ph, c0, FP, nf, cpj, spj)
    if ws[WS_FLAGS + F_SPIN, 0] > 0.0:
        ball_waviness_terms(k, j, ws, ph, c0, FP, nf, z, False, True)


@kernel
def centrifugal_ball_damping(o, wf, cs, y):
    """Squeeze-film damping (physics-spec-realism 4.6) of the ball in the per-ball rows ``o`` of
    :func:`centrifugal_loop` (film on), added to the bearing's force sums (rows from ``cs``), after
    :func:`centrifugal_ball_sums`. The spec's law with the per-ball equilibrium of section 3:

    * the two contacts in series, c = (1/c_i + 1/c_o)^-1 [N s/m], each c_c = 6 pi eta0 R_x^1.5 R_y^0.5 / h_c,c
      on its own film: c_c = c_c(Q_f) (max(x_c, x_f,c) / x_f,c)^0.1005 with the Hertzian approach x_c =
      (Q_c/K_c)^(2/3) of the step's state (``A_BRI``, ``A_BRO`` hold sqrt(x_c)), i.e. h_c,c = h_f,c
      max(Q_c, Q_f)^-0.067 / Q_f^-0.067 as the film law has it;
    * on the rate of the ball's total approach A_j - A0 + w_j: the groove centres' relative velocity along
      their line s / |s| (the ring's motion and the ball's orbit, as in :func:`bearing_block`'s series loop)
      plus the waviness rate ``A_WD``;
    * acting along that line, on the rotor at the inner-groove centre and, reversed, on the housing (the
      quasi-static, massless ball passes it from ring to ring; its own equilibrium is unchanged, so rows
      ``A_DHX .. A_DHZ`` are too); only while the inner contact is loaded, and never pulling it open
      (f_d >= -Q_i: the inner contact's total force stays >= 0).

    The friction sums keep Q_i (as the series loop keeps Q without its damping). Not inlined: one compiled copy
    for its two call sites (the integrator's compile time)."""
    acc = WS_ACC
    v = y + N_DOF
    r_tx = row_offset(y + 3)
    r_ty = row_offset(y + 4)
    r_wx = row_offset(v + 3)
    r_wy = row_offset(v + 4)
    for c in range(BLOCK):
        ct = wf[(acc + A_CT + o) * BLOCK + c]
        st = wf[(acc + A_ST + o) * BLOCK + c]
        s_r = wf[(acc + A_GR + o) * BLOCK + c]
        s_a = wf[(acc + A_GA + o) * BLOCK + c]
        inv = 1.0 / math.sqrt(s_r * s_r + s_a * s_a)
        ca = s_r * inv
        sa = s_a * inv
        ux = wf[(acc + A_UX) * BLOCK + c]
        uy = wf[(acc + A_UY) * BLOCK + c]
        thx = wf[r_tx + uint64(c)]
        thy = wf[r_ty + uint64(c)]
        r_i = wf[(WS_P + P_RI) * BLOCK + c]
        a = wf[(acc + A_ARM) * BLOCK + c]
        w_c = wf[(WS_P + P_OMEGA_C) * BLOCK + c]
        sr_dot = wf[(acc + A_VX) * BLOCK + c] * ct + wf[(acc + A_VY) * BLOCK + c] * st + w_c * (uy * ct - ux * st)
        sa_dot = wf[(acc + A_VZ) * BLOCK + c] + r_i * (wf[r_wx + uint64(c)] * st - wf[r_wy + uint64(c)] * ct)
        sa_dot += r_i * w_c * (thx * ct + thy * st)
        rate = ca * sr_dot + sa * sa_dot + wf[(acc + A_WD + o) * BLOCK + c]
        qi = wf[(acc + A_BQI + o) * BLOCK + c]
        ri = wf[(acc + A_BRI + o) * BLOCK + c]
        ro = wf[(acc + A_BRO + o) * BLOCK + c]
        x_fi = wf[(WS_P + P_EHL_XFI) * BLOCK + c]
        x_fo = wf[(WS_P + P_EHL_XFO) * BLOCK + c]
        c_i = wf[(WS_P + P_EHL_CFI) * BLOCK + c] * vpow(
            max(ri * ri / (x_fi if x_fi > 0.0 else 1.0), 1.0), SQUEEZE_X_EXPONENT
        )
        c_o = wf[(WS_P + P_EHL_CFO) * BLOCK + c] * vpow(
            max(ro * ro / (x_fo if x_fo > 0.0 else 1.0), 1.0), SQUEEZE_X_EXPONENT
        )
        c_d = c_i * c_o / max(c_i + c_o, 1e-300)
        f_d = max(c_d * rate, -qi) if qi > 0.0 else 0.0
        add_ring_force(wf, cs, c, f_d, ca, sa, ct, st, r_i, a)


@inline_kernel
def centrifugal_loop(k, ws, y, ph, c0, FP, nf, cphi, sphi, wavy, power_split, rolling, film):
    """The body of :func:`centrifugal_contacts` (``film`` a literal False) and :func:`centrifugal_contacts_film`
    (True: the per-contact EHL film inside the per-ball equilibrium, physics-spec-realism 4.3 "with section
    3": ball_start on the approaches from the lift-off points, ball_newton_step_film with each lane's
    P_EHL_HFI .. P_EHL_XFO; a lane without the film has h_f,c = 0, the dry law, and takes x_f,c = 1 m). The
    contact loop of bearing ``k`` with the ball centrifugal force (physics-spec-realism section 3): per ball
    and case the two-contact equilibrium of the ball centre X (solver.geometry: ball_start, then
    ball_newton_step as solver.geometry.ball_equilibrium iterates it), warm-started from the same ball's
    previous solution in the rows from ``WS_X``. The rotor takes the inner contact (Q_i, alpha_i; its line of
    action through the inner-groove centre, so the main spec's moment arms), the housing the outer one (rows
    ``A_DHX .. A_DHZ`` hold the difference); the friction sums take Q_i (load sharing, Q^(4/3), Q^(5/3))
    and Q_o (``A_S4O``, ``A_S5O``); with ``rolling`` (the block's F_ROLLING, a runtime value tested outside
    the lane loops) the EHL rolling sums of the same contact state.

    Runs after the series loop of :func:`bearing_block`, summing into the shifted rows (``C_SHIFT``); a
    lane with the option then takes them over the series sums, a lane without it keeps the series sums
    (bit for bit what a block without the option computes: the same loop, not a select inside another
    loop that LLVM might contract or reassociate differently) and exact zeros in the rows of this option.

    Newton steps: up to :data:`~solver.geometry.BALL_NEWTON_COLD` + 1 on the block's first evaluation
    (nothing to warm-start from), :data:`~solver.geometry.BALL_NEWTON_WARM` + 1 after it, ending at the
    first step that moves no lane's X. The two wrappers are not inlined (as :func:`friction_block`): one
    compiled copy serves the 8 calls of an RK step."""
    acc = WS_ACC
    # a flat view with the row stride BLOCK known to LLVM: rows at distinct offsets provably do not overlap,
    # so the case loops vectorise (indexed as ws[row, c] the stride is a runtime value)
    wf = flat_view(ws)
    cs = acc + C_SHIFT
    z = cphi.shape[0]
    warm = ws[WS_FLAGS + F_BALL_WARM, 0] > 0.0
    damp = film and ws[WS_FLAGS + F_FILM_DAMP, 0] > 0.0  # the squeeze-film damping (section 4.6) needs the film
    n_steps = BALL_NEWTON_WARM if warm else BALL_NEWTON_COLD
    arow = WS_P + (P_AL if k == 0 else P_AR)
    for r in range(A_FX, A_S5S + 1):
        rr = row_offset(cs + r)
        for c in range(BLOCK):
            wf[rr + uint64(c)] = 0.0
    for r in range(A_S4O, A_OWNS + 1):
        rr = row_offset(acc + r)
        for c in range(BLOCK):
            wf[rr + uint64(c)] = 0.0
    r_arm = row_offset(arow)
    for c in range(BLOCK):
        wf[(acc + A_ARM) * BLOCK + c] = wf[r_arm + uint64(c)]
    # the balls in pairs (j, j + 1), the second's rows B2 above the first's: the two Newton iterations run in one
    # lane loop, whose step is a chain of dependent square roots and divisions that one ball alone leaves mostly
    # waiting (1.3-1.4x the steps per second in a micro-benchmark); an odd count's last ball is paired with itself
    # (its copy is not summed). Each ball is summed in ball order, so the sums are those of one ball at a time.
    for jp in range(0, z, 2):
        j2 = min(jp + 1, z - 1)
        centrifugal_ball_start(k, j2, B2, ws, wf, y, ph, c0, FP, nf, cphi, sphi, wavy, warm, film, damp)
        centrifugal_ball_start(k, jp, 0, ws, wf, y, ph, c0, FP, nf, cphi, sphi, wavy, warm, film, damp)
        # Newton steps until none moves any lane's X of either ball (each later step would repeat the last: same
        # inputs), at most n_steps + 1; every step leaves the contact state at its input X in the rows A_BQI ..
        # A_BSO, so the state at the solution comes with the step that finds it (a lane's numbers do not depend
        # on how many steps its neighbours or the other ball needed: a lane that no longer moves recomputes the
        # same state)
        for _ in range(n_steps + 1):
            moved = 0.0
            for c in range(BLOCK):
                moved += centrifugal_newton_lane(wf, c, 0, film)
                moved += centrifugal_newton_lane(wf, c, B2, film)
            if moved == 0.0:
                break
        centrifugal_ball_sums(k, jp, 0, wf, cs, z, power_split, rolling)
        if damp:
            centrifugal_ball_damping(0, wf, cs, y)
        if j2 != jp:
            centrifugal_ball_sums(k, j2, B2, wf, cs, z, power_split, rolling)
            if damp:
                centrifugal_ball_damping(B2, wf, cs, y)
    for r in range(A_FX, A_S5S + 1):
        if r < A_RFX or r > A_TORQUE:
            ra = row_offset(acc + r)
            rc = row_offset(cs + r)
            for c in range(BLOCK):
                on = wf[(WS_P + P_BCF_ON) * BLOCK + c] > 0.5
                wf[ra + uint64(c)] = wf[rc + uint64(c)] if on else wf[ra + uint64(c)]
    for r in range(A_S4O, A_OWNS + 1):
        ra = row_offset(acc + r)
        for c in range(BLOCK):
            on = wf[(WS_P + P_BCF_ON) * BLOCK + c] > 0.5
            wf[ra + uint64(c)] = wf[ra + uint64(c)] if on else 0.0


# the per-ball Newton lane loop's step is a chain of dependent square roots and divisions; interleaved twice, the
# two 4-lane halves of the block's pair of balls run side by side (AVX2; all of liu2021_realistic, analytical,
# 3.0 -> 2.9 us a case-step, docs/solver.md "Fifteenth session")
CENTRIFUGAL_VECTOR_INTERLEAVE = 2


@jit(vector_interleave=CENTRIFUGAL_VECTOR_INTERLEAVE)
def centrifugal_contacts(k, ws, y, ph, c0, FP, nf, cphi, sphi, wavy, power_split, rolling):
    """The contact loop of bearing ``k`` with the ball centrifugal force, dry contacts
    (:func:`centrifugal_loop` with ``film`` False: exactly the code of a kernel without the film)."""
    centrifugal_loop(k, ws, y, ph, c0, FP, nf, cphi, sphi, wavy, power_split, rolling, False)


@jit(vector_interleave=CENTRIFUGAL_VECTOR_INTERLEAVE)
def centrifugal_contacts_film(k, ws, y, ph, c0, FP, nf, cphi, sphi, wavy, power_split, rolling):
    """The contact loop of bearing ``k`` with the ball centrifugal force and the per-contact EHL film
    (:func:`centrifugal_loop` with ``film`` True; physics-spec-realism 4.3 "with section 3"), for a block
    that holds a lane with the film and one with the centrifugal force."""
    centrifugal_loop(k, ws, y, ph, c0, FP, nf, cphi, sphi, wavy, power_split, rolling, True)


@kernel
def rolling_sums_dry(ws, y, ph, cphi, sphi):
    """The EHL rolling sums (physics-spec-realism 4.7) of the dry series contact loop of :func:`bearing_block`:
    a second pass over the balls with the same contact law (solver.geometry.ball_load), adding Q^e_R of every
    loaded ball to row ``A_SR`` and, for "split" sharing, its own rolling terms (a_R,i + a_R,o) Q^e_R times
    cos t, sin t to ``A_SRC``, ``A_SRS`` (a_R = 0 in a lane without "split"). Evaluated only in a block with the
    option (F_ROLLING). Not inlined (as :func:`friction_block`): one compiled copy serves every call."""
    acc = WS_ACC
    for j in range(cphi.shape[0]):
        cpj = cphi[j]
        spj = sphi[j]
        for c in range(BLOCK):
            ct = ws[ph, c] * cpj - ws[ph + 1, c] * spj
            st = ws[ph + 1, c] * cpj + ws[ph, c] * spj
            load, q13, ca, sa, delta = ball_load(
                ct,
                st,
                ws[acc + A_UX, c],
                ws[acc + A_UY, c],
                ws[acc + A_UZ, c],
                ws[y + 3, c],
                ws[y + 4, c],
                ws[WS_P + P_SR0, c],
                ws[WS_P + P_A0, c],
                ws[WS_P + P_RI, c],
                ws[WS_P + P_KB, c],
                ws[WS_P + P_KB13, c],
            )
            qr = vpow_third(load, q13, ROLLING_EXCESS)
            ws[acc + A_SR, c] += qr
            own_r = (ws[WS_P + P_SPLIT_ARI, c] + ws[WS_P + P_SPLIT_ARO, c]) * qr
            ws[acc + A_SRC, c] += own_r * ct
            ws[acc + A_SRS, c] += own_r * st


@kernel
def split_rolling_tractions(k, ws):
    """The per-ball EHL rolling terms under "split" sharing (physics-spec-realism 5.2, the terms of 4.7) of
    bearing ``k``: each ball keeps its own a_R,i Q_ij^e_R + a_R,o Q_oj^e_R (rows ``A_SRC``, ``A_SRS``: their sums
    times cos t, sin t), taken out of the part of the torque shared by load (sum a_R,i sr + a_R,o sro), added to
    the bearing's force and moment rows as the split loop of :func:`bearing_block` adds its tractions; 0 in the
    lanes of the other sharing modes. Evaluated only in a block with the option and a "split" lane."""
    acc = WS_ACC
    arow = WS_P + (P_AL if k == 0 else P_AR)
    for c in range(BLOCK):
        a = ws[arow, c]
        loaded = ws[acc + A_TORQUE, c] != 0.0
        spin_s = 1.0 if ((ws[WS_P + P_OMEGA, c] > 0.0) & (ws[WS_P + P_SHARING, c] > 1.5) & loaded) else 0.0
        rc = ws[WS_P + P_RC, c]
        sr = ws[acc + A_SR, c]
        sro_own = ws[acc + A_SRO, c]
        sro = sro_own if ws[WS_P + P_BCF_ON, c] > 0.5 else sr
        own = ws[WS_P + P_SPLIT_ARI, c] * sr + ws[WS_P + P_SPLIT_ARO, c] * sro
        s_l = -spin_s * own / rc / max(ws[acc + A_TOTAL, c], 1e-300)
        s_r = spin_s / rc
        tx = s_l * ws[acc + A_SQS, c] + s_r * ws[acc + A_SRS, c]
        ty = s_l * ws[acc + A_SQC, c] + s_r * ws[acc + A_SRC, c]
        ws[acc + A_FX, c] += tx
        ws[acc + A_FY, c] -= ty
        ws[acc + A_MX, c] += a * ty
        ws[acc + A_MY, c] += a * tx


@inline_kernel
def add_ball(ws, c, f_n, load, q13, ca, sa, ct, st, r_i, a, unloaded, power_split, rolling):
    """Add one ball of the series contact to its bearing's rows ``A_FX ..`` of lane ``c``: the force ``f_n`` [N]
    on the rotor along the contact normal (``ca``, ``sa``) at the ball's angle (``ct``, ``st``), inner-groove
    radius ``r_i`` and axial position ``a`` [m]; the load ``Q`` = ``load`` [N] (``f_n`` less any film damping)
    and ``q13`` = Q^(1/3) in the load statistics and friction sums; ``unloaded`` the ball carries nothing; the
    "split" per-ball sums when ``power_split`` and the EHL rolling sums when ``rolling`` (literal False where
    the block lacks the option: LLVM then drops them)."""
    acc = WS_ACC
    fr = f_n * ca
    fzj = -f_n * sa
    ws[acc + A_FX, c] -= fr * ct
    ws[acc + A_FY, c] -= fr * st
    ws[acc + A_FZ, c] += fzj
    ws[acc + A_MX, c] += r_i * st * fzj + a * fr * st
    ws[acc + A_MY, c] -= a * fr * ct + r_i * ct * fzj
    ws[acc + A_TOTAL, c] += load
    ws[acc + A_QMAX, c] = max(ws[acc + A_QMAX, c], load)
    ws[acc + A_UNLOADED, c] += 1.0 if unloaded else 0.0
    ws[acc + A_SQC, c] += load * ct
    ws[acc + A_SQS, c] += load * st
    ws[acc + A_SC, c] += ct
    ws[acc + A_SS, c] += st
    w = load * q13
    ws[acc + A_S4, c] += w
    ws[acc + A_S5, c] += w * q13
    if power_split:  # the "split" per-ball sums
        ws[acc + A_S4C, c] += w * ct
        ws[acc + A_S4S, c] += w * st
        ws[acc + A_S5C, c] += w * q13 * ct
        ws[acc + A_S5S, c] += w * q13 * st
    if rolling:  # the EHL rolling sums (spec 4.7)
        qr = vpow_third(load, q13, ROLLING_EXCESS)
        ws[acc + A_SR, c] += qr
        if power_split:
            own_r = (ws[WS_P + P_SPLIT_ARI, c] + ws[WS_P + P_SPLIT_ARO, c]) * qr
            ws[acc + A_SRC, c] += own_r * ct
            ws[acc + A_SRS, c] += own_r * st


@inline_kernel
def series_balls(k, ws, y, ph, c0, FP, nf, cphi, sphi, arow, wavy, spin, power_split, rolling):
    """The series contact loop of :func:`bearing_block` (the dry contact law of the main spec), summing into
    the ``A_FX ..`` rows; with ``wavy`` the waviness / ball-diameter terms (physics-spec-realism section 2), the
    "split" per-ball sums when ``power_split`` and the EHL rolling sums when ``rolling``. :func:`bearing_block`
    calls it with literal False for every option the block does not have, so that LLVM drops them from the
    loop: without any it is the loop of a kernel without options (with the flags at runtime it computed the
    sums for every ball under a mask, the rolling sums' power included; perf: most of the waviness' fixed
    cost, 2026-12-21)."""
    acc = WS_ACC
    for j in range(cphi.shape[0]):
        cpj = cphi[j]
        spj = sphi[j]
        if wavy:
            waviness_take(ws, k, j, cphi.shape[0])
            if spin:
                ball_waviness_terms(k, j, ws, ph, c0, FP, nf, cphi.shape[0], False, False)
        for c in range(BLOCK):
            a = ws[arow, c]
            r_i = ws[WS_P + P_RI, c]
            ct = ws[ph, c] * cpj - ws[ph + 1, c] * spj
            st = ws[ph + 1, c] * cpj + ws[ph, c] * spj
            load, q13, ca, sa, delta = ball_load_offset(
                ct,
                st,
                ws[acc + A_UX, c],
                ws[acc + A_UY, c],
                ws[acc + A_UZ, c],
                ws[y + 3, c],
                ws[y + 4, c],
                ws[WS_P + P_SR0, c],
                ws[WS_P + P_A0, c],
                r_i,
                ws[WS_P + P_KB, c],
                ws[WS_P + P_KB13, c],
                ws[acc + A_W, c] if wavy else 0.0,
            )
            add_ball(ws, c, load, load, q13, ca, sa, ct, st, r_i, a, delta <= 0.0, power_split, rolling)


@inline_kernel
def bearing_block(k, ws, y, aux, ph, c0, FP, nf, codes, cphi, sphi):
    """Force of bearing ``k`` (0 left, 1 right) on the rotor for the block of cases starting at ``c0``:
    contact, friction traction and damping, into the ``A_FX .. A_MY`` rows; friction torque and load
    statistics into the ``aux`` rows. ``y``, ``aux``, ``ph`` are row offsets into ``ws``."""
    h = 5 + 3 * k
    v = y + N_DOF
    arow = WS_P + (P_AL if k == 0 else P_AR)
    acc = WS_ACC
    for c in range(BLOCK):
        a = ws[arow, c]
        ws[acc + A_UX, c] = ws[y, c] + a * ws[y + 4, c] - ws[y + h, c]
        ws[acc + A_UY, c] = ws[y + 1, c] - a * ws[y + 3, c] - ws[y + h + 1, c]
        ws[acc + A_UZ, c] = ws[y + 2, c] - ws[y + h + 2, c]
    for r in range(A_FX, A_S5 + 1):
        for c in range(BLOCK):
            ws[acc + r, c] = 0.0
    power_split = ws[WS_FLAGS + F_SPLIT_POWER, 0] > 0.0
    for r in range(A_S4C, A_S5S + 1):
        for c in range(BLOCK):
            ws[acc + r, c] = 0.0
    wavy = ws[WS_FLAGS + F_WAVINESS, 0] > 0.0
    cf = ws[WS_FLAGS + F_CENTRIFUGAL, 0] > 0.0
    film = ws[WS_FLAGS + F_FILM, 0] > 0.0
    damp = ws[WS_FLAGS + F_FILM_DAMP, 0] > 0.0
    rolling = ws[WS_FLAGS + F_ROLLING, 0] > 0.0
    spin = ws[WS_FLAGS + F_SPIN, 0] > 0.0  # ball waviness (the non-inlined call is made only then)
    if wavy and ws[WS_FLAGS + F_WAV_FRESH, 0] > 0.0:
        # every ball's race waviness and diameter terms at once, when this evaluation's time is new (the contact
        # loops below take them)
        waviness_all(k, ws, ph, cphi, sphi)
    if rolling:  # the EHL rolling resistance's sums (physics-spec-realism 4.7), only in a block that has it
        for r in (A_SR, A_SRO, A_SRC, A_SRS, A_SR_CF, A_SRC_CF, A_SRS_CF):
            for c in range(BLOCK):
                ws[acc + r, c] = 0.0
    if damp:
        for c in range(BLOCK):
            a = ws[arow, c]
            ws[acc + A_VX, c] = ws[v, c] + a * ws[v + 4, c] - ws[v + h, c]
            ws[acc + A_VY, c] = ws[v + 1, c] - a * ws[v + 3, c] - ws[v + h + 1, c]
            ws[acc + A_VZ, c] = ws[v + 2, c] - ws[v + h + 2, c]
            ws[acc + A_WD, c] = 0.0
    all_cf = ws[WS_FLAGS + F_ALL_CF, 0] > 0.0
    if all_cf:
        # every lane takes the per-ball equilibrium's sums below (centrifugal_contacts): the series loops' sums
        # would all be discarded (the rows they sum into stay at the zeros set above, which no lane keeps)
        pass
    elif film:
        # the contact loops of the EHL film of the series ball (physics-spec-realism section 4.3), with the
        # waviness terms when the block has them and the "split" per-ball sums when it needs them; a lane
        # without the film takes h_f = 0 (and any x_f > 0): the dry law. The film law is solved stage by stage
        # over all balls (film_start, FILM_STEPS x film_step, film_finish of solver.ehl, per-ball rows in
        # WS_FILM), so that the balls' independent iterations overlap instead of waiting on one another (with
        # the Householder steps: 6.1 against 17.3 us per case-step for 5 fused Newton steps per ball, measured
        # with pipelines/benchmarks/ehl_bench.py, B = 64, friction none); the lane loops run to ws.shape[1]
        # (= BLOCK, not a compile-time constant: LLVM fully unrolls a constant 8-trip loop around these long
        # bodies). They still do not vectorise here (in isolation, with separate scratch arrays, they do:
        # 4.4 against 15 ns per contact and step; one-row views of ws made the kernel slower)
        nl = ws.shape[1]
        nb = cphi.shape[0]
        for j in range(nb):
            cpj = cphi[j]
            spj = sphi[j]
            if wavy:
                waviness_take(ws, k, j, nb)
                if spin:
                    ball_waviness_terms(k, j, ws, ph, c0, FP, nf, nb, False, False)
                if damp:
                    waviness_rates(k, j, ws, ph, c0, FP, nf, cpj, spj)
                    if spin:
                        ball_waviness_terms(k, j, ws, ph, c0, FP, nf, nb, False, True)
            row = WS_FILM + FILM_ROWS * j
            for c in range(nl):
                ct = ws[ph, c] * cpj - ws[ph + 1, c] * spj
                st = ws[ph + 1, c] * cpj + ws[ph, c] * spj
                s_r = ws[WS_P + P_SR0, c] + ws[acc + A_UX, c] * ct + ws[acc + A_UY, c] * st
                s_a = ws[acc + A_UZ, c] + ws[WS_P + P_RI, c] * (ws[y + 3, c] * st - ws[y + 4, c] * ct)
                delta = math.sqrt(s_r * s_r + s_a * s_a) - ws[WS_P + P_A0, c] + (ws[acc + A_W, c] if wavy else 0.0)
                x_f = ws[WS_P + P_EHL_XF, c]
                x, h_film = film_start(delta, ws[WS_P + P_EHL_HF, c], x_f if x_f > 0.0 else 1.0)
                ws[row + FR_DELTA, c] = delta
                ws[row + FR_X, c] = x
                ws[row + FR_H, c] = h_film
                ws[row + FR_RATE, c] = ws[acc + A_WD, c] if damp else 0.0
        for _ in range(FILM_STEPS):
            for j in range(nb):
                row = WS_FILM + FILM_ROWS * j
                for c in range(nl):
                    x_f = ws[WS_P + P_EHL_XF, c]
                    x, h_film = film_step(
                        ws[row + FR_X, c],
                        ws[row + FR_H, c],
                        ws[row + FR_DELTA, c],
                        ws[WS_P + P_EHL_HF, c],
                        x_f if x_f > 0.0 else 1.0,
                    )
                    ws[row + FR_X, c] = x
                    ws[row + FR_H, c] = h_film
        for j in range(nb):
            cpj = cphi[j]
            spj = sphi[j]
            row = WS_FILM + FILM_ROWS * j
            for c in range(nl):
                a = ws[arow, c]
                r_i = ws[WS_P + P_RI, c]
                ct = ws[ph, c] * cpj - ws[ph + 1, c] * spj
                st = ws[ph + 1, c] * cpj + ws[ph, c] * spj
                ux = ws[acc + A_UX, c]
                uy = ws[acc + A_UY, c]
                thx = ws[y + 3, c]
                thy = ws[y + 4, c]
                s_r = ws[WS_P + P_SR0, c] + ux * ct + uy * st
                s_a = ws[acc + A_UZ, c] + r_i * (thx * st - thy * ct)
                inv = 1.0 / math.sqrt(s_r * s_r + s_a * s_a)
                ca = s_r * inv
                sa = s_a * inv
                x_f = ws[WS_P + P_EHL_XF, c]
                x_h, h_film, soft = film_finish(
                    ws[row + FR_X, c],
                    ws[row + FR_H, c],
                    ws[row + FR_DELTA, c],
                    ws[WS_P + P_EHL_HF, c],
                    x_f if x_f > 0.0 else 1.0,
                )
                root = math.sqrt(x_h)
                load = ws[WS_P + P_KB, c] * x_h * root
                q13 = ws[WS_P + P_KB13, c] * root
                f_n = load
                if damp:
                    # squeeze-film damping (section 4.6) on the rate of the ball's approach, the ring's relative
                    # motion, the ball's orbit and the waviness; c = c_f h_f / h (c proportional to 1/h);
                    # only while loaded, and never pulling (the contact force stays >= 0)
                    w_c = ws[WS_P + P_OMEGA_C, c]
                    sr_dot = ws[acc + A_VX, c] * ct + ws[acc + A_VY, c] * st + w_c * (uy * ct - ux * st)
                    sa_dot = ws[acc + A_VZ, c] + r_i * (ws[v + 3, c] * st - ws[v + 4, c] * ct)
                    sa_dot += r_i * w_c * (thx * ct + thy * st)
                    rate = ca * sr_dot + sa * sa_dot + ws[row + FR_RATE, c]
                    c_d = ws[WS_P + P_EHL_CF, c] * ws[WS_P + P_EHL_HF, c] / max(h_film, 1e-300)
                    f_n = max(load + c_d * rate, 0.0) if load > 0.0 else 0.0
                add_ball(ws, c, f_n, load, q13, ca, sa, ct, st, r_i, a, x_h <= 0.0, power_split, rolling)
    elif wavy:  # the series loop with the waviness / ball-diameter terms (physics-spec-realism section 2)
        if power_split or rolling:
            series_balls(k, ws, y, ph, c0, FP, nf, cphi, sphi, arow, True, spin, power_split, rolling)
        else:
            series_balls(k, ws, y, ph, c0, FP, nf, cphi, sphi, arow, True, spin, False, False)
    else:  # without options: every flag a literal False (the "split" and rolling sums follow in passes below)
        series_balls(k, ws, y, ph, c0, FP, nf, cphi, sphi, arow, False, False, False, False)

    if power_split and not wavy and not film and not all_cf:
        # per-ball power sums of "split" sharing for a model with per-ball torque terms: a second pass over
        # the balls (the same contact law), kept out of the loop above so that its code, and therefore
        # every number of the other cases, is exactly that of a kernel without this option
        for j in range(cphi.shape[0]):
            cpj = cphi[j]
            spj = sphi[j]
            for c in range(BLOCK):
                ct = ws[ph, c] * cpj - ws[ph + 1, c] * spj
                st = ws[ph + 1, c] * cpj + ws[ph, c] * spj
                load, q13, ca, sa, delta = ball_load_offset(
                    ct,
                    st,
                    ws[acc + A_UX, c],
                    ws[acc + A_UY, c],
                    ws[acc + A_UZ, c],
                    ws[y + 3, c],
                    ws[y + 4, c],
                    ws[WS_P + P_SR0, c],
                    ws[WS_P + P_A0, c],
                    ws[WS_P + P_RI, c],
                    ws[WS_P + P_KB, c],
                    ws[WS_P + P_KB13, c],
                    0.0,
                )
                w4 = load * q13
                w5 = w4 * q13
                ws[acc + A_S4C, c] += w4 * ct
                ws[acc + A_S4S, c] += w4 * st
                ws[acc + A_S5C, c] += w5 * ct
                ws[acc + A_S5S, c] += w5 * st

    if rolling and not wavy and not film and not all_cf:
        # the EHL rolling sums (physics-spec-realism 4.7) of the dry series loop: a second pass over the balls,
        # kept out of that loop so that its code is exactly the one without the option
        rolling_sums_dry(ws, y, ph, cphi, sphi)

    if cf:
        # the ball centrifugal force (physics-spec-realism section 3): its lanes replace the sums above
        if film:  # the per-contact film inside the ball equilibrium (physics-spec-realism 4.3 with 3)
            centrifugal_contacts_film(k, ws, y, ph, c0, FP, nf, cphi, sphi, wavy, power_split, rolling)
        else:
            centrifugal_contacts(k, ws, y, ph, c0, FP, nf, cphi, sphi, wavy, power_split, rolling)
        if rolling:  # their EHL rolling sums (A_SRO is the centrifugal lanes' own)
            for c in range(BLOCK):
                on = ws[WS_P + P_BCF_ON, c] > 0.5
                ws[acc + A_SR, c] = ws[acc + A_SR_CF, c] if on else ws[acc + A_SR, c]
                ws[acc + A_SRC, c] = ws[acc + A_SRC_CF, c] if on else ws[acc + A_SRC, c]
                ws[acc + A_SRS, c] = ws[acc + A_SRS_CF, c] if on else ws[acc + A_SRS, c]
    friction_block(ws, c0, FP, nf, codes)
    z = float(cphi.shape[0])
    # tractions T_j on the rotor oppose the surface velocity Omega z x r_j: force T_j (sin t_j, -cos t_j, 0)
    # at r_j; T_j = scale Q_j (load sharing) or scale (uniform sharing)
    # "split" sharing (physics-spec-realism section 5), only in a block that holds a "split" lane: the
    # load-independent part m_u shared equally by the Z balls (a pure torque), a model's own per-ball terms
    # a4 Q_j^(4/3) + a5 Q_j^(5/3), and the rest by load, added to the contact sums; the lanes of the other
    # modes add an exact 0 there and take their tractions below, where a "split" lane's spin factor is 0.
    if ws[WS_FLAGS + F_SPLIT, 0] > 0.0:
        for c in range(BLOCK):
            a = ws[arow, c]
            torque = ws[acc + A_TORQUE, c]
            loaded = torque != 0.0
            spin_s = 1.0 if ((ws[WS_P + P_OMEGA, c] > 0.0) & (ws[WS_P + P_SHARING, c] > 1.5) & loaded) else 0.0
            rc = ws[WS_P + P_RC, c]
            m_u = ws[WS_P + P_M_IND, c]
            a4 = ws[WS_P + P_SPLIT_A4, c]
            a5 = ws[WS_P + P_SPLIT_A5, c]
            rest = torque - m_u - a4 * ws[acc + A_S4, c] - a5 * ws[acc + A_S5, c]
            if cf:  # the outer-contact correction of the per-ball terms (0 in a lane without the option)
                rest -= ws[acc + A_OWN, c]
            s_l = spin_s * rest / rc / max(ws[acc + A_TOTAL, c], 1e-300)
            s_u = spin_s * m_u / rc / z
            s4 = spin_s * a4 / rc
            s5 = spin_s * a5 / rc
            tx = s_l * ws[acc + A_SQS, c] + s_u * ws[acc + A_SS, c] + s4 * ws[acc + A_S4S, c] + s5 * ws[acc + A_S5S, c]
            ty = s_l * ws[acc + A_SQC, c] + s_u * ws[acc + A_SC, c] + s4 * ws[acc + A_S4C, c] + s5 * ws[acc + A_S5C, c]
            if cf:
                tx += spin_s / rc * ws[acc + A_OWNS, c]
                ty += spin_s / rc * ws[acc + A_OWNC, c]
            ws[acc + A_FX, c] += tx
            ws[acc + A_FY, c] -= ty
            ws[acc + A_MX, c] += a * ty
            ws[acc + A_MY, c] += a * tx
        if rolling:
            # the per-ball EHL rolling terms under "split" (physics-spec-realism 5.2, the terms of 4.7), in a loop
            # of their own, so that the loop above stays the code without the option
            split_rolling_tractions(k, ws)
    # every row is read before the selects and the conditions combine with & (no short circuit): a load
    # inside a branch, or an "and", made LLVM leave this loop scalar (measured with perf: 11-15 % of a
    # friction-free kernel's time, SOLVER_VERSION 1.7.1)
    for c in range(BLOCK):
        a = ws[arow, c]
        sharing = ws[WS_P + P_SHARING, c]
        uniform = sharing > 0.5
        torque = ws[acc + A_TORQUE, c]
        ws[aux + AUX_TORQUE_L + k, c] = torque
        total = ws[acc + A_TOTAL, c]
        share = z if uniform else total
        spin = 1.0 if ((ws[WS_P + P_OMEGA, c] > 0.0) & (sharing < 1.5)) else 0.0
        scale = spin * torque / ws[WS_P + P_RC, c] / max(share, 1e-300)
        s_c = ws[acc + A_SC, c]
        s_qc = ws[acc + A_SQC, c]
        s_s = ws[acc + A_SS, c]
        s_qs = ws[acc + A_SQS, c]
        wc = s_c if uniform else s_qc
        wsn = s_s if uniform else s_qs
        fx = ws[acc + A_FX, c] + scale * wsn
        fy = ws[acc + A_FY, c] - scale * wc
        mx = ws[acc + A_MX, c] + a * scale * wc
        my = ws[acc + A_MY, c] + a * scale * wsn
        cb = ws[WS_P + P_CB, c]
        fdx = -cb * (ws[v, c] + a * ws[v + 4, c] - ws[v + h, c])
        fdy = -cb * (ws[v + 1, c] - a * ws[v + 3, c] - ws[v + h + 1, c])
        ws[acc + A_FX, c] = fx + fdx
        ws[acc + A_FY, c] = fy + fdy
        ws[acc + A_FZ, c] -= cb * (ws[v + 2, c] - ws[v + h + 2, c])
        ws[acc + A_MX, c] = mx - a * fdy
        ws[acc + A_MY, c] = my + a * fdx
        ws[aux + AUX_QMAX_L + k, c] = ws[acc + A_QMAX, c]
        ws[aux + AUX_UNLOADED_L + k, c] = ws[acc + A_UNLOADED, c]


@inline_kernel
def unbalance_block(ws, sh):
    """Add the rotating unbalance force and moments (physics-spec-realism section 1.2) to the rotor sums
    ``A_RFX, A_RFY, A_RMX, A_RMY``; shaft angle cos/sin rows ``ws[sh]``, ``ws[sh + 1]``.

    Static: F_u = U Omega^2 (cos(Omega t + phi_u), sin(Omega t + phi_u)) at z = a_u, moments
    M_x = -a_u F_u,y, M_y = +a_u F_u,x; couple: M_x = -U_c b Omega^2 sin(Omega t + phi_c),
    M_y = +U_c b Omega^2 cos(Omega t + phi_c)."""
    acc = WS_ACC
    for c in range(BLOCK):
        cs = ws[sh, c]
        sn = ws[sh + 1, c]
        cu = ws[WS_P + P_UNB_C, c]
        su = ws[WS_P + P_UNB_S, c]
        f = ws[WS_P + P_UNB_F, c]
        fux = f * (cs * cu - sn * su)
        fuy = f * (sn * cu + cs * su)
        au = ws[WS_P + P_UNB_A, c]
        mc = ws[WS_P + P_UNBC_M, c]
        cc = ws[WS_P + P_UNBC_C, c]
        sc = ws[WS_P + P_UNBC_S, c]
        ws[acc + A_RFX, c] += fux
        ws[acc + A_RFY, c] += fuy
        ws[acc + A_RMX, c] += -au * fuy - mc * (sn * cc + cs * sc)
        ws[acc + A_RMY, c] += au * fux + mc * (cs * cc - sn * sc)


@inline_kernel
def rhs_block(ws, c0, FP, nf, codes, cphi, sphi):
    """dy/dt of the rotor–bearing–housing system for the block of cases starting at ``c0``
    (physics spec section 4): state rows ``ws[WS_TMP:WS_TMP + N_STATE]`` -> derivative rows
    ``ws[WS_K4:WS_K4 + N_STATE]``, aux rows ``ws[WS_AUX2:WS_AUX2 + N_AUX]``, cage phase cos/sin rows
    ``ws[WS_PH]``, ``ws[WS_PH + 1]`` (shaft and spin at + SHAFT_ROWS, + SPIN_ROWS).

    Fixed rows, and a single call site in the whole solver (a loop over the four RK stages in
    :func:`solver.integrate.run_blocks`, which the serial and the parallel integrator and ``rhs_batch`` call):
    inlined at four call sites, the serial and the parallel integrator held eight copies of it, whose cold
    compile ran past 20 CPU minutes and 11 GB with every realism option's loop copies. Not inlined at all it
    compiles in 5.5 CPU minutes, but LLVM then no longer knows the workspace's row stride and that it aliases
    nothing, and the dry contact loop runs scalar (2.7-4 times slower)."""
    y = WS_TMP
    dy = WS_K4
    aux = WS_AUX2
    ph = WS_PH
    v = N_DOF
    acc = WS_ACC
    for i in range(N_DOF):
        for c in range(BLOCK):
            ws[dy + i, c] = ws[y + v + i, c]
    for r in range(A_RFX, A_RMY + 1):
        for c in range(BLOCK):
            ws[acc + r, c] = 0.0
    for k in range(2):
        bearing_block(k, ws, y, aux, ph, c0, FP, nf, codes, cphi, sphi)
        h = 5 + 3 * k
        for c in range(BLOCK):
            fx = ws[acc + A_FX, c]
            fy = ws[acc + A_FY, c]
            fz = ws[acc + A_FZ, c]
            ws[acc + A_RFX, c] += fx
            ws[acc + A_RFY, c] += fy
            ws[acc + A_RFZ, c] += fz
            ws[acc + A_RMX, c] += ws[acc + A_MX, c]
            ws[acc + A_RMY, c] += ws[acc + A_MY, c]
            kh = ws[WS_P + P_KH, c]
            ch = ws[WS_P + P_CH, c]
            mh = ws[WS_P + P_MH, c]
            ws[dy + v + h, c] = (-fx - kh * ws[y + h, c] - ch * ws[y + v + h, c]) / mh
            ws[dy + v + h + 1, c] = (-fy - kh * ws[y + h + 1, c] - ch * ws[y + v + h + 1, c]) / mh
            ws[dy + v + h + 2, c] = (-fz - kh * ws[y + h + 2, c] - ch * ws[y + v + h + 2, c]) / mh
        if ws[WS_FLAGS + F_CENTRIFUGAL, 0] > 0.0:
            # the housing takes the outer contact: the rotor's reaction plus sum Q_o n_o - Q_i n_i
            for c in range(BLOCK):
                mh = ws[WS_P + P_MH, c]
                ws[dy + v + h, c] += ws[acc + A_DHX, c] / mh
                ws[dy + v + h + 1, c] += ws[acc + A_DHY, c] / mh
                ws[dy + v + h + 2, c] += ws[acc + A_DHZ, c] / mh
    if ws[WS_FLAGS + F_UNBALANCE, 0] > 0.0:
        unbalance_block(ws, ph + SHAFT_ROWS)
    if ws[WS_FLAGS + F_CENTRIFUGAL, 0] > 0.0:
        for c in range(BLOCK):
            ws[WS_FLAGS + F_BALL_WARM, c] = 1.0  # the per-ball solutions now hold this evaluation's
    for c in range(BLOCK):
        mr = ws[WS_P + P_MR, c]
        it = ws[WS_P + P_IT, c]
        a_f = ws[WS_P + P_AF, c]
        fx_ext = ws[WS_P + P_FX, c]
        fy_ext = ws[WS_P + P_FY, c]
        gyro = ws[WS_P + P_IZ, c] * ws[WS_P + P_OMEGA, c]
        ws[dy + v, c] = (ws[acc + A_RFX, c] + mr * ws[WS_P + P_GX, c] + fx_ext) / mr
        ws[dy + v + 1, c] = (ws[acc + A_RFY, c] + mr * ws[WS_P + P_GY, c] + fy_ext) / mr
        ws[dy + v + 2, c] = (ws[acc + A_RFZ, c] + mr * ws[WS_P + P_GZ, c] + ws[WS_P + P_FZ, c]) / mr
        ws[dy + v + 3, c] = (ws[acc + A_RMX, c] - gyro * ws[y + v + 4, c] - a_f * fy_ext) / it
        ws[dy + v + 4, c] = (ws[acc + A_RMY, c] + gyro * ws[y + v + 3, c] + a_f * fx_ext) / it
