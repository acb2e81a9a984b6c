"""Named parameter sets, each citing its source (in the manner of PyBaMM's parameter sets)."""

from __future__ import annotations

import dataclasses

from .errors import UnknownNameError
from .params import (
    BearingGeometry,
    Housing,
    Lubricant,
    Material,
    Realism,
    Rotor,
    RotorBearingSystem,
    SimulationSettings,
    Unbalance,
    Waviness,
)


def liu2021() -> RotorBearingSystem:
    """Rigid rotor on two 6308 deep-groove ball bearings.

    Source: LIU Jing, "A comprehensive comparative investigation of frictional force models for
    dynamics of rotor-bearing systems", J. Cent. South Univ. (2021), Table 1 and section 3, as
    read in the project's physics spec section 1:

    * bearing: Z = 8, D_b = 15.081 mm, d_m = 65 mm, r_i = 7.665 mm, r_o = 8.01 mm, P_d = 5 um
      (alpha0 = 5.26 deg); d = 40 mm, D = 90 mm, B = 23 mm, C0 = 24 kN (catalogue 6308; the table's
      B = 40 mm is not used);
    * E = 206 GPa, nu = 0.33; oil eta = 0.37 Pa s, alpha_p = 1.5e-8 m^2/N, rho = 960 kg/m^3;
    * rotor 3.5 kg, I_x = I_y = 0.5177 kg m^2, I_z = 0.0044 kg m^2, l1 = 0.0875 m, l2 = 0.1275 m,
      load point l = 0.174 m from the left bearing; housings 4.2 kg, k_h = 2.9911e7 N/m;
    * c_b = c_h = 5000 N s/m; preload 20 N along +z; gravity 9.81 m/s^2 along +x.
    """
    return RotorBearingSystem(
        bearing=BearingGeometry(
            n_balls=8,
            ball_diameter=15.081e-3,
            pitch_diameter=65e-3,
            inner_groove_radius=7.665e-3,
            outer_groove_radius=8.01e-3,
            diametral_clearance=5e-6,
            bore=40e-3,
            outside_diameter=90e-3,
            width=23e-3,
            static_load_rating=24e3,
        ),
        material=Material(youngs_modulus=206e9, poisson_ratio=0.33),
        lubricant=Lubricant(dynamic_viscosity=0.37, pressure_viscosity=1.5e-8, density=960.0),
        rotor=Rotor(
            mass=3.5,
            inertia_transverse=0.5177,
            inertia_polar=0.0044,
            left_bearing_distance=0.0875,
            right_bearing_distance=0.1275,
            load_position=0.174,
        ),
        housing=Housing(mass=4.2, stiffness=2.9911e7, damping=5000.0),
        bearing_damping=5000.0,
        axial_preload=20.0,
        gravity_x=9.81,
        gravity_y=0.0,
        gravity_z=0.0,
    )


def liu2021_realistic() -> RotorBearingSystem:
    """:func:`liu2021` plus the physics of a real machine (physics-spec-realism.md section 7):

    * unbalance: grade G2.5, static, a_u = 0, phi_u = 0 (U = m_r G / Omega at each speed) - ISO
      21940-11:2016, the grade for machine-tool drives, small electric armatures, turbo-compressors;
    * race waviness: inner and outer race of both bearings, orders p = 2 .. 10, A_p = 0.2 um x 2 / p
      (0.2 um at p = 2 down to 0.04 um at p = 10), phases seeded - amplitudes within the range of the
      published waviness models, falling with order as measured spectra do (Wardle 1988; Yhland 1992;
      Harsha, Sandeep & Prakash 2004);
    * ball diameters: deviations uniform in +-0.25 um, seeded - ISO 3290-1 grade G10 lot diameter
      variation 0.5 um; no ball waviness (balls are much rounder than rings);
    * seed 2024, drawn with the recipe of the addendum's section 2.2;
    * ball centrifugal force with the per-ball two-contact equilibrium, rho_b = 7850 kg/m^3 (bearing
      steel) - Jones 1960; Harris & Kotzalas 2007 (addendum section 3; ``realism.ball_centrifugal = 1``);
    * friction sharing "split" (addendum section 5; ``realism.friction_sharing = 3``);
    * the analytical friction model with its EHL rolling resistance (addendum section 4.7,
      ``realism.rolling_resistance_ehl = 1``): the hydrodynamic rolling force of every loaded contact,
      F_R = C_R Q^0.3417 from Goksem & Hargreaves (1978, line contact applied strip-wise across the contact
      width), with the paper's oil (eta0 = 0.37 Pa s, alpha = 1.5e-8 m^2/N), its torque sum (F_R,i + F_R,o)
      d_m/2 and its share of the ball-cage force; present whether or not the film enters the contact law (it
      does not here). It acts only where the analytical model is chosen (the other models ignore it).
    """
    return dataclasses.replace(
        liu2021(),
        realism=Realism(
            unbalance=Unbalance(grade=2.5, plane=0.0, phase=0.0),
            waviness=Waviness(
                race_amplitude=0.2e-6, order_min=2, order_max=10, bearings=0, ball_diameter_max=0.25e-6, seed=2024
            ),
            friction_sharing=3,
            ball_centrifugal=1,
            ball_density=7850.0,
            rolling_resistance_ehl=1,
        ),
    )


