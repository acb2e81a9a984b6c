"""The EHL film inside the per-ball centrifugal equilibrium (physics-spec-realism 4.3, "with section 3").

Each contact separately: Q_c = K_c (Delta_c + h_c,c(Q_c))^1.5 inside the per-ball Newton of section 3.2,
with K = K_c and h_f = h_c,c(Q_f) per contact and Delta_c the contact's geometric approach (not clamped:
a contact carries load down to Delta_c = -h_f,c). Sources of the check values: the addendum's section 4.9
(one bearing, 70 N pure axial, 3000 r/min, film and centrifugal force on: Q_i = 139.72 N, alpha_i = 3.590
deg), 4.8 (zero speed: the existing law), 4.3 (the forces derive from a potential, the series law of a
ball without F_c) and 3.2/3.5 (equilibrium, the envelope theorem, the solver tolerance 1e-10 N).
"""

import dataclasses
import math

import numpy as np
import pytest

from solver import FrictionSpec, OperatingPoint, SimulationSettings, liu2021, parameter_set, replace_path
from solver.api import build_problem
from solver.batch import simulate_batch
from solver.ehl import film_load, film_potential
from solver.geometry import (
    BALL_NEWTON_COLD,
    BALL_NEWTON_WARM,
    ball_contact_state_film,
    ball_equilibrium_constants,
    ball_equilibrium_film,
    bearing_constants,
    centrifugal_force,
)
from solver.integrate import evaluate_rhs
from solver.layout import N_DOF
from solver.reference import rhs_numpy
from solver.static import _contacts, solve_bearing

BOTH = {"realism.ball_centrifugal": 1, "realism.ehl_film": 1}


@pytest.fixture(scope="module")
def system():
    return replace_path(liu2021(), BOTH)


@pytest.fixture(scope="module")
def bc(system):
    return bearing_constants(system.bearing, system.material)


def residual(s_r, s_a, x_r, x_a, k):
    """|Q_o n_o - Q_i n_i - (F_c, 0)| [N] of a ball centred at X with the film laws (spec 3.2, 4.3)."""
    q_i, _, ni_r, ni_a, _, q_o, _, no_r, no_a, _ = ball_contact_state_film(
        s_r, s_a, x_r, x_a, 0.0, 0.0, k.k_inner, k.k_outer, k.rho_inner, k.rho_outer, *k.film_tuple()
    )
    return math.hypot(q_o * no_r - q_i * ni_r - k.force, q_o * no_a - q_i * ni_a)


def solve_ball(s_r, s_a, k, x=(0.0, 0.0), warm=False, n_steps=BALL_NEWTON_COLD, tol=None):
    return ball_equilibrium_film(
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
        *k.film_tuple(),
        x[0],
        x[1],
        warm,
        n_steps,
    )


def test_pure_axial_load_with_film_and_centrifugal_force(system, bc):
    """Spec 4.9: one bearing, 70 N pure axial, 3000 r/min, film and centrifugal force on: Q_i = 139.72 N,
    alpha_i = 3.590 deg (to the stated decimals), by the single-bearing static solver (the API of the dry
    section 3.6 table); every ball satisfies both equilibrium equations and Z Q_i sin alpha_i = F_a."""
    eq = solve_bearing(system, axial_load=70.0, speed_rpm=3000.0)
    qi, qo = eq.ball_loads, eq.outer_ball_loads
    ai, ao = eq.contact_angles, eq.outer_angles
    np.testing.assert_allclose(qi, 139.72, rtol=0, atol=0.005)
    np.testing.assert_allclose(np.degrees(ai), 3.590, rtol=0, atol=0.0005)
    fc = centrifugal_force(system.bearing, bc, 7850.0, 3000.0)
    np.testing.assert_allclose(qo * np.cos(ao) - qi * np.cos(ai), fc, rtol=0, atol=1e-9)
    np.testing.assert_allclose(qo * np.sin(ao) - qi * np.sin(ai), 0.0, rtol=0, atol=1e-9)
    assert (qi * np.sin(ai)).sum() == pytest.approx(70.0, rel=1e-10)
    assert (qo > qi).all() and (ai > ao).all()  # spec 3.1: outer load larger, inner angle larger


