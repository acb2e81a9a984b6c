"""Batched quasi-static features (solver.static_features, issue 12.4) against the solver's own
one-case paths: the modal analysis, the system and single-bearing static solvers."""

from __future__ import annotations

import numpy as np
import pytest

import solver
from solver import static_features as sf
from solver.batch import prepare
from solver.modes import modes
from solver.static import solve_bearing, solve_system

OPS = [(3000.0, 80.0, 30.0, 20.0), (1500.0, 25.0, 100.0, 0.0), (4000.0, 100.0, 25.0, 100.0)]


@pytest.fixture(scope="module")
def system():
    return solver.RotorBearingSystem()


@pytest.fixture(scope="module")
def batch(system):
    base = prepare(system, solver.OperatingPoint(), "none", solver.SimulationSettings())
    return sf.operating_features(base, *np.array(OPS).T)


def test_names_and_shape(batch):
    assert batch.values.shape == (len(OPS), len(sf.feature_names()))
    assert batch.ok.all() and np.isfinite(batch.values).all()
    assert sf.feature_names()[:2] == ("n_loaded_left", "n_loaded_right")
    with pytest.raises(KeyError, match="known"):
        batch.column("stiffness")


def test_tilt_frequency_is_that_of_the_modal_analysis(system, batch):
    """f_tilt of the batch = the lowest rotor-tilt natural frequency of solver.modes with one cage phase
    (same linearisation, same steps)."""
    for i, (n, fx, fy, fz) in enumerate(OPS):
        m = modes(system, solver.OperatingPoint(speed_rpm=n, force_x=fx, force_y=fy, force_z=fz), "none", n_phases=1)
        tilt = min(m.frequencies[j] for j in m.find("rotor tilt") if m.damped_frequencies[j] > 0)
        assert batch.column("f_tilt")[i] == pytest.approx(tilt, rel=1e-6)
        assert batch.column("tilt_bpfo_ratio")[i] == pytest.approx(tilt / m.excitations["f_bpfo"], rel=1e-6)


def test_ball_loads_are_those_of_the_system_equilibrium(system, batch):
    """n_loaded and Q_max per bearing = those of solver.static.solve_system (Levenberg-Marquardt) at the
    same operating point and cage phase."""
    for i, (n, fx, fy, fz) in enumerate(OPS):
        case = prepare(
            system, solver.OperatingPoint(speed_rpm=n, force_x=fx, force_y=fy, force_z=fz), "none",
            solver.SimulationSettings(),
        )  # fmt: skip
        eq = solve_system(solver.layout.without_rotating_loads(case.p), case.bc)
        np.testing.assert_allclose(batch.state[i], eq.q, rtol=1e-6, atol=1e-12)
        for k, side in enumerate(("left", "right")):
            assert batch.column(f"n_loaded_{side}")[i] == int((eq.ball_loads[k] > 0).sum())
            assert batch.column(f"q_max_{side}")[i] == pytest.approx(eq.ball_loads[k].max(), rel=1e-6)
            zone = batch.column(f"load_zone_deg_{side}")[i]
            assert 0 < zone <= 360


def test_axial_stiffness_is_the_slope_of_the_static_bearing(system):
    """Under a pure axial load every ball carries the same load and the axial stiffness is dF_a/du_z of
    the single-bearing equilibrium (solver.static.solve_bearing), by a central difference in the load."""
    base = prepare(system, solver.OperatingPoint(force_x=0.0, force_y=0.0), "none", solver.SimulationSettings())
    fa = 200.0
    u = np.zeros((1, 5))
    eq = solve_bearing(system, axial_load=fa)
    u[0, :3] = eq.displacement
    u[0, 3:] = eq.tilt
    P = np.repeat(base.p[: solver.layout.N_HEADER, None], 1, axis=1)
    z = base.z
    off = int(base.p[solver.layout.P_BALL_OFF])
    feats = sf.bearing_features(u, P, base.p[off : off + z], base.p[off + z : off + 2 * z])
    d = 1e-3 * fa
    slope = 2 * d / (solve_bearing(system, axial_load=fa + d).displacement[2]
                     - solve_bearing(system, axial_load=fa - d).displacement[2])  # fmt: skip
    k_axial = feats[0, sf.BEARING_FEATURES.index("k_axial")]
    assert k_axial == pytest.approx(abs(slope), rel=1e-4)
    assert feats[0, sf.BEARING_FEATURES.index("n_loaded")] == z
    assert feats[0, sf.BEARING_FEATURES.index("load_zone_deg")] == 360.0


def test_operating_batch_is_the_packed_cases(system):
    """The column-wise header of operating_batch equals solver.batch.pack_batch of prepared cases."""
    from solver.batch import pack_batch

    base = prepare(system, solver.OperatingPoint(), "none", solver.SimulationSettings())
    ob = sf.operating_batch(base, *np.array(OPS).T)
    cases = [
        prepare(system, solver.OperatingPoint(speed_rpm=n, force_x=fx, force_y=fy, force_z=fz), "none",
                solver.SimulationSettings())
        for n, fx, fy, fz in OPS
    ]  # fmt: skip
    pb = pack_batch(cases)
    np.testing.assert_allclose(ob.P, solver.layout.without_rotating_loads(pb.P), rtol=1e-15, atol=0)
    np.testing.assert_array_equal(ob.codes, pb.codes)
