"""Layout of the flat float64 parameter vector ``p`` read by the numba kernels, and of the state.

The kernels take all physical constants from ``p``, by the slot names below (module-level integer
constants, which numba folds at compile time); nothing physical is hard-coded in a kernel. The same
names index ``p`` in the scipy reference path (:mod:`solver.reference`), the quasi-static solver and
the tests: nothing reads ``p`` by a bare number. :func:`pack` builds ``p`` from the frozen parameter
objects; :data:`HEADER_SLOTS` lists the slots in index order and :func:`header` reads them by name.

``p`` = header (N_HEADER,) | ball cos offsets (Z,) | ball sin offsets (Z,) | friction block (with the
waviness block of :mod:`solver.waviness` at its end when that option is on);
``p[P_BALL_OFF]`` and ``p[P_FRIC_OFF]`` hold the offsets of the last two parts. A batched
(structure-of-arrays) kernel indexes the same slot names per case.

State vector y (22,): positions then velocities of
``x_r, y_r, z_r, theta_x, theta_y, x_hL, y_hL, z_hL, x_hR, y_hR, z_hR`` [m, rad].
"""

from __future__ import annotations

import numpy as np

from .geometry import BearingConstants, ball_angles

N_DOF = 11
N_STATE = 2 * N_DOF
DOF_NAMES = ("x_r", "y_r", "z_r", "theta_x", "theta_y", "x_hL", "y_hL", "z_hL", "x_hR", "y_hR", "z_hR")

# --- scalar slots of p ------------------------------------------------------------------
P_Z = 0  # number of balls
P_KB = 1  # ball stiffness K_b [N/m^1.5]
P_A0 = 2  # A0 [m]
P_SR0 = 3  # A0 cos(alpha0) [m]
P_RI = 4  # inner groove curvature-centre radius R_i [m]
P_RC = 5  # inner-race contact radius r_c [m] (friction traction arm)
P_AL = 6  # axial position of the left bearing, -l1 [m]
P_AR = 7  # axial position of the right bearing, +l2 [m]
P_AF = 8  # axial position of the external load, l - l1 [m]
P_MR = 9  # rotor mass [kg]
P_IT = 10  # transverse inertia I_x = I_y [kg m^2]
P_IZ = 11  # polar inertia I_z [kg m^2]
P_MH = 12  # housing mass [kg]
P_KH = 13  # housing stiffness [N/m]
P_CH = 14  # housing damping [N s/m]
P_CB = 15  # bearing damping [N s/m]
P_GX = 16  # gravity [m/s^2]
P_GY = 17
P_GZ = 18
P_FX = 19  # external load [N]
P_FY = 20
P_FZ = 21  # external axial load plus preload [N]
P_OMEGA = 22  # shaft speed [rad/s]
P_OMEGA_C = 23  # cage speed [rad/s]
P_THETA0 = 24  # angle of ball 1 at t = 0 [rad]
P_FRIC_CODE = 25  # friction model code (see solver.friction)
P_SHARING = 26  # 0: load-proportional traction sharing, 1: uniform over all balls, 2: split (load-independent
#    part uniform, the rest by load; physics-spec-realism section 5)
P_FRIC_OFF = 27  # offset of the friction-model block in p
P_BALL_OFF = 28  # offset of the ball cos/sin offsets in p
P_KB13 = 29  # K_b^(1/3) [N^(1/3) / m^0.5]
# realism options (issue 10, physics-spec-realism.md); all zero when off
P_UNB_F = 30  # static-unbalance force amplitude U Omega^2 [N] (section 1)
P_UNB_A = 31  # its plane a_u, axial position from the COG [m]
P_UNB_C = 32  # cos, sin of its phase phi_u
P_UNB_S = 33
P_UNBC_M = 34  # couple-unbalance moment amplitude U_c b Omega^2 [N m]
P_UNBC_C = 35  # cos, sin of its phase phi_c
P_UNBC_S = 36
P_M_IND = 37  # load-independent friction torque per bearing, shared uniformly under "split" [N m] (section 5)
P_SPLIT_A4 = 38  # "split": the model's own per-ball torque a4 Q_j^(4/3) + a5 Q_j^(5/3) [N m / N^(4/3), / N^(5/3)]
P_SPLIT_A5 = 39  #    (analytical model; 0 for the models whose load-dependent part is shared by load)
P_WAV_OFF = 40  # offset of the waviness block (solver.waviness) inside the case's friction block, -1: none
# EHL film (physics-spec-realism section 4); all zero when realism.ehl_film is off (solver.ehl)
P_EHL_XF = 41  # series ball: x_f = (Q_f / K_b)^(2/3) [m]; > 0 marks a case with the film on
P_EHL_HF = 42  # series ball: film at the floor load, h_c,i(Q_f) + h_c,o(Q_f) [m] (0 at zero speed)
P_EHL_XFI = 43  # per contact (ball equilibrium of section 3): (Q_f / K_i)^(2/3), (Q_f / K_o)^(2/3) [m]
P_EHL_XFO = 44
P_EHL_HFI = 45  # per contact: h_c,i(Q_f), h_c,o(Q_f) [m]
P_EHL_HFO = 46
P_EHL_CF = 47  # series squeeze damping at the floor load c(Q_f) [N s/m] (c = c_f h_f / h); 0: film damping off
# ball centrifugal force (physics-spec-realism section 3)
P_BCF_ON = 48  # 1: per-ball two-contact equilibrium with F_c (realism.ball_centrifugal), 0: series contact law
P_BCF_FC = 49  # F_c = m_b d_m omega_c^2 / 2 per ball [N] (0 with the switch off)
P_BCF_KI = 50  # inner and outer Hertz constants K_i, K_o [N/m^1.5]
P_BCF_KO = 51
P_BCF_KI13 = 52  # their cube roots [N^(1/3)/m^0.5]
P_BCF_KO13 = 53
P_BCF_RHO_I = 54  # rho_i = r_i - D_b/2, rho_o = r_o - D_b/2 [m]
P_BCF_RHO_O = 55
P_BCF_SHARE = 56  # K_i^(2/3) / (K_i^(2/3) + K_o^(2/3)): outer share of the series approach (cold start) [-]
P_BCF_RISE = 57  # (F_c / K_o)^(2/3), the outer approach under F_c alone [m]
P_BCF_RATIO = 58  # (K_o / K_i)^(2/3), the Newton step limit of solver.geometry.ball_newton_step [-]
P_BCF_TOL = 59  # force residual of the per-ball Newton (realism.ball_newton_tol) [N]
P_BCF_A4O = 60  # "split": the outer-contact part of P_SPLIT_A4, P_SPLIT_A5 (their terms take Q_o^(4/3), Q_o^(5/3))
P_BCF_A5O = 61
P_OMEGA_B = 62  # ball spin relative to the cage omega_b [rad/s] when some ball has waviness (section 2.2), else 0
# EHL rolling resistance of the analytical friction model (physics-spec-realism 4.7); all zero when off
P_RR_ON = 63  # 1: the case's friction model uses the sums of Q^e_R over the loaded contacts (C_R nonzero), 0: not
P_SPLIT_ARI = 64  # "split": per-ball rolling terms a_R,i Q_ij^e_R + a_R,o Q_oj^e_R [N m / N^e_R] (spec 5.2)
P_SPLIT_ARO = 65
# film damping with the ball equilibrium (physics-spec-realism 4.6 with 3): each contact's squeeze damping at the
# floor load, c_c(Q_f) = D_c Q_f^0.067 [N s/m] (c_c = c_c(Q_f) h_f,c / h_c); 0: film damping off
P_EHL_CFI = 66
P_EHL_CFO = 67
N_HEADER = 68

