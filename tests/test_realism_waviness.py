"""Race waviness and ball-diameter variation (physics-spec-realism.md section 2).

First validation: the Wardle (1988) / Yhland (1992) frequency table of section 2.3 (which orders excite
which lines, radial/tilting or axial), then the amplitudes, linearity and potential property of 2.6.
Set-up of 2.6: gravity off, F = (0, 0, 50) N plus the 20 N preload (all balls equally loaded), 3000 r/min,
friction 'none', waviness on the left bearing only, A = 0.1 um, phase 0, steady state.
"""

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
    replace_path,
    simulate,
)
from solver.api import build_problem
from solver.integrate import evaluate_rhs
from solver.layout import P_A0, P_AL, P_AR, P_KB, P_OMEGA, P_OMEGA_C, P_RI, P_SR0, P_WAV_OFF
from solver.params import Waviness
from solver.reference import rhs_numpy
from solver.signals import line_at
from solver.waviness import profile, recipe_draws

OP = OperatingPoint(speed_rpm=3000, force_x=0, force_y=0, force_z=50)
SETTINGS = fast_settings(store_signals=True, t_settle=0.3, t_end=1.3)
A = 1e-7


def system(**waviness):
    return replace_path(liu2021(), {"gravity_x": 0.0, **{f"realism.waviness.{k}": v for k, v in waviness.items()}})


def kinematics():
    bc = bearing_constants(liu2021().bearing, liu2021().material)
    f = bc.characteristic_frequencies(3000)
    return f["f_shaft"], f["f_cage"], bc.n_balls


def wardle_lines(source: str, p: int) -> tuple[set, set]:
    """Section 2.3: (radial/tilting lines, axial lines) [Hz] of waviness order p for equally loaded balls,
    k = 1, 2 (the table's first two harmonics of Z)."""
    f_s, f_c, z = kinematics()
    radial, axial = set(), set()
    for k in (1, 2):
        if source == "outer":
            if p in (k * z - 1, k * z + 1):
                radial.add(round(k * z * f_c, 2))
            if p == k * z:
                axial.add(round(k * z * f_c, 2))
        else:
            if p == k * z - 1:
                radial.add(round(k * z * (f_s - f_c) - f_s, 2))
            if p == k * z + 1:
                radial.add(round(k * z * (f_s - f_c) + f_s, 2))
            if p == k * z:
                axial.add(round(k * z * (f_s - f_c), 2))
    return radial, axial


def test_wardle_yhland_table_numbers():
    """Section 2.3's table for the 6308 at 3000 r/min, from the kinematics."""
    assert wardle_lines("outer", 7) == ({153.79}, set()) == wardle_lines("outer", 9)
    assert wardle_lines("outer", 8) == (set(), {153.79})
    assert wardle_lines("outer", 15) == ({307.58}, set())
    assert wardle_lines("inner", 7) == ({196.21}, set())
    assert wardle_lines("inner", 9) == ({296.21}, set())
    assert wardle_lines("inner", 8) == (set(), {246.21})
    assert wardle_lines("inner", 15) == ({442.42}, set())
    assert wardle_lines("inner", 17) == ({542.42}, set())
    assert wardle_lines("inner", 3) == (set(), set())


def test_recipe_first_draw():
    """Section 2.2: with seed 2024 the first draw, phi^i_2 of bearing L, is 4.246373532935511."""
    phases, dd = recipe_draws(2024, list(range(2, 11)), 8, 0.25e-6)
    assert phases[(0, 0)][0] == 4.246373532935511
    assert dd.shape == (2, 8) and np.abs(dd).max() <= 0.25e-6


def test_explicit_lists_are_validated_naming_the_field():
    with pytest.raises(ParameterError, match=r"realism.waviness.left_outer = '9:1e-7'.*order:amplitude:phase"):
        Waviness(left_outer="9:1e-7")
    with pytest.raises(ParameterError, match=r"realism.waviness.right_ball_diameters.*out of range"):
        Waviness(right_ball_diameters="1:1.0")


def _run(**waviness):
    r = simulate(system(**waviness), OP, "none", SETTINGS)
    return r, r.signals


def _line(signals, name, f):
    return line_at(signals[name], SETTINGS.dt, signals["time"][0], f)[0]


def _axial_line(signals, f):
    """z_r acceleration line at f from the stored velocity (z'' is not an output channel): 2 pi f |z'|."""
    return 2 * math.pi * f * line_at(signals["z_r_dot"], SETTINGS.dt, signals["time"][0], f)[0]


