"""Ball centrifugal force with the per-ball two-contact equilibrium (physics-spec-realism section 3).

Sources of the check values: the addendum's section 3.6 (F_c per ball, the one-bearing pure-axial table,
the paper's case at 3000 r/min) and 3.5 (the reduction at zero speed, the potential property); the model
is Jones (1960) / Harris & Kotzalas (2007), the bearing and loads those of Liu (2021) as in the main spec.
"""

import math

import numpy as np
import pytest

from solver import FrictionSpec, OperatingPoint, SimulationSettings, liu2021, parameter_set, replace_path, simulate
from solver.api import build_problem
from solver.batch import simulate_batch
from solver.friction import bearing_friction_torque, get_model
from solver.geometry import (
    BALL_NEWTON_COLD,
    BALL_NEWTON_WARM,
    ball_contact_state,
    ball_equilibrium,
    ball_equilibrium_constants,
    bearing_constants,
    centrifugal_force,
)
from solver.integrate import evaluate_rhs
from solver.layout import N_DOF, P_A0, P_AL, P_AR, P_KB, P_RI, P_SR0, P_THETA0
from solver.reference import rhs_numpy
from solver.static import _contacts, solve_bearing

ON = {"realism.ball_centrifugal": 1}


@pytest.fixture(scope="module")
def system():
    return replace_path(liu2021(), ON)


@pytest.fixture(scope="module")
def bc(system):
    return bearing_constants(system.bearing, system.material)


def residual(s_r, s_a, x_r, x_a, k):
    """|Q_o n_o - Q_i n_i - (F_c, 0)| [N] of a ball centred at X (spec 3.2)."""
    q_i, _, ni_r, ni_a, _, q_o, _, no_r, no_a, _ = ball_contact_state(
        s_r, s_a, x_r, x_a, 0.0, 0.0, k.k_inner, k.k_outer, k.rho_inner, k.rho_outer
    )
    return math.hypot(q_o * no_r - q_i * ni_r - k.force, q_o * no_a - q_i * ni_a)


def solve_ball(s_r, s_a, k, x=(0.0, 0.0), warm=False, n_steps=BALL_NEWTON_COLD, tol=None):
    return ball_equilibrium(
        s_r,
        s_a,
        0.0,
        0.0,
        k.force,
        k.k_inner,
        k.k_outer,
        k.rho_inner,
        k.rho_outer,
        k.outer_share,
        k.outer_rise,
        k.ratio,
        k.tol if tol is None else tol,
        x[0],
        x[1],
        warm,
        n_steps,
    )


@pytest.mark.parametrize("speed, force", [(1000, 0.7428), (2000, 2.9710), (3000, 6.6848), (4000, 11.884)])
def test_centrifugal_force_per_ball(system, bc, speed, force):
    """Spec 3.6: F_c = m_b d_m omega_c^2 / 2 with m_b = 14.098 g (rho_b = 7850 kg/m^3)."""
    assert centrifugal_force(system.bearing, bc, 7850.0, speed) == pytest.approx(force, rel=1e-4)


TABLE = [  # F_a [N], n [r/min], Q_i, Q_o [N], alpha_i, alpha_o [deg] (spec 3.6)
    (70, 0, 65.739, 65.739, 7.649, 7.649),
    (70, 1000, 65.184, 65.920, 7.714, 7.628),
    (70, 2000, 63.542, 66.486, 7.915, 7.562),
    (70, 3000, 60.888, 67.511, 8.262, 7.447),
    (70, 4000, 57.364, 69.133, 8.774, 7.271),
    (35, 0, 36.127, 36.127, 6.956, 6.956),
    (35, 3000, 31.386, 38.017, 8.013, 6.608),
]


