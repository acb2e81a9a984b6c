"""EHL film functions of solver/ehl.py against the check values of physics-spec-realism section 4.

Source of every number: physics-spec-realism.md sections 4.3, 4.6, 4.7 and 4.9 (paper's oil eta0 =
0.37 Pa s, alpha = 1.5e-8 m^2/N; liu2021 bearing), themselves from Hamrock & Dowson (1977, Part III),
Goksem & Hargreaves (1978) and the squeeze film of Hamrock, Schmid & Jacobson (2004).
"""

import math

import numpy as np
import pytest

from solver import bearing_constants, ehl
from solver.hertz import reduced_modulus


def omega(rpm):
    return 2.0 * math.pi * rpm / 60.0


@pytest.fixture(scope="module")
def setup(system):
    bc = bearing_constants(system.bearing, system.material)
    e_red = reduced_modulus(system.material.youngs_modulus, system.material.poisson_ratio)
    lub = system.lubricant
    return bc, e_red, lub, system.bearing.pitch_diameter


def film_at(setup, rpm, floor=5.0, scale=1.0):
    bc, e_red, lub, d_m = setup
    return ehl.series_film(bc, e_red, omega(rpm), d_m, lub.dynamic_viscosity, lub.pressure_viscosity, floor, scale)


def contact_args(setup, contact, rpm=3000):
    bc, e_red, lub, d_m = setup
    u = ehl.entrainment_speed(omega(rpm), d_m, bc.gamma)
    c = bc.inner if contact == "i" else bc.outer
    return u, lub.dynamic_viscosity, lub.pressure_viscosity, e_red, c


def test_entrainment_speed(setup):
    """Spec section 0: u = Omega d_m (1 - gamma^2)/4 = 4.8326 m/s at 3000 r/min."""
    bc, _, _, d_m = setup
    assert ehl.entrainment_speed(omega(3000), d_m, bc.gamma) == pytest.approx(4.8326, rel=1e-4)


def test_dimensionless_groups_inner_20n(setup):
    """Spec 4.9: inner contact, Q = 20 N: U = 1.3339e-9, G = 3467.6, W = 2.5732e-6."""
    u, eta, alpha, e_red, c = contact_args(setup, "i")
    uu, g, w = ehl.dimensionless_groups(20.0, u, eta, alpha, e_red, c.r_x)
    assert uu == pytest.approx(1.3339e-9, rel=1e-4)
    assert g == pytest.approx(3467.6, rel=1e-4)
    assert w == pytest.approx(2.5732e-6, rel=1e-4)


@pytest.mark.parametrize(
    "contact, load, h_c, h_min",
    [("i", 20.0, 3.145, 2.697), ("i", 50.0, 2.958, 2.523), ("o", 20.0, 3.870, 3.280), ("o", 50.0, 3.640, 3.068)],
)
def test_central_and_minimum_film(setup, contact, load, h_c, h_min):
    """Spec 4.9: h_c and h_min [um] at 3000 r/min, within 1e-3; Lambda = h_min / 0.1 um (27.0, 25.2,
    32.8, 30.7: full film)."""
    u, eta, alpha, e_red, c = contact_args(setup, contact)
    hc = ehl.central_film(load, u, eta, alpha, e_red, c.r_x, c.kappa)
    hm = ehl.minimum_film(load, u, eta, alpha, e_red, c.r_x, c.kappa)
    assert hc * 1e6 == pytest.approx(h_c, rel=1e-3)
    assert hm * 1e6 == pytest.approx(h_min, rel=1e-3)
    lam = ehl.lubricant_parameter(hm, 0.1e-6)
    assert lam == pytest.approx({2.697: 27.0, 2.523: 25.2, 3.280: 32.8, 3.068: 30.7}[h_min], abs=0.05)
    assert lam > 3.0


