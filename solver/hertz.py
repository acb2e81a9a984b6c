"""Hertzian point contact of a ball on a groove: ellipticity, load–deflection constant, semi-axes.

Notation after Hamrock & Dowson / Harris & Kotzalas (Rolling Bearing Analysis, 5th ed., ch. 6):
``R_x`` is the effective radius in the rolling direction, ``R_y`` across it (``R_y > R_x`` for a
ball in a conforming groove); the contact ellipse has semi-axis ``a`` across the rolling
direction and ``b`` along it, ellipticity ``kappa = a / b > 1``.

Exact relations with the complete elliptic integrals F = K(m), E = E(m) of parameter
``m = 1 - 1/kappa^2`` (scipy's convention):

    R_y / R_x = (kappa^2 E - F) / (F - E)                       (fixes kappa)
    Q = pi kappa E' sqrt(R E / (4.5 F^3)) delta^1.5             (load-deflection constant K)
    a = (6 kappa^2 E Q R / (pi E'))^(1/3),  b = (6 E Q R / (pi kappa E'))^(1/3)

with ``1/R = 1/R_x + 1/R_y`` and ``E' = E/(1 - nu^2)`` for two bodies of the same material.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq
from scipy.special import ellipe, ellipk


@dataclass(frozen=True)
class ContactConstants:
    """Hertz constants of one ball–race contact.

    Attributes: ``r_x``, ``r_y``, ``r_eff`` [m]; ``kappa`` [-]; ``ellip_k`` = F, ``ellip_e`` = E [-];
    ``stiffness`` K [N/m^1.5]; ``a_coef``, ``b_coef`` [m/N^(1/3)] so that a = a_coef Q^(1/3).
    """

    r_x: float
    r_y: float
    r_eff: float
    kappa: float
    ellip_k: float
    ellip_e: float
    stiffness: float
    a_coef: float
    b_coef: float

    def semi_axes(self, load: float) -> tuple[float, float]:
        """Semi-axes (a across, b along the rolling direction) [m] for contact load ``load`` [N]."""
        q13 = max(load, 0.0) ** (1.0 / 3.0)
        return self.a_coef * q13, self.b_coef * q13


def reduced_modulus(youngs_modulus: float, poisson_ratio: float) -> float:
    """E' = E / (1 - nu^2) [Pa] for two bodies of the same material."""
    return youngs_modulus / (1.0 - poisson_ratio**2)


def ellipticity(radius_ratio: float) -> float:
    """Exact ellipticity kappa >= 1 for R_y / R_x = ``radius_ratio`` >= 1."""
    if radius_ratio < 1.0:
        raise ValueError(f"radius_ratio = {radius_ratio} must be >= 1 (R_y along the groove is the larger)")
    if radius_ratio == 1.0:
        return 1.0

    def gap(kappa: float) -> float:
        m = 1.0 - 1.0 / kappa**2
        f, e = ellipk(m), ellipe(m)
        return (kappa**2 * e - f) / (f - e) - radius_ratio

    hi = 2.0
    while gap(hi) < 0.0:
        hi *= 2.0
    return brentq(gap, 1.0 + 1e-12, hi, xtol=1e-14, rtol=1e-15)


def contact_constants(r_x: float, r_y: float, e_reduced: float) -> ContactConstants:
    """Exact Hertz constants for effective radii ``r_x`` (rolling) and ``r_y`` (across) [m]."""
    kappa = ellipticity(r_y / r_x)
    m = 1.0 - 1.0 / kappa**2
    f, e = float(ellipk(m)), float(ellipe(m))
    r_eff = 1.0 / (1.0 / r_x + 1.0 / r_y)
    stiffness = math.pi * kappa * e_reduced * math.sqrt(r_eff * e / (4.5 * f**3))
    a_coef = (6.0 * kappa**2 * e * r_eff / (math.pi * e_reduced)) ** (1.0 / 3.0)
    b_coef = (6.0 * e * r_eff / (math.pi * kappa * e_reduced)) ** (1.0 / 3.0)
    return ContactConstants(r_x, r_y, r_eff, kappa, f, e, stiffness, a_coef, b_coef)


def brewe_hamrock_stiffness(r_x: float, r_y: float, e_reduced: float) -> float:
    """K from the Brewe–Hamrock curve fits (Hamrock & Brewe, J. Lubr. Technol. 105, 1983):
    kappa = 1.0339 (R_y/R_x)^0.6360, E = 1.0003 + 0.5968 R_x/R_y, F = 1.5277 + 0.6023 ln(R_y/R_x)."""
    ratio = r_y / r_x
    kappa = 1.0339 * ratio**0.6360
    e = 1.0003 + 0.5968 / ratio
    f = 1.5277 + 0.6023 * math.log(ratio)
    r_eff = 1.0 / (1.0 / r_x + 1.0 / r_y)
    return math.pi * kappa * e_reduced * math.sqrt(r_eff * e / (4.5 * f**3))


def combined_stiffness(k_inner: float, k_outer: float) -> float:
    """Series ball stiffness K_b = (K_i^(-2/3) + K_o^(-2/3))^(-3/2) [N/m^1.5]."""
    return (k_inner ** (-2.0 / 3.0) + k_outer ** (-2.0 / 3.0)) ** (-1.5)