def test_zero_speed_reduces_to_the_dry_ball(system):
    """Spec 4.8: the film on at zero speed (h = 0) is the existing law exactly: the film ball equals the dry
    per-ball equilibrium within 1e-9, in the static solver and in the kernel's right-hand side."""
    dry = replace_path(liu2021(), {"realism.ball_centrifugal": 1})
    kw = dict(radial_load=120.0, axial_load=30.0, moment=0.5, speed_rpm=0.0)
    a, b = solve_bearing(system, **kw), solve_bearing(dry, **kw)
    scale = b.ball_loads.max()
    np.testing.assert_allclose(a.ball_loads, b.ball_loads, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_allclose(a.outer_ball_loads, b.outer_ball_loads, rtol=1e-9, atol=1e-9 * scale)
    np.testing.assert_allclose(a.contact_angles, b.contact_angles, rtol=1e-9)
    np.testing.assert_allclose(a.outer_angles, b.outer_angles, rtol=1e-9)
    op = OperatingPoint(speed_rpm=0.0, force_x=50.0, force_y=50.0, force_z=50.0)
    p_dry, _, y0 = build_problem(dry, op, "skf", SimulationSettings())
    p_film, _, y_film = build_problem(system, op, "skf", SimulationSettings())
    np.testing.assert_allclose(y_film, y0, rtol=1e-8, atol=1e-16)
    y = y0.copy()
    y[:N_DOF] *= 1.05
    dy_dry, _ = evaluate_rhs(0.0, y, p_dry)
    dy_film, _ = evaluate_rhs(0.0, y, p_film)
    np.testing.assert_allclose(dy_film, dy_dry, rtol=1e-9, atol=1e-9 * np.abs(dy_dry).max())


@pytest.mark.parametrize("speed", [1000.0, 3000.0])
def test_without_centrifugal_force_the_ball_is_the_series_film_law(system, bc, speed):
    """Spec 4.3: with F_c = 0 the per-contact laws in series are the series film law
    (Q/K_b)^(2/3) = A - A0 + h_c,i(Q) + h_c,o(Q) (both films scale as max(Q, Q_f)^-0.067, K_b^(-2/3) =
    K_i^(-2/3) + K_o^(-2/3)): Q_i = Q_o = the series law's Q (1e-9), the ball on the line of centres."""
    from solver.layout import P_EHL_HF, P_EHL_XF, film_slots

    # F_c = 0 at this speed's films (outer_rise: the film law's outer approach under F_c = 0 from lift-off, 0)
    k = dataclasses.replace(ball_equilibrium_constants(system, bc, speed), force=0.0, outer_rise=0.0)
    slots = film_slots(system, bc, 2 * math.pi * speed / 60)
    for delta in (-7e-6, -2e-6, 0.0, 1e-6, 5e-6):
        ang = 0.13
        length = bc.a0 + delta
        s_r, s_a = length * math.cos(ang), length * math.sin(ang)
        _, _, _, state = solve_ball(s_r, s_a, k, tol=0.0)
        q_series, _ = film_load(delta, bc.stiffness, slots[P_EHL_HF], slots[P_EHL_XF])
        assert state[0] == pytest.approx(q_series, rel=1e-9, abs=1e-9)
        assert state[5] == pytest.approx(q_series, rel=1e-9, abs=1e-9)
        if q_series > 0:
            assert math.atan2(state[3], state[2]) == pytest.approx(ang, abs=1e-9)


def test_newton_counts_reach_the_tolerance(system, bc):
    """The fixed step counts of solver.geometry with the film (spec 3.2: force residual below 1e-10 N): from
    the cold start within BALL_NEWTON_COLD steps over random ring positions, speeds and loads (inner contact
    open, near its lift-off at -h_f,i, below and above the load floor); from the warm start along a ball's
    path through a radially and axially loaded ring (the steps an RK4 run takes) within BALL_NEWTON_WARM,
    including the balls that enter and leave the load zone. As for the dry ball (docs/solver.md), a ball
    leaving the load zone with an axial offset at the coarse step keeps more after the warm steps (u_x =
    20 um, dt = 5e-5 s: 4.7e-9 N at u_z = 3 um, dry below 1e-10 N; 7.7e-3 N at u_z = 10 um, dry 1.8e-3 N):
    near its lift-off the inner contact's K e^1.5 is approached only linearly."""
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(400):
        k = ball_equilibrium_constants(system, bc, float(rng.choice([0, 300, 1000, 3000, 6000])))
        ang = rng.uniform(-0.5, 0.5)
        length = bc.a0 + rng.uniform(-12e-6, 6e-5) * rng.uniform() ** 2
        s_r, s_a = length * math.cos(ang), length * math.sin(ang)
        x_r, x_a, _, _ = solve_ball(s_r, s_a, k, tol=0.0)
        worst = max(worst, residual(s_r, s_a, x_r, x_a, k))
    assert worst < 1e-10
    s_r0 = bc.a0 * math.cos(bc.alpha0)
    for speed, dt, ux, uz in ((1000.0, 2.5e-5, 1.2e-5, 0.0), (3000.0, 1e-5, 2e-5, 5e-6), (3000.0, 5e-5, 2e-5, 0.0)):
        k = ball_equilibrium_constants(system, bc, speed)
        step = 2.0 * math.pi * speed / 60.0 * bc.cage_ratio() * dt / 2.0  # a half RK step of the cage
        x, worst, loads = (0.0, 0.0), 0.0, []
        for i in range(int(2.0 * math.pi / step) + 1):
            s_r = s_r0 + ux * math.cos(i * step)
            out = solve_ball(s_r, uz, k, x, warm=i > 0, n_steps=BALL_NEWTON_COLD if i == 0 else BALL_NEWTON_WARM)
            x = out[:2]
            loads.append(out[3][0])
            worst = max(worst, residual(s_r, uz, *x, k))
        assert worst < 1e-10 + 5e-12  # the tolerance, up to the rounding of the residual itself
        assert min(loads) == 0.0 < max(loads)  # the path crosses the edge of the load zone


def test_a_step_down_across_the_film_floor_does_not_cycle(system, bc):
    """Spec 3.2 with 4.3: the per-ball Newton must converge to the 1e-10 N tolerance where the inner contact's
    root lies just below its film floor (Q_i < Q_f = 5 N) and the start above it. The film law's stiffness drops
    by 1 + 0.1005 h/x (3.5 here) at the floor point, and up to solver 1.7.4 this ball (from a run at 2 kN radial,
    6000 r/min) cycled through Q_i = 0, 5.0 and 5.7 N with a residual of 2.6-5.4 N whatever the step count;
    solver.geometry.floor_cut stops such a step just below the floor point. The reference's Newton with
    backtracking (solver.reference.ball_equilibrium_film_numpy) gives the same root. Then random ring
    positions around the inner floor at 4500 and 9000 r/min, all within BALL_NEWTON_COLD steps."""
    from solver.layout import P_BCF_FC
    from solver.reference import ball_equilibrium_film_numpy

    k = ball_equilibrium_constants(system, bc, 6000.0)
    s_r, s_a = 5.829965116332422e-4, 1.2607671240706825e-5  # the inner-groove centre [m]
    x_r, x_a, res, state = solve_ball(s_r, s_a, k)
    assert res < 1e-10 and residual(s_r, s_a, x_r, x_a, k) < 1e-10 + 5e-12
    p, _, _ = build_problem(system, OperatingPoint(speed_rpm=6000.0, force_x=2000.0), "none", SimulationSettings())
    assert p[P_BCF_FC] == k.force
    ref = ball_equilibrium_film_numpy(np.array([s_r]), np.array([s_a]), np.zeros(1), np.zeros(1), p)
    assert 0.5 < state[0] < 5.0
    assert state[0] == pytest.approx(ref[0][0], rel=1e-9)
    # random ring positions that put the inner contact near its floor (1.7.4: 0.1-0.2 % of them above 6000 r/min
    # missed the tolerance, by up to 47 N)
    rng = np.random.default_rng(5)
    for speed in (4500.0, 9000.0):
        k = ball_equilibrium_constants(system, bc, speed)
        h_fi = k.film_tuple()[0]
        worst = 0.0
        for _ in range(1500):
            ang = rng.uniform(-0.3, 0.3)
            length = bc.a0 + rng.uniform(-3.0 * h_fi, 3.0 * h_fi + 2e-6)
            worst = max(worst, solve_ball(length * math.cos(ang), length * math.sin(ang), k)[2])
        assert worst < 1e-10, speed


def potential(x, bc, k, cos_t, sin_t):
    """Pi(u) = sum_j min_X V_j(X; u), V = Pi_o(Delta_o) + Pi_i(Delta_i) - F_c X_r [J] with the film laws'
    potentials (solver.ehl.film_potential, closed form; spec 4.3 and 3.5)."""
    h_fi, x_fi, h_fo, x_fo = k.film_tuple()
    total = 0.0
    s_r0 = bc.a0 * math.cos(bc.alpha0)
    for c, s in zip(cos_t, sin_t):
        s_r = s_r0 + x[0] * c + x[1] * s
        s_a = x[2] + bc.r_inner_centre * (x[3] * s - x[4] * c)
        x_r, x_a, _, state = solve_ball(s_r, s_a, k, tol=0.0)
        d_o = state[9] - k.rho_outer
        d_i = state[4] - k.rho_inner
        total += film_potential(d_o, k.k_outer, h_fo, x_fo) + film_potential(d_i, k.k_inner, h_fi, x_fi)
        total -= k.force * x_r
    return total


def test_ring_force_is_the_gradient_of_the_contact_potential(system, bc):
    """Spec 4.3 and 3.5 (envelope theorem): with the film inside the ball equilibrium the ring's force and
    moment are still -dPi/du, by central differences of the minimised potential (balls below and above the
    load floor, one near lift-off)."""
    k = ball_equilibrium_constants(system, bc, 3000.0)
    th = np.arange(8) * 2 * np.pi / 8 + 0.3
    cos_t, sin_t = np.cos(th), np.sin(th)
    x = np.array([8e-6, -3e-6, 6e-6, 2e-5, -4e-5])
    q = _contacts(x, bc, cos_t, sin_t, k.as_tuple() + k.film_tuple())[0]
    assert q.min() < 5.0 < q.max()  # both sides of the floor Q_f = 5 N
    force = _contacts(x, bc, cos_t, sin_t, k.as_tuple() + k.film_tuple())[3]
    for i, h in enumerate((1e-9, 1e-9, 1e-9, 1e-8, 1e-8)):
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        grad = (potential(xp, bc, k, cos_t, sin_t) - potential(xm, bc, k, cos_t, sin_t)) / (2 * h)
        assert -grad == pytest.approx(force[i], rel=2e-6, abs=1e-6 * np.abs(force[:3]).max())


@pytest.mark.parametrize("friction", ["none", FrictionSpec("analytical", sharing="split"), "skf"])
def test_kernel_and_reference_agree(system, friction):
    """The kernel's right-hand side (film ball: fixed Newton counts, film law by Householder steps) and the
    scipy reference's own per-ball Newton with line search and the film law by bisection give the same
    derivatives, with waviness, near and off the start state."""
    wavy = replace_path(system, {"realism.waviness.race_amplitude": 0.2e-6, "realism.waviness.ball_diameter_max": 2e-7})
    op = OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=5.0)
    p, _, y0 = build_problem(wavy, op, friction, SimulationSettings())
    rng = np.random.default_rng(1)
    for t, scale in ((0.0, 0.0), (1.3e-3, 2e-7), (4.1e-3, 1e-6), (2.2e-3, 1e-5)):
        y = y0.copy()
        y[:N_DOF] += scale * rng.standard_normal(N_DOF) * np.r_[1, 1, 1, 0.01, 0.01, 1, 1, 1, 1, 1, 1]
        y[N_DOF:] += scale * 100 * rng.standard_normal(N_DOF)
        dy_k, aux = evaluate_rhs(t, y, p)
        dy_r, info = rhs_numpy(t, y, p)
        # as in tests/test_ball_centrifugal.py: 1e-7 m/s^2 is what a ball residual of 1e-10 N can leave
        np.testing.assert_allclose(dy_k[N_DOF:], dy_r[N_DOF:], rtol=1e-8, atol=1e-7)
        assert np.abs(dy_r[N_DOF:]).max() > 1e3 * scale
        for b in range(2):
            assert aux[b] == pytest.approx(info[b][0], rel=1e-9, abs=1e-15)
            assert aux[2 + b] == pytest.approx(info[b][1], rel=1e-9)


