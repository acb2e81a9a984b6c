"""The batched kernel: a case's numbers do not depend on its batch (issue 11)."""

import numpy as np
import pytest

import solver
from solver import OperatingPoint, SimulationDiverged, available_models, replace_path, simulate, simulate_batch
from solver.dynamics import BLOCK


def assert_same(a, b):
    """Bit-identical scalars and spectra."""
    assert a.scalars == b.scalars
    for ch in a.spectra:
        np.testing.assert_array_equal(a.spectra[ch], b.spectra[ch])


@pytest.fixture(scope="module")
def mixed_cases(system):
    """More cases than one block, friction models interleaved, speeds and loads varied."""
    models = available_models()
    return [
        (
            system,
            OperatingPoint(speed_rpm=1000.0 + 250.0 * i, force_x=50.0 + 5.0 * i, force_z=50.0 - 10.0 * (i % 3)),
            models[i % len(models)],
        )
        for i in range(BLOCK + 3)
    ]


@pytest.fixture(scope="module")
def mixed_batch(mixed_cases, short_settings):
    return simulate_batch(mixed_cases, short_settings)


def test_each_case_of_a_batch_equals_the_case_alone(mixed_cases, mixed_batch, short_settings):
    """B cases integrated together give each case bit for bit the numbers it gets alone (simulate() is
    the batch of one): every case runs in a lane of its own, with the same start-state iterations."""
    for case, res in zip(mixed_cases, mixed_batch):
        assert_same(res, simulate(*case, settings=short_settings))


def test_mixing_friction_models_equals_one_batch_per_model(mixed_cases, mixed_batch, short_settings):
    for model in available_models():
        idx = [i for i, c in enumerate(mixed_cases) if c[2] == model]
        alone = simulate_batch([mixed_cases[i] for i in idx], short_settings)
        for i, res in zip(idx, alone):
            assert_same(mixed_batch[i], res)


def test_order_of_the_batch_does_not_matter(mixed_cases, mixed_batch, short_settings):
    rev = simulate_batch(mixed_cases[::-1], short_settings)[::-1]
    for a, b in zip(mixed_batch, rev):
        assert_same(a, b)


def test_a_diverging_case_fails_alone(system, short_settings):
    """A housing 3e4 times stiffer puts its mode far beyond the RK4 stability limit of dt = 5e-5 s:
    that case diverges, its batch neighbours complete with their own numbers."""
    stiff = replace_path(system, {"housing.stiffness": 1e12})
    cases = [
        (system, OperatingPoint(speed_rpm=2000.0), "skf"),
        (stiff, OperatingPoint(speed_rpm=2000.0), "skf"),
        (system, OperatingPoint(speed_rpm=3000.0), "palmgren"),
    ]
    out = simulate_batch(cases, short_settings)
    assert isinstance(out[1], SimulationDiverged) and "diverged at t = " in str(out[1])
    assert_same(out[0], simulate(*cases[0], settings=short_settings))
    assert_same(out[2], simulate(*cases[2], settings=short_settings))
    with pytest.raises(SimulationDiverged):
        simulate(*cases[1], settings=short_settings)


def test_invalid_cases_come_back_as_their_errors(system, short_settings):
    out = simulate_batch([(system, OperatingPoint(), "coulomb"), (system, OperatingPoint(), "none")], short_settings)
    assert isinstance(out[0], solver.UnknownNameError) and "known: none, palmgren" in str(out[0])
    assert_same(out[1], simulate(system, OperatingPoint(), "none", short_settings))


def test_batch_of_another_ball_count(system, short_settings):
    """Cases of different ball counts are integrated in separate kernel calls, each its own ball loop."""
    other = replace_path(system, {"bearing.n_balls": 9})
    cases = [(other, OperatingPoint(), "analytical"), (system, OperatingPoint(), "analytical")]
    out = simulate_batch(cases, short_settings)
    assert out[0].scalars["f_bpfo"] == pytest.approx(9 / 8 * out[1].scalars["f_bpfo"])
    assert_same(out[0], simulate(*cases[0], settings=short_settings))


def test_batched_start_state_is_the_static_equilibrium(system, short_settings):
    """The batched Newton start state satisfies the quasi-static equations as tightly as the scipy
    solver of solver.static (relative residual < 1e-9), and both agree."""
    from solver.api import build_problem
    from solver.integrate import evaluate_rhs
    from solver.layout import N_DOF, masses
    from solver.static import solve_system

    for friction in ("none", "palmgren"):
        p, bc, y0 = build_problem(system, OperatingPoint(force_z=0.0), friction, short_settings)
        dy, _ = evaluate_rhs(0.0, y0, p)
        assert np.abs(dy[N_DOF:] * masses(p)).max() < 1e-9 * 50.0
        ref = solve_system(p, bc)
        np.testing.assert_allclose(y0[:N_DOF], ref.q, rtol=1e-7, atol=1e-15)


