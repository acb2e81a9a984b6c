"""Modal analysis and the Campbell diagram (issue 10.7), against closed forms of a rigid rotor on springs.

Reference: M. I. Friswell, J. E. T. Penny, S. D. Garvey, A. W. Lees, "Dynamics of Rotating Machines",
Cambridge University Press 2010, section 3.5 (a rigid rotor on flexible supports: the translational and
tilting motions coupled through the stiffness; gyroscopic splitting into forward and backward whirl),
and G. Genta, "Dynamics of Rotating Systems", Springer 2005, ch. 3 (springs in series).
"""

import dataclasses
import math

import numpy as np
import pytest

import solver
from solver import OperatingPoint, replace_path
from solver.errors import ParameterError
from solver.geometry import ball_angles, bearing_constants
from solver.modes import Modes, campbell, crossings, modes
from solver.static import _contacts

AXIAL = 180.0  # N external axial load; with the 20 N preload each bearing carries 100 N, every ball loaded


def bearing_stiffness(system, axial_load):
    """5 x 5 stiffness -d(F_x, F_y, F_z, M_x, M_y)/d(u_x, u_y, u_z, theta_x, theta_y) of one bearing at its
    equilibrium under ``axial_load`` [N], by central differences of the contact model (solver.static)."""
    bc = bearing_constants(system.bearing, system.material)
    eq = solver.solve_bearing(system, axial_load=axial_load)
    x0 = np.array([*eq.displacement, *eq.tilt])
    th = ball_angles(system.bearing.n_balls)
    c, s = np.cos(th), np.sin(th)
    k = np.zeros((5, 5))
    for i in range(5):
        h = 1e-5 * abs(x0[2]) * (1.0 if i < 3 else 1.0 / bc.r_inner_centre)
        xp, xm = x0.copy(), x0.copy()
        xp[i] += h
        xm[i] -= h
        k[:, i] = -(_contacts(xp, bc, c, s)[3] - _contacts(xm, bc, c, s)[3]) / (2 * h)
    return k


def in_series(k_b, k_h):
    """The bearing's 5 x 5 stiffness in series with the housing spring k_h on u_x, u_y, u_z (compliances add)."""
    return np.linalg.inv(np.linalg.inv(k_b) + np.diag([1.0 / k_h] * 3 + [0.0, 0.0]))


def undamped(system, k_h, m_h, **more):
    return replace_path(
        system,
        {
            "housing.stiffness": k_h,
            "housing.mass": m_h,
            "housing.damping": 0.0,
            "bearing_damping": 0.0,
            "gravity_x": 0.0,
            **more,
        },
    )


def rigid_rotor_frequencies(system, k_b, k_h):
    """Friswell et al. (2010) section 3.5: rotor (x, psi) with M = diag(m, I_t) on two supports at a_L = -l1,
    a_R = l2; each support the bearing's (u_x, theta_y) stiffness in series with the housing spring k_h on
    u_x (Genta 2005 ch. 3: compliances add). det(K - w^2 M) = 0 gives, with A = K11/m, B = K22/I_t,
    C = K12^2/(m I_t): w^2 = (A + B -+ sqrt((A - B)^2 + 4 C)) / 2. Returns (tilt, translation) [Hz]."""
    r = system.rotor
    kr = plane_matrices(system, in_series(k_b, k_h), 0.0)[1]
    a_, b_, c_ = kr[0, 0] / r.mass, kr[1, 1] / r.inertia_transverse, kr[0, 1] ** 2 / (r.mass * r.inertia_transverse)
    root = math.sqrt((a_ - b_) ** 2 + 4 * c_)
    return tuple(math.sqrt(w2) / (2 * math.pi) for w2 in ((a_ + b_ - root) / 2, (a_ + b_ + root) / 2))


def plane_matrices(system, k_s, c_b):
    """(M, K, C) of the rotor (x, psi = theta_y) on the two supports of stiffness ``k_s`` (5 x 5) and bearing
    damping ``c_b`` on u_x = x + a psi (physics spec section 4; Friswell et al. section 3.5)."""
    r = system.rotor
    kr, cr = np.zeros((2, 2)), np.zeros((2, 2))
    for a in (-r.left_bearing_distance, r.right_bearing_distance):
        t = np.array([[1.0, a], [0.0, 1.0]])
        kr += t.T @ k_s[np.ix_([0, 4], [0, 4])] @ t
        cr += c_b * np.outer(t[0], t[0])
    return np.diag([r.mass, r.inertia_transverse]), kr, cr


