"""EHL film in the system (physics-spec-realism.md section 4.3, 4.8, 4.9, section 7): the kernel's film
copy of the contact loop against the numpy reference, the reductions, the static solvers, the potential
property, the parameters and the liu2021_realistic_ehl set. The film functions alone: tests/test_ehl.py."""

import math

import numpy as np
import pytest

from solver import (
    FrictionSpec,
    OperatingPoint,
    ParameterError,
    bearing_constants,
    fast_settings,
    liu2021,
    parameter_set,
    replace_path,
    simulate,
    solve_bearing,
)
from solver.api import build_problem
from solver.ehl import film_potential
from solver.integrate import evaluate_rhs
from solver.layout import (
    P_A0,
    P_AL,
    P_AR,
    P_EHL_CF,
    P_EHL_HF,
    P_EHL_HFI,
    P_EHL_HFO,
    P_EHL_XF,
    P_EHL_XFI,
    P_EHL_XFO,
    P_KB,
    P_OMEGA_C,
    P_RI,
    P_SR0,
)
from solver.parameter_sets import PARAMETER_SETS
from solver.reference import ball_loads_numpy, rhs_numpy
from solver.static import solve_system

PAPER = OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=50)
FILM = {"realism.ehl_film": 1}
WAVY = {"realism.waviness.race_amplitude": 2e-7, "realism.waviness.ball_diameter_max": 2.5e-7}


def film_system(**extra):
    return replace_path(liu2021(), {**FILM, **extra})


def test_film_off_packs_zero_slots_and_on_packs_the_floors():
    """Off (the default): every EHL slot is 0. On at 3000 r/min: the series floor h_f = 7.70 um (spec 4.3),
    x_f = (Q_f/K_b)^(2/3), the per-contact floors sum to the series film, no damping unless switched on."""
    p0, _, _ = build_problem(liu2021(), PAPER, "none", fast_settings())
    assert all(p0[s] == 0.0 for s in (P_EHL_XF, P_EHL_HF, P_EHL_XFI, P_EHL_XFO, P_EHL_HFI, P_EHL_HFO, P_EHL_CF))
    p, bc, _ = build_problem(film_system(), PAPER, "none", fast_settings())
    assert p[P_EHL_HF] * 1e6 == pytest.approx(7.70, abs=0.005)
    assert p[P_EHL_XF] == pytest.approx((5.0 / bc.stiffness) ** (2 / 3), rel=1e-14)
    assert p[P_EHL_HFI] + p[P_EHL_HFO] == pytest.approx(p[P_EHL_HF], rel=1e-14)
    assert p[P_EHL_XFI] == pytest.approx((5.0 / bc.inner.stiffness) ** (2 / 3), rel=1e-14)
    assert p[P_EHL_CF] == 0.0


@pytest.mark.parametrize(
    "extra, friction",
    [({}, "none"), (WAVY, FrictionSpec("analytical", sharing="split")), (WAVY, "skf")],
    ids=["film", "film-waviness-analytical-split", "film-waviness-skf"],
)
def test_kernel_and_reference_agree(extra, friction):
    """The kernel's film loop (5 fixed Newton steps) equals the numpy reference (bisection, written
    independently) at a perturbed start state, also with waviness and the 'split' per-ball sums."""
    p, _, y0 = build_problem(film_system(**extra), PAPER, friction, fast_settings())
    y = y0 + np.random.default_rng(7).normal(0, 1e-9, y0.size)
    for t in (0.0, 3.1e-3):
        dy, aux = evaluate_rhs(t, y, p)
        ref, info = rhs_numpy(t, y, p)
        np.testing.assert_allclose(dy, ref, rtol=1e-8, atol=1e-8 * np.abs(ref).max())
        assert aux[2] == pytest.approx(info[0][1], rel=1e-10)  # max ball load, left bearing