def liu2021_realistic_ehl() -> RotorBearingSystem:
    """:func:`liu2021_realistic` plus the EHL oil film in the contact law (physics-spec-realism.md section 7,
    the film row, and section 4):

    * ``realism.ehl_film = 1``: Hamrock-Dowson central film at both contacts of every ball, isothermal and
      fully flooded (Hamrock & Dowson 1977, Part III), with the paper's oil eta0 = 0.37 Pa s and alpha =
      1.5e-8 m^2/N (liu2021's lubricant; Liu 2021, Table 1), the exact ellipticity of the Hertz contact;
    * ``realism.film_floor = 5`` N: the film is frozen below 5 N, where the formula leaves its
      elastic-piezoviscous regime (spec 4.2-4.3: at 5 N, alpha p_H = 3.7 and g_E = 17 at 3000 r/min);
    * ``realism.film_scale = 1``: no starvation or thermal correction (spec 4.4-4.5; the paper gives neither
      the inlet meniscus nor the oil's thermal data);
    * ``realism.film_damping = 0``: no squeeze-film damping (spec 4.6: the lumped c_b = 5000 N s/m is kept);
    * ``realism.roughness = 0.1e-6`` m: sigma for Lambda only (spec 4.4's default; no effect on the dynamics).

    Why a second set and not the realistic default (spec section 7): with this oil and speed the formula is
    extrapolated far outside the range it was fitted on, and with its weak load dependence it predicts a
    film preload of about 100 N per ball at 3000 r/min that makes the response nearly independent of the
    external axial load; until checked against measurement it stays a named option. The rest of the set
    (the EHL rolling resistance of the analytical model included, spec 4.7) is :func:`liu2021_realistic`'s,
    including the ball centrifugal force (``realism.ball_centrifugal = 1``, section 7's row "ball centrifugal
    force: on" for both sets) with the per-contact film law inside the per-ball equilibrium (spec 4.3, "with
    section 3: each contact separately", Q_c = K_c (Delta_c + h_c,c(Q_c))^1.5; film damping stays off, as
    section 7 says, and is refused together with the centrifugal force).
    """
    base = liu2021_realistic()
    return dataclasses.replace(
        base,
        realism=dataclasses.replace(
            base.realism,
            ehl_film=1,
            film_floor=5.0,
            film_scale=1.0,
            film_damping=0,
            roughness=0.1e-6,
            ball_centrifugal=1,
        ),
    )


PARAMETER_SETS = {
    "liu2021": liu2021,
    "liu2021_realistic": liu2021_realistic,
    "liu2021_realistic_ehl": liu2021_realistic_ehl,
}


def parameter_set(name: str) -> RotorBearingSystem:
    """The named parameter set; an unknown name lists the known ones."""
    try:
        return PARAMETER_SETS[name]()
    except KeyError:
        raise UnknownNameError(f"unknown parameter set {name!r}; known: {', '.join(PARAMETER_SETS)}") from None


def paper_settings(**overrides) -> SimulationSettings:
    """The paper's integration: dt = 1e-5 s, 2 s simulated, the first 1 s discarded (1 Hz resolution)."""
    return SimulationSettings(**{"dt": 1e-5, "t_end": 2.0, "t_settle": 1.0, **overrides})


# Chosen by the convergence study kept in tests/test_convergence.py (see docs/solver.md): against
# dt = 1e-5 s with a long settling time (window start shifted by whole ball-pass periods, so that both
# windows see the same phase of the periodic response), the RMS of every channel agrees within 1e-4.
# Measured (max over channels, 5 operating points x models): dt = 5e-5 s leaves 2e-4 on the tiny
# rotor translational channels (theta channels 1e-5); dt = 2.5e-5 s with 0.1 s settling leaves <= 2.5e-5;
# 0.05 s settling leaves ~4e-4 (a slowly decaying mode).
FAST_DT = 2.5e-5
FAST_SETTLE = 0.1


def fast_settings(**overrides) -> SimulationSettings:
    """Faster preset: dt = 2.5e-5 s, 0.1 s settling from the static equilibrium, 1 s analysis window."""
    return SimulationSettings(**{"dt": FAST_DT, "t_end": FAST_SETTLE + 1.0, "t_settle": FAST_SETTLE, **overrides})


SETTINGS_PRESETS = {"paper": paper_settings, "fast": fast_settings}


def settings_preset(name: str, **overrides) -> SimulationSettings:
    try:
        return SETTINGS_PRESETS[name](**overrides)
    except KeyError:
        raise UnknownNameError(f"unknown settings preset {name!r}; known: {', '.join(SETTINGS_PRESETS)}") from None