@pytest.fixture(scope="module")
def rigid_housing(system):
    return undamped(system, 1e12, 4.2)


def _freqs(m: Modes, group):
    return m.frequencies[m.find(group)]


def test_rigid_rotor_on_bearing_springs(rigid_housing):
    """Undamped, rigid housings (k_h = 1e12 N/m), no spin, every ball loaded by the axial load: the lateral
    and tilting frequencies are the closed form of Friswell et al. section 3.5 on the bearing's linearised
    stiffness (each a degenerate x/y pair), the axial one sqrt(2 k_zz / m); damping ratios zero."""
    k_b = bearing_stiffness(rigid_housing, (AXIAL + 20.0) / 2)
    tilt, lateral = rigid_rotor_frequencies(rigid_housing, k_b, 1e12)
    m = modes(rigid_housing, OperatingPoint(speed_rpm=0.0, force_x=0.0, force_y=0.0, force_z=AXIAL))
    np.testing.assert_allclose(_freqs(m, "rotor tilt"), [tilt, tilt], rtol=1e-6)
    np.testing.assert_allclose(_freqs(m, "rotor lateral"), [lateral, lateral], rtol=1e-6)
    axial = math.sqrt(2 * in_series(k_b, 1e12)[2, 2] / rigid_housing.rotor.mass) / (2 * math.pi)
    np.testing.assert_allclose(_freqs(m, "rotor axial"), [axial], rtol=1e-6)
    assert np.abs(m.damping_ratios).max() < 1e-9
    assert m.labels[m.find("rotor tilt")[0]] in ("theta_x", "theta_y")
    assert m.whirl == ("",) * len(m)  # no spin, no whirl


def test_housing_spring_in_series(system):
    """A light housing (1 g) on the paper's k_h: the bearing and housing springs act in series (Genta ch. 3).
    Against the coupled closed form within 1e-3 (the housing's mass is what is left); the decoupled
    textbook estimates sqrt(2 k_eq / m) and sqrt(k_eq (l1^2 + l2^2) / I_t), k_eq = 1 / (1/k_xx + 1/k_h),
    within 3 % (they drop the translation-tilt coupling of l1 != l2 and the bearing's own cross stiffness)."""
    k_h = 2.9911e7
    light = undamped(system, k_h, 1e-3)
    k_b = bearing_stiffness(light, (AXIAL + 20.0) / 2)
    tilt, lateral = rigid_rotor_frequencies(light, k_b, k_h)
    m = modes(light, OperatingPoint(speed_rpm=0.0, force_x=0.0, force_y=0.0, force_z=AXIAL))
    np.testing.assert_allclose(_freqs(m, "rotor tilt"), [tilt, tilt], rtol=1e-3)
    np.testing.assert_allclose(_freqs(m, "rotor lateral"), [lateral, lateral], rtol=1e-3)
    r = light.rotor
    k_eq = 1.0 / (1.0 / k_b[0, 0] + 1.0 / k_h)
    assert tilt == pytest.approx(
        math.sqrt(k_eq * (r.left_bearing_distance**2 + r.right_bearing_distance**2) / r.inertia_transverse)
        / (2 * math.pi),
        rel=0.03,
    )
    assert lateral == pytest.approx(math.sqrt(2 * k_eq / r.mass) / (2 * math.pi), rel=0.03)


def test_tilt_damping_ratio(system):
    """Rigid housing, bearing damping only: the damped rigid rotor (x, psi) with C = c_b sum [1 a; a a^2]
    gives the tilting mode's eigenvalue exactly; its decay rate is close to the uncoupled
    c_b (l1^2 + l2^2) / (2 I_t) (physics spec section 9: a decay time of about 9 ms), within 5 %."""
    sys_c = undamped(system, 1e12, 4.2, bearing_damping=5000.0)
    m = modes(sys_c, OperatingPoint(speed_rpm=0.0, force_x=0.0, force_y=0.0, force_z=AXIAL))
    i = m.find("rotor tilt")[0]
    mass, kr, cr = plane_matrices(sys_c, in_series(bearing_stiffness(sys_c, (AXIAL + 20.0) / 2), 1e12), 5000.0)
    a_mat = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(mass, kr), -np.linalg.solve(mass, cr)]])
    lam = min((v for v in np.linalg.eigvals(a_mat) if v.imag > 0), key=abs)
    assert m.frequencies[i] == pytest.approx(abs(lam) / (2 * math.pi), rel=1e-6)
    # the damper acts on u_x = x + a psi - x_h: the housing's motion (k_b / k_h ~ 2e-4) is what is left
    assert m.damping_ratios[i] == pytest.approx(-lam.real / abs(lam), rel=1e-3)
    r = sys_c.rotor
    rate = 5000.0 * (r.left_bearing_distance**2 + r.right_bearing_distance**2) / (2 * r.inertia_transverse)
    assert -lam.real == pytest.approx(rate, rel=0.05)
    assert 1.0 / rate == pytest.approx(8.7e-3, rel=0.02)


