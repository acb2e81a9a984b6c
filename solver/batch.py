"""Simulate many cases at once: pack them, find their start states, integrate them in one kernel
call per batch, and summarise them together.

:func:`simulate_batch` is the solver's one simulation path (:func:`solver.simulate` is the batch of
one). Cases share the settings (dt, step counts, window); each has its own system, operating point
and friction model. A case that fails (invalid parameters, no start state, divergence) comes back
as its exception, in its place; the rest of the batch is unaffected. The kernel computes every case
in a lane of its own, so a case's numbers do not depend on the other cases of its batch, their
number or their order.

Packing: the cases are grouped by ball count (the ball loop's length) and by the options that select the
kernel's loop copies (:func:`~solver.dynamics.option_signature`), sorted by friction model inside a group
(a block of :data:`~solver.dynamics.BLOCK` lanes then mostly holds one model), and each group is padded
to a multiple of BLOCK by repeating its last case. Groups are split into kernel calls of at most
:data:`MAX_CHANNEL_BYTES` of stored channels.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np

from .dynamics import BLOCK, FRICTION_CONSTANTS, option_signature
from .errors import EquilibriumError, ParameterError, SimulationDiverged
from .friction import as_spec
from .geometry import bearing_constants
from .integrate import N_STATS, STATUS_NONFINITE, STATUS_OK, rk4_batch
from .layout import (
    CHANNEL_STATE_INDEX,
    CHANNELS,
    N_DOF,
    N_HEADER,
    N_STATE,
    P_BALL_OFF,
    P_FRIC_CODE,
    P_FRIC_OFF,
    P_Z,
    pack,
    without_rotating_loads,
)
from .params import OperatingPoint, RotorBearingSystem, SimulationSettings

MAX_CHANNEL_BYTES = 256 * 2**20  # stored channels of one kernel call at most [bytes]; larger groups are split


@dataclass(frozen=True)
class Prepared:
    """One case ready for the kernel: its flat parameter vector ``p``, bearing constants and friction code."""

    system: RotorBearingSystem
    operating: OperatingPoint
    p: np.ndarray
    bc: object

    @property
    def z(self) -> int:
        return int(self.p[P_Z])

    @property
    def code(self) -> int:
        return int(self.p[P_FRIC_CODE])

    @property
    def friction_block(self) -> np.ndarray:
        return self.p[int(self.p[P_FRIC_OFF]) :]


def prepare(system: RotorBearingSystem, operating: OperatingPoint, friction, settings: SimulationSettings) -> Prepared:
    """Pack one case (raises ParameterError / UnknownNameError for an invalid one)."""
    spec = as_spec(friction)
    bc = bearing_constants(system.bearing, system.material)
    override = system.realism.friction_sharing_name
    sharing = spec.sharing if override == "spec" else override
    block = spec.block(system, bc, operating.speed_rpm)
    if block.size > FRICTION_CONSTANTS:
        raise ParameterError(
            f"friction model {spec.model!r}: its block holds {block.size} constants, the kernel at most "
            f"{FRICTION_CONSTANTS} (solver.dynamics.FRICTION_CONSTANTS)"
        )
    p = pack(
        system,
        operating,
        bc,
        spec.registered.code,
        sharing,
        block,
        settings.cage_angle0,
        spec.load_independent_torque(block),
        spec.split_powers(block),
        spec.split_powers_outer(block),
        spec.rolling(block),
        spec.split_rolling(block),
    )
    return Prepared(system, operating, p, bc)


@dataclass
class PackedBatch:
    """Cases of one ball count in kernel layout (see :mod:`solver.dynamics`), padded to BLOCK lanes."""

    P: np.ndarray  # (N_HEADER, Bp)
    FP: np.ndarray  # (Bp * nf,)
    nf: int
    codes: np.ndarray  # (Bp,) int64
    cphi: np.ndarray  # (Z,)
    sphi: np.ndarray  # (Z,)
    n: int  # real cases (the rest of the Bp lanes repeat the last one)


def pack_batch(cases: Sequence[Prepared]) -> PackedBatch:
    """Kernel layout of ``cases`` (all with the same ball count), padded to a multiple of BLOCK."""
    n = len(cases)
    z = cases[0].z
    if any(c.z != z for c in cases):
        raise ValueError("a packed batch holds one ball count")
    bp = -(-n // BLOCK) * BLOCK
    nf = max(1, max(c.friction_block.size for c in cases))
    P = np.empty((N_HEADER, bp))
    FP = np.zeros((bp, nf))
    codes = np.empty(bp, dtype=np.int64)
    for i in range(bp):
        c = cases[min(i, n - 1)]
        P[:, i] = c.p[:N_HEADER]
        blk = c.friction_block
        FP[i, : blk.size] = blk
        codes[i] = c.code
    off = int(cases[0].p[P_BALL_OFF])
    p0 = cases[0].p
    return PackedBatch(P, FP.reshape(-1), nf, codes, p0[off : off + z].copy(), p0[off + z : off + 2 * z].copy(), n)


def paper_state(settings: SimulationSettings) -> np.ndarray:
    """The paper's start: uniform small displacement of rotor and housings, zero velocity (22,)."""
    y0 = np.zeros(N_STATE)
    y0[[0, 1, 2, 5, 6, 7, 8, 9, 10]] = settings.initial_displacement
    return y0