@pytest.mark.parametrize("f_a, speed, q_i, q_o, a_i, a_o", TABLE)
def test_pure_axial_table(system, bc, f_a, speed, q_i, q_o, a_i, a_o):
    """Spec 3.6 table, one bearing under pure axial load, by the single-bearing static solver (1e-3); both
    equilibrium equations of every ball hold to round-off and Z Q_i sin alpha_i = F_a."""
    eq = solve_bearing(system, axial_load=float(f_a), speed_rpm=float(speed))
    qi, qo = eq.ball_loads, eq.outer_ball_loads
    ai, ao = eq.contact_angles, eq.outer_angles
    assert qi == pytest.approx(np.full(8, q_i), rel=1e-3)
    assert qo == pytest.approx(np.full(8, q_o), rel=1e-3)
    assert np.degrees(ai) == pytest.approx(np.full(8, a_i), rel=1e-3)
    assert np.degrees(ao) == pytest.approx(np.full(8, a_o), rel=1e-3)
    fc = centrifugal_force(system.bearing, bc, 7850.0, speed)
    np.testing.assert_allclose(qo * np.cos(ao) - qi * np.cos(ai), fc, rtol=0, atol=1e-9)
    np.testing.assert_allclose(qo * np.sin(ao) - qi * np.sin(ai), 0.0, rtol=0, atol=1e-9)
    assert (qi * np.sin(ai)).sum() == pytest.approx(f_a, rel=1e-10)
    if speed:
        assert (qo - qi).min() > 0 and (ai > ao).all()  # inner larger, outer smaller (spec 3.1)


def test_zero_speed_reproduces_the_closed_form(system, bc):
    """Spec 3.5: the switch on at F_c = 0 gives Q_i = Q_o = K_b (A - A0)^1.5 and alpha_i = alpha_o within
    1e-9 relative, in the static solver and in the kernel's right-hand side."""
    off = solve_bearing(liu2021(), radial_load=120.0, axial_load=30.0, moment=0.5)
    on = solve_bearing(system, radial_load=120.0, axial_load=30.0, moment=0.5, speed_rpm=0.0)
    np.testing.assert_allclose(on.ball_loads, off.ball_loads, rtol=1e-9, atol=1e-9 * off.ball_loads.max())
    np.testing.assert_allclose(on.outer_ball_loads, off.ball_loads, rtol=1e-9, atol=1e-9 * off.ball_loads.max())
    np.testing.assert_allclose(on.contact_angles, off.contact_angles, rtol=1e-9)
    np.testing.assert_allclose(on.outer_angles, off.contact_angles, rtol=1e-9)
    op = OperatingPoint(speed_rpm=0.0, force_x=50.0, force_y=50.0, force_z=50.0)
    p_off, _, y0 = build_problem(liu2021(), op, "skf", SimulationSettings())
    p_on, _, y_on = build_problem(system, op, "skf", SimulationSettings())
    np.testing.assert_allclose(y_on, y0, rtol=1e-8, atol=1e-16)
    y = y0.copy()
    y[:N_DOF] *= 1.05  # off the equilibrium, so that the forces are not ~0
    dy_off, _ = evaluate_rhs(0.0, y, p_off)
    dy_on, _ = evaluate_rhs(0.0, y, p_on)
    np.testing.assert_allclose(dy_on, dy_off, rtol=1e-9, atol=1e-9 * np.abs(dy_off).max())


def test_newton_counts_reach_the_tolerance(system, bc):
    """The fixed step counts of solver.geometry (spec 3.2: force residual below 1e-10 N): from the cold
    start within BALL_NEWTON_COLD steps over random ring positions, speeds and loads; from the warm start
    along a ball's path through a radially loaded bearing (the steps an RK4 run takes) within
    BALL_NEWTON_WARM, including the balls that enter and leave the load zone."""
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(400):
        k = ball_equilibrium_constants(system, bc, float(rng.choice([0, 300, 1000, 3000, 6000])))
        ang = rng.uniform(-0.5, 0.5)
        length = bc.a0 + rng.uniform(-5e-6, 6e-5) * rng.uniform() ** 2
        s_r, s_a = length * math.cos(ang), length * math.sin(ang)
        x_r, x_a, _, _ = solve_ball(s_r, s_a, k, tol=0.0)
        worst = max(worst, residual(s_r, s_a, x_r, x_a, k))
    assert worst < 1e-10
    eq = solve_bearing(liu2021(), radial_load=200.0)
    ux, uz = eq.displacement[0], eq.displacement[2]
    s_r0 = bc.a0 * math.cos(bc.alpha0)
    for speed, dt in ((1000.0, 2.5e-5), (3000.0, 1e-5), (3000.0, 5e-5)):
        k = ball_equilibrium_constants(system, bc, speed)
        step = 2.0 * math.pi * speed / 60.0 * bc.cage_ratio() * dt / 2.0  # a half RK step of the cage
        x, worst, loads = (0.0, 0.0), 0.0, []
        for i in range(int(2.0 * math.pi / step) + 1):
            s_r = s_r0 + ux * math.cos(i * step)
            out = solve_ball(s_r, uz, k, x, warm=i > 0, n_steps=BALL_NEWTON_COLD if i == 0 else BALL_NEWTON_WARM)
            x = out[:2]
            loads.append(out[3][0])
            worst = max(worst, residual(s_r, uz, *x, k))
        assert worst < 1e-10 + 5e-12  # the tolerance, up to the rounding of the residual itself (~1e-12 N)
        assert min(loads) == 0.0 < max(loads)  # the path crosses the edge of the load zone