def test_zero_speed_film_is_the_dry_model():
    """Spec 4.8: with the film on at zero speed (u = 0, h = 0) the law is the existing one: the same start
    state and the same right-hand side as with the film off."""
    op = OperatingPoint(speed_rpm=0.0, force_x=50, force_y=50, force_z=50)
    p0, _, y0 = build_problem(liu2021(), op, "palmgren", fast_settings())
    p1, _, y1 = build_problem(film_system(), op, "palmgren", fast_settings())
    assert p1[P_EHL_HF] == 0.0 and p1[P_EHL_XF] > 0.0
    np.testing.assert_allclose(y1, y0, rtol=1e-12, atol=1e-18)
    y = y0 + np.random.default_rng(3).normal(0, 1e-9, y0.size)
    np.testing.assert_allclose(evaluate_rhs(0.0, y, p1)[0], evaluate_rhs(0.0, y, p0)[0], rtol=1e-13, atol=1e-9)


def test_paper_case_static_ball_loads():
    """Spec 4.9: paper's case at 3000 r/min with only the film on: static ball loads 101-135 N, all balls
    loaded (the start state, from the kernel's right-hand side, and the scipy system solver agree)."""
    p, bc, y0 = build_problem(film_system(), PAPER, "none", fast_settings())
    eq = solve_system(p, bc)
    np.testing.assert_allclose(eq.q, y0[:11], rtol=1e-6, atol=1e-12)
    assert eq.ball_loads.min() == pytest.approx(101.0, abs=0.5)
    assert eq.ball_loads.max() == pytest.approx(135.0, abs=0.5)
    assert (eq.ball_loads > 0).all()
    dry = solve_system(*build_problem(liu2021(), PAPER, "none", fast_settings())[:2])
    assert dry.ball_loads.max() < 60.0  # the film preload: without it the loads are 20-55 N


def test_single_bearing_axial_load_with_film():
    """solve_bearing at a speed uses the same contact routine: pure axial 70 N at 3000 r/min, every ball
    equally loaded with Z Q sin(alpha) = F_a, Q the film law (the reference's bisection) at the ring's
    approach; at zero speed the dry answer."""
    s = film_system()
    eq = solve_bearing(s, axial_load=70.0, speed_rpm=3000.0)
    q = eq.ball_loads
    np.testing.assert_allclose(q, q.mean(), rtol=1e-9)
    assert (q * np.sin(eq.contact_angles)).sum() == pytest.approx(70.0, rel=1e-9)
    bc = bearing_constants(s.bearing, s.material)
    p, _, _ = build_problem(s, PAPER, "none", fast_settings())
    approach = math.hypot(bc.a0 * math.cos(bc.alpha0), eq.displacement[2]) - bc.a0
    assert q[0] == pytest.approx(ball_loads_numpy(np.array([approach]), p)[0], rel=1e-10)
    assert q[0] > 100.0  # film preload (dry: 65.7 N, spec 3.6)
    dry = solve_bearing(liu2021(), axial_load=70.0)
    np.testing.assert_allclose(solve_bearing(s, axial_load=70.0).ball_loads, dry.ball_loads, rtol=1e-12)
    assert dry.ball_loads[0] == pytest.approx(65.739, rel=1e-3)


def test_force_is_the_gradient_of_the_film_potential():
    """Spec 4.3: with the film the bearing forces on the rotor derive from Pi = sum over the balls of both
    bearings of the contact potential (closed form, solver.ehl.film_potential), also with waviness absent:
    central finite differences of Pi against the kernel's forces (housings fixed, velocities 0)."""
    p, _, y0 = build_problem(film_system(), PAPER, "none", fast_settings())
    y = y0.copy()
    y[5:] = 0.0
    t = 1.7e-3
    dy, _ = evaluate_rhs(t, y, p)
    mass = np.array([3.5, 3.5, 3.5, 0.5177, 0.5177])
    a_f = 0.174 - 0.0875
    ext = np.array([50.0 + 3.5 * 9.81, 50.0, 70.0, -a_f * 50.0, a_f * 50.0])
    force = dy[11:16] * mass - ext

    def potential(x):
        th = 2 * np.pi * np.arange(8) / 8 + p[P_OMEGA_C] * t
        c, s = np.cos(th), np.sin(th)
        total = 0.0
        for a in (p[P_AL], p[P_AR]):
            ux, uy, uz = x[0] + a * x[4], x[1] - a * x[3], x[2]
            s_r = p[P_SR0] + ux * c + uy * s
            s_a = uz + p[P_RI] * (x[3] * s - x[4] * c)
            for d in np.hypot(s_r, s_a) - p[P_A0]:
                total += film_potential(float(d), p[P_KB], p[P_EHL_HF], p[P_EHL_XF])
        return total

    grad = np.empty(5)
    for i in range(5):
        h = 1e-10 if i < 3 else 1e-9
        e = np.zeros(5)
        e[i] = h
        grad[i] = (potential(y[:5] + e) - potential(y[:5] - e)) / (2 * h)
    np.testing.assert_allclose(force, -grad, rtol=1e-5, atol=1e-5 * np.abs(grad).max())


