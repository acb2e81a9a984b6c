"""The 11-DOF equations of motion (physics spec section 4) as a pure numba function.

``rhs(t, y, p, dy, aux, cos_t, sin_t, q, q13, cos_a, sin_a)``: state ``y`` (22,) -> derivative
``dy`` (22,), with the layout of :mod:`solver.layout`. ``aux`` (N_AUX,) receives per-bearing
friction torque, maximum ball load and number of unloaded balls; the six (Z,) arrays are scratch
space (separate arrays rather than slices of one, so no reference counting in the hot loop).
No allocation.
"""

from __future__ import annotations

import math

from .jit import inline_kernel

from .friction.dispatch import friction_torque
from .friction.none import CODE as NO_FRICTION
from .geometry import ball_contacts
from .layout import (AUX_QMAX_L, AUX_TORQUE_L, AUX_UNLOADED_L, N_DOF, P_A0, P_AF, P_AL, P_AR, P_BALL_OFF,
                     P_CB, P_CH, P_FRIC_CODE, P_FRIC_OFF, P_FX, P_FY, P_FZ, P_GX, P_GY, P_GZ, P_IT, P_IZ,
                     P_KB, P_KB13, P_KH, P_MH, P_MR, P_OMEGA, P_OMEGA_C, P_RC, P_RI, P_SHARING, P_SR0,
                     P_THETA0, P_Z)


@inline_kernel
def bearing_force(k, axial_pos, y, p, cos_t, sin_t, q, q13, cos_a, sin_a, aux):
    """Total force of bearing ``k`` (0 left, 1 right) on the rotor: contact, friction traction and
    damping, as (F_x, F_y, F_z, M_x, M_y). Writes friction torque and load statistics into ``aux``."""
    h = 5 + 3 * k
    v = N_DOF
    ux = y[0] + axial_pos * y[4] - y[h]
    uy = y[1] - axial_pos * y[3] - y[h + 1]
    uz = y[2] - y[h + 2]
    fx, fy, fz, mx, my, total, q_max, unloaded, sqc, sqs = ball_contacts(
        ux, uy, uz, y[3], y[4], axial_pos, cos_t, sin_t, p[P_KB], p[P_KB13], p[P_SR0], p[P_A0], p[P_RI],
        q, q13, cos_a, sin_a)

    torque = 0.0
    code = int(p[P_FRIC_CODE])
    if code != NO_FRICTION and total > 0.0:
        f_r = math.sqrt(fx * fx + fy * fy)
        torque = friction_torque(code, p, int(p[P_FRIC_OFF]), f_r, abs(fz), q, q13)
        if p[P_OMEGA] > 0.0 and torque != 0.0:
            # traction T_j on the rotor opposes the surface velocity Omega z x r_j:
            # force T_j (sin t_j, -cos t_j, 0) at r_j; T_j = scale * Q_j (load) or scale (uniform)
            if p[P_SHARING] > 0.5:
                scale = torque / p[P_RC] / cos_t.shape[0]
                wc = 0.0
                ws = 0.0
                for j in range(cos_t.shape[0]):
                    wc += cos_t[j]
                    ws += sin_t[j]
            else:
                scale = torque / p[P_RC] / total
                wc = sqc
                ws = sqs
            fx += scale * ws
            fy -= scale * wc
            mx += axial_pos * scale * wc
            my += axial_pos * scale * ws
    aux[AUX_TORQUE_L + k] = torque
    aux[AUX_QMAX_L + k] = q_max
    aux[AUX_UNLOADED_L + k] = unloaded

    cb = p[P_CB]
    dux = y[v] + axial_pos * y[v + 4] - y[v + h]
    duy = y[v + 1] - axial_pos * y[v + 3] - y[v + h + 1]
    duz = y[v + 2] - y[v + h + 2]
    fdx = -cb * dux
    fdy = -cb * duy
    fx += fdx
    fy += fdy
    fz -= cb * duz
    mx -= axial_pos * fdy
    my += axial_pos * fdx
    return fx, fy, fz, mx, my


@inline_kernel
def rhs(t, y, p, dy, aux, cos_t, sin_t, q, q13, cos_a, sin_a):
    """dy/dt of the rotor–bearing–housing system at time ``t`` [s] (physics spec section 4)."""
    z = int(p[P_Z])
    off = int(p[P_BALL_OFF])
    phase = p[P_THETA0] + p[P_OMEGA_C] * t
    c0 = math.cos(phase)
    s0 = math.sin(phase)
    for j in range(z):
        cp = p[off + j]
        sp = p[off + z + j]
        cos_t[j] = c0 * cp - s0 * sp
        sin_t[j] = s0 * cp + c0 * sp

    v = N_DOF
    for i in range(N_DOF):
        dy[i] = y[v + i]

    mr = p[P_MR]
    it = p[P_IT]
    mh = p[P_MH]
    kh = p[P_KH]
    ch = p[P_CH]
    omega = p[P_OMEGA]
    a_f = p[P_AF]
    fx_ext = p[P_FX]
    fy_ext = p[P_FY]
    sfx = 0.0
    sfy = 0.0
    sfz = 0.0
    smx = 0.0
    smy = 0.0
    for k in range(2):
        axial_pos = p[P_AL] if k == 0 else p[P_AR]
        fx, fy, fz, mx, my = bearing_force(k, axial_pos, y, p, cos_t, sin_t, q, q13, cos_a, sin_a, aux)
        sfx += fx
        sfy += fy
        sfz += fz
        smx += mx
        smy += my
        h = 5 + 3 * k
        dy[v + h] = (-fx - kh * y[h] - ch * y[v + h]) / mh
        dy[v + h + 1] = (-fy - kh * y[h + 1] - ch * y[v + h + 1]) / mh
        dy[v + h + 2] = (-fz - kh * y[h + 2] - ch * y[v + h + 2]) / mh

    gyro = p[P_IZ] * omega
    dy[v] = (sfx + mr * p[P_GX] + fx_ext) / mr
    dy[v + 1] = (sfy + mr * p[P_GY] + fy_ext) / mr
    dy[v + 2] = (sfz + mr * p[P_GZ] + p[P_FZ]) / mr
    dy[v + 3] = (smx - gyro * y[v + 4] - a_f * fy_ext) / it
    dy[v + 4] = (smy + gyro * y[v + 3] + a_f * fx_ext) / it