# slot names in index order (every P_* constant above; checked contiguous at import)
HEADER_SLOTS = tuple(
    name for name, _ in sorted(((n, v) for n, v in globals().items() if n.startswith("P_")), key=lambda item: item[1])
)
if [globals()[n] for n in HEADER_SLOTS] != list(range(N_HEADER)):
    raise AssertionError(f"solver.layout: header slots must be 0..{N_HEADER - 1}, each once")

SHARING_CODES = {"load": 0, "uniform": 1, "split": 2}

# channel indices into dy (accelerations), in output order
CHANNELS = (
    "theta_x_ddot",
    "theta_y_ddot",
    "rotor_x_ddot",
    "rotor_y_ddot",
    "housing_left_x_ddot",
    "housing_left_y_ddot",
    "housing_right_x_ddot",
    "housing_right_y_ddot",
)
CHANNEL_UNITS = ("rad/s^2", "rad/s^2", "m/s^2", "m/s^2", "m/s^2", "m/s^2", "m/s^2", "m/s^2")
CHANNEL_STATE_INDEX = np.array(
    [N_DOF + 3, N_DOF + 4, N_DOF + 0, N_DOF + 1, N_DOF + 5, N_DOF + 6, N_DOF + 8, N_DOF + 9], dtype=np.int64
)

# aux outputs of the right-hand side
AUX_TORQUE_L = 0  # friction torque, left bearing [N m]
AUX_TORQUE_R = 1
AUX_QMAX_L = 2  # max ball load [N]
AUX_QMAX_R = 3
AUX_UNLOADED_L = 4  # number of unloaded balls
AUX_UNLOADED_R = 5
N_AUX = 6