@pytest.mark.parametrize(
    "path, value", [("realism.film_floor", 0.0), ("realism.film_scale", -0.1), ("realism.roughness", 0.0)]
)
def test_film_parameters_are_validated_naming_the_field(path, value):
    with pytest.raises(ParameterError, match=path.replace(".", r"\.")):
        replace_path(liu2021(), {path: value})
    with pytest.raises(ParameterError, match="realism.ehl_film"):
        replace_path(liu2021(), {"realism.ehl_film": 2})


def test_liu2021_realistic_ehl_values():
    """Spec section 7: liu2021_realistic plus the Hamrock-Dowson film, Q_f = 5 N, phi_film = 1, film damping
    off; selectable by name."""
    s = parameter_set("liu2021_realistic_ehl")
    assert "liu2021_realistic_ehl" in PARAMETER_SETS
    r = s.realism
    assert (r.ehl_film, r.film_floor, r.film_scale, r.film_damping) == (1, 5.0, 1.0, 0)
    assert s.lubricant == liu2021().lubricant
    # spec 7: the ball centrifugal force is on in both sets (the per-contact film inside the ball equilibrium)
    assert r.ball_centrifugal == 1
    assert replace_path(s, {"realism.ehl_film": 0, "realism.ball_centrifugal": 1}) == parameter_set("liu2021_realistic")


@pytest.mark.slow
def test_paper_case_film_only_vibration_level():
    """Spec 4.9: paper's case, 3000 r/min, only the film on, friction none: the varying-compliance theta_x
    RMS is about 1.6e-10 rad/s^2 (dry: 7.7e-7). Numbers this small are set by the start state's residual
    and round-off; asserted to within a factor of 3, and far below the dry value."""
    settings = fast_settings()
    film = simulate(film_system(), PAPER, "none", settings).scalars["rms_theta_x_ddot"]
    dry = simulate(liu2021(), PAPER, "none", settings).scalars["rms_theta_x_ddot"]
    assert 1.6e-10 / 3 < film < 1.6e-10 * 3
    assert film < dry / 100


DAMPED = {"realism.film_damping": 1}


def test_film_damping_kernel_and_reference_agree():
    """Spec 4.6: squeeze damping on the rate of each ball's approach (ring motion, orbit, waviness); the
    kernel's analytic rate against the reference's central difference in time, at random velocities."""
    p, _, y0 = build_problem(film_system(**WAVY, **DAMPED), PAPER, "none", fast_settings())
    assert p[P_EHL_CF] > 0.0
    rng = np.random.default_rng(11)
    y = y0 + np.r_[rng.normal(0, 1e-9, 11), rng.normal(0, 1e-4, 11)]
    for t in (0.0, 2.9e-3):
        dy, _ = evaluate_rhs(t, y, p)
        ref, _ = rhs_numpy(t, y, p)
        np.testing.assert_allclose(dy, ref, rtol=1e-7, atol=1e-7 * np.abs(ref).max())
    p_off, _, _ = build_problem(film_system(**WAVY), PAPER, "none", fast_settings())
    assert np.abs(evaluate_rhs(0.0, y, p)[0] - evaluate_rhs(0.0, y, p_off)[0]).max() > 1e-6  # it acts


