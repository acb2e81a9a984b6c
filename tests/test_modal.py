"""The rotor's tilting mode lies near 150 Hz (issue 9.4; physics spec section 8, "with this
parameter set the rotor's tilting mode lies near 150 Hz"; physics-spec-realism section 1: a
linearised 11-DOF model of the paper's case, F = (50, 50, 50) N, has its lowest natural frequency,
tilting, at 154.3 Hz).

The system is linearised about its quasi-static state by central finite differences of the kernel's
own right-hand side (``solver.integrate.evaluate_rhs``), at zero speed (time-invariant, no
gyroscopic or friction terms) with the ball positions of t = 0. The tilting modes are the complex
eigenvalue pairs whose eigenvectors carry most of their kinetic energy in theta_x, theta_y.

Closed-form estimate (rigid rotor on two elastic supports, pitch mode uncoupled from translation,
Den Hartog, Mechanical Vibrations, section 2.3; here the bounce mode is near 540 Hz, far above):

    w^2 = (k_L l1^2 + k_R l2^2) / I_t,   1 / k = 1 / k_b + 1 / (k_h - m_h w^2)

with k_b the bearing's radial stiffness, dF/du of the contact kernel at the static displacement
(finite differences of ``solver.geometry.ball_contacts``), in series with the housing's support
spring, whose mass m_h lowers its dynamic stiffness at w (solved by fixed-point iteration); l1, l2
the bearing spans from the centre of mass, I_t the transverse inertia. With the static housing
stiffness alone (m_h = 0) the estimate is 8% high.
"""

import math

import numpy as np
import pytest

from solver import OperatingPoint, SimulationSettings, liu2021
from solver.api import build_problem
from solver.geometry import ball_contacts
from solver.integrate import evaluate_rhs
from solver.layout import (
    N_DOF,
    N_STATE,
    P_A0,
    P_AL,
    P_AR,
    P_BALL_OFF,
    P_IT,
    P_KB,
    P_KB13,
    P_KH,
    P_MH,
    P_RI,
    P_SR0,
    P_Z,
    masses,
)

PAPER_TILT_HZ = 154.3  # physics-spec-realism section 1, linearised model of the paper's case
THETA = slice(3, 5)  # theta_x, theta_y among the DOFs


def linearise(p, y0, rel_step=1e-4):
    """Jacobian (22, 22) of the kernel's rhs at (0, y0) by central differences."""
    scale = np.r_[np.full(N_DOF, 1e-6), np.full(N_DOF, 1e-3)]
    scale[THETA] = 1e-6 / p[P_RI]
    jac = np.empty((N_STATE, N_STATE))
    for i in range(N_STATE):
        h = rel_step * scale[i]
        yp, ym = y0.copy(), y0.copy()
        yp[i] += h
        ym[i] -= h
        jac[:, i] = (evaluate_rhs(0.0, yp, p)[0] - evaluate_rhs(0.0, ym, p)[0]) / (2.0 * h)
    return jac


def tilting_modes(p, y0):
    """Undamped natural frequencies [Hz] of the modes with > 80% of their kinetic energy in tilt."""
    lam, vec = np.linalg.eig(linearise(p, y0))
    m = masses(p)
    out = []
    for k in np.flatnonzero(lam.imag > 0):
        energy = m * np.abs(vec[N_DOF:, k]) ** 2
        if energy[THETA].sum() > 0.8 * energy.sum():
            out.append(abs(lam[k]) / (2.0 * math.pi))
    return sorted(out)


def bearing_stiffness(p, y0, k, direction):
    """Radial stiffness -dF/du [N/m] of bearing ``k`` along x (0) or y (1) at the state y0."""
    z, off = int(p[P_Z]), int(p[P_BALL_OFF])
    cos_t, sin_t = p[off : off + z].copy(), p[off + z : off + 2 * z].copy()
    a, h = (p[P_AL], p[P_AR])[k], 5 + 3 * k
    u = np.array([y0[0] + a * y0[4] - y0[h], y0[1] - a * y0[3] - y0[h + 1], y0[2] - y0[h + 2], y0[3], y0[4]])

    def force(du):
        v = u.copy()
        v[direction] += du
        scratch = [np.empty(z) for _ in range(4)]
        return ball_contacts(*v, 0.0, cos_t, sin_t, p[P_KB], p[P_KB13], p[P_SR0], p[P_A0], p[P_RI], *scratch)[direction]

    d = 1e-10
    return -(force(d) - force(-d)) / (2.0 * d)


def closed_form_tilt_hz(p, y0, direction, housing_mass=True):
    """The rigid-rotor pitch estimate of the module docstring [Hz], tilting in the plane of ``direction``."""
    kb = [bearing_stiffness(p, y0, k, direction) for k in (0, 1)]
    mh = p[P_MH] if housing_mass else 0.0
    w = 2.0 * math.pi * 150.0
    for _ in range(100):
        series = [1.0 / (1.0 / kb_k + 1.0 / (p[P_KH] - mh * w * w)) for kb_k in kb]
        w = math.sqrt((series[0] * p[P_AL] ** 2 + series[1] * p[P_AR] ** 2) / p[P_IT])
    return w / (2.0 * math.pi)


@pytest.fixture(scope="module")
def paper_case():
    op = OperatingPoint(speed_rpm=0.0, force_x=50.0, force_y=50.0, force_z=50.0)
    p, _, y0 = build_problem(liu2021(), op, "none", SimulationSettings())
    return p, y0


def test_tilting_modes_lie_near_150_hz(paper_case):
    modes = tilting_modes(*paper_case)
    assert len(modes) == 2  # about x and about y
    assert modes == pytest.approx([PAPER_TILT_HZ] * 2, abs=1.5)  # the spec's 154.3 Hz within 1%


def test_tilting_mode_matches_the_rigid_rotor_estimate(paper_case):
    p, y0 = paper_case
    modes = tilting_modes(p, y0)
    estimates = sorted(closed_form_tilt_hz(p, y0, d) for d in (0, 1))
    assert modes == pytest.approx(estimates, rel=0.03)  # coupling and bearing tilt stiffness: ~1.5%
    static = closed_form_tilt_hz(p, y0, 0, housing_mass=False)
    assert static > 1.05 * modes[0]  # the housing's mass matters at this frequency