def pack(
    system,
    operating,
    bc: BearingConstants,
    friction_code: int,
    sharing: str,
    friction_block: np.ndarray,
    theta0: float,
    load_independent_torque: float = 0.0,
    split_powers: tuple[float, float] = (0.0, 0.0),
    split_powers_outer: tuple[float, float] = (0.0, 0.0),
    rolling: tuple[float, float] = (0.0, 0.0),
    split_rolling: tuple[float, float] = (0.0, 0.0),
) -> np.ndarray:
    """Build the kernel parameter vector ``p`` (float64) from the parameter objects.

    ``load_independent_torque`` [N m] and ``split_powers`` (a4, a5): the friction model's load-independent
    part and its per-ball torque terms, used by the "split" sharing only; ``split_powers_outer`` the part of
    (a4, a5) that belongs to the outer contact (its terms take Q_o with the ball centrifugal force).
    ``rolling`` (C_R,i, C_R,o): the model's EHL rolling-force coefficients (physics-spec-realism 4.7; either
    nonzero marks the case ``P_RR_ON``), ``split_rolling`` (a_R,i, a_R,o) its per-ball rolling terms under
    "split". The realism options (unbalance, waviness, EHL film, ball centrifugal force) come from ``system.realism``.

    ``friction_code`` must have a branch in the friction dispatch (else an error naming the known
    models; the kernel itself would return NaN torques for it)."""
    from .friction.dispatch import check_code

    check_code(friction_code)
    if sharing not in SHARING_CODES:
        raise ValueError(f"friction sharing {sharing!r} is not known; known: {', '.join(SHARING_CODES)}")
    z = system.bearing.n_balls
    rotor, housing = system.rotor, system.housing
    omega = operating.omega
    from .waviness import block as waviness_block
    from .waviness import has_ball_waviness

    wav = waviness_block(system.realism.waviness, z)
    p = np.zeros(N_HEADER + 2 * z + friction_block.size + wav.size)
    p[P_Z] = z
    p[P_KB] = bc.stiffness
    p[P_KB13] = np.cbrt(bc.stiffness)
    p[P_A0] = bc.a0
    p[P_SR0] = bc.a0 * np.cos(bc.alpha0)
    p[P_RI] = bc.r_inner_centre
    p[P_RC] = bc.r_contact
    p[P_AL] = -rotor.left_bearing_distance
    p[P_AR] = rotor.right_bearing_distance
    p[P_AF] = rotor.load_position - rotor.left_bearing_distance
    p[P_MR] = rotor.mass
    p[P_IT] = rotor.inertia_transverse
    p[P_IZ] = rotor.inertia_polar
    p[P_MH] = housing.mass
    p[P_KH] = housing.stiffness
    p[P_CH] = housing.damping
    p[P_CB] = system.bearing_damping
    p[P_GX] = system.gravity_x
    p[P_GY] = system.gravity_y
    p[P_GZ] = system.gravity_z
    p[P_FX] = operating.force_x
    p[P_FY] = operating.force_y
    p[P_FZ] = operating.force_z + system.axial_preload
    p[P_OMEGA] = omega
    p[P_OMEGA_C] = omega * bc.cage_ratio()
    p[P_THETA0] = theta0
    p[P_FRIC_CODE] = friction_code
    p[P_SHARING] = SHARING_CODES[sharing]
    unb = system.realism.unbalance
    u_static = unb.static_unbalance(rotor.mass, omega)
    p[P_UNB_F] = u_static * omega * omega
    p[P_UNB_A] = unb.plane
    p[P_UNB_C] = np.cos(unb.phase)
    p[P_UNB_S] = np.sin(unb.phase)
    p[P_UNBC_M] = unb.couple * omega * omega
    p[P_UNBC_C] = np.cos(unb.couple_phase)
    p[P_UNBC_S] = np.sin(unb.couple_phase)
    split = sharing == "split"
    p[P_M_IND] = load_independent_torque if split else 0.0
    p[P_SPLIT_A4] = split_powers[0] if split else 0.0
    p[P_SPLIT_A5] = split_powers[1] if split else 0.0
    film = film_slots(system, bc, omega)
    for slot, value in film.items():
        p[slot] = value
    p[P_BCF_A4O] = split_powers_outer[0] if split else 0.0
    p[P_BCF_A5O] = split_powers_outer[1] if split else 0.0
    from .geometry import ball_equilibrium_constants

    bcf = ball_equilibrium_constants(system, bc, operating.speed_rpm)
    on = bool(system.realism.ball_centrifugal)
    p[P_BCF_ON] = 1.0 if on else 0.0
    p[P_BCF_FC] = bcf.force if on else 0.0
    p[P_BCF_KI] = bcf.k_inner
    p[P_BCF_KO] = bcf.k_outer
    p[P_BCF_KI13] = np.cbrt(bcf.k_inner)
    p[P_BCF_KO13] = np.cbrt(bcf.k_outer)
    p[P_BCF_RHO_I] = bcf.rho_inner
    p[P_BCF_RHO_O] = bcf.rho_outer
    p[P_BCF_SHARE] = bcf.outer_share
    p[P_BCF_RISE] = bcf.outer_rise if on else 0.0
    p[P_BCF_RATIO] = bcf.ratio
    p[P_BCF_TOL] = bcf.tol
    p[P_RR_ON] = 1.0 if (rolling[0] != 0.0 or rolling[1] != 0.0) else 0.0
    p[P_SPLIT_ARI] = split_rolling[0] if split else 0.0
    p[P_SPLIT_ARO] = split_rolling[1] if split else 0.0
    p[P_BALL_OFF] = N_HEADER
    phi = ball_angles(z)
    p[N_HEADER : N_HEADER + z] = np.cos(phi)
    p[N_HEADER + z : N_HEADER + 2 * z] = np.sin(phi)
    off = N_HEADER + 2 * z
    p[P_FRIC_OFF] = off
    p[off : off + friction_block.size] = friction_block
    p[P_WAV_OFF] = friction_block.size if wav.size else -1.0
    if has_ball_waviness(system.realism.waviness, z):
        p[P_OMEGA_B] = 2.0 * np.pi * bc.characteristic_frequencies(operating.speed_rpm)["f_ball_spin"]
    p[off + friction_block.size :] = wav
    return p


