"""'split' friction sharing (physics-spec-realism.md section 5): the load-independent part of each
friction model as a pure torque (shared equally by the Z balls), the load-dependent part by load.

Check values: the addendum's section 5.3 (fractions and resultant traction forces at the paper's case,
3000 r/min, static state) and the properties of 5.5."""

import dataclasses

import numpy as np
import pytest

from solver import (
    FrictionSpec,
    OperatingPoint,
    bearing_constants,
    bearing_friction_torque,
    fast_settings,
    liu2021,
    replace_path,
    simulate,
)
from solver.api import build_problem
from solver.friction import PalmgrenCoefficients
from solver.geometry import ball_angles, ball_contacts
from solver.integrate import evaluate_rhs
from solver.layout import P_AL, P_AR, P_M_IND, P_SHARING, SHARING_CODES
from solver.reference import rhs_numpy, traction_forces
from solver.static import solve_system

PAPER_CASE = OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=50)


@pytest.fixture(scope="module")
def static_bearings():
    """Per bearing (ball loads (Z,), cos t, sin t, F_r, F_a) of the paper's case at its static state
    (friction 'none', cage angle 0)."""
    system = liu2021()
    p, bc, _ = build_problem(system, PAPER_CASE, "none", fast_settings())
    x = solve_system(p, bc).q
    th = ball_angles(bc.n_balls)
    c, s = np.cos(th), np.sin(th)
    out = []
    for k, a in enumerate((p[P_AL], p[P_AR])):
        h = 5 + 3 * k
        z = bc.n_balls
        q, q13, ca, sa = (np.empty(z) for _ in range(4))
        fx, fy, fz, *_ = ball_contacts(
            x[0] + a * x[4] - x[h],
            x[1] - a * x[3] - x[h + 1],
            x[2] - x[h + 2],
            x[3],
            x[4],
            0.0,
            c,
            s,
            bc.stiffness,
            np.cbrt(bc.stiffness),
            bc.a0 * np.cos(bc.alpha0),
            bc.a0,
            bc.r_inner_centre,
            q,
            q13,
            ca,
            sa,
        )
        out.append((q, c, s, float(np.hypot(fx, fy)), abs(fz)))
    return system, bc, out


def _torque_and_split(system, bc, model, bearing):
    q, _, _, f_r, f_a = bearing
    spec = FrictionSpec(model)
    m_f = bearing_friction_torque(spec, system, 3000.0, f_r, f_a, q).total
    blk = spec.block(system, bc, 3000.0)
    return m_f, (spec.load_independent_torque(blk), *spec.split_powers(blk))


def _lateral(bc, torque, split, bearing, mode):
    q, c, s, _, _ = bearing
    t = traction_forces(torque, q, SHARING_CODES[mode], *split) / bc.r_contact
    return float(np.hypot(np.sum(t * s), np.sum(t * c)))


@pytest.mark.parametrize(
    "model, left, right", [("palmgren", 0.9993, 0.9990), ("skf", 0.0274, 0.0265), ("analytical", 0.9925, 0.9920)]
)
def test_load_independent_fractions(static_bearings, model, left, right):
    """Spec 5.3: load-independent fraction M_ind / M_f of each model, left / right bearing (within 1%)."""
    system, bc, bearings = static_bearings
    for bearing, expected in zip(bearings, (left, right)):
        m_f, split = _torque_and_split(system, bc, model, bearing)
        assert split[0] / m_f == pytest.approx(expected, rel=0.01)


@pytest.mark.parametrize(
    "model, load_lr, split_lr",
    [
        ("palmgren", (1.887, 4.367), (0.0013, 0.0042)),
        ("skf", (0.255, 0.612), (0.248, 0.596)),
        ("analytical", (0.452, 1.046), (0.0052, 0.0122)),
    ],
)
def test_resultant_traction_force_load_vs_split(static_bearings, model, load_lr, split_lr):
    """Spec 5.3: resultant lateral force of the friction tractions under 'load' (1%) and 'split' (2%, or
    half a unit of the spec's last printed digit, 0.5e-4 N, for its two-digit values such as 0.0013)."""
    system, bc, bearings = static_bearings
    for bearing, f_load, f_split in zip(bearings, load_lr, split_lr):
        m_f, split = _torque_and_split(system, bc, model, bearing)
        assert _lateral(bc, m_f, split, bearing, "load") == pytest.approx(f_load, rel=0.01)
        assert _lateral(bc, m_f, split, bearing, "split") == pytest.approx(f_split, rel=0.02, abs=0.5e-4)


