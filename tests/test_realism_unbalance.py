"""Rotor unbalance and the 1x line (physics-spec-realism.md section 1 and its outputs).

Check values are the addendum's section 1.6 (ISO 21940-11:2016 for the grade -> unbalance relation).
"""

import dataclasses
import math

import numpy as np
import pytest

from solver import CHANNELS, OperatingPoint, ParameterError, fast_settings, liu2021, replace_path, simulate
from solver.api import build_problem
from solver.integrate import evaluate_rhs
from solver.layout import P_UNB_F, P_UNBC_M
from solver.params import Unbalance
from solver.reference import rhs_numpy
from solver.signals import line_at

PAPER_CASE = OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=50)


def with_unbalance(**kw):
    return replace_path(liu2021(), {f"realism.unbalance.{k}": v for k, v in kw.items()})


def problem(system, op=PAPER_CASE, friction="none"):
    return build_problem(system, op, friction, fast_settings())


@pytest.mark.parametrize(
    "grade, rpm, force",
    [
        (2.5, 3000, 2.7489),
        (0.4, 3000, 0.4398),
        (1.0, 3000, 1.0996),
        (6.3, 3000, 6.9272),
        (2.5, 1000, 0.9163),
        (2.5, 2000, 1.8326),
        (2.5, 4000, 3.6652),
    ],
)
def test_grade_gives_the_spec_force_amplitude(grade, rpm, force):
    """Spec 1.6: U = m_r G / Omega, force U Omega^2 (m_r = 3.5 kg); within 1e-4."""
    p, _, _ = problem(with_unbalance(grade=grade), OperatingPoint(speed_rpm=rpm))
    assert p[P_UNB_F] == pytest.approx(force, rel=1e-4)


def test_grade_2p5_unbalance_and_eccentricity():
    """Spec 1.6: G2.5 at 3000 r/min: e = 7.958 um, U = 2.7852e-5 kg m."""
    u = Unbalance(grade=2.5).static_unbalance(3.5, 2 * math.pi * 50)
    assert u == pytest.approx(2.7852e-5, rel=1e-4)
    assert u / 3.5 == pytest.approx(7.958e-6, rel=1e-4)


def test_couple_unbalance_moment_amplitude():
    """Spec 1.6: U_c b = 1e-6 kg m^2 at 3000 r/min gives a moment amplitude of 0.09870 N m."""
    p, _, _ = problem(with_unbalance(couple=1e-6))
    assert p[P_UNBC_M] == pytest.approx(0.09870, rel=1e-4)


def test_static_and_grade_together_are_refused():
    with pytest.raises(ParameterError, match=r"realism.unbalance.static = 1e-05 kg m and realism.unbalance.grade"):
        Unbalance(static=1e-5, grade=2.5)


def test_unbalance_fields_are_sweepable_by_dotted_name():
    from solver import field_info, flatten

    flat = flatten(liu2021())
    for name in ("static", "grade", "plane", "phase", "couple", "couple_phase"):
        assert f"realism.unbalance.{name}" in flat
    assert field_info(liu2021(), "realism.unbalance.grade")["unit"] == "mm/s"
    with pytest.raises(ParameterError, match="realism.unbalance.grade = -1"):
        with_unbalance(grade=-1.0)


@pytest.mark.parametrize("t", [0.0, 1.234e-3, 0.0171])
def test_kernel_rhs_adds_exactly_the_rotating_force_and_moments(t):
    """Kernel minus the balanced kernel = U Omega^2 e^{i(Omega t + phi)} at a_u plus the couple, and the
    numpy reference (an independent statement of the same equations) agrees."""
    a_u, phi, uc, phic = 0.05, 0.7, 3e-7, -1.1
    sys_u = with_unbalance(grade=2.5, plane=a_u, phase=phi, couple=uc, couple_phase=phic)
    p, _, y0 = problem(sys_u)
    p0, _, _ = problem(liu2021())
    rng = np.random.default_rng(1)
    y = y0 + rng.normal(0, 1e-8, y0.size)
    dy, _ = evaluate_rhs(t, y, p)
    dy0, _ = evaluate_rhs(t, y, p0)
    om = 2 * math.pi * 50
    f = 3.5 * 2.5e-3 * om
    fx, fy = f * math.cos(om * t + phi), f * math.sin(om * t + phi)
    mx = -a_u * fy - uc * om**2 * math.sin(om * t + phic)
    my = a_u * fx + uc * om**2 * math.cos(om * t + phic)
    m_r, i_t = 3.5, 0.5177
    np.testing.assert_allclose(
        dy[11:16] - dy0[11:16], [fx / m_r, fy / m_r, 0.0, mx / i_t, my / i_t], rtol=1e-6, atol=1e-9
    )
    ref, _ = rhs_numpy(t, y, p)
    np.testing.assert_allclose(dy, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())