def potential(x, bc, k, cos_t, sin_t):
    """Pi(u) = sum_j min_X V_j(X; u) [J] of a bearing at axial position 0 (spec 3.5)."""
    total = 0.0
    s_r0 = bc.a0 * math.cos(bc.alpha0)
    for c, s in zip(cos_t, sin_t):
        s_r = s_r0 + x[0] * c + x[1] * s
        s_a = x[2] + bc.r_inner_centre * (x[3] * s - x[4] * c)
        x_r, x_a, _, state = solve_ball(s_r, s_a, k, tol=0.0)
        total += 0.4 * state[0] * state[1] + 0.4 * state[5] * state[6] - k.force * x_r
    return total


def test_ring_force_is_the_gradient_of_the_minimised_potential(system, bc):
    """Spec 3.5 (envelope theorem): the ring's force and moment are -dPi/du by central differences."""
    k = ball_equilibrium_constants(system, bc, 3000.0)
    th = np.arange(8) * 2 * np.pi / 8 + 0.3
    cos_t, sin_t = np.cos(th), np.sin(th)
    x = np.array([8e-6, -3e-6, 12e-6, 2e-5, -4e-5])
    force = _contacts(x, bc, cos_t, sin_t, k.as_tuple())[3]
    for i, h in enumerate((1e-9, 1e-9, 1e-9, 1e-8, 1e-8)):
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        grad = (potential(xp, bc, k, cos_t, sin_t) - potential(xm, bc, k, cos_t, sin_t)) / (2 * h)
        assert -grad == pytest.approx(force[i], rel=2e-6, abs=1e-6 * np.abs(force[:3]).max())


@pytest.mark.parametrize("friction", ["none", FrictionSpec("analytical", sharing="split"), "skf"])
def test_kernel_and_reference_agree(system, friction):
    """The kernel's right-hand side (fixed Newton counts, cold start) and the scipy reference's own
    per-ball Newton with line search give the same derivatives, with waviness, near and off the start."""
    wavy = replace_path(system, {"realism.waviness.race_amplitude": 0.2e-6, "realism.waviness.ball_diameter_max": 2e-7})
    op = OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=5.0)
    p, _, y0 = build_problem(wavy, op, friction, SimulationSettings())
    rng = np.random.default_rng(1)
    for t, scale in ((0.0, 0.0), (1.3e-3, 2e-7), (4.1e-3, 1e-6)):
        y = y0.copy()
        y[:N_DOF] += scale * rng.standard_normal(N_DOF) * np.r_[1, 1, 1, 0.01, 0.01, 1, 1, 1, 1, 1, 1]
        y[N_DOF:] += scale * 100 * rng.standard_normal(N_DOF)
        dy_k, aux = evaluate_rhs(t, y, p)
        dy_r, info = rhs_numpy(t, y, p)
        # accelerations [m/s^2, rad/s^2]: 1e-7 is 0.4 uN on the rotor, what a ball residual of 1e-10 N can
        # leave in a ball's loads along the soft direction of its equilibrium (the outer contact's Q_o/L_o)
        np.testing.assert_allclose(dy_k[N_DOF:], dy_r[N_DOF:], rtol=1e-8, atol=1e-7)
        assert np.abs(dy_r[N_DOF:]).max() > 1e3 * scale  # off the start, the forces are not ~0
        for b in range(2):
            assert aux[b] == pytest.approx(info[b][0], rel=1e-9, abs=1e-15)  # friction torque
            assert aux[2 + b] == pytest.approx(info[b][1], rel=1e-9)  # max inner-contact load