@pytest.mark.parametrize("rpm, h_c", [(1000, 1.506), (2000, 2.397), (3000, 3.145), (4000, 3.813)])
def test_speed_dependence(setup, rpm, h_c):
    """Spec 4.9: inner h_c at 20 N is 1.506 / 2.397 / 3.145 / 3.813 um at 1000 .. 4000 r/min (h ~ u^0.67),
    and the per-case coefficient gives the same film: h_c(Q) = C_c Q^-0.067."""
    u, eta, alpha, e_red, c = contact_args(setup, "i", rpm)
    assert ehl.central_film(20.0, u, eta, alpha, e_red, c.r_x, c.kappa) * 1e6 == pytest.approx(h_c, rel=1e-3)
    coef = ehl.film_coefficient(c, u, eta, alpha, e_red)
    assert coef * 20.0**-0.067 == pytest.approx(ehl.central_film(20.0, u, eta, alpha, e_red, c.r_x, c.kappa), rel=1e-13)


def test_film_scale_and_zero_speed(setup):
    """phi_film scales the film linearly; at zero speed the coefficient, the floor film, the squeeze and
    rolling coefficients are all 0 (spec 4.8: the law is the dry one)."""
    u, eta, alpha, e_red, c = contact_args(setup, "o")
    assert ehl.film_coefficient(c, u, eta, alpha, e_red, 0.5) == pytest.approx(
        0.5 * ehl.film_coefficient(c, u, eta, alpha, e_red), rel=1e-14
    )
    f0 = film_at(setup, 0.0)
    assert (f0.coef_inner, f0.coef_outer, f0.h_floor, f0.squeeze, f0.rolling_inner) == (0.0, 0.0, 0.0, 0.0, 0.0)


def test_lift_off_gap(setup):
    """Spec 4.3: the combined lift-off gap of a ball at 3000 r/min is h_c,i(5 N) + h_c,o(5 N) = 7.70 um;
    the ball unloads continuously at Delta = -h_f."""
    f = film_at(setup, 3000)
    assert f.h_floor * 1e6 == pytest.approx(7.70, abs=0.005)
    assert f.load(-f.h_floor - 1e-9)[0] == 0.0
    assert 0.0 < f.load(-f.h_floor + 1e-9)[0] < 1e-3


@pytest.mark.parametrize("load, ratio", [(20.0, 0.643), (50.0, 0.779)])
def test_stiffness_ratio(setup, load, ratio):
    """Spec 4.3 / 4.9: series-ball stiffness with film over the dry one at the same load, 0.643 at 20 N
    and 0.779 at 50 N (3000 r/min); from dQ/dDelta of film_load at the approach that carries ``load``."""
    bc = setup[0]
    f = film_at(setup, 3000)
    h_i, h_o = f.films(load)
    x = (load / bc.stiffness) ** (2.0 / 3.0)
    q, dq = f.load(x - h_i - h_o)
    assert q == pytest.approx(load, rel=1e-12)
    assert dq / (1.5 * bc.stiffness * math.sqrt(x)) == pytest.approx(ratio, abs=5e-4)


@pytest.mark.parametrize(
    "approach_um, film_n, dry_n",
    [(-2.5, 102.80, 0.0), (-1.0, 160.75, 0.0), (0.0, 205.17, 0.0), (1.0, 253.84, 13.95), (2.0, 306.47, 39.47)],
)
def test_film_preloaded_series_law(setup, approach_um, film_n, dry_n):
    """Spec 4.9: series contact law at 3000 r/min, Q_f = 5 N: Q at A_j - A0 = -2.5 .. +2 um with the film,
    and dry (h_f = 0: the dry law K_b max(Delta, 0)^1.5)."""
    bc = setup[0]
    f = film_at(setup, 3000)
    assert f.load(approach_um * 1e-6)[0] == pytest.approx(film_n, abs=0.006)
    q_dry, _ = ehl.film_load(approach_um * 1e-6, bc.stiffness, 0.0, f.x_floor)
    assert q_dry == pytest.approx(dry_n, abs=0.006)


