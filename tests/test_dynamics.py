"""Dynamic response: spectra and friction effects (physics spec sections 5, 8 and 9)."""

import numpy as np
import pytest

from solver import (
    CHANNELS,
    OperatingPoint,
    SimulationDiverged,
    SimulationSettings,
    available_models,
    fast_settings,
    replace_path,
    scalar_names,
    scalar_unit,
    simulate,
)


@pytest.fixture(scope="module")
def runs_3000(system):
    return {m: simulate(system, OperatingPoint(speed_rpm=3000), m, fast_settings()) for m in available_models()}


def test_result_holds_every_scalar_with_a_unit(runs_3000):
    r = runs_3000["analytical"]
    assert tuple(r.scalars) == scalar_names()
    assert all(np.isfinite(v) for v in r.scalars.values())
    assert scalar_unit("rms_theta_x_ddot") == "rad/s^2" and scalar_unit("rms_rotor_x_ddot") == "m/s^2"
    assert scalar_unit("friction_torque_mean_left") == "N m" and scalar_unit("f_bpfo") == "Hz"
    assert set(r.spectra) == set(CHANNELS) and r.frequencies[-1] == 1000.0
    assert r.frequencies[1] == pytest.approx(1.0)


def test_dominant_peak_is_bpfo_at_3000_rpm_for_every_model(runs_3000):
    """Physics spec section 8 / paper Fig. 3: the theta_x spectrum peaks at Z f_c = BPFO = 153.8 Hz at
    3000 r/min (paper: 153.3 Hz against BPFO 154.06 Hz), within one frequency bin, whatever the
    friction model: friction changes amplitudes, not the characteristic frequency."""
    for m, r in runs_3000.items():
        assert r.scalars["f_bpfo"] == pytest.approx(153.79, abs=0.01)
        for ch in ("theta_x_ddot", "theta_y_ddot"):
            assert abs(r.scalars[f"peak_freq_{ch}"] - r.scalars["f_bpfo"]) <= 1.0, (m, ch)


@pytest.mark.parametrize("force_z", [50.0, 0.0])
@pytest.mark.parametrize("rpm", [1000, 2000, 3000, 4000])
def test_spectral_peaks_at_multiples_of_bpfo(system, rpm, force_z):
    """Physics spec section 8: the peaks of the theta_x spectrum sit at multiples of Z f_c within one
    bin, at 1000-4000 r/min. Every local maximum above 1e-3 of the largest is checked; with the
    preload alone (F_z = 0) the response is rich in harmonics and at 1000 r/min the third one, near
    the ~150 Hz tilting mode, dominates (section 9)."""
    r = simulate(system, OperatingPoint(speed_rpm=rpm, force_z=force_z), "none", fast_settings())
    bpfo = r.scalars["f_bpfo"]
    f_pk = r.scalars["peak_freq_theta_x_ddot"]
    assert round(f_pk / bpfo) >= 1 and abs(f_pk - round(f_pk / bpfo) * bpfo) <= 1.0
    spec = r.spectra["theta_x_ddot"]
    interior = (spec[1:-1] > spec[:-2]) & (spec[1:-1] > spec[2:]) & (spec[1:-1] > 1e-3 * spec.max())
    peaks = r.frequencies[np.nonzero(interior)[0] + 1]
    assert len(peaks) >= 1
    for f in peaks:
        assert abs(f - round(f / bpfo) * bpfo) <= 1.0, (f, bpfo)
    if force_z == 0.0:
        assert len(peaks) >= 3  # harmonics present
    if force_z == 0.0 and rpm == 1000:
        assert round(f_pk / bpfo) == 3


def test_friction_changes_amplitude(runs_3000):
    base = runs_3000["none"].scalars["rms_theta_x_ddot"]
    for m in (m for m in available_models() if m != "none"):
        r = runs_3000[m].scalars
        assert r["rms_theta_x_ddot"] != pytest.approx(base, rel=1e-3)
        assert r["friction_torque_mean_left"] > 0 and r["drive_torque_mean"] > 0
        assert r["friction_power_mean"] == pytest.approx(r["drive_torque_mean"] * 2 * np.pi * 50)
    assert runs_3000["none"].scalars["drive_torque_mean"] == 0.0


def test_axial_load_suppresses_vibration(system):
    """Physics spec section 9: with preload + 50 N axial load the theta RMS is ~1e-6 rad/s^2; with the
    preload alone 1e-2..1e-1; with no net axial load ~0.5."""
    s = SimulationSettings(dt=5e-5, t_end=0.45, t_settle=0.2)
    rms = {
        fz: simulate(system, OperatingPoint(force_z=fz), "none", s).scalars["rms_theta_x_ddot"]
        for fz in (50.0, 0.0, -20.0)
    }
    assert 1e-7 < rms[50.0] < 1e-5
    assert 1e-2 <= rms[0.0] <= 1e-1
    assert 0.1 < rms[-20.0] < 2.0


