"""The public entry point: :func:`simulate` one operating point, get a :class:`SimulationResult`."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .errors import SimulationDiverged
from .friction import FrictionSpec, as_spec
from .geometry import bearing_constants
from .integrate import (N_STATS, ST_QMAX, ST_TORQUE_M2, ST_TORQUE_MAX, ST_TORQUE_MEAN, ST_TORQUE_MIN,
                        ST_UNLOADED_SUM, STATUS_NONFINITE, STATUS_OK, rk4_run)
from .layout import CHANNEL_STATE_INDEX, CHANNEL_UNITS, CHANNELS, DOF_NAMES, N_DOF, N_STATE, pack
from .params import OperatingPoint, RotorBearingSystem, SimulationSettings
from .signals import amplitude_spectrum, dominant_peak, peak_to_peak, rms
from .static import solve_system

# Bump when a change alters any simulated number (tests/golden.json holds the numbers of this version).
# 1.1.0: friction-torque mean and std by Welford's update (the std was E[M^2] - mean^2, which cancelled).
SOLVER_VERSION = "1.1.0"


@dataclass(frozen=True)
class SimulationResult:
    """Outputs of one simulation.

    ``scalars``: every scalar output by name (units in :data:`SCALAR_UNITS` via :func:`scalar_unit`);
    ``frequencies`` (M,) [Hz] and ``spectra`` {channel: (M,)} amplitude spectra in the channel's unit;
    ``signals`` {"time": (N,), channel: (N,), dof: (N,), dof_dot: (N,)} the analysed window, only when
    ``settings.store_signals``; ``wall_time`` [s] of the integration (compilation excluded once warm).
    """

    scalars: dict
    frequencies: np.ndarray = field(repr=False)
    spectra: dict = field(repr=False)
    signals: dict | None = field(default=None, repr=False)
    wall_time: float = 0.0

    def to_dict(self, spectra: bool = False) -> dict:
        out = {"scalars": dict(self.scalars), "wall_time_s": self.wall_time}
        if spectra:
            out["frequencies_hz"] = self.frequencies.tolist()
            out["spectra"] = {k: v.tolist() for k, v in self.spectra.items()}
        return out


def scalar_names() -> tuple[str, ...]:
    """Names of every scalar output of :func:`simulate`, in a fixed order."""
    names = []
    for ch in CHANNELS:
        names += [f"rms_{ch}", f"ptp_{ch}", f"peak_freq_{ch}", f"peak_amp_{ch}"]
    names += ["f_shaft", "f_cage", "f_bpfo", "f_bpfi", "f_ball_spin"]
    for side in ("left", "right"):
        names += [f"friction_torque_mean_{side}", f"friction_torque_std_{side}",
                  f"friction_torque_ripple_{side}", f"max_ball_load_{side}", f"unloaded_fraction_{side}"]
    names += ["drive_torque_mean", "friction_power_mean"]
    return tuple(names)


def scalar_unit(name: str) -> str:
    """Unit of a scalar output."""
    for ch, unit in zip(CHANNELS, CHANNEL_UNITS):
        if name.endswith(ch) and (name.startswith("rms_") or name.startswith("ptp_") or name.startswith("peak_amp_")):
            return unit
    if name.startswith("peak_freq_") or name.startswith("f_"):
        return "Hz"
    if "torque" in name:
        return "N m"
    if name.startswith("max_ball_load"):
        return "N"
    if name == "friction_power_mean":
        return "W"
    return "-"


def simulate(system: RotorBearingSystem, operating: OperatingPoint | None = None,
             friction: "str | FrictionSpec" = "none", settings: SimulationSettings | None = None
             ) -> SimulationResult:
    """Simulate the rotor–bearing system at one operating point (physics spec section 7).

    Starts from the quasi-static equilibrium (or the paper's 1e-6 m displacements), integrates with
    RK4 at ``settings.dt`` to ``settings.t_end``, and analyses the window after ``settings.t_settle``.
    Raises :class:`~solver.errors.SimulationDiverged` on a non-finite state or runaway displacement.
    """
    operating = operating or OperatingPoint()
    settings = settings or SimulationSettings()
    p, bc, y0 = build_problem(system, operating, friction, settings)

    n_w = settings.n_window
    channels = np.empty((n_w, len(CHANNELS)))
    states = np.empty((n_w if settings.store_signals else 0, N_STATE))
    stats = np.empty((2, N_STATS))
    t0 = time.perf_counter()
    status, step, _ = rk4_run(y0, p, settings.dt, settings.n_steps, settings.n_settle,
                              settings.max_displacement, CHANNEL_STATE_INDEX, channels, states, stats)
    wall = time.perf_counter() - t0
    if status != STATUS_OK:
        reason = "non-finite state" if status == STATUS_NONFINITE else "runaway displacement"
        raise SimulationDiverged(step * settings.dt, reason, settings.max_displacement)

    return summarise(channels, stats, states if settings.store_signals else None, system, operating, bc,
                     settings, wall)


def summarise(channels: np.ndarray, stats: np.ndarray, states: np.ndarray | None, system: RotorBearingSystem,
              operating: OperatingPoint, bc, settings: SimulationSettings, wall: float) -> SimulationResult:
    """Build the :class:`SimulationResult` from the analysed window.

    ``channels`` (N, len(CHANNELS)) accelerations sampled every ``settings.dt`` from ``settings.t_settle``;
    ``stats`` (2, N_STATS) per-bearing accumulators (see :mod:`solver.integrate`); ``states`` (N, 22) or None.
    """
    n_w = channels.shape[0]
    freqs, spec_all = amplitude_spectrum(channels.T, settings.dt, settings.f_max)
    scalars: dict[str, float] = {}
    rms_all, ptp_all = rms(channels.T), peak_to_peak(channels.T)
    spectra = {}
    for c, ch in enumerate(CHANNELS):
        f_pk, a_pk = dominant_peak(freqs, spec_all[c])
        scalars[f"rms_{ch}"] = float(rms_all[c])
        scalars[f"ptp_{ch}"] = float(ptp_all[c])
        scalars[f"peak_freq_{ch}"] = f_pk
        scalars[f"peak_amp_{ch}"] = a_pk
        spectra[ch] = spec_all[c]
    scalars.update(bc.characteristic_frequencies(operating.speed_rpm))
    z = system.bearing.n_balls
    drive = 0.0
    for b, side in enumerate(("left", "right")):
        mean = stats[b, ST_TORQUE_MEAN]
        var = stats[b, ST_TORQUE_M2] / n_w
        scalars[f"friction_torque_mean_{side}"] = float(mean)
        scalars[f"friction_torque_std_{side}"] = float(np.sqrt(var))
        scalars[f"friction_torque_ripple_{side}"] = float(stats[b, ST_TORQUE_MAX] - stats[b, ST_TORQUE_MIN])
        scalars[f"max_ball_load_{side}"] = float(stats[b, ST_QMAX])
        scalars[f"unloaded_fraction_{side}"] = float(stats[b, ST_UNLOADED_SUM] / (n_w * z))
        drive += mean
    if operating.omega == 0.0:
        drive = 0.0   # no rotation: no traction is applied, the drive supplies nothing
    scalars["drive_torque_mean"] = float(drive)
    scalars["friction_power_mean"] = float(drive * operating.omega)

    signals = None
    if states is not None:
        signals = {"time": (settings.n_settle + np.arange(n_w)) * settings.dt}
        for c, ch in enumerate(CHANNELS):
            signals[ch] = channels[:, c].copy()
        for i, name in enumerate(DOF_NAMES):
            signals[name] = states[:, i].copy()
            signals[f"{name}_dot"] = states[:, N_DOF + i].copy()
    return SimulationResult(scalars, freqs, spectra, signals, wall)


def build_problem(system: RotorBearingSystem, operating: OperatingPoint, friction: "str | FrictionSpec",
                  settings: SimulationSettings):
    """(kernel parameter vector p, bearing constants, initial state y0 (22,)) of one simulation."""
    spec = as_spec(friction)
    bc = bearing_constants(system.bearing, system.material)
    p = pack(system, operating, bc, spec.registered.code, spec.sharing,
             spec.block(system, bc, operating.speed_rpm), settings.cage_angle0)
    return p, bc, initial_state(p, bc, settings)


def initial_state(p: np.ndarray, bc, settings: SimulationSettings) -> np.ndarray:
    """State at t = 0: the quasi-static equilibrium, or the paper's uniform small displacement."""
    if settings.initial == "paper":
        y0 = np.zeros(N_STATE)
        y0[[0, 1, 2, 5, 6, 7, 8, 9, 10]] = settings.initial_displacement
        return y0
    return solve_system(p, bc).state()
