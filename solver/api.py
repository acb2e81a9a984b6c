"""The public entry point: :func:`simulate` one operating point, get a :class:`SimulationResult`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .friction import FrictionSpec
from .integrate import ST_QMAX, ST_TORQUE_M2, ST_TORQUE_MAX, ST_TORQUE_MEAN, ST_TORQUE_MIN, ST_UNLOADED_SUM
from .layout import CHANNEL_UNITS, CHANNELS, DOF_NAMES, N_DOF
from .params import OperatingPoint, RotorBearingSystem, SimulationSettings
from .summaries import window_summaries

# Bump when a change alters any simulated number (tests/golden.json holds the numbers of this version).
# 1.1.0: friction-torque mean and std by Welford's update (the std was E[M^2] - mean^2, which cancelled).
# 1.2.0: RMS outputs Hann-weighted (solver.signals.hann_rms): the plain RMS depended on where the window
#        started by up to 6e-3 relative (a partial ball-pass period at the ends), now <= 2e-6 (issue 10.8b).
# 1.3.0: one batched kernel (issue 11): start state by the batched Newton of solver.start_state instead
#        of Levenberg-Marquardt + polish, cage phase by rotation, ball sums in ball order per case,
#        Palmgren/SKF powers and sine by solver.vmath; changes at the rounding level (golden cases:
#        RMS <= 2e-11, PTP <= 3e-10, torques <= 1e-15 relative).
# 1.4.0: realism options (issue 10: unbalance, race waviness and ball-diameter variation, 'split' sharing),
#        all off by default; new outputs (the 1x line per channel) and new inputs (realism.*) in every
#        record, so case ids change; with every option off the old outputs are bit-for-bit 1.3.0's.
# 1.4.1: the friction laws run as one vectorised loop per model present in a block of 8 cases (issue 11,
#        SKF 2.3x, Palmgren 1.3x faster per step); every number with friction moved at the rounding level
#        (fast-math contraction differs between the vector and the old scalar loop), so case ids change.
# 1.5.0: ball centrifugal force with the per-ball two-contact equilibrium (issue 10.3, physics-spec-realism
#        section 3), off by default and on in liu2021_realistic (whose numbers change); the EHL film
#        (section 4, off by default, on in liu2021_realistic_ehl); new inputs realism.ball_centrifugal,
#        ball_density, ball_newton_tol, ehl_film, film_floor, film_scale, roughness, film_damping in every
#        record; with them off every number is bit for bit 1.4.1's.
# 1.6.0: the EHL film inside the per-ball equilibrium (physics-spec-realism 4.3 with 3), so the centrifugal
#        force is on in liu2021_realistic_ehl (whose numbers change); the analytical model's EHL rolling
#        resistance (4.7, off by default, on in liu2021_realistic: its analytical-friction numbers change);
#        ball waviness (2.2, spin orders); new inputs realism.rolling_resistance_ehl,
#        friction.analytical.rolling_resistance_ehl, realism.waviness.ball_amplitude, ball_order_max in
#        every record; the integrator calls the inlined rhs_block from one site (a loop over the RK stages):
#        the ideal model's and the film-alone golden numbers are bit for bit 1.5.0's, the centrifugal cases
#        move by up to 2.2e-8 relative and film + waviness by 4.8e-10 (fast-math code generation).
# 1.6.1: compile time only: integrate.run_block is a function of its own (not inlined) that holds the one
#        inlined rhs_block, and rhs_batch / evaluate_rhs call it (derivative-only mode) instead of a second
#        inlined copy: the integrator's cold compile 420 -> 223 CPU seconds. Same per-step cost; the ideal
#        and film-alone golden numbers are bit for bit 1.6.0's, the ball-centrifugal cases move by up to
#        7.2e-8 relative (the 1x line's phase of a housing channel; fast-math code generation).
# 1.6.2: the 1x line's DFT as two real contractions (cos, sin) instead of one complex product: its amplitude
#        and phase move at the summation-order level (golden: <= 1.6e-12 relative, every other number bit for
#        bit 1.6.1's); run_blocks (a range of blocks) is the one compiled integrator function, rk4_batch a
#        Python call of it (cold compile of simulate + evaluate_rhs 178 CPU s).
# 1.7.0: per-case overhead (issue 11.2): the window statistics, the windowed signal and the 1x line in one
#        compiled pass per case and channel (solver.summaries; tile-wise sums, the line's phase by rotation),
#        and the start-state Newton stops a case at the residual's rounding floor instead of iterating on
#        1e-15 improvements; race waviness (issue 10's cost): every ball's terms at once from lane-major
#        coefficient rows, twice per RK step instead of four times (they depend on time only), odd and even
#        orders in two chains; a block holds cases of one option signature (a lane without waviness in a
#        block with it took the waviness loop copy and moved by 1e-10). Every number moves at the rounding
#        level (golden: RMS <= 1.2e-10, PTP <= 2.6e-10, 1x line phase of tiny lines <= 7.2e-8 relative).
# 1.7.1: a block whose every lane has the ball centrifugal force skips the series contact loops, whose sums the
#        per-ball equilibrium replaces in every lane (dynamics.F_ALL_CF; the option-signature grouping of 1.7.0
#        makes such blocks the rule): 5-8 % less kernel time with the centrifugal force (alternating processes).
#        The centrifugal cases' numbers move by up to 7.2e-8 relative (the 1x line phase of tiny lines; the
#        fast-math code generation of the centrifugal kernels, which moved them as much between builds
#        before); every other number is bit for bit 1.7.0's.
# 1.7.2: profile-guided (pipelines/benchmarks/kernel_profile.py): the waviness copy of the series contact loop
#        is inlined with literal False "split"/rolling flags where the block has neither, so LLVM no longer
#        computes those sums (the rolling power included) under a mask for every ball; the rolling sums after
#        the per-ball equilibrium read their runtime-offset rows from fixed scratch rows and vectorise (film and
#        dry as two kernels). Numbers move at the rounding level in the cases that take these loops with the
#        analytical model (its Q^(4/3), Q^(5/3) sums): waviness without the centrifugal force <= 8.8e-9 relative
#        (1x lines), liu2021_realistic <= 5.9e-11; every other model's and every golden number of 1.7.1 is bit
#        for bit the same (the earlier kernel changes of this session, scalar loops vectorised and no atomic
#        reference counts, changed no number).
# 1.7.3: the per-ball equilibrium's Newton iteration ends at the first step that moves no lane's X (each later
#        step would repeat it; at most BALL_NEWTON_* + 1 steps) and takes the contact state from that step (no
#        separate evaluation; the EHL rolling sums from the same state, in the same loop); ball_start tests the
#        outer contact squared; the race waviness sums over the balls as a Z-point DFT of the orders folded
#        modulo Z (dynamics.race_dft / race_ball) in place of a power chain per ball. With the centrifugal force
#        or waviness, numbers move at the rounding level (golden cases <= 5.4e-8 relative, 1x lines of
#        1e-6-amplitude signals); every other golden number is bit for bit 1.7.2's.
# 1.7.4: BALL_NEWTON_WARM 4 -> 8. In RK stages 2-4 a ball crossing the edge of the load zone under a radial
#        load needed more than 4 warm moves: at 1000 r/min and 300 N radial such balls were left unconverged
#        (a step's velocities 1e-8 m/s off a step taken with cold-started balls) and the run's RMS was 2.8e-3
#        (dry) and 3.5e-3 (film) off the converged one; 8 give the numbers of 40. Numbers move in the
#        centrifugal cases with radial load (golden: the film case's RMS by 3.5e-3); the iteration ends when no
#        ball moves, so balls that converge cost no more.
# 1.7.5: accuracy and speed of the per-ball equilibrium. (a) The film ball's Newton step stops a step down across
#        a contact's film floor point just below it (geometry.floor_cut): the film law is 3.5x softer above the
#        floor, and a ball at 2 kN radial, 6000 r/min cycled through Q_i = 0, 5.0, 5.7 N with residuals of 2.6-5.4
#        N (its root 1.3 N), whatever the step count. (b) The dry step forms its step factor with one division
#        (geometry.step_scale: 1/det or room/(rise det), which lay one after the other on the step's critical
#        path). (c) dynamics.centrifugal_loop solves the balls in pairs in one lane loop (the step is a chain of
#        dependent square roots and divisions; one ball left it mostly waiting). (b) and (c) move numbers at the
#        rounding level (golden <= 4.7e-8 relative, 1x line phases); (a) moves film cases whose balls cross
#        their floor.
# 1.7.6: the friction laws' lane loop vectorised on AVX2 (it was scalar there: LLVM's cost model priced the
#        lane-major friction constants, c * FRICTION_CONSTANTS + i, as gathers, and vmath's float <-> integer
#        conversions, which AVX2 has not for vectors). The constants are row-major (row WS_FRIC + i, lane c,
#        read through vmath.lane_view) and vmath forms exponents without conversions; the same arithmetic, so
#        numbers move only by the vector code's rounding (golden <= 3.2e-8 relative, 1x line phases of
#        1e-6-amplitude signals). On an AVX2 machine the SKF kernel 2.1x, the others 1.2-1.26x faster
#        per case-step (with solver.jit's loop options, which move no number; docs/solver.md).
# 1.7.7: the EHL rolling force's Q^e_R (e_R = 0.3417) as Q^(1/3) e^(0.0084 ln Q) from the contact's known
#        Q^(1/3) (vmath.vpow_third: shorter log and exp series, evaluated as trees) in place of the general
#        e^(e_R ln Q); Q^e_R moves by a few ulp (vpow_third is the nearer to the exact power), so every number of
#        a case with the rolling resistance moves at the rounding level. Cases without it are bit for bit 1.7.6.
# 1.7.8: vmath's log, exp and sine polynomials as trees (Estrin) instead of Horner chains, and each series cut
#        where its remainder falls below 2.4e-17 (log to u^19, exp to r^13, sine to x^21): the friction laws'
#        lane loop is bound by the latency of those chains. The powers move by an ulp or two, so every number
#        of a Palmgren or SKF case, of a case with the EHL film or its damping, moves at the rounding level.
# 1.7.9: the ball centrifugal force's contact loop (dynamics.centrifugal_contacts) compiled with its vectorised
#        loops interleaved twice, so that the two 4-lane halves of the per-ball Newton steps run side by side
#        on AVX2; the code generation moves the numbers of a dry case with the ball centrifugal force at the
#        rounding level (<= 2e-10 relative in the exact comparison), the film's loop not at all.
SOLVER_VERSION = "1.7.9"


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
    for ch in CHANNELS:
        names += [f"line1x_amp_{ch}", f"line1x_phase_{ch}"]
    names += ["f_shaft", "f_cage", "f_bpfo", "f_bpfi", "f_ball_spin"]
    for side in ("left", "right"):
        names += [
            f"friction_torque_mean_{side}",
            f"friction_torque_std_{side}",
            f"friction_torque_ripple_{side}",
            f"max_ball_load_{side}",
            f"unloaded_fraction_{side}",
        ]
    names += ["drive_torque_mean", "friction_power_mean"]
    return tuple(names)


def scalar_unit(name: str) -> str:
    """Unit of a scalar output."""
    for ch, unit in zip(CHANNELS, CHANNEL_UNITS):
        if name.endswith(ch) and name.startswith(("rms_", "ptp_", "peak_amp_", "line1x_amp_")):
            return unit
    if name.startswith("line1x_phase_"):
        return "rad"
    if name.startswith("peak_freq_") or name.startswith("f_"):
        return "Hz"
    if "torque" in name:
        return "N m"
    if name.startswith("max_ball_load"):
        return "N"
    if name == "friction_power_mean":
        return "W"
    return "-"


def simulate(
    system: RotorBearingSystem,
    operating: OperatingPoint | None = None,
    friction: "str | FrictionSpec" = "none",
    settings: SimulationSettings | None = None,
) -> SimulationResult:
    """Simulate the rotor–bearing system at one operating point (physics spec section 7).

    Starts from the quasi-static equilibrium (or the paper's 1e-6 m displacements), integrates with
    RK4 at ``settings.dt`` to ``settings.t_end``, and analyses the window after ``settings.t_settle``.
    The batch of one of :func:`solver.batch.simulate_batch` (same kernel, same numbers as inside any
    batch). Raises :class:`~solver.errors.SimulationDiverged` on a non-finite state or runaway
    displacement, :class:`~solver.errors.EquilibriumError` when no start state is found.
    """
    from .batch import simulate_batch

    out = simulate_batch([(system, operating or OperatingPoint(), friction)], settings or SimulationSettings())[0]
    if isinstance(out, BaseException):
        raise out
    return out


def summarise(
    channels: np.ndarray,
    stats: np.ndarray,
    states: np.ndarray | None,
    system: RotorBearingSystem,
    operating: OperatingPoint,
    bc,
    settings: SimulationSettings,
    wall: float,
) -> SimulationResult:
    """Build the :class:`SimulationResult` of one case from its analysed window.

    ``channels`` (N, len(CHANNELS)) accelerations sampled every ``settings.dt`` from ``settings.t_settle``;
    ``stats`` (2, N_STATS) per-bearing accumulators (see :mod:`solver.integrate`); ``states`` (N, 22) or None.
    """
    return summarise_batch(
        np.array(channels.T, dtype=np.float64, order="C")[None],  # (1, C, N), C-contiguous
        np.zeros(1, dtype=np.int64),
        stats[None],
        None if states is None else np.ascontiguousarray(states.T)[None],
        [system],
        [operating],
        [bc],
        settings,
        wall,
    )[0]


def summarise_batch(
    channels: np.ndarray,
    lanes: np.ndarray,
    stats: np.ndarray,
    states: np.ndarray | None,
    systems,
    operatings,
    bcs,
    settings: SimulationSettings,
    wall: float,
) -> list[SimulationResult]:
    """:class:`SimulationResult` of the cases in the kernel lanes ``lanes`` (K,) of a batch, in that order.

    ``channels`` (B, len(CHANNELS), N) accelerations sampled every ``settings.dt`` from ``settings.t_settle``
    (float64, C-contiguous; only read); ``stats``
    (B, 2, N_STATS) per-bearing accumulators (see :mod:`solver.integrate`); ``states`` (B, 22, N) or None;
    ``systems``, ``operatings``, ``bcs`` one per summarised case; ``wall`` [s] per case. Spectra and window
    statistics by :func:`solver.summaries.window_summaries`.
    """
    lanes = np.asarray(lanes, dtype=np.int64)
    n_w = channels.shape[2]
    signals_of = []
    for e in lanes if states is not None else ():  # copies: the channel buffer is reused by the next batch
        sig = {"time": (settings.n_settle + np.arange(n_w)) * settings.dt}
        for c, ch in enumerate(CHANNELS):
            sig[ch] = channels[e, c].copy()
        for i, name in enumerate(DOF_NAMES):
            sig[name] = states[e, i].copy()
            sig[f"{name}_dot"] = states[e, N_DOF + i].copy()
        signals_of.append(sig)
    f_shaft = np.array([op.speed_rpm / 60.0 for op in operatings])
    freqs, spec_all, rms_all, ptp_all, a_1x, phi_1x = window_summaries(
        channels, lanes, settings.dt, settings.n_settle * settings.dt, f_shaft, settings.f_max
    )
    i_pk = np.argmax(spec_all[:, :, 1:], axis=2) + 1  # largest bin above DC
    a_pk = np.take_along_axis(spec_all, i_pk[:, :, None], axis=2)[:, :, 0]
    stats = stats[lanes]
    mean = stats[:, :, ST_TORQUE_MEAN]  # (B, 2)
    std = np.sqrt(stats[:, :, ST_TORQUE_M2] / n_w)
    ripple = stats[:, :, ST_TORQUE_MAX] - stats[:, :, ST_TORQUE_MIN]
    out = []
    for b in range(lanes.size):
        system, operating, bc = systems[b], operatings[b], bcs[b]
        scalars: dict[str, float] = {}
        spectra = {}
        for c, ch in enumerate(CHANNELS):
            scalars[f"rms_{ch}"] = float(rms_all[b, c])
            scalars[f"ptp_{ch}"] = float(ptp_all[b, c])
            scalars[f"peak_freq_{ch}"] = float(freqs[i_pk[b, c]])
            scalars[f"peak_amp_{ch}"] = float(a_pk[b, c])
            spectra[ch] = spec_all[b, c].copy()
        for c, ch in enumerate(CHANNELS):
            scalars[f"line1x_amp_{ch}"] = float(a_1x[b, c])
            scalars[f"line1x_phase_{ch}"] = float(phi_1x[b, c])
        scalars.update(bc.characteristic_frequencies(operating.speed_rpm))
        z = system.bearing.n_balls
        drive = 0.0
        for k, side in enumerate(("left", "right")):
            scalars[f"friction_torque_mean_{side}"] = float(mean[b, k])
            scalars[f"friction_torque_std_{side}"] = float(std[b, k])
            scalars[f"friction_torque_ripple_{side}"] = float(ripple[b, k])
            scalars[f"max_ball_load_{side}"] = float(stats[b, k, ST_QMAX])
            scalars[f"unloaded_fraction_{side}"] = float(stats[b, k, ST_UNLOADED_SUM] / (n_w * z))
            drive += float(mean[b, k])
        if operating.omega == 0.0:
            drive = 0.0  # no rotation: no traction is applied, the drive supplies nothing
        scalars["drive_torque_mean"] = float(drive)
        scalars["friction_power_mean"] = float(drive * operating.omega)
        out.append(SimulationResult(scalars, freqs, spectra, signals_of[b] if signals_of else None, wall))
    return out


def build_problem(
    system: RotorBearingSystem, operating: OperatingPoint, friction: "str | FrictionSpec", settings: SimulationSettings
):
    """(kernel parameter vector p, bearing constants, initial state y0 (22,)) of one simulation, as
    :func:`simulate` builds them (the scipy reference starts from the same state)."""
    from .batch import pack_batch, prepare, start_states

    case = prepare(system, operating, friction, settings)
    y0, errors = start_states(pack_batch([case]), [case], settings)
    if errors[0] is not None:
        raise errors[0]
    return case.p, case.bc, y0[:, 0].copy()