@pytest.mark.parametrize("rpm, load", [(1000, 13.07), (2000, 55.02), (3000, 102.80), (4000, 152.46)])
def test_concentric_rings_film_preload(setup, rpm, load):
    """Spec 4.9: rings concentric (A_j - A0 = -P_d/2 for every ball), film on, Q_f = 5 N: every ball
    carries 13.07 / 55.02 / 102.80 / 152.46 N at 1000 .. 4000 r/min."""
    bc = setup[0]
    approach = bc.a0 * math.cos(bc.alpha0) - bc.a0  # ball_load's dist - A0 at zero displacement
    assert approach == pytest.approx(-2.5e-6, rel=1e-9)
    assert film_at(setup, rpm).load(approach)[0] == pytest.approx(load, abs=0.006)


def test_zero_film_is_the_dry_law_exactly(setup):
    """Spec 4.8: with h_f = 0 film_load returns the dry law of solver.geometry.ball_load bit for bit,
    K Delta sqrt(Delta) for Delta > 0 and 0 otherwise, and dQ/dDelta = 1.5 K sqrt(Delta)."""
    bc = setup[0]
    k = bc.stiffness
    x_f = (5.0 / k) ** (2.0 / 3.0)
    for d in np.concatenate([-np.geomspace(1e-9, 1e-4, 7), [0.0], np.geomspace(1e-12, 1e-4, 40)]):
        q, dq = ehl.film_load(float(d), k, 0.0, x_f)
        dd = max(float(d), 0.0)
        assert q == pytest.approx(k * dd * math.sqrt(dd), rel=4e-16, abs=0.0)
        assert dq == pytest.approx(1.5 * k * math.sqrt(dd), rel=1e-15)


def test_zero_film_contact_is_the_dry_contact(setup):
    """Spec 4.8 in the kernels' own contact routine: geometry.ball_load_film with h_f = 0 returns what the dry
    geometry.ball_load_offset returns, for loaded and unloaded balls: the same law, equal to the rounding
    of Delta = dist - A0 + extra, whose association fast-math may choose differently in the two inlined
    copies (dist ~ 4e-4 m against Delta ~ 1e-6 m: up to ~1e-13 relative)."""
    from solver.geometry import ball_load_film, ball_load_offset

    bc = setup[0]
    k = bc.stiffness
    x_f = (5.0 / k) ** (2.0 / 3.0)
    a0 = bc.a0
    for d in np.concatenate([-np.geomspace(1e-9, 1e-4, 5), [0.0], np.geomspace(1e-12, 1e-4, 30)]):
        args = (0.6, 0.8, 1e-6, -2e-6, 3e-6, 1e-5, -2e-5, a0 * 0.99, a0, 0.03, k, k ** (1 / 3), float(d))
        dry = ball_load_offset(*args)
        wet = ball_load_film(*args, 0.0, x_f)
        np.testing.assert_allclose(wet[:5], dry[:5], rtol=1e-12, atol=0.0)
        assert (wet[0] == 0.0) == (dry[0] == 0.0)
        assert wet[5] == 0.0


def reference_root(delta, h_f, x_f):
    """x of the film law by bisection (200 halvings; independent of film_load's Householder steps)."""
    e = ehl.FILM_X_EXPONENT
    if delta + h_f <= x_f:
        return max(delta + h_f, 0.0)
    lo, hi = x_f, delta + h_f
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid - h_f * (mid / x_f) ** -e < delta:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("h_f", [1e-7, 3e-6, 7.7e-6, 2.5e-5, 1e-4])
@pytest.mark.parametrize("q_f", [1.0, 5.0, 10.0])
def test_film_load_step_count(setup, h_f, q_f):
    """FILM_STEPS (4) fixed third-order Householder steps solve the law to 1e-12 relative in Q over Delta
    from the floor to +200 um, for films up to 100 um and floors 1 .. 10 N (the range the count was chosen on)."""
    k = setup[0].stiffness
    x_f = (q_f / k) ** (2.0 / 3.0)
    deltas = np.concatenate([np.linspace(-h_f + x_f, 2e-4, 150), -h_f + x_f * (1.0 + np.geomspace(1e-10, 1e4, 80))])
    worst = 0.0
    for d in deltas:
        x = reference_root(float(d), h_f, x_f)
        q_ref = k * x**1.5
        q, _ = ehl.film_load(float(d), k, h_f, x_f)
        worst = max(worst, abs(q - q_ref) / q_ref)
    assert worst < 1e-12