def test_gyroscopic_splitting_forward_backward(rigid_housing):
    """Friswell et al. section 3.5: with spin the tilting pair splits into a backward whirl below and a
    forward whirl above the standstill frequency; for the rigid rotor on springs (q = x, y, theta_x,
    theta_y; M q'' + Omega G q' + K q = 0, G from I_z theta_x'' + ... of physics spec section 4) the
    state-space eigenvalues of that 4-DOF model give both. I_z raised to 0.3 kg m^2 so the split is large."""
    sys_g = replace_path(rigid_housing, {"rotor.inertia_polar": 0.3})
    op = OperatingPoint(speed_rpm=6000.0, force_x=0.0, force_y=0.0, force_z=AXIAL)
    m = modes(sys_g, op)
    still = modes(sys_g, dataclasses.replace(op, speed_rpm=0.0))
    k_b = bearing_stiffness(sys_g, (AXIAL + 20.0) / 2)
    r = sys_g.rotor
    kr = np.zeros((4, 4))
    for a in (-r.left_bearing_distance, r.right_bearing_distance):
        t = np.zeros((5, 4))  # (u_x, u_y, u_z, theta_x, theta_y) from (x, y, theta_x, theta_y)
        t[0, 0], t[0, 3], t[1, 1], t[1, 2], t[3, 2], t[4, 3] = 1.0, a, 1.0, -a, 1.0, 1.0
        kr += t.T @ in_series(k_b, 1e12) @ t
    mass = np.diag([r.mass, r.mass, r.inertia_transverse, r.inertia_transverse])
    g = np.zeros((4, 4))
    g[2, 3], g[3, 2] = r.inertia_polar * op.omega, -r.inertia_polar * op.omega
    a_mat = np.block([[np.zeros((4, 4)), np.eye(4)], [-np.linalg.solve(mass, kr), -np.linalg.solve(mass, g)]])
    lam = np.linalg.eigvals(a_mat)
    ref = np.sort(np.abs(lam[lam.imag > 0])) / (2 * math.pi)
    backward, forward = m.find("rotor tilt", "backward"), m.find("rotor tilt", "forward")
    assert len(backward) == 1 and len(forward) == 1
    np.testing.assert_allclose([m.frequencies[backward[0]], m.frequencies[forward[0]]], ref[:2], rtol=1e-6)
    f0 = still.frequencies[still.find("rotor tilt")[0]]
    assert m.frequencies[backward[0]] < f0 < m.frequencies[forward[0]]
    # for the uncoupled disc w_f - w_b = (I_z / I_t) Omega exactly; the coupling to translation is small here
    split = 2 * math.pi * (m.frequencies[forward[0]] - m.frequencies[backward[0]])
    assert split == pytest.approx(r.inertia_polar / r.inertia_transverse * op.omega, rel=0.05)


def test_liu2021_tilting_mode_sits_on_bpfo_at_3000_rpm(system):
    """Physics spec section 9: with the paper's parameters the rotor's tilting mode lies near 150 Hz, on the
    ball-pass frequency (BPFO = Z f_c = 153.8 Hz) at 3000 r/min: it is the lowest mode, a forward/backward
    pair split by the spin, within 2 % of BPFO; its damping ratio from c_b and c_h is a few percent."""
    m = modes(system, OperatingPoint(speed_rpm=3000.0))
    tilt = m.find("rotor tilt")
    assert tilt == [0, 1]
    assert sorted(m.whirl[i] for i in tilt) == ["backward", "forward"]
    f_bpfo = m.excitations["f_bpfo"]
    assert f_bpfo == pytest.approx(153.79, abs=0.01)
    for i in tilt:
        assert 140.0 < m.frequencies[i] < 160.0
        assert m.frequencies[i] == pytest.approx(f_bpfo, rel=0.02)
        assert 0.02 < m.damping_ratios[i] < 0.15
    assert m.phase_spread.max() < 1e-3  # all balls loaded: the averaged system is nearly time-invariant