@pytest.mark.parametrize("mode", ["load", "uniform", "split"])
def test_tractions_sum_to_the_friction_torque(mode):
    """Spec 5.5: sum_j T_j r_c = M_f in every sharing mode (round-off)."""
    q = np.array([0.0, 3.0, 17.5, 40.0, 55.1, 12.0, 0.0, 1e-3])
    assert traction_forces(0.47, q, SHARING_CODES[mode], 0.45).sum() == pytest.approx(0.47, rel=1e-14)
    assert traction_forces(0.47, q, SHARING_CODES[mode], 0.40, 1e-4, 2e-5).sum() == pytest.approx(0.47, rel=1e-14)


@pytest.mark.parametrize("theta0, force_z", [(0.0, 50.0), (0.3, 0.0), (1.7, -15.0)])
def test_uniform_part_alone_has_no_resultant(theta0, force_z):
    """Spec 5.5: the uniformly shared part alone (Palmgren with M1 = 0) adds a lateral force and tilting
    moment of round-off size (below 1e-12 N) to the kernel's rotor and housing rows, for any ball loads
    (unloaded balls included) and cage angle."""
    system = liu2021()
    op = dataclasses.replace(PAPER_CASE, force_z=force_z)
    settings = dataclasses.replace(fast_settings(), cage_angle0=theta0)
    spec = FrictionSpec("palmgren", PalmgrenCoefficients(z=0.0), sharing="split")
    p, _, y0 = build_problem(system, op, spec, settings)
    p0, _, _ = build_problem(system, op, "none", settings)
    assert p[P_M_IND] > 0.4
    for t in (0.0, 3.1e-3):
        dy, aux = evaluate_rhs(t, y0, p)
        dy0, _ = evaluate_rhs(t, y0, p0)
        assert aux[0] == pytest.approx(p[P_M_IND], rel=1e-12)
        m = np.array([3.5, 3.5, 3.5, 0.5177, 0.5177, 4.2, 4.2, 4.2, 4.2, 4.2, 4.2])
        assert np.abs((dy[11:] - dy0[11:]) * m).max() < 1e-12


@pytest.mark.parametrize("model", ["palmgren", "skf", "analytical"])
def test_kernel_split_agrees_with_the_numpy_reference(model):
    """The kernel's 'split' tractions and the reference's independent statement agree (rhs at a state)."""
    system = liu2021()
    p, _, y0 = build_problem(system, PAPER_CASE, FrictionSpec(model, sharing="split"), fast_settings())
    assert p[P_SHARING] == 2
    y = y0 + np.random.default_rng(3).normal(0, 1e-8, y0.size)
    dy, _ = evaluate_rhs(2e-3, y, p)
    ref, _ = rhs_numpy(2e-3, y, p)
    np.testing.assert_allclose(dy, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())


def test_system_level_override_equals_the_friction_spec_sharing():
    """realism.friction_sharing = 3 ('split', sweepable by dotted name) is the FrictionSpec's 'split'."""
    system = replace_path(liu2021(), {"realism.friction_sharing": 3})
    p1, _, _ = build_problem(system, PAPER_CASE, "palmgren", fast_settings())
    p2, _, _ = build_problem(liu2021(), PAPER_CASE, FrictionSpec("palmgren", sharing="split"), fast_settings())
    np.testing.assert_array_equal(p1, p2)


def test_split_keeps_the_drive_torque():
    """Spec 5.2/5.5: the mean drive torque is the same in every sharing mode (the tractions only move)."""
    settings = dataclasses.replace(fast_settings(), t_end=0.2)
    drive = [
        simulate(liu2021(), PAPER_CASE, FrictionSpec("palmgren", sharing=m), settings).scalars["drive_torque_mean"]
        for m in ("load", "uniform", "split")
    ]
    assert drive[1] == pytest.approx(drive[0], rel=1e-6)
    assert drive[2] == pytest.approx(drive[0], rel=1e-6)
    bc = bearing_constants(liu2021().bearing, liu2021().material)
    assert bc.n_balls == 8