@pytest.mark.parametrize(
    "film, dt, speed, load, settle, n",
    [
        (True, 5e-5, 1000.0, 300.0, 0.01, 400),
        (False, 2.5e-5, 1000.0, 300.0, 0.01, 400),
        (True, 5e-5, 6000.0, 2000.0, 0.01 + 590 * 5e-5, 40),
    ],
)
def test_each_rk_step_equals_one_taken_with_cold_started_balls(system, film, dt, speed, load, settle, n):
    """Spec 6: the per-ball positions are algebraic unknowns, so every RK stage must solve them to the 1e-10 N
    tolerance, not only the stored first stage. Each stored step of a run (warm-started per-ball Newton in
    every stage, solver.dynamics.centrifugal_loop) is taken again from its stored state with four right-hand
    sides evaluated from the cold start (solver.integrate.evaluate_rhs); the velocities must agree to what the
    tolerance allows: 16 balls x 1e-10 N over the 3.5 kg rotor, times dt = 5e-5 s, ~2e-14 m/s. The case is the
    film golden case (300 N radial at 1000 r/min, dt 5e-5 s): balls cross the edge of the load zone, where
    the film's inner contact is approached slowly; and the dry ball at the fast preset's dt. Up to solver
    1.7.3 (4 warm moves) stages 2-4 left such balls unconverged: 1.2e-8 (film) and 1.7e-8 m/s (dry) here,
    and the runs' RMS were 3.5e-3 and 2.8e-3 off; 1.7.4 allows 8 moves (the iteration ends as soon as no
    ball moves, so converged balls cost no more). The third case (film, 2 kN radial, 6000 r/min) has balls whose
    inner contact crosses the film floor: up to 1.7.4 their Newton could cycle (3.6e-5 m/s in the steps 14 and
    30 of this window; test_a_step_down_across_the_film_floor_does_not_cycle)."""
    case = system if film else replace_path(liu2021(), {"realism.ball_centrifugal": 1})
    op = OperatingPoint(speed_rpm=speed, force_x=load, force_y=0.0, force_z=0.0)
    st = SimulationSettings(dt=dt, t_end=settle + n * dt, t_settle=settle, store_signals=True)
    res = simulate_batch([(case, op, "none")], st)[0]
    p, _, _ = build_problem(case, op, "none", st)
    sig = res.signals
    names = ("x_r", "y_r", "z_r", "theta_x", "theta_y", "x_hL", "y_hL", "z_hL", "x_hR", "y_hR", "z_hR")
    t = sig["time"]
    y_all = np.array([[sig[n][i] for n in names] + [sig[n + "_dot"][i] for n in names] for i in range(t.size)])
    h = st.dt
    worst = 0.0
    for i in range(t.size - 1):
        y = y_all[i]
        k1, _ = evaluate_rhs(t[i], y, p)
        k2, _ = evaluate_rhs(t[i] + h / 2, y + h / 2 * k1, p)
        k3, _ = evaluate_rhs(t[i] + h / 2, y + h / 2 * k2, p)
        k4, _ = evaluate_rhs(t[i] + h, y + h * k3, p)
        y_next = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        worst = max(worst, np.abs(y_next[N_DOF:] - y_all[i + 1][N_DOF:]).max())
    assert worst < 1e-12


