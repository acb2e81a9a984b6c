"""Step-size convergence, the fast preset's convergence study, the scipy cross-check and the
compilation cache (physics spec sections 8 and 9)."""

import subprocess
import sys

import numpy as np
import pytest

from solver import (
    CHANNELS,
    OperatingPoint,
    SimulationSettings,
    available_models,
    bearing_constants,
    fast_settings,
    simulate,
)
from solver.parameter_sets import FAST_SETTLE
from solver.reference import simulate_reference

PAPER_CASE = OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=50)
PRELOAD_ONLY = OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=0)


def rms_all(result):
    return np.array([result.scalars[f"rms_{ch}"] for ch in CHANNELS])


@pytest.mark.parametrize("op, friction", [(PAPER_CASE, "palmgren"), (PRELOAD_ONLY, "analytical")])
def test_halving_dt_changes_rms_by_less_than_one_percent(system, op, friction):
    """Physics spec section 8: halving dt from the paper's 1e-5 s changes every RMS by less than 1%
    (section 9 expects ~1e-6 relative)."""
    coarse = simulate(system, op, friction, SimulationSettings(dt=1e-5, t_end=0.3, t_settle=0.1))
    fine = simulate(system, op, friction, SimulationSettings(dt=5e-6, t_end=0.3, t_settle=0.1))
    np.testing.assert_allclose(rms_all(coarse), rms_all(fine), rtol=1e-2)


@pytest.mark.parametrize("op, friction", [(PAPER_CASE, "analytical"), (PRELOAD_ONLY, "skf")])
def test_fast_kernel_agrees_with_solve_ivp_reference(system, op, friction):
    """Physics spec section 8: the numba RK4 kernel agrees with an independent numpy implementation of
    the same equations integrated by scipy's RK45 (rtol 1e-7) within 0.5% in every RMS."""
    settings = SimulationSettings(dt=1e-5, t_end=0.05, t_settle=0.02)
    fast = simulate(system, op, friction, settings)
    ref = simulate_reference(system, op, friction, settings, rtol=1e-7)
    np.testing.assert_allclose(rms_all(fast), rms_all(ref), rtol=5e-3)
    assert fast.scalars["friction_torque_mean_left"] == pytest.approx(ref.scalars["friction_torque_mean_left"],
                                                                      rel=1e-6)


@pytest.mark.parametrize("op, friction", [
    *((PAPER_CASE, m) for m in available_models()),
    (OperatingPoint(speed_rpm=1000, force_z=0.0), "none"), (OperatingPoint(speed_rpm=4000, force_z=-20.0), "skf"),
])
def test_fast_preset_convergence_study(system, op, friction):
    """The fast preset (dt = FAST_DT, t_settle = FAST_SETTLE) reproduces every RMS within 1e-4 of the
    fine-step answer (dt = 1e-5 s) after a long settling time. The fine window starts a whole number
    of ball-pass periods later, so both windows see the same phase of the periodic steady response."""
    period = 1.0 / bearing_constants(system.bearing, system.material).characteristic_frequencies(
        op.speed_rpm)["f_bpfo"]
    t_long = round((FAST_SETTLE + round(0.5 / period) * period) / 1e-5) * 1e-5
    fine = simulate(system, op, friction, SimulationSettings(dt=1e-5, t_settle=t_long, t_end=t_long + 1.0))
    fast = simulate(system, op, friction, fast_settings())
    np.testing.assert_allclose(rms_all(fast), rms_all(fine), rtol=1e-4)
    assert fast.scalars["peak_freq_theta_x_ddot"] == fine.scalars["peak_freq_theta_x_ddot"]
    assert len(fast.frequencies) == len(fine.frequencies)


def test_compiled_kernels_are_cached_on_disk(system):
    """numba cache=True: a fresh process loads the compiled integrator instead of compiling it."""
    code = ("from solver import *; from solver.integrate import rk4_batch; "
            "simulate(liu2021(), OperatingPoint(), 'skf', SimulationSettings(dt=5e-5, t_end=0.01, t_settle=0.0)); "
            "print(sum(rk4_batch.stats.cache_hits.values()), sum(rk4_batch.stats.cache_misses.values()))")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)   # fills the cache if empty
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout.split()
    hits, misses = int(out[0]), int(out[1])
    assert hits >= 1 and misses == 0