def test_campbell_crossing_near_3000_rpm(system):
    """The Campbell diagram: the tilting pair crosses BPFO near 3000 r/min (spec section 9: RMS against speed
    peaks there), the forward line rises with speed and the backward one falls; 1x stays far below."""
    c = campbell(system, [2000.0, 2500.0, 3000.0, 3500.0, 4000.0])
    fwd, bwd = c.lines["rotor tilt 1 (forward)"], c.lines["rotor tilt 1 (backward)"]
    assert np.all(np.diff(fwd[1:]) > 0) and np.all(np.diff(bwd[1:]) < 0)
    hits = [x for x in c.crossings if x["excitation"] == "BPFO" and x["mode"].startswith("rotor tilt")]
    assert len(hits) == 2
    for x in hits:
        assert 2900.0 < x["speed_rpm"] < 3100.0
        assert x["frequency_hz"] == pytest.approx(
            x["speed_rpm"] / 60 * 8 * c.modes[0].excitations["f_cage"] / c.modes[0].excitations["f_shaft"], rel=1e-3
        )
    assert not [x for x in c.crossings if x["excitation"] == "1x" and x["mode"].startswith("rotor tilt")]
    d = c.to_dict()
    assert set(d) == {"speeds_rpm", "natural_frequencies_hz", "damping_ratios", "excitations_hz", "crossings"}


def test_crossings_interpolate_linearly():
    speeds = np.array([0.0, 1000.0, 2000.0])
    assert crossings(speeds, np.array([100.0, 100.0, 100.0]), np.array([0.0, 50.0, 200.0])) == [
        (1333.3333333333333, 100.0)
    ]
    assert crossings(speeds, np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.0, 0.0])) == []


def test_modes_result_is_frozen_and_serialisable(system):
    m = modes(system, OperatingPoint(speed_rpm=1000.0), friction="skf")
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.speed_rpm = 2.0
    d = m.to_dict()
    assert len(d["modes"]) == len(m) == 11
    assert abs(sum(d["modes"][0]["energy_share"].values()) - 1.0) < 0.01
    assert np.all(np.diff(m.frequencies) >= 0)


def test_bad_phase_count_names_the_argument(system):
    with pytest.raises(ParameterError, match="n_phases"):
        modes(system, n_phases=0)


# --------------------------------------------------------------------------- the CLI: rbs modes


def _cli(capsys, *args):
    from pipelines.cli import main

    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_modes_json(capsys):
    code, out, _ = _cli(capsys, "modes", "--speed", "3000", "--set", "housing.stiffness=1e8", "--json")
    assert code == 0
    data = __import__("json").loads(out)
    assert {"parameter_set", "operating_point", "solver_version", "excitations_hz", "modes"} <= set(data)
    assert data["overrides"] == {"housing.stiffness": 1e8}
    first = data["modes"][0]
    assert {"frequency_hz", "damping_ratio", "dominant_dof", "group", "whirl"} <= set(first)
    assert first["group"] == "rotor tilt" and first["frequency_hz"] > 160.0  # a stiffer housing raises it


def test_cli_campbell_writes_png_and_json(capsys, tmp_path):
    png = tmp_path / "c.png"
    code, out, _ = _cli(capsys, "modes", "--speeds", "1000:4000:4", "--plot", str(png), "--json")
    assert code == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = __import__("json").loads(out)
    assert data["speeds_rpm"] == [1000.0, 2000.0, 3000.0, 4000.0]
    assert set(data["excitations_hz"]) == {"1x", "BPFO", "BPFI"}
    assert any(x["excitation"] == "BPFO" and x["mode"].startswith("rotor tilt") for x in data["crossings"])


@pytest.mark.parametrize(
    "args, option",
    [
        (("--speeds", "0:6000"), "--speeds"),
        (("--speeds", "a:b:3"), "--speeds"),
        (("--speeds", "4000:1000:5"), "--speeds"),
        (("--speeds", "0:6000:1"), "--speeds"),
        (("--speed", "-5"), "--speed"),
        (("--fz", "1e9"), "--fz"),
        (("--set", "housing.stiffness=-1"), "housing.stiffness"),
        (("--set", "rotor.nope=1"), "rotor.nope"),
        (("--speeds", "0:10:3", "--plot", "x.txt"), "--plot"),
        (("--friction", "nope"), "nope"),
    ],
)
def test_cli_modes_bad_values_exit_2_naming_the_option(capsys, args, option):
    """(A non-number such as ``--speed abc`` is typer's usage error, handled by pipelines.cli for every command.)"""
    code, out, err = _cli(capsys, "modes", *args)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and option in lines[0], err