def test_lanes_beside_a_film_ball_lane():
    """The option is evaluated per block: a film-only lane beside a lane with film and centrifugal force keeps
    its numbers bit for bit (its own series film loop); a centrifugal-only lane, computed there by the film
    variant with zero film (the dry law exactly, only the step limit written differently), agrees to 1e-9."""
    op = OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=0.0)
    st = SimulationSettings(dt=5e-5, t_end=0.02, t_settle=0.01)
    film = replace_path(liu2021(), {"realism.ehl_film": 1})
    dry_cf = replace_path(liu2021(), {"realism.ball_centrifugal": 1})
    both = replace_path(liu2021(), BOTH)
    alone = simulate_batch([(film, op, "none"), (dry_cf, op, "none")], st)
    mixed = simulate_batch([(film, op, "none"), (dry_cf, op, "none"), (both, op, "none")], st)
    alone_film = simulate_batch([(film, op, "none")], st)[0]
    alone_cf = simulate_batch([(dry_cf, op, "none")], st)[0]
    assert mixed[0].scalars == alone_film.scalars == alone[0].scalars
    for key, value in alone_cf.scalars.items():
        if isinstance(value, float) and math.isfinite(value) and "phase" not in key:
            assert mixed[1].scalars[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key
    assert mixed[2].scalars["rms_theta_x_ddot"] != mixed[0].scalars["rms_theta_x_ddot"]


def test_realistic_ehl_set_static_loads():
    """Spec 7: liu2021_realistic_ehl has the ball centrifugal force on with the film; paper's case
    F = (50, 50, 50) N at 3000 r/min: static inner-contact loads 90-140 N (film preload), within about 10%."""
    from solver.static import solve_system

    s = parameter_set("liu2021_realistic_ehl")
    assert s.realism.ball_centrifugal == 1 and s.realism.ehl_film == 1 and s.realism.film_damping == 0
    op = OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=50.0)
    p, bc, _ = build_problem(s, op, "none", SimulationSettings())
    loads = solve_system(p, bc).ball_loads
    assert 0.9 * 90 < loads.min() and loads.max() < 1.1 * 140


