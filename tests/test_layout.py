"""The named layout of the kernel parameter vector ``p`` (issue 9.2)."""

import numpy as np

from solver import OperatingPoint, SimulationSettings, get_model, layout
from solver.api import build_problem
from solver.geometry import ball_angles


def test_header_slots_are_contiguous_and_named():
    assert len(layout.HEADER_SLOTS) == layout.N_HEADER == len(set(layout.HEADER_SLOTS))
    assert [getattr(layout, n) for n in layout.HEADER_SLOTS] == list(range(layout.N_HEADER))
    assert not hasattr(layout, "P_SPEED_RPM")  # was written and never read


def test_pack_places_each_quantity_in_its_slot(system):
    op = OperatingPoint(speed_rpm=1200.0, force_x=10.0, force_y=-20.0, force_z=30.0)
    p, bc, _ = build_problem(system, op, "skf", SimulationSettings(cage_angle0=0.3))
    h = layout.header(p)
    assert h["P_KH"] == system.housing.stiffness and h["P_MH"] == system.housing.mass
    assert (h["P_AL"], h["P_AR"]) == (-system.rotor.left_bearing_distance, system.rotor.right_bearing_distance)
    assert h["P_FZ"] == 30.0 + system.axial_preload and h["P_FY"] == -20.0
    assert h["P_OMEGA"] == op.omega and h["P_THETA0"] == 0.3
    assert h["P_FRIC_CODE"] == get_model("skf").code and h["P_Z"] == system.bearing.n_balls
    z, ball, fric = system.bearing.n_balls, int(h["P_BALL_OFF"]), int(h["P_FRIC_OFF"])
    assert ball == layout.N_HEADER and fric == ball + 2 * z
    np.testing.assert_array_equal(p[ball : ball + z], np.cos(ball_angles(z)))
    assert p.size == fric + get_model("skf").block(get_model("skf").default_coefficients(), system, bc, 1200.0).size
