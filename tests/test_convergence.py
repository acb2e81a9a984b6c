"""Step-size convergence, the fast preset's convergence study, the scipy cross-check and the
compilation cache (physics spec sections 8 and 9)."""

import subprocess
import sys
from dataclasses import replace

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
from solver.parameter_sets import FAST_DT, FAST_SETTLE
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
    assert fast.scalars["friction_torque_mean_left"] == pytest.approx(
        ref.scalars["friction_torque_mean_left"], rel=1e-6
    )


@pytest.mark.parametrize(
    "op, friction",
    [
        *((PAPER_CASE, m) for m in available_models()),
        (OperatingPoint(speed_rpm=1000, force_z=0.0), "none"),
        (OperatingPoint(speed_rpm=4000, force_z=-20.0), "skf"),
        (OperatingPoint(speed_rpm=1000), "skf"),
    ],
)
def test_fast_preset_convergence_study(system, op, friction):
    """The fast preset (dt = FAST_DT, t_settle = FAST_SETTLE) reproduces every RMS within 1e-4 of the
    fine-step answer (dt = 1e-5 s) after a long settling time. The fine window starts a whole number
    of ball-pass periods later, so both windows see the same phase of the periodic steady response.

    Every channel is checked. Where the fine answer is not itself reproducible to 1e-4 (the housing
    channels at 1000 r/min under the 50 N axial load: 1e-10 m/s^2, the difference of ~14 m/s^2 terms,
    which a 1e-12 relative change of a load moves by up to 1e-4; the fine step against 5e-6 s differs by
    9e-5 there), that channel is held to ten times its measured sensitivity instead (docs/solver.md)."""
    period = 1.0 / bearing_constants(system.bearing, system.material).characteristic_frequencies(op.speed_rpm)["f_bpfo"]
    t_long = round((FAST_SETTLE + round(0.5 / period) * period) / 1e-5) * 1e-5
    fine_settings = SimulationSettings(dt=1e-5, t_settle=t_long, t_end=t_long + 1.0)
    fine = simulate(system, op, friction, fine_settings)
    fast = simulate(system, op, friction, fast_settings())
    err = np.abs(rms_all(fast) / rms_all(fine) - 1)
    tol = np.full(err.shape, 1e-4)
    if (err > 1e-4).any():
        noise = np.zeros(err.shape)
        for load in ("force_x", "force_z"):
            nudged = replace(op, **{load: getattr(op, load) * (1 + 1e-12)})
            noise = np.maximum(
                noise, np.abs(rms_all(simulate(system, nudged, friction, fine_settings)) / rms_all(fine) - 1)
            )
        tol = np.where(noise > 1e-5, np.maximum(tol, 10 * noise), tol)
        assert noise[:2].max() < 1e-5  # the tilt channels, the paper's outputs, are never at the floor
    assert np.all(err <= tol), (err, tol)
    assert fast.scalars["peak_freq_theta_x_ddot"] == fine.scalars["peak_freq_theta_x_ddot"]
    assert len(fast.frequencies) == len(fine.frequencies)


def test_compiled_kernels_are_cached_on_disk(system):
    """numba cache=True: a fresh process loads the compiled integrator instead of compiling it."""
    code = (
        "from solver import *; from solver.integrate import run_blocks; "
        "simulate(liu2021(), OperatingPoint(), 'skf', SimulationSettings(dt=5e-5, t_end=0.01, t_settle=0.0)); "
        "print(sum(run_blocks.stats.cache_hits.values()), sum(run_blocks.stats.cache_misses.values()))"
    )
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)  # fills the cache if empty
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout.split()
    hits, misses = int(out[0]), int(out[1])
    assert hits >= 1 and misses == 0


@pytest.mark.parametrize(
    "op, friction", [(OperatingPoint(speed_rpm=1000, force_z=0.0), "none"), (PAPER_CASE, "analytical")]
)
def test_window_statistics_do_not_depend_on_the_window_start(system, op, friction):
    """Issue 10.8b: moving the start of the 1 s analysis window of a settled response (by fractions of a
    ball-pass period and by several periods) changes every RMS, PTP and peak amplitude by less than 1e-4
    relative. The plain RMS moved by up to 6e-3 (a partial period at the window's ends); the
    Hann-weighted RMS (solver.signals.hann_rms) leaves ~2e-6 (docs/solver.md)."""
    out = []
    for t_settle in (0.2, 0.2013, 0.2031, 0.2077, 0.25):
        r = simulate(system, op, friction, SimulationSettings(dt=FAST_DT, t_settle=t_settle, t_end=t_settle + 1.0))
        out.append([r.scalars[f"{stat}_{ch}"] for stat in ("rms", "ptp", "peak_amp") for ch in CHANNELS])
    out = np.array(out)
    spread = (out.max(axis=0) - out.min(axis=0)) / np.abs(out).min(axis=0)
    assert spread.max() < 1e-4, spread