DAMPED = {**BOTH, "realism.film_damping": 1}


def test_film_damping_kernel_and_reference_agree():
    """Spec 4.6 with section 3: the squeeze damping of both contacts in series, each on its own load, on the rate
    of the ball's total approach (ring motion, orbit, waviness), along the line of the groove centres. The
    kernel's analytic rate against the reference's central difference in time, at random velocities, with
    race and ball waviness; and it acts (the right-hand side moves by far more than the tolerance)."""
    from solver.layout import P_EHL_CFI, P_EHL_CFO

    wav = {"realism.waviness.race_amplitude": 2e-7, "realism.waviness.ball_diameter_max": 2.5e-7}
    damped = replace_path(liu2021(), {**DAMPED, **wav})
    op = OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=5.0)
    p, _, y0 = build_problem(damped, op, "none", SimulationSettings())
    assert p[P_EHL_CFI] > 0.0 and p[P_EHL_CFO] > 0.0
    p_off, _, _ = build_problem(replace_path(damped, {"realism.film_damping": 0}), op, "none", SimulationSettings())
    rng = np.random.default_rng(11)
    for t in (0.0, 2.9e-3):
        y = y0 + np.r_[rng.normal(0, 1e-9, N_DOF), rng.normal(0, 1e-4, N_DOF)]
        dy, _ = evaluate_rhs(t, y, p)
        ref, _ = rhs_numpy(t, y, p)
        np.testing.assert_allclose(dy, ref, rtol=1e-7, atol=1e-7 * np.abs(ref).max())
        assert np.abs(dy - evaluate_rhs(t, y, p_off)[0]).max() > 1e-3 * np.abs(ref).max()