def test_force_is_the_gradient_of_the_potential(setup):
    """Spec 4.3: the law Q(Delta) derives from a potential, Q = dPi/dDelta (central finite differences of
    the closed-form Pi of ehl.film_potential), and dQ/dDelta of film_load is the derivative of Q; both
    below and above the floor, at 3000 r/min."""
    f = film_at(setup, 3000)
    k, h_f, x_f = f.stiffness, f.h_floor, f.x_floor
    step = 1e-10
    for d in (-7.6e-6, -7.3e-6, -5e-6, -2.5e-6, 0.0, 2e-6, 2e-5):
        q, dq = ehl.film_load(d, k, h_f, x_f)
        fd = (ehl.film_potential(d + step, k, h_f, x_f) - ehl.film_potential(d - step, k, h_f, x_f)) / (2 * step)
        assert fd == pytest.approx(q, rel=1e-5)
        fdq = (ehl.film_load(d + step, k, h_f, x_f)[0] - ehl.film_load(d - step, k, h_f, x_f)[0]) / (2 * step)
        assert fdq == pytest.approx(dq, rel=1e-5)


def test_squeeze_damping(setup):
    """Spec 4.6: at 3000 r/min and 20 N, c_i = 667 N s/m, c_o = 578 N s/m, series 310 N s/m per ball;
    none for an unloaded ball."""
    u, eta, alpha, e_red, ci = contact_args(setup, "i")
    co = setup[0].outer
    h_i = ehl.central_film(20.0, u, eta, alpha, e_red, ci.r_x, ci.kappa)
    d_i = ehl.squeeze_coefficient(ci, eta, ehl.film_coefficient(ci, u, eta, alpha, e_red))
    d_o = ehl.squeeze_coefficient(co, eta, ehl.film_coefficient(co, u, eta, alpha, e_red))
    assert d_i * 20.0**0.067 == pytest.approx(6 * math.pi * eta * ci.r_x**1.5 * ci.r_y**0.5 / h_i, rel=1e-13)
    assert d_i * 20.0**0.067 == pytest.approx(667.0, abs=0.5)
    assert d_o * 20.0**0.067 == pytest.approx(578.0, abs=0.5)
    f = film_at(setup, 3000)
    assert f.damping(20.0) == pytest.approx(310.0, abs=0.5)
    assert f.damping(0.0) == 0.0


@pytest.mark.parametrize("load, f_i, f_o", [(20.0, 0.5575, 0.3751), (50.0, 0.7625, 0.5130)])
def test_rolling_force(setup, load, f_i, f_o):
    """Spec 4.7: Goksem-Hargreaves rolling force at 3000 r/min, F_R,i / F_R,o = 0.5575 / 0.3751 N at
    20 N and 0.7625 / 0.5130 N at 50 N, as C_R Q^e_R with e_R = 0.0126 + 0.9874/3; the direct formula
    with l = 2a gives the same."""
    f = film_at(setup, 3000)
    assert ehl.ROLLING_LOAD_EXPONENT == pytest.approx(0.0126 + 0.9874 / 3, rel=1e-15)
    assert ehl.rolling_force(load, f.rolling_inner) == pytest.approx(f_i, abs=5e-5)
    assert ehl.rolling_force(load, f.rolling_outer) == pytest.approx(f_o, abs=5e-5)
    assert ehl.rolling_force(0.0, f.rolling_inner) == 0.0
    u, eta, alpha, e_red, c = contact_args(setup, "i")
    a, _ = c.semi_axes(load)
    direct = (4.318 / alpha) * (alpha * e_red * eta * u / (e_red * c.r_x)) ** 0.658
    direct *= (load / (e_red * c.r_x * 2 * a)) ** 0.0126 * c.r_x * 2 * a
    assert ehl.rolling_force(load, f.rolling_inner) == pytest.approx(direct, rel=1e-12)
