"""Conservation of energy without damping and rotation (physics spec section 8)."""

import numpy as np

from solver import OperatingPoint, SimulationSettings, replace_path, simulate
from solver.api import build_problem
from solver.layout import N_DOF, P_AF, P_AL, P_AR, P_FX, P_FY, P_FZ, P_GX, P_GY, P_GZ, P_KH, P_MR, masses
from tests.test_kinematics import potential


def total_energy(states, p, bc):
    """Kinetic + Hertz + housing-spring energy minus the work potential of the constant loads [J]."""
    m = masses(p)
    q, v = states[:, :N_DOF], states[:, N_DOF:]
    kinetic = 0.5 * np.sum(m * v**2, axis=1)
    k_h = p[P_KH]
    springs = 0.5 * k_h * np.sum(q[:, 5:] ** 2, axis=1)
    th = 2 * np.pi * np.arange(bc.n_balls) / bc.n_balls
    cos_t, sin_t = np.cos(th), np.sin(th)
    hertz = np.zeros(len(q))
    for k, a in enumerate((p[P_AL], p[P_AR])):
        h = 5 + 3 * k
        for i, row in enumerate(q):
            rel = [row[0] + a * row[4] - row[h], row[1] - a * row[3] - row[h + 1], row[2] - row[h + 2], row[3], row[4]]
            hertz[i] += potential(rel, bc, cos_t, sin_t)
    f = np.array([p[P_FX] + p[P_MR] * p[P_GX], p[P_FY] + p[P_MR] * p[P_GY], p[P_FZ] + p[P_MR] * p[P_GZ]])
    loads = -(q[:, :3] @ f) - p[P_AF] * (p[P_FX] * q[:, 4] - p[P_FY] * q[:, 3])
    return kinetic + springs + hertz + loads, kinetic


def test_energy_is_conserved_without_damping_or_speed(system):
    """Zero speed, zero damping, no friction, started off equilibrium (the paper's 1e-6 m start):
    the total energy drifts by less than 1e-6 of the oscillation's kinetic energy over 0.1 s."""
    undamped = replace_path(system, {"bearing_damping": 0.0, "housing.damping": 0.0})
    settings = SimulationSettings(dt=2e-6, t_end=0.1, t_settle=0.0, initial="paper", store_signals=True)
    op = OperatingPoint(speed_rpm=0.0)
    res = simulate(undamped, op, "none", settings)
    p, bc, _ = build_problem(undamped, op, "none", settings)
    names = [n for n in res.signals if n.endswith("_dot")]
    assert len(names) == N_DOF
    pos = np.column_stack([res.signals[n[:-4]] for n in names])
    vel = np.column_stack([res.signals[n] for n in names])
    states = np.hstack([pos, vel])[::500]
    energy, kinetic = total_energy(states, p, bc)
    scale = kinetic.max()
    assert scale > 0
    assert np.abs(energy - energy[0]).max() / scale < 1e-6


def test_damping_dissipates_energy(system):
    settings = SimulationSettings(dt=2e-6, t_end=0.02, t_settle=0.0, initial="paper", store_signals=True)
    op = OperatingPoint(speed_rpm=0.0)
    res = simulate(system, op, "none", settings)
    p, bc, _ = build_problem(system, op, "none", settings)
    names = [n for n in res.signals if n.endswith("_dot")]
    states = np.hstack(
        [np.column_stack([res.signals[n[:-4]] for n in names]), np.column_stack([res.signals[n] for n in names])]
    )[::200]
    energy, _ = total_energy(states, p, bc)
    assert energy[-1] < energy[0]
    assert np.all(np.diff(energy) <= 1e-12 * np.abs(energy).max())