def test_ideal_bearing_is_silent():
    """Section 2.6: without waviness every channel's RMS is at round-off level (below 1e-9)."""
    r = simulate(system(), OP, "none", fast_settings()).scalars
    assert max(v for k, v in r.items() if k.startswith("rms_")) < 1e-9


@pytest.mark.parametrize(
    "field, p, f, thx, xr, tol",
    [
        ("left_outer", 9, 153.792, 2.820, 0.0784, 0.05),
        ("left_inner", 7, 196.208, 0.9623, 0.07303, 0.02),
        ("left_inner", 9, 296.208, 0.4254, 0.2466, 0.02),
    ],
)
def test_radial_lines_frequency_and_amplitude(field, p, f, thx, xr, tol):
    """Sections 2.3 and 2.6: the order's radial/tilting line is the dominant one (within one bin), with the
    spec's theta_x and x_r amplitudes (2%; 5% for the near-resonant outer p = 9)."""
    r, sig = _run(**{field: f"{p}:{A}:0"})
    radial, _ = wardle_lines(field.split("_")[1], p)
    assert abs(r.scalars["peak_freq_theta_x_ddot"] - radial.pop()) <= 1.0
    assert _line(sig, "theta_x_ddot", f) == pytest.approx(thx, rel=tol)
    assert _line(sig, "rotor_x_ddot", f) == pytest.approx(xr, rel=tol)


@pytest.mark.parametrize("field, p, f, zr", [("left_outer", 8, 153.792, 0.2615), ("left_inner", 8, 246.208, 0.4911)])
def test_axial_orders_excite_only_the_axial_line(field, p, f, zr):
    """Sections 2.3 and 2.6: orders kZ give an axial line (z_r amplitude within 2%) and no tilting."""
    r, sig = _run(**{field: f"{p}:{A}:0"})
    assert _axial_line(sig, f) == pytest.approx(zr, rel=0.02)
    assert r.scalars["rms_theta_x_ddot"] < 1e-6 * zr


def test_one_larger_ball_excites_the_cage_frequency():
    """Section 2.6: one ball larger by 0.5 um: theta_x 8.93e-3 rad/s^2 and x_r 1.09e-3 m/s^2 at f_c =
    19.22 Hz (3%)."""
    _, f_c, _ = kinematics()
    _, sig = _run(left_ball_diameters="1:5e-7")
    assert _line(sig, "theta_x_ddot", f_c) == pytest.approx(8.93e-3, rel=0.03)
    assert _line(sig, "rotor_x_ddot", f_c) == pytest.approx(1.09e-3, rel=0.03)


def test_doubling_the_amplitude_doubles_the_line():
    """Section 2.6: doubling A (inner p = 7) doubles the 196.21 Hz line within 1e-3."""
    _, one = _run(left_inner=f"7:{A}:0")
    _, two = _run(left_inner=f"7:{A}:0", amplitude_scale=2.0)
    assert _line(two, "theta_x_ddot", 196.208) == pytest.approx(2 * _line(one, "theta_x_ddot", 196.208), rel=1e-3)


WAVY = dict(race_amplitude=2e-7, ball_diameter_max=2.5e-7, left_inner="7:1e-7:0.3", right_outer="9:5e-8:1.0")


@pytest.mark.parametrize("friction", ["none", FrictionSpec("analytical", sharing="split")])
def test_kernel_profile_and_reference_agree(friction):
    """The kernel's rhs with waviness (powers of e^{ix}) equals the numpy reference (cosines), also with
    the analytical model's 'split' per-ball sums (accumulated in the waviness loop)."""
    p, _, y0 = build_problem(system(**WAVY), OP, friction, fast_settings())
    assert p[P_WAV_OFF] >= 0
    y = y0 + np.random.default_rng(5).normal(0, 1e-9, y0.size)
    for t in (0.0, 4.7e-3):
        dy, _ = evaluate_rhs(t, y, p)
        ref, _ = rhs_numpy(t, y, p)
        np.testing.assert_allclose(dy, ref, rtol=1e-8, atol=1e-8 * np.abs(ref).max())