def start_states(
    batch: PackedBatch, cases: Sequence[Prepared], settings: SimulationSettings
) -> tuple[np.ndarray, list]:
    """(y0 (N_STATE, Bp), per case None or its EquilibriumError)."""
    from .start_state import ACCEPT_TOL, solve_start_states

    bp = batch.P.shape[1]
    errors: list = [None] * batch.n
    if settings.initial == "paper":
        return np.repeat(paper_state(settings)[:, None], bp, axis=1), errors
    x, res = solve_start_states(
        without_rotating_loads(batch.P),
        batch.FP,
        batch.nf,
        batch.codes,
        batch.cphi,
        batch.sphi,
        batch.n,
        [c.bc for c in cases],
    )
    for i in np.nonzero(~(res < ACCEPT_TOL))[0]:
        # the batched Newton did not get there: the quasi-static solver of solver.static (Levenberg-Marquardt)
        from .static import solve_system

        try:
            x[i] = solve_system(without_rotating_loads(cases[i].p), cases[i].bc).q
        except EquilibriumError as exc:
            errors[i] = exc
    y0 = np.zeros((N_STATE, bp))
    y0[:N_DOF, : batch.n] = x.T
    y0[:, batch.n :] = y0[:, batch.n - 1 : batch.n]
    return y0, errors


@dataclass
class BatchRun:
    """Raw kernel outputs of a packed batch (first ``n`` lanes are the real cases)."""

    channels: np.ndarray  # (Bp, n_channels, n_window)
    states: np.ndarray  # (Bp, N_STATE, n_window) or (Bp, N_STATE, 0)
    stats: np.ndarray  # (Bp, 2, N_STATS)
    status: np.ndarray  # (Bp,)
    stop: np.ndarray  # (Bp,)
    y_end: np.ndarray  # (N_STATE, Bp)
    wall: float  # [s]


_BUFFERS = threading.local()  # per thread: the last kernel call's channel array, reused for the same shape


def _channel_buffer(shape: tuple) -> np.ndarray:
    """An uninitialised (B, channels, window) array, the previous call's when the shape is the same:
    a fresh array of this size is mapped from the system page by page as the kernel first writes it,
    which costs more than the FFTs here (measured: 1.7 s for 164 MB on the loaded machine). The
    results never keep a view of it (summarise_batch copies what it keeps)."""
    buf = getattr(_BUFFERS, "channels", None)
    if buf is None or buf.shape != shape:
        buf = _BUFFERS.channels = np.empty(shape)
    return buf