def test_film_damping_at_zero_speed_adds_nothing():
    """Spec 4.8: no film at zero speed, so no squeeze damping: the dry right-hand side (at any velocity)."""
    op = OperatingPoint(speed_rpm=0.0, force_x=50, force_y=50, force_z=50)
    p0, _, y0 = build_problem(liu2021(), op, "none", fast_settings())
    p1, _, _ = build_problem(film_system(**DAMPED), op, "none", fast_settings())
    assert p1[P_EHL_CF] == 0.0
    y = y0 + np.r_[np.zeros(11), np.random.default_rng(2).normal(0, 1e-3, 11)]
    np.testing.assert_allclose(evaluate_rhs(0.0, y, p1)[0], evaluate_rhs(0.0, y, p0)[0], rtol=1e-13, atol=1e-9)


@pytest.mark.parametrize("v_x", [1e-4, -0.5, 0.5])
def test_film_damping_coefficient_in_the_kernel(v_x):
    """Rings concentric (every ball at A_j - A0 = -P_d/2, Q = 102.80 N at 3000 r/min, spec 4.9), rotor
    moving radially at v_x: ball j's approach rate is v_x cos(theta_j), its normal force max(Q + c v_x
    cos(theta_j), 0) with c = D Q^0.067 of solver.ehl (spec 4.6; never pulling); the rotor's x force
    against the undamped film's."""
    from solver.batch import prepare
    from solver.ehl import series_film
    from solver.hertz import reduced_modulus

    s = film_system(**DAMPED, gravity_x=0.0, axial_preload=0.0)
    op = OperatingPoint(speed_rpm=3000, force_x=0, force_y=0, force_z=0)
    p = prepare(s, op, "none", fast_settings()).p
    p_off = prepare(replace_path(s, {"realism.film_damping": 0}), op, "none", fast_settings()).p
    y = np.zeros(22)
    y[11] = v_x
    bc = bearing_constants(s.bearing, s.material)
    e_red = reduced_modulus(s.material.youngs_modulus, s.material.poisson_ratio)
    film = series_film(bc, e_red, op.omega, s.bearing.pitch_diameter, 0.37, 1.5e-8, 5.0)
    q = film.load(bc.a0 * math.cos(bc.alpha0) - bc.a0)[0]
    assert q == pytest.approx(102.80, abs=0.006)
    c = film.damping(q)
    th = 2 * np.pi * np.arange(8) / 8
    f_n = np.maximum(q + c * v_x * np.cos(th), 0.0)
    expected = -2 * (f_n * np.cos(th)).sum()  # both bearings, on the rotor
    undamped = -2 * (q * np.cos(th)).sum()
    got = (evaluate_rhs(0.0, y, p)[0][11] - evaluate_rhs(0.0, y, p_off)[0][11]) * s.rotor.mass
    assert got == pytest.approx(expected - undamped, rel=1e-9, abs=1e-12)
    if abs(v_x) < 1e-3:
        assert got == pytest.approx(-8 * c * v_x, rel=1e-9)  # (Z/2) c per bearing


def test_rolling_resistance_moment_of_the_paper_case():
    """Spec 4.7: M_RH = sum_j (F_R,ij + F_R,oj) d_m/2 with F_R,c = C_R,c Q_j^e_R over the loaded balls, at the
    paper's case's static ball loads (ideal model, 3000 r/min): 0.2955 N m (left), 0.2937 N m (right). The
    per-case constants an analytical friction model needs are C_R,i, C_R,o (solver.ehl.series_film) and
    e_R = solver.ehl.ROLLING_LOAD_EXPONENT."""
    from solver.ehl import ROLLING_LOAD_EXPONENT, series_film
    from solver.hertz import reduced_modulus

    s = liu2021()
    p, bc, _ = build_problem(s, PAPER, "none", fast_settings())
    loads = solve_system(p, bc).ball_loads
    e_red = reduced_modulus(s.material.youngs_modulus, s.material.poisson_ratio)
    film = series_film(bc, e_red, PAPER.omega, s.bearing.pitch_diameter, 0.37, 1.5e-8, 5.0)
    for q, m_rh in zip(loads, (0.2955, 0.2937)):
        sr = (q[q > 0] ** ROLLING_LOAD_EXPONENT).sum()
        moment = (film.rolling_inner + film.rolling_outer) * sr * s.bearing.pitch_diameter / 2
        assert moment == pytest.approx(m_rh, abs=5e-5)
