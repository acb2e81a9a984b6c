"""EHL rolling resistance of the analytical friction model (physics-spec-realism.md section 4.7, option
``rolling_resistance_ehl``; Goksem & Hargreaves 1978): F_R,c = C_R,c Q_c^e_R per loaded contact, M_RH =
sum_j (F_R,ij + F_R,oj) d_m/2 added to the torque and F_R,ij + F_R,oj to the ball-cage force; under "split"
sharing each ball keeps its own rolling terms (section 5.2).

Check values: section 4.7 (F_R at 20 and 50 N, M_RH of the paper's case at its static ball loads), 4.8 (off or
at zero speed nothing is added), 5.5 (sum_j T_j r_c = M_f); the kernel against the static torque and against
the numpy reference."""

import dataclasses
import math

import numpy as np
import pytest

from solver import (
    FrictionSpec,
    OperatingPoint,
    ParameterError,
    bearing_constants,
    bearing_friction_torque,
    fast_settings,
    liu2021,
    parameter_set,
    replace_path,
)
from solver.api import build_problem
from solver.ehl import ROLLING_LOAD_EXPONENT
from solver.friction import AnalyticalCoefficients
from solver.friction.analytical import rolling_force_coefficients
from solver.integrate import evaluate_rhs
from solver.layout import AUX_TORQUE_L, P_FRIC_OFF, P_RR_ON, P_SHARING, P_SPLIT_ARI, P_SPLIT_ARO, SHARING_CODES
from solver.reference import rhs_numpy, traction_forces
from solver.static import solve_system

PAPER = OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=50)
ON = AnalyticalCoefficients(rolling_resistance_ehl=1)


def on_spec(sharing="load"):
    return FrictionSpec("analytical", ON, sharing=sharing)


@pytest.fixture(scope="module")
def paper_loads():
    """Ball loads (2, Z) [N] of the paper's case at its static state (ideal liu2021, friction 'none')."""
    system = liu2021()
    p, bc, _ = build_problem(system, PAPER, "none", fast_settings())
    return system, bc, solve_system(p, bc).ball_loads


@pytest.mark.parametrize(
    "load, inner, outer",
    [(20.0, 0.5575, 0.3751), (50.0, 0.7625, 0.5130)],
)
def test_rolling_force_numbers(load, inner, outer):
    """Spec 4.7 at 3000 r/min (u = 4.8326 m/s, the paper's oil): F_R,i = 0.5575 N, F_R,o = 0.3751 N at Q = 20 N;
    0.7625 N and 0.5130 N at 50 N (1e-3 relative); e_R = 0.0126 + (1 - 0.0126)/3 = 0.341733."""
    assert ROLLING_LOAD_EXPONENT == pytest.approx(0.341733, abs=1e-6)
    system = liu2021()
    bc = bearing_constants(system.bearing, system.material)
    c_i, c_o = rolling_force_coefficients(system, bc, 3000.0)
    assert c_i * load**ROLLING_LOAD_EXPONENT == pytest.approx(inner, rel=1e-3)
    assert c_o * load**ROLLING_LOAD_EXPONENT == pytest.approx(outer, rel=1e-3)
    blk = on_spec().block(system, bc, 3000.0)
    dm = system.bearing.pitch_diameter
    np.testing.assert_allclose(blk[12:16], [c_i * dm / 2, c_o * dm / 2, c_i, c_o], rtol=1e-15)


def test_rolling_torque_of_the_paper_case(paper_loads):
    """Spec 4.7: at the paper's case's static ball loads (3000 r/min) M_RH = 0.2955 N m (left) and 0.2937 N m
    (right bearing), within 1%; the rolling force also adds mu_c (omega_b D_b / 2 Omega) sum (F_R,i + F_R,o) to
    the cage term; the slip and drag terms do not change."""
    system, bc, loads = paper_loads
    c_i, c_o = rolling_force_coefficients(system, bc, 3000.0)
    cage = system.bearing.pitch_diameter * (1 - bc.gamma**2) / 4 * ON.mu_cage
    for q, m_rh in zip(loads, (0.2955, 0.2937)):
        on = bearing_friction_torque(on_spec(), system, 3000.0, 0.0, 0.0, q)
        off = bearing_friction_torque("analytical", system, 3000.0, 0.0, 0.0, q)
        added = on.components["hysteresis"] - off.components["hysteresis"]
        assert added == pytest.approx(m_rh, rel=0.01)
        f_r = (c_i + c_o) * (q[q > 0] ** ROLLING_LOAD_EXPONENT).sum()
        assert added == pytest.approx(f_r * system.bearing.pitch_diameter / 2, rel=1e-12)
        assert on.components["cage"] - off.components["cage"] == pytest.approx(cage * f_r, rel=1e-9)
        for part in ("slip", "drag"):
            assert on.components[part] == pytest.approx(off.components[part], rel=1e-14)


