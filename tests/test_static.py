"""Quasi-static solver (physics spec section 8, items 2)."""

import math

import numpy as np
import pytest

from solver import ParameterError, bearing_constants, replace_path, solve_bearing
from solver.api import build_problem
from solver.integrate import evaluate_rhs
from solver.layout import N_DOF, masses
from solver.params import OperatingPoint, SimulationSettings


@pytest.fixture(scope="module")
def zero_clearance(system):
    return replace_path(system, {"bearing.diametral_clearance": 0.0})


@pytest.mark.parametrize("f_r", [50.0, 500.0, 5000.0])
def test_stribeck_zero_clearance(zero_clearance, f_r):
    """Stribeck (1901): with zero clearance under a pure radial load, Q_max = 4.37 F_r / Z within 2%.
    For Z = 8 with a ball under the load the exact sum gives Z / (1 + 2 cos(45 deg)^2.5) = 4.346."""
    eq = solve_bearing(zero_clearance, radial_load=f_r)
    assert eq.max_ball_load == pytest.approx(4.37 * f_r / 8, rel=0.02)
    assert eq.residual < 1e-9
    assert eq.n_loaded == 3  # balls at 0 and +-45 deg carry it


def test_radial_equilibrium_balances_the_load(system):
    eq = solve_bearing(system, radial_load=300.0)
    psi = eq.ball_angles
    fx = np.sum(eq.ball_loads * np.cos(eq.contact_angles) * np.cos(psi))
    assert fx == pytest.approx(300.0, rel=1e-9)
    # clearance concentrates the load: Q_max above the zero-clearance 4.37 F_r / Z
    assert eq.max_ball_load > 4.37 * 300.0 / 8
    assert eq.displacement[0] > bearing_constants(system.bearing, system.material).radial_gap


def test_pure_axial_load_is_shared_equally(system):
    """Under a pure axial load all balls carry Q = F_a / (Z sin alpha) at the same contact angle,
    which exceeds the free contact angle alpha0 (Harris & Kotzalas, ch. 7)."""
    eq = solve_bearing(system, axial_load=400.0)
    assert np.allclose(eq.ball_loads, eq.ball_loads[0], rtol=1e-9)
    alpha = eq.contact_angles[0]
    assert eq.ball_loads[0] == pytest.approx(400.0 / (8 * math.sin(alpha)), rel=1e-9)
    assert alpha > bearing_constants(system.bearing, system.material).alpha0
    assert eq.residual < 1e-9


def test_axial_load_in_either_direction(system):
    up, down = solve_bearing(system, axial_load=100.0), solve_bearing(system, axial_load=-100.0)
    assert up.displacement[2] == pytest.approx(-down.displacement[2], rel=1e-9)
    assert np.allclose(up.contact_angles, -down.contact_angles)


def test_combined_load_and_moment(system):
    """Radial, axial and moment load at once: the ball forces balance all three (radial along x,
    axial along z, the moment about y from the axial force components at radius R_i), and the ring
    tilts about y only."""
    eq = solve_bearing(system, radial_load=200.0, axial_load=100.0, moment=0.5)
    assert eq.residual < 1e-9
    q, a, psi = eq.ball_loads, eq.contact_angles, eq.ball_angles
    r_i = bearing_constants(system.bearing, system.material).r_inner_centre
    assert np.sum(q * np.cos(a) * np.cos(psi)) == pytest.approx(200.0, rel=1e-9)
    assert np.sum(q * np.cos(a) * np.sin(psi)) == pytest.approx(0.0, abs=1e-9 * 200.0)
    assert np.sum(q * np.sin(a)) == pytest.approx(100.0, rel=1e-9)
    assert r_i * np.sum(q * np.sin(a) * np.cos(psi)) == pytest.approx(-0.5, rel=1e-9)  # the reaction
    assert eq.tilt[1] > 0.0 and abs(eq.tilt[0]) < 1e-12 * eq.tilt[1]


def test_unloaded_bearing_rejected(system):
    with pytest.raises(ParameterError, match="no unique equilibrium"):
        solve_bearing(system)


def test_system_equilibrium_residual(system):
    """The static state the dynamics start from: every generalised force below 1e-9 of the load."""
    settings = SimulationSettings(dt=5e-5, t_end=0.01, t_settle=0.0)
    for friction in ("none", "analytical"):
        p, bc, y0 = build_problem(system, OperatingPoint(), friction, settings)
        dy, _ = evaluate_rhs(0.0, y0, p)
        forces = dy[N_DOF:] * masses(p)
        assert np.abs(forces[:3]).max() < 1e-9 * 50.0 * 3
        assert np.abs(forces[3:5]).max() < 1e-9 * 50.0 * 0.2
        assert np.abs(forces[5:]).max() < 1e-9 * 50.0 * 3


CLEARANCES = [0.0, 1e-6, 5e-6, 5e-5, 2e-4, 1e-3]  # m: zero, the paper's 5 um, up to the validated maximum


@pytest.mark.parametrize("clearance", CLEARANCES)
@pytest.mark.parametrize("moment", [1.0, -0.01, 50.0])
def test_pure_moment_converges_for_any_clearance(system, clearance, moment):
    """Issue 10.8a: a pure tilting moment (``rbs bearing --moment 1`` failed: its start tilt lay inside the
    clearance, where no ball touches). The answer carries the moment and no force: the balls at 0 and 180
    deg pair up on opposite groove sides (Harris & Kotzalas, ch. 7, moment loading)."""
    sys_c = replace_path(system, {"bearing.diametral_clearance": clearance})
    eq = solve_bearing(sys_c, moment=moment)
    assert eq.residual < 1e-9
    assert math.copysign(1.0, eq.tilt[1]) == math.copysign(1.0, moment)
    bc = bearing_constants(sys_c.bearing, sys_c.material)
    # the tilt exceeds the free tilt A0 sin(alpha0) / R_i at which the balls first touch
    assert abs(eq.tilt[1]) > bc.a0 * math.sin(bc.alpha0) / bc.r_inner_centre
    # the balls' moment on the ring, M_y = -r_x f_z = sum Q sin(alpha) R_i cos(psi) (spec section 3, a_k = 0),
    # balances the applied one
    m_y = np.sum(eq.ball_loads * np.sin(eq.contact_angles) * bc.r_inner_centre * np.cos(eq.ball_angles))
    assert m_y == pytest.approx(-moment, rel=1e-8)
    fz = np.sum(eq.ball_loads * np.sin(eq.contact_angles))
    assert abs(fz) < 1e-8 * abs(moment) / bc.r_inner_centre


@pytest.mark.parametrize("clearance", CLEARANCES)
@pytest.mark.parametrize(
    "loads",
    [
        dict(radial_load=50.0, moment=1.0),
        dict(radial_load=1000.0, moment=-5.0),
        dict(axial_load=20.0, moment=0.3),
        dict(radial_load=-300.0, axial_load=300.0, moment=3.0),
        dict(radial_load=100.0),
        dict(axial_load=-50.0),
    ],
)
def test_combined_loads_converge_for_any_clearance(system, clearance, loads):
    """Issue 10.8a: every load combination converges from zero to large clearance (a large clearance let
    the direct start of radial load plus moment fall into a local minimum; continuation in the load
    reaches it)."""
    eq = solve_bearing(replace_path(system, {"bearing.diametral_clearance": clearance}), **loads)
    assert eq.residual < 1e-9
    fx = np.sum(eq.ball_loads * np.cos(eq.contact_angles) * np.cos(eq.ball_angles))
    assert fx == pytest.approx(loads.get("radial_load", 0.0), abs=1e-8 * 1000)
