"""Contact kinematics: forces are the gradient of the Hertz potential (physics spec section 3)."""

import numpy as np
import pytest

from solver import bearing_constants
from solver.geometry import ball_angles, ball_contacts


def potential(x, bc, cos_t, sin_t):
    """Sum over balls of (2/5) K_b delta^2.5 [J] for the relative displacement x (5,)."""
    ux, uy, uz, thx, thy = x
    s_r = bc.a0 * np.cos(bc.alpha0) + ux * cos_t + uy * sin_t
    s_a = uz + bc.r_inner_centre * (thx * sin_t - thy * cos_t)
    delta = np.clip(np.hypot(s_r, s_a) - bc.a0, 0, None)
    return np.sum(0.4 * bc.stiffness * delta**2.5)


def forces(x, bc, cos_t, sin_t, axial_pos):
    z = cos_t.size
    q, q13, ca, sa = (np.zeros(z) for _ in range(4))
    return np.array(
        ball_contacts(
            x[0],
            x[1],
            x[2],
            x[3],
            x[4],
            axial_pos,
            cos_t,
            sin_t,
            bc.stiffness,
            np.cbrt(bc.stiffness),
            bc.a0 * np.cos(bc.alpha0),
            bc.a0,
            bc.r_inner_centre,
            q,
            q13,
            ca,
            sa,
        )[:5]
    )


@pytest.mark.parametrize(
    "x",
    [
        np.array([6e-6, 1e-6, 2e-6, 1e-5, -2e-5]),
        np.array([-3e-6, 4e-6, -5e-6, -3e-5, 1e-5]),
    ],
)
def test_contact_forces_are_minus_gradient_of_potential(system, x):
    """Central differences of the potential against the kernel's ring force and moments, with the
    moments taken about the bearing centre (axial position 0)."""
    bc = bearing_constants(system.bearing, system.material)
    th = ball_angles(8, 0.3)
    cos_t, sin_t = np.cos(th), np.sin(th)
    f = forces(x, bc, cos_t, sin_t, 0.0)
    grad = np.empty(5)
    for i in range(5):
        h = 1e-10 if i < 3 else 1e-9
        e = np.zeros(5)
        e[i] = h
        grad[i] = (potential(x + e, bc, cos_t, sin_t) - potential(x - e, bc, cos_t, sin_t)) / (2 * h)
    assert np.any(np.abs(f) > 1.0)
    np.testing.assert_allclose(f, -grad, rtol=1e-5, atol=1e-6 * np.abs(f).max())


def test_moment_transfer_to_shaft_position(system):
    """Moving the bearing to axial position a adds a x F to the moments: M_x - a (-F_y), M_y + a F_x."""
    bc = bearing_constants(system.bearing, system.material)
    th = ball_angles(8)
    cos_t, sin_t = np.cos(th), np.sin(th)
    x = np.array([6e-6, 2e-6, 2e-6, 0.0, 0.0])
    f0 = forces(x, bc, cos_t, sin_t, 0.0)
    fa = forces(x, bc, cos_t, sin_t, 0.1)
    np.testing.assert_allclose(fa[:3], f0[:3])
    assert fa[3] == pytest.approx(f0[3] - 0.1 * f0[1])
    assert fa[4] == pytest.approx(f0[4] + 0.1 * f0[0])