def test_housing_takes_the_outer_contacts(system):
    """Spec 3.2: the housing receives +Q_o n_o, the rotor -Q_i n_i; with equal F_c on equally spaced
    balls the two resultants agree (to round-off), but a single ball differs from it by F_c radially."""
    op = OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=50.0)
    p, bc, y0 = build_problem(system, op, "none", SimulationSettings())
    k = ball_equilibrium_constants(system, bc, 3000.0)
    th = np.arange(8) * 2 * np.pi / 8 + p[P_THETA0]
    a = p[P_AL]
    rel = np.array([y0[0] + a * y0[4] - y0[5], y0[1] - a * y0[3] - y0[6], y0[2] - y0[7], y0[3], y0[4]])
    q, ca, sa, ring, q_o, co, so = _contacts(rel, bc, np.cos(th), np.sin(th), k.as_tuple(), outer=True)
    housing = np.array([(q_o * co * np.cos(th)).sum(), (q_o * co * np.sin(th)).sum(), (q_o * so).sum()])
    np.testing.assert_allclose(housing, -ring[:3], atol=1e-9)
    np.testing.assert_allclose(q_o * co - q * ca, k.force, atol=1e-9)
    assert p[P_AR] > 0 and p[P_RI] > 0 and p[P_KB] > 0 and p[P_SR0] < p[P_A0]


def test_warm_start_does_not_change_results_beyond_the_tolerance(system):
    """Spec 6: the per-ball positions are algebraic unknowns. The accelerations a run stores (first RK
    stage, warm-started from the previous stage's solution of each ball) equal the right-hand side
    evaluated afresh (cold start) at the stored states, within what the 1e-10 N force tolerance allows."""
    op = OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=0.0)
    st = SimulationSettings(dt=2.5e-5, t_end=0.006, t_settle=0.002, store_signals=True, f_max=2000.0)
    res = simulate(system, op, "analytical", st)
    p, _, _ = build_problem(system, op, "analytical", st)
    sig = res.signals
    names = ("x_r", "y_r", "z_r", "theta_x", "theta_y", "x_hL", "y_hL", "z_hL", "x_hR", "y_hR", "z_hR")
    worst = 0.0
    for i in range(0, sig["time"].size, 17):
        y = np.r_[[sig[n][i] for n in names], [sig[n + "_dot"][i] for n in names]]
        dy, _ = evaluate_rhs(sig["time"][i], y, p)
        worst = max(worst, abs(dy[N_DOF + 3] - sig["theta_x_ddot"][i]))
    # 16 balls at 1e-10 N, lever arms < 0.2 m, I_x = 0.5177 kg m^2: about 1e-9 rad/s^2 at most
    assert worst < 1e-8 < 1e-3 * res.scalars["rms_theta_x_ddot"]


def test_lane_without_the_option_is_unchanged_beside_one_with_it():
    """The option is evaluated per block; a case without it computed in the same block as one with it
    gives its numbers bit for bit (the golden test keeps the numbers of a block without it)."""
    op = OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=0.0)
    st = SimulationSettings(dt=5e-5, t_end=0.02, t_settle=0.01)
    spec = FrictionSpec("analytical", sharing="split")
    alone = simulate_batch([(liu2021(), op, spec)], st)[0]
    mixed = simulate_batch([(liu2021(), op, spec), (replace_path(liu2021(), ON), op, spec)], st)
    assert mixed[0].scalars == alone.scalars
    assert mixed[1].scalars["rms_theta_x_ddot"] != alone.scalars["rms_theta_x_ddot"]


def test_a_case_does_not_depend_on_how_many_newton_steps_its_neighbours_need(system):
    """The per-ball Newton iteration of a block ends at the first step that moves none of its lanes
    (solver.dynamics.centrifugal_loop), so a light case shares its steps with a heavily loaded, fast one
    whose balls need more; a lane that has stopped recomputes the same numbers, and the case gives bit for
    bit what it gives alone. The rolling resistance's sums come from the same state and are checked with it."""
    st = SimulationSettings(dt=2.5e-5, t_end=0.01, t_settle=0.005)
    light = OperatingPoint(speed_rpm=1000.0, force_x=20.0, force_y=0.0, force_z=40.0)
    heavy = OperatingPoint(speed_rpm=6000.0, force_x=2000.0, force_y=-800.0, force_z=2.0)
    realistic = parameter_set("liu2021_realistic")
    alone = simulate_batch([(realistic, light, "analytical")], st)[0]
    mixed = simulate_batch([(realistic, light, "analytical"), (realistic, heavy, "analytical")], st)
    assert mixed[0].scalars == alone.scalars
    assert mixed[1].scalars["rms_theta_x_ddot"] > 10.0 * alone.scalars["rms_theta_x_ddot"]


