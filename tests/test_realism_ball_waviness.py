"""Ball waviness (physics-spec-realism.md section 2.2: spin-frequency orders of the balls' profile).

dD_j(t) = dD_j0 + 2 sum_{p even} A^b_j,p cos(p omega_b t + phi^b_j,p): the inner and outer contact of a
ball lie at opposite points of it, so an even order changes its effective diameter by 2A cos(p psi) and
an odd one not at all. Lines (section 2.3): 2k f_b -+ f_c radial/tilting (balls differing in phase or
amplitude), 2k f_b axial. Set-up of section 2.6 as in tests/test_realism_waviness.py: gravity off,
F = (0, 0, 50) N plus the 20 N preload, 3000 r/min, friction 'none', left bearing only, A = 0.1 um,
phase 0, steady state.
"""

import math

import numpy as np
import pytest

from solver import FrictionSpec, ParameterError, bearing_constants, fast_settings, liu2021, replace_path, simulate
from solver.api import build_problem
from solver.integrate import evaluate_rhs
from solver.layout import P_OMEGA_B
from solver.params import Waviness
from solver.reference import rhs_numpy
from solver.waviness import ball_components, profile, recipe_draws
from tests.test_realism_waviness import OP, SETTINGS, A, _axial_line, _line, system


def frequencies():
    bc = bearing_constants(liu2021().bearing, liu2021().material)
    f = bc.characteristic_frequencies(3000)
    return f["f_ball_spin"], f["f_cage"]


def test_spin_frequency_of_the_table():
    """Section 2.3, 6308 at 3000 r/min: ball order 2 gives 2 f_b = 204.00 Hz (axial) and 2 f_b -+ f_c =
    184.78 / 223.22 Hz (radial); order 4 408.00, 388.78 / 427.22 Hz."""
    f_b, f_c = frequencies()
    assert round(2 * f_b, 2) == 204.00
    assert (round(2 * f_b - f_c, 2), round(2 * f_b + f_c, 2)) == (184.78, 223.22)
    assert (round(4 * f_b, 2), round(4 * f_b - f_c, 2), round(4 * f_b + f_c, 2)) == (408.00, 388.78, 427.22)


def test_ball_order_two_on_one_ball_lines_and_amplitudes():
    """Section 2.6: ball order 2 (A = 0.1 um, so 0.2 um in diameter) on ball 1 of the left bearing:
    theta_x 0.2994 rad/s^2 at 184.78 Hz and 0.1729 rad/s^2 at 223.22 Hz, z_r 0.0986 m/s^2 at 204.00 Hz
    (within 3%)."""
    f_b, f_c = frequencies()
    r = simulate(system(left_ball_waviness=f"1:2:{A}:0"), OP, "none", SETTINGS)
    sig = r.signals
    assert _line(sig, "theta_x_ddot", 2 * f_b - f_c) == pytest.approx(0.2994, rel=0.03)
    assert _line(sig, "theta_x_ddot", 2 * f_b + f_c) == pytest.approx(0.1729, rel=0.03)
    assert _axial_line(sig, 2 * f_b) == pytest.approx(0.0986, rel=0.03)


def test_odd_ball_order_has_no_effect():
    """Section 2.6: ball order 3 -> no effect (the opposite contact points cancel): every RMS at round-off
    level, as the ideal bearing of this set-up (below 1e-9)."""
    sysw = system(left_ball_waviness=f"1:3:{A}:0")
    assert ball_components(sysw.realism.waviness, 8)[(0, 0)] == {}
    r = simulate(sysw, OP, "none", fast_settings()).scalars
    assert max(v for k, v in r.items() if k.startswith("rms_")) < 1e-9