def test_start_state_newton_stops_at_the_rounding_floor(mixed_cases, short_settings, monkeypatch):
    """Quadratic convergence takes a case from the Stribeck guess to ~1e-13 (the residual's rounding floor) in
    a handful of steps; the iteration then stops (solver.start_state.FLOOR_FACTOR) instead of running on to
    MAX_NEWTON on 1e-15 improvements: every case ends below ACCEPT_TOL within 12 Newton steps (at 1.6, with
    NEWTON_TOL = 1e-13 under the floor, a mixed fast batch took 32)."""
    import solver.start_state as ss
    from solver.batch import pack_batch, prepare, start_states

    history = []
    real = ss.BatchResidual.__call__

    def recorded(self, x):
        history.append(x.ndim)  # 3: the 22 positions of a Jacobian in one call; 2: the residual at one position
        return real(self, x)

    monkeypatch.setattr(ss.BatchResidual, "__call__", recorded)
    cases = [prepare(s, o, f, short_settings) for s, o, f in mixed_cases[:BLOCK]]
    batch = pack_batch(cases)
    y0, errors = start_states(batch, cases, short_settings)
    assert all(e is None for e in errors)
    steps = history.count(3)  # one Jacobian a Newton step
    assert 1 <= steps <= 12, f"{steps} Newton steps: the iteration did not stop at the floor"
    x, res = ss.solve_start_states(
        batch.P, batch.FP, batch.nf, batch.codes, batch.cphi, batch.sphi, batch.n, [c.bc for c in cases]
    )
    assert (res < ss.ACCEPT_TOL).all()


@pytest.mark.slow
def test_two_threads_give_the_same_numbers(mixed_cases, mixed_batch, short_settings):
    """The parallel variant (blocks over numba's threads) computes every case as the serial one."""
    for a, b in zip(mixed_batch, simulate_batch(mixed_cases, short_settings, threads=2)):
        assert_same(a, b)


def test_a_friction_block_longer_than_the_kernel_holds_is_refused(system, short_settings, monkeypatch):
    """The kernel copies at most FRICTION_CONSTANTS constants per case into its workspace; a longer
    block would be cut silently, so prepare() refuses it, naming the model and the limit."""
    from solver.batch import prepare
    from solver.dynamics import FRICTION_CONSTANTS
    from solver.friction import FrictionSpec

    monkeypatch.setattr(FrictionSpec, "block", lambda self, *a: np.ones(FRICTION_CONSTANTS + 1))
    with pytest.raises(
        solver.ParameterError, match=rf"'skf'.*{FRICTION_CONSTANTS + 1} constants.*at most {FRICTION_CONSTANTS}"
    ):
        prepare(system, OperatingPoint(), "skf", short_settings)
    monkeypatch.undo()
    assert prepare(system, OperatingPoint(), "skf", short_settings).friction_block.size <= FRICTION_CONSTANTS


def test_waviness_of_neighbours_does_not_change_a_case(system, short_settings):
    """The kernel holds a block's race waviness lane by lane up to the block's highest order per race (zeros
    above a lane's own): cases with few orders, many orders, one high explicit order and ball diameters only
    share a block, and a case without waviness one of its own (solver.dynamics.option_signature; in the
    waviness loop copy it was 1e-10 apart); each gives bit for bit the numbers it gets alone."""
    op = OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=20.0)
    variants = [
        {},
        {"realism.waviness.race_amplitude": 0.2e-6, "realism.waviness.order_max": 4},
        {"realism.waviness.race_amplitude": 0.2e-6, "realism.waviness.order_max": 12, "realism.waviness.bearings": 1},
        {"realism.waviness.left_outer": "17:0.1e-6:0.3", "realism.waviness.right_inner": "3:0.05e-6:1.1"},
        {"realism.waviness.ball_diameter_max": 0.25e-6},
    ]
    cases = [(replace_path(system, v), op, "analytical") for v in variants]
    together = simulate_batch(cases, short_settings)
    for case, res in zip(cases, together):
        assert_same(res, simulate(*case, settings=short_settings))
    assert len({res.scalars["rms_theta_x_ddot"] for res in together}) == len(variants)