@pytest.mark.parametrize("v_x", [1e-4, -0.5, 0.5])
def test_film_damping_coefficient_with_the_ball_equilibrium(system, bc, v_x):
    """Rings concentric (no load, no gravity, no preload: every ball at s = (A0 cos alpha0, 0), the same Q_i,
    Q_o of its two-contact equilibrium at 3000 r/min), rotor moving radially at v_x: ball j's total approach
    rate is v_x cos(theta_j) along the radial line of its groove centres; the damping force is
    max(c v_x cos(theta_j), -Q_i) with c = (1/c_i + 1/c_o)^-1, c_c = D_c max(Q_c, Q_f)^0.067 (spec 4.6, D_c of
    solver.ehl.squeeze_coefficient: 667 and 578 N s/m at 20 N, tests/test_ehl.py); the rotor's x force against
    the undamped one's. The small-velocity limit is (Z/2) c per bearing."""
    from solver.batch import prepare
    from solver.ehl import series_film, squeeze_coefficient
    from solver.hertz import reduced_modulus
    from solver.layout import P_SR0

    s = replace_path(liu2021(), {**DAMPED, "gravity_x": 0.0, "axial_preload": 0.0})
    op = OperatingPoint(speed_rpm=3000, force_x=0, force_y=0, force_z=0)
    p = prepare(s, op, "none", SimulationSettings()).p
    p_off = prepare(replace_path(s, {"realism.film_damping": 0}), op, "none", SimulationSettings()).p
    y = np.zeros(2 * N_DOF)
    y[N_DOF] = v_x
    k = ball_equilibrium_constants(s, bc, 3000.0)
    _, _, res, state = solve_ball(p[P_SR0], 0.0, k)
    assert res < 1e-10
    q_i, q_o = state[0], state[5]
    assert q_o - q_i == pytest.approx(centrifugal_force(s.bearing, bc, 7850.0, 3000.0), rel=1e-9)
    e_red = reduced_modulus(s.material.youngs_modulus, s.material.poisson_ratio)
    film = series_film(bc, e_red, op.omega, s.bearing.pitch_diameter, 0.37, 1.5e-8, 5.0)
    c_i = squeeze_coefficient(bc.inner, 0.37, film.coef_inner) * max(q_i, 5.0) ** 0.067
    c_o = squeeze_coefficient(bc.outer, 0.37, film.coef_outer) * max(q_o, 5.0) ** 0.067
    c = 1.0 / (1.0 / c_i + 1.0 / c_o)
    th = 2 * np.pi * np.arange(8) / 8
    f_d = np.maximum(c * v_x * np.cos(th), -q_i)
    expected = -2 * (f_d * np.cos(th)).sum()  # both bearings, on the rotor
    got = (evaluate_rhs(0.0, y, p)[0][N_DOF] - evaluate_rhs(0.0, y, p_off)[0][N_DOF]) * s.rotor.mass
    assert got == pytest.approx(expected, rel=1e-9, abs=1e-12)
    if abs(v_x) < 1e-3:
        assert got == pytest.approx(-8 * c * v_x, rel=1e-9)
    else:
        assert (c * abs(v_x) > q_i) and got != pytest.approx(-8 * c * v_x, rel=0.01)  # the clip acts