def test_recipe_draws_ball_phases_after_the_diameters():
    """Section 2.2: the ball waviness phases come after the race phases and the diameter deviations, so
    adding them leaves the earlier draws (first draw 4.246373532935511 with seed 2024) unchanged."""
    orders = list(range(2, 11))
    phases, dd = recipe_draws(2024, orders, 8, 0.25e-6)
    phases2, dd2, ball = recipe_draws(2024, orders, 8, 0.25e-6, [2, 4])
    assert phases2 == phases and np.array_equal(dd2, dd) and phases[(0, 0)][0] == 4.246373532935511
    rng = np.random.default_rng(2024)
    rng.uniform(0, 2 * np.pi, 4 * len(orders))
    rng.uniform(-0.25e-6, 0.25e-6, 16)
    assert ball[0, 0, 0] == rng.uniform(0, 2 * np.pi)
    w = Waviness(ball_amplitude=5e-8, ball_order_max=5, bearings=2)
    comp = ball_components(w, 8)
    assert all(comp[(0, j)] == {} for j in range(8))
    assert sorted(comp[(1, 3)]) == [2, 4]
    assert abs(comp[(1, 3)][4]) == pytest.approx(2 * 5e-8 * 2 / 4)  # 2 A_p in diameter, A_p = A 2/p


def test_explicit_ball_waviness_is_validated_naming_the_field():
    with pytest.raises(ParameterError, match=r"realism.waviness.left_ball_waviness.*ball:order:amplitude:phase"):
        Waviness(left_ball_waviness="1:2:1e-7")
    with pytest.raises(ParameterError, match=r"realism.waviness.right_ball_waviness.*out of range"):
        Waviness(right_ball_waviness="1:2:1.0:0")
    with pytest.raises(ParameterError, match=r"ball 9 does not exist"):
        build_problem(system(left_ball_waviness="9:2:1e-7:0"), OP, "none", fast_settings())


def test_spin_slot_only_with_ball_waviness():
    """omega_b = 2 pi f_b in the header only when a ball carries an even order (else 0: no spin rows)."""
    f_b, _ = frequencies()
    assert build_problem(system(left_ball_waviness=f"2:4:{A}:1"), OP, "none", fast_settings())[0][
        P_OMEGA_B
    ] == pytest.approx(2 * math.pi * f_b)
    assert build_problem(system(left_inner=f"7:{A}:0"), OP, "none", fast_settings())[0][P_OMEGA_B] == 0.0


WAVY = dict(
    race_amplitude=2e-7,
    ball_diameter_max=2.5e-7,
    ball_amplitude=5e-8,
    left_ball_waviness="3:2:1e-7:0.4; 5:6:3e-8:2.0",
)


@pytest.mark.parametrize(
    "friction, realism",
    [
        ("none", {}),
        (FrictionSpec("analytical", sharing="split"), {}),
        ("none", {"realism.ball_centrifugal": 1}),
        ("none", {"realism.ehl_film": 1, "realism.film_damping": 1}),
    ],
)
def test_kernel_and_reference_agree(friction, realism):
    """The kernel's rhs with ball waviness (powers of e^{i 2 omega_b t} from the rotated spin rows) equals
    the numpy reference (cosines of omega_b t), in the series loop, the 'split' loop, the per-ball
    equilibrium (half the diameter term to each contact) and the film loop with squeeze damping (the
    rate of the diameter term)."""
    sysw = replace_path(system(**WAVY), realism)
    p, _, y0 = build_problem(sysw, OP, friction, fast_settings())
    assert p[P_OMEGA_B] > 0
    y = y0 + np.random.default_rng(7).normal(0, 1e-9, y0.size)
    for t in (0.0, 3.1e-3):
        dy, _ = evaluate_rhs(t, y, p)
        ref, _ = rhs_numpy(t, y, p)
        np.testing.assert_allclose(dy, ref, rtol=1e-7, atol=1e-7 * np.abs(ref).max())


def test_profile_matches_the_definition():
    """solver.waviness.profile: dD_j(t) = 2 A cos(p omega_b t + phi) for an explicit even order on ball j."""
    w = system(left_ball_waviness="2:4:1e-7:0.5").realism.waviness
    theta = 2 * np.pi * np.arange(8) / 8
    prof = profile(w, 8, 0, theta, 0.0, spin_angle=0.3)
    expected = np.zeros(8)
    expected[1] = 2e-7 * math.cos(4 * 0.3 + 0.5)
    np.testing.assert_allclose(prof, expected, atol=1e-22)