def _potential(p, x, t, wav):
    """Pi = sum over both bearings and balls of (2/5) K_b max(delta_j, 0)^2.5, delta with the waviness
    profile of solver.waviness.profile (written with cosines), rotor displacement x (5,), housings fixed."""
    z = 8
    th = 2 * np.pi * np.arange(z) / z + p[P_OMEGA_C] * t
    c, s = np.cos(th), np.sin(th)
    total = 0.0
    for k, a in enumerate((p[P_AL], p[P_AR])):
        ux, uy, uz = x[0] + a * x[4], x[1] - a * x[3], x[2]
        s_r = p[P_SR0] + ux * c + uy * s
        s_a = uz + p[P_RI] * (x[3] * s - x[4] * c)
        delta = np.hypot(s_r, s_a) - p[P_A0] + profile(wav, z, k, th, p[P_OMEGA] * t)
        total += np.sum(0.4 * p[P_KB] * np.clip(delta, 0, None) ** 2.5)
    return total


def test_force_is_the_gradient_of_the_contact_potential():
    """Section 2.2: with waviness the bearing forces on the rotor still derive from the (time-dependent)
    potential sum (2/5) K_b delta^2.5 (central finite differences, 1e-6 relative)."""
    sysw = system(**WAVY)
    p, _, y0 = build_problem(sysw, OP, "none", fast_settings())
    t = 2.3e-3
    y = y0.copy()
    y[5:11] = 0.0
    y[11:] = 0.0
    dy, _ = evaluate_rhs(t, y, p)
    mass = np.array([3.5, 3.5, 3.5, 0.5177, 0.5177])
    ext = np.array([0.0, 0.0, 70.0, 0.0, 0.0])
    force = dy[11:16] * mass - ext
    x = y[:5]
    grad = np.empty(5)
    for i in range(5):
        h = 1e-10 if i < 3 else 1e-9
        e = np.zeros(5)
        e[i] = h
        wav = sysw.realism.waviness
        grad[i] = (_potential(p, x + e, t, wav) - _potential(p, x - e, t, wav)) / (2 * h)
    np.testing.assert_allclose(force, -grad, rtol=1e-6, atol=1e-6 * np.abs(grad).max())


def _rk4_steps(f, y, dt, n, stage_times=(0.0, 0.5, 0.5, 1.0)):
    """n classical RK4 steps of dy/dt = f(t, y) from t = 0; ``stage_times`` the stages' times in steps."""
    for i in range(n):
        t = i * dt
        k1 = f(t + stage_times[0] * dt, y)
        k2 = f(t + stage_times[1] * dt, y + 0.5 * dt * k1)
        k3 = f(t + stage_times[2] * dt, y + 0.5 * dt * k2)
        k4 = f(t + stage_times[3] * dt, y + dt * k3)
        y = y + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return y


def test_integrator_evaluates_the_waviness_at_each_stage_time():
    """The kernel computes the race waviness terms only at new times (dynamics.F_WAV_FRESH: stages 2 and 3
    share t + dt/2, a step's stage 1 is the previous step's stage 4) and reuses them otherwise. 40 of its
    steps equal 40 steps of a Python RK4 on evaluate_rhs, which evaluates everything afresh at each stage's
    time, to the phase rotation's rounding (measured 2.3e-13 of the motion). The comparison resolves stage
    times: an RK4 with every stage at the step's start time is 3e-2 off, and half of that (1.5e-2 without the
    race waviness) is the waviness terms' time dependence, which a stale cache would get wrong."""
    from solver.batch import integrate_batch, pack_batch, prepare, start_states
    from solver.params import SimulationSettings

    sys_ = replace_path(
        liu2021(), {"realism.waviness.race_amplitude": 0.2e-6, "realism.waviness.ball_diameter_max": 0.25e-6}
    )
    dt, n = 2.5e-5, 40
    settings = SimulationSettings(dt=dt, t_end=n * dt, t_settle=0.0)
    case = prepare(sys_, OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=20), "skf", settings)
    batch = pack_batch([case])
    y0, errors = start_states(batch, [case], settings)
    assert errors[0] is None
    kernel = integrate_batch(batch, y0, settings).y_end[:, 0]

    def f(t, y):
        return evaluate_rhs(t, y, case.p)[0]

    fresh = _rk4_steps(f, y0[:, 0], dt, n)
    stale = _rk4_steps(f, y0[:, 0], dt, n, stage_times=(0.0, 0.0, 0.0, 0.0))
    scale = np.abs(fresh - y0[:, 0]).max()  # the motion over the 40 steps
    err = np.abs(kernel - fresh).max() / scale
    assert err < 1e-9
    assert np.abs(stale - fresh).max() / scale > 1e3 * max(err, 1e-12)
