"""Modal analysis of the 11-DOF rotor–bearing–housing system and its Campbell diagram.

:func:`modes` linearises the equations of motion (physics spec section 4, the kernel's own
right-hand side :func:`solver.integrate.evaluate_rhs`) about the quasi-static state of an operating
point (:func:`solver.static.solve_system`), for any parameter set and friction option:

* the state Jacobian A = d(dy/dt)/dy (22 x 22) by central finite differences, the step of each state
  scaled to its magnitude (:data:`REL_STEP` times max(|y_i|, a floor of the system's own size: the
  largest static displacement for the translations, that over R_i for the tilts, that times
  :data:`VELOCITY_RATE` for the velocities);
* the ball positions move with the cage, so the system is periodic with the ball-pass period
  2 pi / (Z omega_c), not constant: A is averaged over that period at :data:`N_PHASES` equally spaced
  cage phases (each phase its own quasi-static state), i.e. the modes are those of the
  period-averaged (time-invariant) system; the varying compliance itself is what the simulation
  adds. The spread of the natural frequencies over the phases is reported (``phase_spread``);
* the eigenvalues lambda of A give the natural frequencies f_n = |lambda| / 2 pi [Hz], the damped
  frequencies |Im lambda| / 2 pi [Hz] and the damping ratios zeta = -Re lambda / |lambda|; an
  overdamped mode shows as two real eigenvalues with one dominant DOF, paired into
  f_n = sqrt(lambda_1 lambda_2) / 2 pi and zeta = -(lambda_1 + lambda_2) / (2 sqrt(lambda_1 lambda_2));
* each mode shape (11 complex displacements) is labelled by its dominant DOF, the one with the largest
  share m_i |v_i|^2 of the modal kinetic energy (m_i the generalised mass: kg, or kg m^2 for a tilt),
  and grouped (rotor lateral / axial / tilt, housing left / right lateral / axial). A rotor tilt mode
  whirls forward (with the spin, +z) or backward: its tilt vector (theta_y, -theta_x), the direction
  of the shaft axis, turns the way of its larger circular component.

:func:`campbell` repeats :func:`modes` over a range of speeds and finds where each mode's natural
frequency crosses the excitation lines 1x (shaft), BPFO and BPFI. Units: Hz, r/min, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .layout import DOF_NAMES, N_DOF, N_STATE, P_OMEGA_C, P_THETA0, masses
from .params import OperatingPoint, RotorBearingSystem, SimulationSettings

REL_STEP = 1e-5  # finite-difference step relative to each state's magnitude [-]
VELOCITY_RATE = 2e3  # velocity floor of the step: the length floor times this rate [1/s] (A is linear in them)
N_PHASES = 4  # cage phases per ball-pass period over which the Jacobian is averaged
REAL_TOL = 1e-9  # |Im lambda| / |lambda| below this: a real (overdamped) eigenvalue
WHIRL_TOL = 0.05  # circular components differing by less than this share: a planar (non-whirling) mode

GROUPS = {
    "x_r": "rotor lateral",
    "y_r": "rotor lateral",
    "z_r": "rotor axial",
    "theta_x": "rotor tilt",
    "theta_y": "rotor tilt",
    "x_hL": "housing left lateral",
    "y_hL": "housing left lateral",
    "z_hL": "housing left axial",
    "x_hR": "housing right lateral",
    "y_hR": "housing right lateral",
    "z_hR": "housing right axial",
}
EXCITATIONS = {"1x": "f_shaft", "BPFO": "f_bpfo", "BPFI": "f_bpfi"}


@dataclass(frozen=True)
class Modes:
    """Modes of the linearised system at one operating point, sorted by natural frequency.

    ``frequencies`` (n,) natural frequencies f_n [Hz]; ``damped_frequencies`` (n,) [Hz] (0 for an
    overdamped mode); ``damping_ratios`` (n,) [-]; ``labels`` dominant DOF of each mode (names of
    :data:`solver.layout.DOF_NAMES`); ``groups`` its group (:data:`GROUPS`); ``whirl`` "forward",
    "backward" or "" (rotor tilt modes only); ``energy`` (n, 11) share of each DOF in the modal
    kinetic energy; ``shapes`` (n, 11) complex mode shapes [m, rad], largest component 1;
    ``phase_spread`` (n,) largest relative deviation of f_n between the cage phases [-];
    ``speed_rpm`` [r/min]; ``excitations`` {"f_shaft", "f_bpfo", "f_bpfi", ...} [Hz];
    ``jacobian`` (22, 22) the phase-averaged state Jacobian [1/s, 1/s^2].
    """

    frequencies: np.ndarray
    damped_frequencies: np.ndarray
    damping_ratios: np.ndarray
    labels: tuple
    groups: tuple
    whirl: tuple
    energy: np.ndarray = field(repr=False)
    shapes: np.ndarray = field(repr=False)
    phase_spread: np.ndarray = field(repr=False)
    speed_rpm: float = 0.0
    excitations: dict = field(default_factory=dict)
    jacobian: np.ndarray = field(default=None, repr=False)

    def __len__(self) -> int:
        return len(self.frequencies)

    def find(self, group: str, whirl: str | None = None) -> list[int]:
        """Indices of the modes of ``group`` (and ``whirl`` if given), lowest frequency first."""
        return [i for i in range(len(self)) if self.groups[i] == group and (whirl is None or self.whirl[i] == whirl)]

    def to_dict(self) -> dict:
        return {
            "speed_rpm": self.speed_rpm,
            "excitations_hz": dict(self.excitations),
            "modes": [
                {
                    "frequency_hz": float(self.frequencies[i]),
                    "damped_frequency_hz": float(self.damped_frequencies[i]),
                    "damping_ratio": float(self.damping_ratios[i]),
                    "dominant_dof": self.labels[i],
                    "group": self.groups[i],
                    "whirl": self.whirl[i],
                    "energy_share": {n: float(e) for n, e in zip(DOF_NAMES, self.energy[i]) if e >= 1e-3},
                    "phase_spread": float(self.phase_spread[i]),
                }
                for i in range(len(self))
            ],
        }


def jacobian(p: np.ndarray, y: np.ndarray, t: float = 0.0) -> np.ndarray:
    """State Jacobian d(dy/dt)/dy (22, 22) of the case packed in ``p`` at (t, y), by central differences
    with the step of each state scaled to its magnitude (see the module docstring)."""
    from .integrate import evaluate_rhs
    from .layout import P_RI

    length = max(float(np.abs(y[:3]).max()), float(np.abs(y[5:N_DOF]).max()), 1e-9)
    floor = np.full(N_STATE, length)
    floor[3:5] = length / p[P_RI]
    floor[N_DOF:] = floor[:N_DOF] * VELOCITY_RATE
    h = REL_STEP * np.maximum(np.abs(y), floor)
    jac = np.empty((N_STATE, N_STATE))
    for i in range(N_STATE):
        yp, ym = y.copy(), y.copy()
        yp[i] += h[i]
        ym[i] -= h[i]
        jac[:, i] = (evaluate_rhs(t, yp, p)[0] - evaluate_rhs(t, ym, p)[0]) / (yp[i] - ym[i])
    return jac


def averaged_jacobian(p: np.ndarray, bc, n_phases: int = N_PHASES) -> tuple[np.ndarray, list[np.ndarray]]:
    """(mean Jacobian, the Jacobian at each phase) over ``n_phases`` cage phases of one ball-pass period,
    each about its own quasi-static state."""
    from .static import solve_system

    z = int(bc.n_balls)
    jacs = []
    for k in range(n_phases):
        pk = p.copy()
        pk[P_THETA0] = p[P_THETA0] + 2.0 * math.pi * k / (z * n_phases)
        eq = solve_system(pk, bc)
        jacs.append(jacobian(pk, eq.state()))
    return np.mean(jacs, axis=0), jacs


def _energy(p: np.ndarray, shapes: np.ndarray) -> np.ndarray:
    e = masses(p)[None, :] * np.abs(shapes) ** 2
    return e / e.sum(axis=1, keepdims=True)


def _whirl(shape: np.ndarray) -> str:
    """Whirl of a rotor tilt mode: the tilt vector (theta_y, -theta_x) = Re(w e^(i omega t)) splits into
    a forward circle (w_y - i w_x) / 2 e^(i omega t) and a backward one; the larger one decides."""
    a, b = shape[4], -shape[3]
    fwd, bwd = abs(a + 1j * b), abs(a - 1j * b)
    if abs(fwd - bwd) <= WHIRL_TOL * (fwd + bwd):
        return ""
    return "forward" if fwd > bwd else "backward"


def eigen_modes(jac: np.ndarray, p: np.ndarray) -> dict:
    """Natural frequencies, damping ratios, shapes, labels of the state matrix ``jac`` (unsorted dict of arrays)."""
    lam, vec = np.linalg.eig(jac)
    shapes_all = vec[:N_DOF].T  # (22, 11) displacement part of each eigenvector
    energy_all = _energy(p, shapes_all)
    dominant = np.argmax(energy_all, axis=1)
    mag = np.abs(lam)
    real = np.abs(lam.imag) <= REAL_TOL * np.maximum(mag, 1e-300)
    out = {"wn": [], "wd": [], "zeta": [], "shape": [], "energy": [], "dof": []}

    def add(wn, wd, zeta, i):
        out["wn"].append(wn)
        out["wd"].append(wd)
        out["zeta"].append(zeta)
        out["shape"].append(shapes_all[i])
        out["energy"].append(energy_all[i])
        out["dof"].append(int(dominant[i]))

    for i in np.nonzero(~real & (lam.imag > 0))[0]:
        add(mag[i], lam.imag[i], -lam.real[i] / mag[i], i)
    # real eigenvalues: pair those of the same dominant DOF (an overdamped mode); a lone one is a first-order mode
    reals = sorted(np.nonzero(real)[0], key=lambda i: (dominant[i], mag[i]))
    used: set = set()
    for i in reals:
        if i in used:
            continue
        partner = next((j for j in reals if j != i and j not in used and dominant[j] == dominant[i]), None)
        used.add(i)
        if partner is None:
            add(mag[i], 0.0, 1.0 if lam.real[i] < 0 else -1.0, i)
            continue
        used.add(partner)
        l1, l2 = lam.real[i], lam.real[partner]
        wn = math.sqrt(abs(l1 * l2))
        add(wn, 0.0, -(l1 + l2) / (2.0 * wn) if wn > 0 else 1.0, i if mag[i] < mag[partner] else partner)
    return {k: np.array(v) for k, v in out.items()}


def modes(
    system: RotorBearingSystem,
    operating: OperatingPoint | None = None,
    friction="none",
    n_phases: int = N_PHASES,
    cage_angle0: float = 0.0,
) -> Modes:
    """Modes of ``system`` linearised about its quasi-static state at ``operating`` (speed, loads) with the
    ``friction`` option (a model name or a :class:`~solver.friction.FrictionSpec`); see the module docstring.
    Raises :class:`~solver.errors.EquilibriumError` when no quasi-static state is found."""
    from .batch import prepare
    from .errors import ParameterError

    if not (isinstance(n_phases, int) and 1 <= n_phases <= 64):
        raise ParameterError(f"n_phases = {n_phases!r} must be an integer in [1, 64]")
    operating = operating or OperatingPoint()
    case = prepare(system, operating, friction, SimulationSettings(cage_angle0=cage_angle0))
    p, bc = case.p, case.bc
    jac, jacs = averaged_jacobian(p, bc, n_phases)
    em = eigen_modes(jac, p)
    order = np.argsort(em["wn"], kind="stable")
    wn = em["wn"][order]
    # spread over the phases: each phase's modes, matched by nearest natural frequency
    spread = np.zeros(wn.size)
    for jk in jacs:
        wk = np.sort(eigen_modes(jk, p)["wn"])
        if wk.size == wn.size:
            spread = np.maximum(spread, np.abs(wk - wn) / np.maximum(wn, 1e-300))
    shapes = em["shape"][order]
    norm = shapes[np.arange(shapes.shape[0]), np.argmax(np.abs(shapes), axis=1)]
    shapes = shapes / norm[:, None]
    labels = tuple(DOF_NAMES[d] for d in em["dof"][order])
    groups = tuple(GROUPS[lab] for lab in labels)
    whirl = tuple(_whirl(s) if g == "rotor tilt" and p[P_OMEGA_C] != 0.0 else "" for s, g in zip(shapes, groups))
    return Modes(
        wn / (2 * math.pi),
        em["wd"][order] / (2 * math.pi),
        em["zeta"][order],
        labels,
        groups,
        whirl,
        em["energy"][order],
        shapes,
        spread,
        float(operating.speed_rpm),
        bc.characteristic_frequencies(operating.speed_rpm),
        jac,
    )


@dataclass(frozen=True)
class Campbell:
    """Natural frequencies against speed.

    ``speeds`` (S,) [r/min]; ``lines`` {name: (S,) [Hz]} one line per mode, named "group k" (k-th lowest
    of its group) plus " (forward)" / " (backward)" for whirling tilt modes (NaN where the mode is
    missing); ``damping`` {name: (S,)} damping ratios; ``excitations`` {"1x", "BPFO", "BPFI": (S,) [Hz]};
    ``crossings`` list of {"mode", "excitation", "speed_rpm", "frequency_hz"} (linear interpolation
    between the grid speeds; underdamped modes only); ``modes`` the :class:`Modes` at each speed.
    """

    speeds: np.ndarray
    lines: dict
    damping: dict
    excitations: dict
    crossings: list
    modes: tuple = field(repr=False)

    def to_dict(self) -> dict:
        def clean(a):
            return [None if not np.isfinite(v) else float(v) for v in a]

        return {
            "speeds_rpm": self.speeds.tolist(),
            "natural_frequencies_hz": {k: clean(v) for k, v in self.lines.items()},
            "damping_ratios": {k: clean(v) for k, v in self.damping.items()},
            "excitations_hz": {k: v.tolist() for k, v in self.excitations.items()},
            "crossings": list(self.crossings),
        }


def _line_names(m: Modes) -> list[str]:
    """Campbell line of each mode: "group k" (+ its whirl); at standstill the tilt modes, which do not whirl,
    continue the backward (lower) and forward (higher) lines of the spinning rotor."""
    names, count = [], {}
    still = [i for i in m.find("rotor tilt") if not m.whirl[i]] if m.speed_rpm == 0.0 else []
    for i, (g, w) in enumerate(zip(m.groups, m.whirl)):
        if i in still[:2]:
            w = ("backward", "forward")[still.index(i)]
        key = (g, w)
        count[key] = count.get(key, 0) + 1
        names.append(f"{g} {count[key]}" + (f" ({w})" if w else ""))
    return names


def crossings(speeds: np.ndarray, line: np.ndarray, excitation: np.ndarray) -> list[tuple[float, float]]:
    """(speed, frequency) where ``line`` - ``excitation`` changes sign between grid speeds (linear interpolation)."""
    d = line - excitation
    out = []
    for i in range(len(speeds) - 1):
        if not (np.isfinite(d[i]) and np.isfinite(d[i + 1])):
            continue
        if d[i] == 0.0:
            out.append((float(speeds[i]), float(line[i])))
        elif d[i] * d[i + 1] < 0:
            s = d[i] / (d[i] - d[i + 1])
            out.append(
                (float(speeds[i] + s * (speeds[i + 1] - speeds[i])), float(line[i] + s * (line[i + 1] - line[i])))
            )
    if len(d) and d[-1] == 0.0:
        out.append((float(speeds[-1]), float(line[-1])))
    return out


def campbell(
    system: RotorBearingSystem,
    speeds,
    operating: OperatingPoint | None = None,
    friction="none",
    n_phases: int = N_PHASES,
) -> Campbell:
    """:func:`modes` at each of ``speeds`` [r/min] (the loads of ``operating``), the 1x, BPFO and BPFI lines
    and their crossings with each mode."""
    import dataclasses

    speeds = np.asarray(speeds, dtype=float)
    operating = operating or OperatingPoint()
    per_speed = tuple(
        modes(system, dataclasses.replace(operating, speed_rpm=float(n)), friction, n_phases) for n in speeds
    )
    names: list[str] = []
    for m in per_speed:
        for nm in _line_names(m):
            if nm not in names:
                names.append(nm)
    lines = {nm: np.full(speeds.size, np.nan) for nm in names}
    damping = {nm: np.full(speeds.size, np.nan) for nm in names}
    for s, m in enumerate(per_speed):
        for i, nm in enumerate(_line_names(m)):
            lines[nm][s] = m.frequencies[i]
            damping[nm][s] = m.damping_ratios[i]
    exc = {k: np.array([m.excitations[v] for m in per_speed]) for k, v in EXCITATIONS.items()}
    # an overdamped mode (zeta >= 1) does not resonate: no crossing is reported for it
    under = {nm: np.where(damping[nm] < 1.0, lines[nm], np.nan) for nm in names}
    cross = [
        {"mode": nm, "excitation": k, "speed_rpm": sp, "frequency_hz": fq}
        for nm in names
        for k in exc
        for sp, fq in crossings(speeds, under[nm], exc[k])
    ]
    return Campbell(speeds, lines, damping, exc, cross, per_speed)