def test_start_state_ignores_the_rotating_force():
    """Spec 1.3: the quasi-static start state is computed without the rotating unbalance force."""
    _, _, y_u = problem(with_unbalance(grade=6.3))
    _, _, y_0 = problem(liu2021())
    np.testing.assert_array_equal(y_u, y_0)


def test_line_at_recovers_an_off_bin_sine():
    """The Hann-weighted DFT at exactly f has no scalloping loss: a sine at 16.67 Hz (off the 1 Hz bins)
    of amplitude 2 and phase 0.3 comes back within 1e-3."""
    dt, n = 1e-4, 10000
    t0 = 0.1
    t = t0 + dt * np.arange(n)
    f = 1000 / 60
    x = 2.0 * np.cos(2 * np.pi * f * t + 0.3) + 0.5 * np.cos(2 * np.pi * 153.8 * t) + 7.0
    amp, ph = line_at(x, dt, t0, f)
    assert amp == pytest.approx(2.0, rel=1e-3)
    assert ph == pytest.approx(0.3, abs=1e-3)


@pytest.fixture(scope="module")
def g25():
    """The spec 1.6 response case: paper's case, friction none, G2.5 at a_u = 0, phase 0, steady state."""
    settings = dataclasses.replace(fast_settings(), t_end=1.1)
    return {
        "on": simulate(with_unbalance(grade=2.5), PAPER_CASE, "none", settings).scalars,
        "double": simulate(with_unbalance(grade=5.0), PAPER_CASE, "none", settings).scalars,
    }


@pytest.mark.parametrize(
    "channel, expected",
    [
        ("theta_x_ddot", 8.880e-3),
        ("theta_y_ddot", 8.883e-3),
        ("rotor_x_ddot", 5.988e-3),
        ("rotor_y_ddot", 5.985e-3),
        ("housing_left_x_ddot", 5.388e-3),
    ],
)
def test_g25_one_x_amplitudes(g25, channel, expected):
    """Spec 1.6: the 1x amplitudes of the paper's case under G2.5 (within 2%)."""
    assert g25["on"][f"line1x_amp_{channel}"] == pytest.approx(expected, rel=0.02)


def test_g25_rms_and_linearity(g25):
    """Spec 1.6: theta_x RMS 6.28e-3 rad/s^2 (2%); doubling U doubles every 1x line within 1e-3."""
    assert g25["on"]["rms_theta_x_ddot"] == pytest.approx(6.28e-3, rel=0.02)
    for ch in CHANNELS:
        assert g25["double"][f"line1x_amp_{ch}"] == pytest.approx(2 * g25["on"][f"line1x_amp_{ch}"], rel=1e-3)


def test_g25_one_x_line_is_the_peak_within_one_bin(g25):
    """Spec 1.6: every lateral channel has its line at f_s = 50 Hz (here the dominant one)."""
    for ch in CHANNELS:
        assert abs(g25["on"][f"peak_freq_{ch}"] - 50.0) <= 1.0


def test_unbalance_in_the_load_plane():
    """Spec 1.6: with a_u = a_F = 0.0865 m the theta_x 1x amplitude is 3.895e-2 rad/s^2 (2%)."""
    settings = dataclasses.replace(fast_settings(), t_end=1.1)
    r = simulate(with_unbalance(grade=2.5, plane=0.0865), PAPER_CASE, "none", settings).scalars
    assert r["line1x_amp_theta_x_ddot"] == pytest.approx(3.895e-2, rel=0.02)


@pytest.mark.parametrize("rpm, expected", [(1000, 2.967e-4), (2000, 2.464e-3), (4000, 2.323e-2)])
def test_one_x_amplitude_over_speed(rpm, expected):
    """Spec 1.6: theta_x 1x amplitude at 1000 / 2000 / 4000 r/min under G2.5 (within 3%)."""
    op = dataclasses.replace(PAPER_CASE, speed_rpm=rpm)
    r = simulate(with_unbalance(grade=2.5), op, "none", fast_settings()).scalars
    assert r["line1x_amp_theta_x_ddot"] == pytest.approx(expected, rel=0.03)