def test_film_damping_raises_the_rotor_modes_damping_as_the_series_ball_does():
    """Spec 4.6 says the squeeze damping acts "in both contact models". rbs modes (solver.modes, the Jacobian of
    the right-hand side, velocities included) of liu2021_realistic_ehl at the paper's case, 3000 r/min: film
    damping raises the damping ratio of the two rotor-lateral modes (the modes the bearings' radial damping
    carries) by 0.04-0.07 (the films' c, about 1.2e3 N s/m radially per bearing, against the lumped 5e3 N s/m),
    and by the same amount within 10 % with and without the ball equilibrium: its two contacts on their own
    loads (Q_o - Q_i = F_c = 6.7 N against 90-140 N) are close to the series ball's."""
    from solver.modes import modes

    op = OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=50.0)
    rise = {}
    for cf in (1, 0):
        base = replace_path(parameter_set("liu2021_realistic_ehl"), {"realism.ball_centrifugal": cf})
        off, on = (modes(replace_path(base, {"realism.film_damping": d}), op) for d in (0, 1))
        lateral = [i for i, g in enumerate(off.groups) if g == "rotor lateral"]
        assert len(lateral) == 2 and [on.groups[i] for i in lateral] == ["rotor lateral"] * 2
        rise[cf] = on.damping_ratios[lateral] - off.damping_ratios[lateral]
        np.testing.assert_allclose(on.frequencies, off.frequencies, rtol=2e-3)  # damping, not stiffness
    assert ((rise[1] > 0.04) & (rise[1] < 0.07)).all()
    np.testing.assert_allclose(rise[1], rise[0], rtol=0.1)
