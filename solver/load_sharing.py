"""Quasi-static load sharing of the rigid rotor between its two bearings (the lever rule), vectorised.

The rotor is simply supported (the bearings carry no moment; physics spec section 4) at the axial
positions a_L = -l1 (left) and a_R = +l2 (right) from its centre of gravity. A transverse load F acts
at a_F = l - l1 and the weight W = m g at the COG (a = 0). The support reactions on the rotor follow
from the balance of forces and of moments about the COG,

    R_L + R_R + F + W = 0,        a_L R_L + a_R R_R + a_F F = 0,

so R_R = (a_L (F + W) - a_F F) / (a_R - a_L) and R_L = -(F + W) - R_R. The bearing loads are the
reactions' opposites: the right bearing carries (a_F - a_L) / (a_R - a_L) of F and -a_L / (a_R - a_L)
of W. ``solver.static.solve_system`` starts its equilibrium search from these reactions; the
``bearing_load_ratio`` surrogate feature is their magnitudes over the net axial load.

Every argument may be a float or a numpy array (the result broadcasts like numpy arithmetic).
"""

from __future__ import annotations

import numpy as np


def support_reactions(force_x, force_y, weight_x, weight_y, a_left, a_right, a_load):
    """Reactions of the two supports on the rotor [N]: ((R_Lx, R_Ly), (R_Rx, R_Ry)).

    ``force_*``: external transverse load [N] at ``a_load`` [m]; ``weight_*``: rotor weight m g [N]
    at the COG; ``a_left`` < ``a_right``: bearing positions from the COG [m] (-l1 and +l2)."""
    span = np.subtract(a_right, a_left)
    out_r = []
    for f, w in ((force_x, weight_x), (force_y, weight_y)):
        total = np.add(f, w)
        right = (np.multiply(a_left, total) - np.multiply(a_load, f)) / span
        out_r.append((-total - right, right))
    (lx, rx), (ly, ry) = out_r
    return (lx, ly), (rx, ry)


def radial_bearing_loads(force_x, force_y, weight_x, weight_y, a_left, a_right, a_load):
    """Magnitudes of the radial loads on the left and right bearings [N] (see :func:`support_reactions`)."""
    (lx, ly), (rx, ry) = support_reactions(force_x, force_y, weight_x, weight_y, a_left, a_right, a_load)
    return np.hypot(lx, ly), np.hypot(rx, ry)