def test_option_off_adds_nothing_exactly(paper_loads):
    """Spec 4.8: switched off (the default) the block's rolling constants and header slots are 0 and the torque
    is the model's without them, to the last bit (same compiled code path); the system-level switch
    ``realism.rolling_resistance_ehl`` is the coefficient's."""
    system, bc, loads = paper_loads
    assert AnalyticalCoefficients().rolling_resistance_ehl == 0
    blk = FrictionSpec("analytical").block(system, bc, 3000.0)
    assert blk.size == 16 and not blk[12:].any()
    p, _, _ = build_problem(system, PAPER, "analytical", fast_settings())
    assert (p[P_RR_ON], p[P_SPLIT_ARI], p[P_SPLIT_ARO]) == (0.0, 0.0, 0.0)
    q = loads[0]
    t = bearing_friction_torque("analytical", system, 3000.0, 0.0, 0.0, q)
    assert t.total == sum(t.components.values())
    # the system-level switch (parameter sets, datasets) packs exactly what the coefficient packs
    flagged = replace_path(system, {"realism.rolling_resistance_ehl": 1})
    p_sys, _, _ = build_problem(flagged, PAPER, "analytical", fast_settings())
    p_coef, _, _ = build_problem(system, PAPER, on_spec(), fast_settings())
    np.testing.assert_array_equal(p_sys, p_coef)
    assert p_coef[P_RR_ON] == 1.0
    # other models ignore it
    for model in ("none", "palmgren", "skf"):
        a, _, _ = build_problem(flagged, PAPER, model, fast_settings())
        b, _, _ = build_problem(system, PAPER, model, fast_settings())
        np.testing.assert_array_equal(a, b)


def test_option_on_at_zero_speed_adds_nothing(paper_loads):
    """Spec 4.8: at zero speed (u = 0) the rolling force is 0: the packed problem is the one without it."""
    system, bc, loads = paper_loads
    assert not on_spec().block(system, bc, 0.0)[12:].any()
    still = dataclasses.replace(PAPER, speed_rpm=0.0)
    p_on, _, _ = build_problem(system, still, on_spec("split"), fast_settings())
    p_off, _, _ = build_problem(system, still, FrictionSpec("analytical", sharing="split"), fast_settings())
    np.testing.assert_array_equal(p_on, p_off)
    q = loads[1]
    on = bearing_friction_torque(on_spec(), system, 0.0, 0.0, 0.0, q)
    assert on.total == bearing_friction_torque("analytical", system, 0.0, 0.0, 0.0, q).total


def test_the_option_is_validated_naming_the_field():
    with pytest.raises(ParameterError, match=r"friction.analytical.rolling_resistance_ehl = 2 is out of range"):
        AnalyticalCoefficients(rolling_resistance_ehl=2)
    with pytest.raises(ParameterError, match=r"realism.rolling_resistance_ehl = 0.5 must be an integer"):
        replace_path(liu2021(), {"realism.rolling_resistance_ehl": 0.5})


def _kernel_and_static_torques(system, op, spec):
    p, bc, _ = build_problem(system, op, spec, fast_settings())
    eq = solve_system(p, bc)
    _, aux = evaluate_rhs(0.0, eq.state(), p)
    static = [bearing_friction_torque(spec, system, op.speed_rpm, 0.0, 0.0, eq.ball_loads[k]).total for k in range(2)]
    return p, aux[AUX_TORQUE_L : AUX_TORQUE_L + 2], static


@pytest.mark.parametrize("sharing", ["load", "split"])
def test_kernel_torque_equals_the_static_torque(sharing):
    """The kernel's friction torque (aux output) at the static state is the static solver's analytical torque
    with the rolling resistance (its Q^e_R sums by solver.vmath.vpow against numpy's power: 1e-12)."""
    p, kernel, static = _kernel_and_static_torques(liu2021(), PAPER, on_spec(sharing))
    assert p[P_RR_ON] == 1.0 and p[P_SHARING] == SHARING_CODES[sharing]
    np.testing.assert_allclose(kernel, static, rtol=1e-12)
    _, off, _ = _kernel_and_static_torques(liu2021(), PAPER, FrictionSpec("analytical", sharing=sharing))
    assert kernel[0] - off[0] > 0.3  # M_RH ~ 0.30 N m plus its cage part