def test_analytical_friction_takes_the_outer_loads_at_the_outer_contacts(system, bc):
    """Spec 3.2: the analytical model's inner terms take Q_i, its outer terms Q_o (hysteresis and slip
    with their own semi-axes); the empirical models take the inner-contact resultant only."""
    eq = solve_bearing(system, axial_load=70.0, speed_rpm=3000.0)
    qi, qo = eq.ball_loads, eq.outer_ball_loads
    c = get_model("analytical").default_coefficients()
    r = system.bearing.ball_diameter / 2
    d_b, dm = system.bearing.ball_diameter, system.bearing.pitch_diameter
    hyst = 2 * c.hysteresis / (3 * math.pi * r) * dm / 2
    m_e = hyst * (bc.inner.b_coef * (qi ** (4 / 3)).sum() + bc.outer.b_coef * (qo ** (4 / 3)).sum())
    si = 0.08 * c.mu_slip * (bc.inner.a_coef / r) ** 2
    so = 0.08 * c.mu_slip * (bc.outer.a_coef / r) ** 2
    m_s = si * (dm - d_b) / 2 * (qi ** (5 / 3)).sum() + so * (dm + d_b) / 2 * (qo ** (5 / 3)).sum()
    t = bearing_friction_torque("analytical", system, 3000.0, 0.0, 70.0)
    assert t.components["hysteresis"] == pytest.approx(m_e, rel=1e-12)
    assert t.components["slip"] == pytest.approx(m_s, rel=1e-12)
    same = bearing_friction_torque("analytical", system, 3000.0, 0.0, 70.0, ball_loads=qi, outer_ball_loads=qi)
    assert same.components["hysteresis"] < t.components["hysteresis"]


def test_realistic_set_has_the_option_on():
    """Spec 7: liu2021_realistic has the ball centrifugal force on with rho_b = 7850 kg/m^3."""
    r = parameter_set("liu2021_realistic").realism
    assert r.ball_centrifugal == 1 and r.ball_density == 7850.0
    assert liu2021().realism.ball_centrifugal == 0


def test_parameters_are_validated_with_units():
    from solver import ParameterError, field_info

    with pytest.raises(ParameterError, match=r"realism.ball_centrifugal = 2 is out of range; allowed \[0, 1\]"):
        replace_path(liu2021(), {"realism.ball_centrifugal": 2})
    with pytest.raises(ParameterError, match=r"realism.ball_density = 0"):
        replace_path(liu2021(), {"realism.ball_density": 0.0})
    assert field_info(liu2021(), "realism.ball_density")["unit"] == "kg/m^3"
    assert field_info(liu2021(), "realism.ball_newton_tol")["unit"] == "N"


def test_papers_case_at_3000_rpm():
    """Spec 3.6, paper's case F = (50, 50, 50) N at 3000 r/min with only this switch on: the smallest
    static inner-contact load falls from 19.86 to 15.83 N, the theta_x RMS rises from 7.7e-7 to about
    1.0e-4 rad/s^2 and the dominant line stays at BPFO (153.79 Hz; 5 Hz bins here). A short run: 0.1 s
    settling, 0.2 s window at the fast preset's dt."""
    op = OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=50.0)
    st = SimulationSettings(dt=2.5e-5, t_end=0.3, t_settle=0.1)
    out = {}
    for name, system in (("off", liu2021()), ("on", replace_path(liu2021(), ON))):
        p, bc, y0 = build_problem(system, op, "none", st)
        k = ball_equilibrium_constants(system, bc, 3000.0)
        th = np.arange(8) * 2 * np.pi / 8 + p[P_THETA0]
        smallest = np.inf
        for b, a in enumerate((p[P_AL], p[P_AR])):
            h = 5 + 3 * b
            rel = np.array([y0[0] + a * y0[4] - y0[h], y0[1] - a * y0[3] - y0[h + 1], y0[2] - y0[h + 2], y0[3], y0[4]])
            bcf = k.as_tuple() if system.realism.ball_centrifugal else None
            smallest = min(smallest, _contacts(rel, bc, np.cos(th), np.sin(th), bcf)[0].min())
        res = simulate(system, op, "none", st).scalars
        out[name] = (smallest, res["rms_theta_x_ddot"], res["peak_freq_theta_x_ddot"], res["f_bpfo"])
    assert out["off"][0] == pytest.approx(19.86, abs=0.01)
    assert out["on"][0] == pytest.approx(15.83, abs=0.01)
    assert out["off"][1] == pytest.approx(7.7e-7, rel=0.05)
    assert out["on"][1] == pytest.approx(1.0e-4, rel=0.1)
    assert abs(out["on"][2] - out["on"][3]) <= 5.0