def test_uniform_sharing_removes_the_lateral_friction_force(system, short_settings):
    """With 'uniform' sharing over all 8 balls the tractions sum to a pure torque, so the static
    lateral position matches the frictionless one; 'load' sharing pushes the rotor sideways."""
    from solver import FrictionSpec
    from solver.api import build_problem

    op = OperatingPoint()
    y_none = build_problem(system, op, "none", short_settings)[2]
    y_unif = build_problem(system, op, FrictionSpec("palmgren", sharing="uniform"), short_settings)[2]
    y_load = build_problem(system, op, FrictionSpec("palmgren", sharing="load"), short_settings)[2]
    assert y_unif[1] == pytest.approx(y_none[1], rel=1e-6)
    assert abs(y_load[1] - y_none[1]) > 1e-3 * abs(y_none[1])


def test_divergence_raises_typed_error(system):
    """An unstable step (dt far beyond the RK4 limit of the stiff contact) is reported, not returned."""
    with pytest.raises(SimulationDiverged, match="simulation diverged at t = .* s"):
        simulate(system, OperatingPoint(), "none", SimulationSettings(dt=1e-3, t_end=0.5, t_settle=0.1, f_max=400))


def test_runaway_displacement_detected(system):
    with pytest.raises(SimulationDiverged, match="runaway displacement"):
        simulate(
            system,
            OperatingPoint(force_x=1e5),
            "none",
            SimulationSettings(dt=5e-5, t_end=0.2, t_settle=0.1, initial="paper", max_displacement=1e-5),
        )


def test_signals_on_request(system, short_settings):
    from dataclasses import replace

    r = simulate(system, OperatingPoint(), "skf", replace(short_settings, store_signals=True))
    assert r.signals["time"][0] == pytest.approx(0.05) and len(r.signals["time"]) == short_settings.n_window
    from solver.signals import hann_rms  # the RMS outputs are Hann-weighted (SOLVER_VERSION 1.2.0)

    assert hann_rms(r.signals["theta_x_ddot"]) == pytest.approx(r.scalars["rms_theta_x_ddot"], rel=1e-12)
    assert simulate(system, OperatingPoint(), "skf", short_settings).signals is None


def test_paper_initial_condition_decays_to_the_same_steady_response(system):
    """The paper's start (1e-6 m on every translational DOF, at rest) is what the state holds at t = 0,
    and its transient dies out: after 0.2 s the response is that of the static-equilibrium start
    within 1e-3 in RMS (preload-only case, where the vibration is of order 0.05 rad/s^2)."""
    op = OperatingPoint(force_z=0.0)
    start = simulate(
        system, op, "none", SimulationSettings(dt=5e-5, t_end=0.01, t_settle=0.0, initial="paper", store_signals=True)
    ).signals
    assert start["x_r"][0] == start["z_hR"][0] == 1e-6 and start["theta_x"][0] == 0.0 == start["x_r_dot"][0]
    window = dict(dt=5e-5, t_end=0.3, t_settle=0.2)
    paper = simulate(system, op, "none", SimulationSettings(**window, initial="paper")).scalars
    equilibrium = simulate(system, op, "none", SimulationSettings(**window)).scalars
    for ch in ("theta_x_ddot", "theta_y_ddot"):
        assert paper[f"rms_{ch}"] == pytest.approx(equilibrium[f"rms_{ch}"], rel=1e-3)


def test_another_bearing_can_be_described(system, short_settings):
    """A 6208-like bearing (Z = 9, D_b = 12.7 mm, d_m = 60 mm): BPFO follows its own geometry."""
    other = replace_path(
        system,
        {
            "bearing.n_balls": 9,
            "bearing.ball_diameter": 12.7e-3,
            "bearing.pitch_diameter": 60e-3,
            "bearing.inner_groove_radius": 6.6e-3,
            "bearing.outer_groove_radius": 6.7e-3,
            "bearing.bore": 40e-3,
            "bearing.outside_diameter": 80e-3,
            "bearing.static_load_rating": 19e3,
        },
    )
    r = simulate(other, OperatingPoint(), "analytical", short_settings)
    alpha0 = np.arccos(1 - 5e-6 / (2 * 0.6e-3))  # A0 = r_i + r_o - D_b = 0.6 mm
    gamma = 12.7e-3 * np.cos(alpha0) / 60e-3
    assert r.scalars["f_bpfo"] == pytest.approx(9 * 50 * (1 - gamma) / 2, rel=1e-9)