CASES = {
    "dry-load": ({}, "load"),
    "dry-split": ({}, "split"),
    "waviness-split": (
        {"realism.waviness.race_amplitude": 2e-7, "realism.waviness.ball_diameter_max": 2.5e-7},
        "split",
    ),
    "film-split": ({"realism.ehl_film": 1}, "split"),
    "film-load": ({"realism.ehl_film": 1, "realism.film_damping": 1}, "load"),
    "centrifugal-split": ({"realism.ball_centrifugal": 1, "realism.waviness.race_amplitude": 2e-7}, "split"),
    "centrifugal-load": ({"realism.ball_centrifugal": 1}, "load"),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_kernel_agrees_with_the_reference(name):
    """Every contact-loop copy of the kernel (dry, waviness, film, ball centrifugal force) with the rolling
    resistance, in 'load' and 'split' sharing, against the reference's independent statement (right-hand side
    at a perturbed state; 1e-9, the centrifugal cases 1e-7 as tests/test_ball_centrifugal.py); the rolling
    resistance itself moves the right-hand side by far more than that."""
    overrides, sharing = CASES[name]
    system = replace_path(liu2021(), overrides)
    op = dataclasses.replace(PAPER, force_z=0.0)  # unloaded balls: the rolling force only at loaded contacts
    p, _, y0 = build_problem(system, op, on_spec(sharing), fast_settings())
    p_off, _, _ = build_problem(system, op, FrictionSpec("analytical", sharing=sharing), fast_settings())
    assert p[P_RR_ON] == 1.0
    y = y0 + np.random.default_rng(5).normal(0, 1e-8, y0.size)
    dy, aux = evaluate_rhs(2e-3, y, p)
    ref, info = rhs_numpy(2e-3, y, p)
    tol = 1e-7 if "centrifugal" in name else 1e-9
    np.testing.assert_allclose(dy, ref, rtol=tol, atol=tol * np.abs(ref).max())
    np.testing.assert_allclose(aux[:2], [info[0][0], info[1][0]], rtol=1e-12)
    dy_off, aux_off = evaluate_rhs(2e-3, y, p_off)
    assert aux[0] - aux_off[0] > 0.1
    assert np.abs(dy - dy_off).max() > 1e3 * tol * np.abs(ref).max()


def test_split_per_ball_terms_sum_to_the_friction_torque(paper_loads):
    """Spec 5.2/5.5 with 4.7: under 'split' each ball keeps M_ind/Z + a4 Q^(4/3) + a5 Q^(5/3) + a_R Q^e_R; with
    the analytical model these per-ball terms make up the whole torque (nothing is left to share by load) and
    sum_j T_j r_c = M_f to round-off."""
    system, bc, loads = paper_loads
    spec = on_spec("split")
    blk = spec.block(system, bc, 3000.0)
    m_ind = spec.load_independent_torque(blk)
    a4, a5 = spec.split_powers(blk)
    ar_i, ar_o = spec.split_rolling(blk)
    c_i, c_o = spec.rolling(blk)
    cage = blk[4]
    arm = system.bearing.pitch_diameter / 2 + cage
    assert (ar_i, ar_o) == pytest.approx((arm * c_i, arm * c_o), rel=1e-15)
    for q in loads:
        m_f = bearing_friction_torque(spec, system, 3000.0, 0.0, 0.0, q).total
        qr = np.where(q > 0, q, 0.0) ** ROLLING_LOAD_EXPONENT
        own = a4 * q ** (4 / 3) + a5 * q ** (5 / 3) + (ar_i + ar_o) * qr
        assert m_ind + own.sum() == pytest.approx(m_f, rel=1e-12)
        t = traction_forces(m_f, q, SHARING_CODES["split"], m_ind, a4, a5, None, 0.0, 0.0, ar_i, ar_o)
        assert t.sum() == pytest.approx(m_f, rel=1e-14)
        np.testing.assert_allclose(t, m_ind / q.size + own, rtol=1e-12)
    # the kernel's block carries the same per-ball coefficients
    p, _, _ = build_problem(system, PAPER, spec, fast_settings())
    assert (p[P_SPLIT_ARI], p[P_SPLIT_ARO]) == (ar_i, ar_o)
    assert p[int(p[P_FRIC_OFF]) + 14] == c_i


def test_liu2021_realistic_has_it_on():
    """Spec 7's table: 'split' sharing; analytical model with EHL rolling resistance on (film off in
    liu2021_realistic, on in liu2021_realistic_ehl, which derives from it)."""
    for name, film in (("liu2021_realistic", 0), ("liu2021_realistic_ehl", 1)):
        s = parameter_set(name)
        assert (s.realism.rolling_resistance_ehl, s.realism.ehl_film) == (1, film)
        p, bc, _ = build_problem(s, PAPER, "analytical", fast_settings())
        c_i, c_o = rolling_force_coefficients(s, bc, 3000.0)
        assert p[P_RR_ON] == 1.0 and p[int(p[P_FRIC_OFF]) + 14 : int(p[P_FRIC_OFF]) + 16].tolist() == [c_i, c_o]
        assert math.isclose(p[P_SPLIT_ARI] / p[P_SPLIT_ARO], c_i / c_o, rel_tol=1e-12)
