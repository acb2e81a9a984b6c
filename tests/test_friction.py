"""Friction models against hand computations of their formulas (physics spec section 6), at two
operating points each, and the registry."""

import math

import numpy as np
import pytest

from solver import FrictionSpec, ParameterError, available_models, bearing_friction_torque, get_model, replace_path
from solver.errors import UnknownNameError
from solver.friction import AnalyticalCoefficients, SKFCoefficients


def test_registry_holds_the_paper_models_in_code_order():
    names = available_models()
    assert {"none", "palmgren", "skf", "analytical"} <= set(names)
    assert [get_model(n).code for n in names] == sorted(get_model(n).code for n in names)
    assert get_model(names[0]).code == 0 == get_model("none").code


def test_unknown_model_lists_known():
    known = ", ".join(available_models())
    with pytest.raises(UnknownNameError, match=f"unknown friction model 'coulomb'; known: {known}$"):
        get_model("coulomb")
    with pytest.raises(UnknownNameError, match="known: none"):
        FrictionSpec("coulomb")


def test_wrong_coefficients_type_is_rejected():
    with pytest.raises(ParameterError, match="must be PalmgrenCoefficients"):
        FrictionSpec("palmgren", coefficients=SKFCoefficients())


def test_none_is_zero(system):
    assert bearing_friction_torque("none", system, 3000, 50, 35).total == 0.0


def test_palmgren_load_independent_term_at_3000_rpm(system):
    """Physics spec section 6 check: M0 ~ 454 N mm at 3000 r/min for the liu2021 bearing."""
    t = bearing_friction_torque("palmgren", system, 3000, 50, 35)
    assert t.components["load_independent"] * 1e3 == pytest.approx(454, abs=1)


@pytest.mark.parametrize("n, f_r, f_a", [(3000.0, 50.0, 35.0), (4.0, 200.0, 0.0)])
def test_palmgren_hand_computation(system, n, f_r, f_a):
    """Harris & Kotzalas' Palmgren formula worked by hand in N mm, r/min, mm^2/s, mm. The second point
    has nu n = 1542 < 2000 (low-speed branch of M0) and no axial load (P1 = F_r)."""
    nu = 0.37 / 960 * 1e6  # mm^2/s
    dm = 65.0  # mm
    m0 = 1e-7 * 1.5 * (nu * n) ** (2 / 3) * dm**3 if nu * n >= 2000 else 160e-7 * 1.5 * dm**3
    p_s = max(0.6 * f_r + 0.5 * f_a, f_r)
    f1 = 0.0005 * (p_s / 24000.0) ** 0.55
    alpha0 = math.acos(1 - 5e-3 / (2 * (7.665 + 8.01 - 15.081)))
    p1 = max(0.9 * f_a / math.tan(alpha0) - 0.1 * f_r, f_r) if f_a > 0 else f_r
    expected = (m0 + f1 * p1 * dm) * 1e-3  # N m
    assert bearing_friction_torque("palmgren", system, n, f_r, f_a).total == pytest.approx(expected, rel=1e-12)


def test_palmgren_refuses_zero_contact_angle(system):
    with pytest.raises(ParameterError, match="alpha0 > 0"):
        bearing_friction_torque("palmgren", replace_path(system, {"bearing.diametral_clearance": 0.0}), 3000, 50, 5)


@pytest.mark.parametrize("n, f_r, f_a", [(3000.0, 50.0, 35.0), (1000.0, 120.0, 0.0)])
def test_skf_hand_computation(system, n, f_r, f_a):
    """SKF catalogue four-component model, series 63 constants, N mm / r/min / mm^2/s / mm, loads in N."""
    nu, dm, d, dd, c0 = 0.37 / 960 * 1e6, 65.0, 40.0, 90.0, 24000.0
    r1, r2, s1, s2 = 3.7e-7, 1.7, 2.84e-3, 92.8
    if f_a > 0:
        a_f = math.radians(24.6 * (f_a / c0) ** 0.24)
        g_rr = r1 * dm**1.96 * (f_r + r2 * f_a / math.sin(a_f)) ** 0.54
        g_sl = s1 * dm**-0.145 * (f_r**5 + s2 * dm**1.5 * f_a**4 / math.sin(a_f)) ** (1 / 3)
    else:
        g_rr = r1 * dm**1.96 * f_r**0.54
        g_sl = s1 * dm**-0.26 * f_r ** (5 / 3)
    phi_ish = 1 / (1 + 1.84e-9 * (n * dm) ** 1.28 * nu**0.64)
    phi_rs = 1 / math.exp(3e-8 * nu * n * (d + dd) * math.sqrt(3.1 / (2 * (dd - d))))
    m_rr = g_rr * (nu * n) ** 0.6
    m_sl = g_sl * 0.02
    m_drag = 0.4 * 5e-5 * (3.1 * (d + dd) / (dd - d) * 1e-12) * dm**5 * n**2
    t = bearing_friction_torque("skf", system, n, f_r, f_a)
    assert t.components["rolling"] == pytest.approx(phi_ish * phi_rs * m_rr * 1e-3, rel=1e-12)
    assert t.components["sliding"] == pytest.approx(m_sl * 1e-3, rel=1e-12)
    assert t.components["drag"] == pytest.approx(m_drag * 1e-3, rel=1e-12)
    assert t.components["seal"] == 0.0
    assert t.total == pytest.approx((phi_ish * phi_rs * m_rr + m_sl + m_drag) * 1e-3, rel=1e-12)