def integrate_batch(
    batch: PackedBatch, y0: np.ndarray, settings: SimulationSettings, threads: int = 1, reuse: bool = False
) -> BatchRun:
    """Run the kernel on a packed batch (``threads`` > 1: its blocks on all of numba's threads). ``reuse``:
    write the channels into the module's reusable buffer (the caller must not keep them)."""
    bp = batch.P.shape[1]
    n_w = settings.n_window
    shape = (bp, len(CHANNELS), n_w)
    channels = _channel_buffer(shape) if reuse else np.empty(shape)
    states = np.empty((bp, N_STATE, n_w if settings.store_signals else 0))
    stats = np.empty((bp, 2, N_STATS))
    status = np.empty(bp, dtype=np.int64)
    stop = np.empty(bp, dtype=np.int64)
    y_end = np.empty((N_STATE, bp))
    t0 = time.perf_counter()
    rk4_batch(
        y0,
        batch.P,
        batch.FP,
        batch.nf,
        batch.codes,
        batch.cphi,
        batch.sphi,
        settings.dt,
        settings.n_steps,
        settings.n_settle,
        settings.max_displacement,
        CHANNEL_STATE_INDEX,
        channels,
        states,
        stats,
        status,
        stop,
        y_end,
        numba.get_num_threads() if threads > 1 else 1,
    )
    return BatchRun(channels, states, stats, status, stop, y_end, time.perf_counter() - t0)


def _groups(prepared: list, settings: SimulationSettings) -> list[list[int]]:
    """Indices of the prepared cases, grouped by ball count and option signature
    (:func:`solver.dynamics.option_signature`), sorted by friction code, split by memory."""
    by_z: dict[tuple, list[int]] = {}
    for i, c in enumerate(prepared):
        if c is not None:
            by_z.setdefault((c.z, option_signature(c.p)), []).append(i)
    per_case = len(CHANNELS) * settings.n_window * 8 * (1 + (N_STATE / len(CHANNELS) if settings.store_signals else 0))
    limit = max(BLOCK, int(MAX_CHANNEL_BYTES // per_case) // BLOCK * BLOCK)
    out = []
    for key in sorted(by_z):
        idx = sorted(by_z[key], key=lambda i: prepared[i].code)  # stable: case order kept within a model
        out += [idx[k : k + limit] for k in range(0, len(idx), limit)]
    return out


def simulate_batch(cases: Sequence[tuple], settings: SimulationSettings | None = None, threads: int = 1) -> list:
    """Simulate every ``(system, operating, friction)`` of ``cases`` with the shared ``settings``.

    Returns one entry per case, in order: its :class:`~solver.api.SimulationResult`, or the exception
    that stopped it (:class:`~solver.errors.ParameterError`, :class:`~solver.errors.EquilibriumError`,
    :class:`~solver.errors.SimulationDiverged`, ...). ``threads`` > 1 runs the kernel's blocks on numba's
    threads (at most ``numba.get_num_threads()``). ``wall_time`` of a result is its share of its
    batch's kernel time.
    """
    from .api import summarise_batch

    settings = settings or SimulationSettings()
    out: list = [None] * len(cases)
    prepared: list = [None] * len(cases)
    for i, (system, operating, friction) in enumerate(cases):
        try:
            prepared[i] = prepare(system, operating or OperatingPoint(), friction, settings)
        except Exception as exc:  # noqa: BLE001 - a case's own failure is returned in its place
            out[i] = exc
    for idx in _groups(prepared, settings):
        group = [prepared[i] for i in idx]
        batch = pack_batch(group)
        y0, errors = start_states(batch, group, settings)
        run = integrate_batch(batch, y0, settings, threads, reuse=True)
        ok = []
        for k, i in enumerate(idx):
            if errors[k] is not None:
                out[i] = errors[k]
            elif run.status[k] != STATUS_OK:
                reason = "non-finite state" if run.status[k] == STATUS_NONFINITE else "runaway displacement"
                out[i] = SimulationDiverged(int(run.stop[k]) * settings.dt, reason, settings.max_displacement)
            else:
                ok.append(k)
        if ok:
            results = summarise_batch(
                run.channels,
                np.array(ok, dtype=np.int64),
                run.stats,
                run.states if settings.store_signals else None,
                [group[k].system for k in ok],
                [group[k].operating for k in ok],
                [group[k].bc for k in ok],
                settings,
                run.wall / len(idx),
            )
            for k, res in zip(ok, results, strict=True):
                out[idx[k]] = res
    return out