def film_slots(system, bc: BearingConstants, omega: float) -> dict[int, float]:
    """The EHL-film header slots of a case at shaft speed ``omega`` [rad/s] (physics-spec-realism section 4,
    :mod:`solver.ehl`): series and per-contact floors, squeeze damping at the floor; all 0 with the film off."""
    slots = (P_EHL_XF, P_EHL_HF, P_EHL_XFI, P_EHL_XFO, P_EHL_HFI, P_EHL_HFO, P_EHL_CF, P_EHL_CFI, P_EHL_CFO)
    r = system.realism
    if not r.ehl_film:
        return dict.fromkeys(slots, 0.0)
    from . import ehl
    from .hertz import reduced_modulus

    e_red = reduced_modulus(system.material.youngs_modulus, system.material.poisson_ratio)
    lub = system.lubricant
    film = ehl.series_film(
        bc,
        e_red,
        omega,
        system.bearing.pitch_diameter,
        lub.dynamic_viscosity,
        lub.pressure_viscosity,
        r.film_floor,
        r.film_scale,
    )
    h_fi, x_fi = ehl.film_floor(film.coef_inner, bc.inner.stiffness, r.film_floor)
    h_fo, x_fo = ehl.film_floor(film.coef_outer, bc.outer.stiffness, r.film_floor)
    floor = r.film_floor**ehl.FILM_LOAD_EXPONENT  # Q_f^0.067: c_c(Q_f) = D_c Q_f^0.067
    d_i = ehl.squeeze_coefficient(bc.inner, lub.dynamic_viscosity, film.coef_inner)
    d_o = ehl.squeeze_coefficient(bc.outer, lub.dynamic_viscosity, film.coef_outer)
    return {
        P_EHL_XF: film.x_floor,
        P_EHL_HF: film.h_floor,
        P_EHL_XFI: x_fi,
        P_EHL_XFO: x_fo,
        P_EHL_HFI: h_fi,
        P_EHL_HFO: h_fo,
        P_EHL_CF: film.damping(r.film_floor) if r.film_damping else 0.0,
        P_EHL_CFI: d_i * floor if r.film_damping else 0.0,
        P_EHL_CFO: d_o * floor if r.film_damping else 0.0,
    }


def without_rotating_loads(p: np.ndarray) -> np.ndarray:
    """A copy of ``p`` (or of a header block ``P`` (N_HEADER, B)) with the unbalance amplitudes zeroed: the
    quasi-static start state is computed without the rotating unbalance force (physics-spec-realism 1.3)."""
    out = np.array(p, dtype=np.float64, copy=True)
    out[P_UNB_F] = 0.0
    out[P_UNBC_M] = 0.0
    return out


def masses(p: np.ndarray) -> np.ndarray:
    """Generalised masses (11,) for the DOF order of the state [kg, kg m^2]."""
    mr, it, mh = p[P_MR], p[P_IT], p[P_MH]
    return np.array([mr, mr, mr, it, it, mh, mh, mh, mh, mh, mh])


def header(p: np.ndarray) -> dict[str, float]:
    """The scalar slots of ``p`` by name (``{"P_Z": 8.0, ...}``), for inspection and tests."""
    return {name: float(p[i]) for i, name in enumerate(HEADER_SLOTS)}