def test_skf_blend_mu(system):
    """SKF's mixed-film blend: mu = phi_bl mu_bl + (1 - phi_bl) mu_EHL, phi_bl = exp(-2.6e-8 (n nu)^1.4 d_m),
    in the sliding torque G_sl mu with G_sl = S1 d_m^-0.26 F_r^(5/3) at F_a = 0 (worked by hand)."""
    nu, n, dm, f_r = 0.37 / 960 * 1e6, 10.0, 65.0, 80.0
    spec = FrictionSpec("skf", SKFCoefficients(mu_mode="blend"))
    phi_bl = math.exp(-2.6e-8 * (n * nu) ** 1.4 * dm)
    mu = phi_bl * 0.15 + (1 - phi_bl) * 0.05
    g_sl = 2.84e-3 * dm**-0.26 * f_r ** (5 / 3)
    got = bearing_friction_torque(spec, system, n, f_r, 0.0).components["sliding"]
    assert got == pytest.approx(g_sl * mu * 1e-3, rel=1e-12)


@pytest.mark.parametrize("n", [3000.0, 1500.0])
def test_analytical_hand_computation(system, n):
    """Analytical model (physics spec section 6) with its own Hertz semi-axes, given ball loads."""
    from solver import bearing_constants

    bc = bearing_constants(system.bearing, system.material)
    q = np.array([60.0, 30.0, 5.0, 0.0, 0.0, 0.0, 5.0, 30.0])
    d_b, dm, rho = 15.081e-3, 65e-3, 960.0
    r = d_b / 2
    m_e = m_s = f_c = 0.0
    for qj in q:
        a_i, b_i = bc.inner.semi_axes(qj)
        a_o, b_o = bc.outer.semi_axes(qj)
        f_h = 2 * 0.01 * qj * b_i / (3 * math.pi * r) + 2 * 0.01 * qj * b_o / (3 * math.pi * r)
        fs_i, fs_o = 0.08 * 0.05 * qj * (a_i / r) ** 2, 0.08 * 0.05 * qj * (a_o / r) ** 2
        m_e += f_h * dm / 2
        m_s += fs_i * (dm - d_b) / 2 + fs_o * (dm + d_b) / 2
        f_c += f_h + fs_i + fs_o
    omega = 2 * math.pi * n / 60
    omega_c = omega / 2 * (1 - bc.gamma)
    f_d = math.pi / 32 * 3.0 * 0.1 * rho * d_b**2 * (dm * omega_c) ** 2
    m_d = 8 * f_d * dm / 2
    f_c += 8 * f_d
    omega_b = dm / (2 * d_b) * omega * (1 - bc.gamma**2)
    m_c = omega_b * d_b * 0.1 * f_c / (2 * omega)
    t = bearing_friction_torque("analytical", system, n, 100.0, 0.0, ball_loads=q)
    assert t.components == pytest.approx({"hysteresis": m_e, "slip": m_s, "cage": m_c, "drag": m_d}, rel=1e-10)
    assert t.total == pytest.approx(m_e + m_s + m_c + m_d, rel=1e-10)


def test_analytical_drag_with_full_oil_is_about_one_newton_metre(system):
    """Physics spec section 6: X = 1 gives about 1 N m at 3000 r/min."""
    spec = FrictionSpec("analytical", AnalyticalCoefficients(oil_fraction=1.0))
    assert bearing_friction_torque(spec, system, 3000, 0.0, 0.0).components["drag"] == pytest.approx(1.0, rel=0.1)


def test_analytical_without_ball_loads_uses_static_solver(system):
    """Without ball loads the analytical model takes them from the bearing's quasi-static equilibrium
    under the given loads: its hysteresis torque is then 2 a_h (b*_i + b*_o) / (3 pi R) (d_m / 2)
    sum Q_j^(4/3) (paper Eq. 10, b = b* Q^(1/3)) with loads that balance F_r = 100 N."""
    from solver import bearing_constants, solve_bearing

    bc = bearing_constants(system.bearing, system.material)
    eq = solve_bearing(system, radial_load=100.0)
    q = eq.ball_loads
    assert np.sum(q * np.cos(eq.contact_angles) * np.cos(eq.ball_angles)) == pytest.approx(100.0, rel=1e-9)
    r_ball, dm = 15.081e-3 / 2, 65e-3
    _, b_i = bc.inner.semi_axes(1.0)
    _, b_o = bc.outer.semi_axes(1.0)
    expected = 2 * 0.01 * (b_i + b_o) / (3 * math.pi * r_ball) * dm / 2 * np.sum(q ** (4 / 3))
    t = bearing_friction_torque("analytical", system, 3000, 100.0, 0.0)
    assert t.components["hysteresis"] == pytest.approx(expected, rel=1e-9) and expected > 0


def test_negative_loads_rejected(system):
    with pytest.raises(ParameterError, match="must all be >= 0"):
        bearing_friction_torque("skf", system, 3000, -5.0, 0.0)
