"""Order of the integrator: the kernel's RK4 converges as dt^4 (issue 9.4).

Configuration with a known solution: the liu2021 system with a 1 mm diametral clearance (no ball in
contact at micrometre displacements), no bearing damping, no gravity, loads or preload, at rest.
Each housing is then an uncoupled linear damped oscillator m_h x'' + c_h x' + k_h x = 0, started by
the paper's initial condition (x0 = 1e-6 m, zero velocity), whose solution is

    x(t) = x0 exp(-zeta w t) (cos(w_d t) + zeta w / w_d sin(w_d t)),
    w = sqrt(k_h / m_h), zeta = c_h / (2 sqrt(k_h m_h)), w_d = w sqrt(1 - zeta^2)

(e.g. Rao, Mechanical Vibrations, section 2.6). The classical RK4 scheme has global error O(dt^4)
(Hairer, Norsett & Wanner, Solving ODEs I, section II.1), so halving dt divides the error by 16.
"""

import math

import numpy as np
import pytest

from solver import OperatingPoint, SimulationSettings, liu2021, replace_path, simulate

FREE = {"bearing.diametral_clearance": 1e-3, "bearing_damping": 0.0, "gravity_x": 0.0, "axial_preload": 0.0}
STEPS = (4e-5, 2e-5, 1e-5)  # w dt = 0.11, 0.053, 0.027: well inside RK4's asymptotic range
T_END = 4e-3  # 1.7 periods of the 425 Hz housing mode


def housing_errors(dt):
    system = replace_path(liu2021(), FREE)
    kh, ch, mh = system.housing.stiffness, system.housing.damping, system.housing.mass
    w, zeta = math.sqrt(kh / mh), ch / (2.0 * math.sqrt(kh * mh))
    wd = w * math.sqrt(1.0 - zeta**2)
    settings = SimulationSettings(dt=dt, t_end=T_END, t_settle=0.0, initial="paper", store_signals=True, f_max=0.5 / dt)
    r = simulate(system, OperatingPoint(speed_rpm=0.0, force_x=0.0, force_y=0.0, force_z=0.0), "none", settings)
    x0, t = settings.initial_displacement, r.signals["time"]
    exact = x0 * np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))
    assert r.scalars["max_ball_load_left"] == 0.0 == r.scalars["max_ball_load_right"]  # no contact
    np.testing.assert_array_equal(r.signals["x_r"], x0)  # free rotor at rest
    return max(np.abs(r.signals[n] - exact).max() for n in ("x_hL", "y_hL", "z_hL", "x_hR", "y_hR", "z_hR"))


def test_rk4_global_error_falls_as_dt_to_the_fourth():
    errors = [housing_errors(dt) for dt in STEPS]
    slopes = np.diff(np.log(errors)) / np.diff(np.log(STEPS))
    assert slopes == pytest.approx([4.0, 4.0], abs=0.1)
    assert errors[-1] < 1e-14  # 1e-8 of the 1e-6 m amplitude at dt = 1e-5 s
