"""Hertz contact constants (physics spec section 3; validation item 1 of section 8)."""

import math

import numpy as np
import pytest
from scipy.special import ellipe, ellipk

from solver import bearing_constants
from solver.hertz import brewe_hamrock_stiffness, combined_stiffness, contact_constants, ellipticity, reduced_modulus


def test_sphere_on_flat_matches_classical_hertz():
    """kappa = 1 reduces to Hertz's sphere on a flat: Q = (4/3) E* sqrt(r) delta^1.5 with E* = E'/2,
    contact radius a = (3 Q r / (4 E*))^(1/3) (Johnson, Contact Mechanics, eqs. 4.22-4.23)."""
    e_red = reduced_modulus(206e9, 0.3)
    r = 0.01
    cc = contact_constants(r, r, e_red)
    assert cc.kappa == 1.0
    assert cc.stiffness == pytest.approx(4.0 / 3.0 * (e_red / 2) * math.sqrt(r), rel=1e-12)
    a, b = cc.semi_axes(100.0)
    assert a == pytest.approx((3 * 100.0 * r / (4 * e_red / 2)) ** (1 / 3), rel=1e-12)
    assert b == pytest.approx(a, rel=1e-12)


@pytest.mark.parametrize("ratio", [1.5, 7.3, 40.0, 300.0])
def test_ellipticity_solves_the_exact_relation(ratio):
    kappa = ellipticity(ratio)
    m = 1 - 1 / kappa**2
    f, e = ellipk(m), ellipe(m)
    assert (kappa**2 * e - f) / (f - e) == pytest.approx(ratio, rel=1e-10)


def test_ball_stiffness_of_liu2021_bearing(system):
    """K_b ~ 1.40e10 N/m^1.5 for the 6308 of the paper (physics spec section 3)."""
    bc = bearing_constants(system.bearing, system.material)
    assert bc.stiffness == pytest.approx(1.40e10, rel=0.01)
    assert math.degrees(bc.alpha0) == pytest.approx(5.26, abs=0.01)  # Table 1


def test_exact_constants_agree_with_brewe_hamrock(system):
    """Physics spec section 8: K_b from the exact elliptic integrals agrees with the Brewe-Hamrock
    curve fits (Hamrock & Brewe, J. Lubr. Technol. 105 (1983) 171-177) within 3%. Per contact the
    outer (R_y/R_x = 14) agrees within 1%; the inner (R_y/R_x = 80) within 5%, because the
    ellipticity fit kappa = 1.0339 (R_y/R_x)^0.636 drifts at such conformity (16.8 against 15.96)."""
    bc = bearing_constants(system.bearing, system.material)
    e_red = reduced_modulus(system.material.youngs_modulus, system.material.poisson_ratio)
    assert brewe_hamrock_stiffness(bc.outer.r_x, bc.outer.r_y, e_red) == pytest.approx(bc.outer.stiffness, rel=0.01)
    assert brewe_hamrock_stiffness(bc.inner.r_x, bc.inner.r_y, e_red) == pytest.approx(bc.inner.stiffness, rel=0.05)
    k_bh = combined_stiffness(
        brewe_hamrock_stiffness(bc.inner.r_x, bc.inner.r_y, e_red),
        brewe_hamrock_stiffness(bc.outer.r_x, bc.outer.r_y, e_red),
    )
    assert k_bh == pytest.approx(bc.stiffness, rel=0.03)


def test_semi_axes_reproduce_hertz_deflection(system):
    """Semi-axes and load-deflection constant agree with Hamrock's closed forms (Hamrock, Fundamentals
    of Fluid Film Lubrication, ch. 17): a / b = kappa, a ~ Q^(1/3), and
    delta = F ((9 / (2 E R)) (Q / (pi kappa E'))^2)^(1/3) = (Q / K)^(2/3)."""
    bc = bearing_constants(system.bearing, system.material)
    for cc in (bc.inner, bc.outer):
        a1, b1 = cc.semi_axes(10.0)
        a8, b8 = cc.semi_axes(80.0)
        assert a1 / b1 == pytest.approx(cc.kappa, rel=1e-12)
        assert a8 / a1 == pytest.approx(2.0, rel=1e-12)  # a ~ Q^(1/3)
        # Hamrock: delta = F (9 / (2 E R)) (Q / (pi kappa E'))^2)^(1/3) equals (Q / K)^(2/3)
        e_red = reduced_modulus(system.material.youngs_modulus, system.material.poisson_ratio)
        q = 50.0
        delta = cc.ellip_k * ((9 / (2 * cc.ellip_e * cc.r_eff)) * (q / (math.pi * cc.kappa * e_red)) ** 2) ** (1 / 3)
        assert (q / cc.stiffness) ** (2 / 3) == pytest.approx(delta, rel=1e-12)
        # and the contact ellipse's area pi a b = pi kappa^(1/3) (6 E Q R / (pi E'))^(2/3)
        a, b = cc.semi_axes(q)
        expected = cc.kappa ** (1 / 3) * (6 * cc.ellip_e * q * cc.r_eff / (math.pi * e_red)) ** (2 / 3)
        assert a * b == pytest.approx(expected, rel=1e-12)


def test_ellipticity_rejects_ratio_below_one():
    with pytest.raises(ValueError, match="radius_ratio"):
        ellipticity(0.5)


def test_ellipticity_grows_with_conformity():
    assert np.all(np.diff([ellipticity(r) for r in (2, 5, 10, 50)]) > 0)
