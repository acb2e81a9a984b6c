"""Batch-kernel benchmark (issue 11): the batched RK4 kernel against the scalar kernel it replaced,
ratios measured in one process.

* ``kernel``: ns per case and step, per friction model, at B = 1, 8, 32, 128, 512 cases per kernel
  call, on 1 thread (``solver.integrate.rk4_batch``) and 2 threads (``rk4_batch(..., threads=2)``), against
  the scalar kernel of solver 1.1.0 (one case per call, kept below as the baseline and nowhere
  else), the three timed in turn within each repeat; integrator time only (start states computed
  before the clock starts). B = 1 pays for a whole block of BLOCK lanes. The baseline keeps 1.1.0's
  structure but calls today's contact and friction functions (``solver.geometry.ball_contacts``,
  ``solver.friction.dispatch.friction_torque``), so a change there moves it too (1.7.8's ``vmath`` made its
  SKF step 2.54-2.69 -> 2.12 us): compare ratios across solver versions with that in mind;
* ``overhead``: a batch of fast-preset cases through :func:`solver.simulate_batch` (packing, batched
  start-state Newton, kernel, FFTs and summaries) against the kernel time of the same call;
* ``centrifugal`` (not in the default parts): ns per case and step with the ball centrifugal force on
  against off (physics-spec-realism section 3), B = 8 and 64, 1 thread, timed in turn;
* ``paper``: the paper's case (2 s at dt = 1e-5 s) per case inside a batch of one block, 1 and 2 threads;
* ``reference``: the scipy ``solve_ivp`` reference per simulated second against the kernel, as in
  ``solver_bench.py``;
* ``sweep``: cases per second for the shipped 10,000-case ``large`` sweep (fast preset, liu2021),
  or its first ``--sweep-cases``, on ``--workers`` local processes, through ``rbs_data.generate``.

The machine may be shared: every figure is the best of ``--repeats`` runs, the load average is
reported with the figures, and the ratios (batched / scalar in the same process) are the numbers
to compare.

    python -m pipelines.benchmarks.batch_bench [--parts kernel,centrifugal,overhead,paper,reference,sweep]
        [--steps 2000] [--sweep-cases 10000] [--workers 2] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from solver.friction.dispatch import friction_torque
from solver.friction.none import CODE as NO_FRICTION
from solver.geometry import ball_contacts
from solver.integrate import ST_QMAX, ST_TORQUE_MAX, ST_TORQUE_MIN, ST_UNLOADED_SUM, accumulate_torque
from solver.jit import inline_kernel, kernel
from solver.layout import (
    AUX_QMAX_L,
    AUX_TORQUE_L,
    AUX_UNLOADED_L,
    N_AUX,
    N_DOF,
    N_STATE,
    P_A0,
    P_AF,
    P_AL,
    P_AR,
    P_BALL_OFF,
    P_CB,
    P_CH,
    P_FRIC_CODE,
    P_FRIC_OFF,
    P_FX,
    P_FY,
    P_FZ,
    P_GX,
    P_GY,
    P_GZ,
    P_IT,
    P_IZ,
    P_KB,
    P_KB13,
    P_KH,
    P_MH,
    P_MR,
    P_OMEGA,
    P_OMEGA_C,
    P_RC,
    P_RI,
    P_SHARING,
    P_SR0,
    P_THETA0,
    P_Z,
)

BATCH_SIZES = (1, 8, 32, 128, 512)

# ----------------------------------------------------------------------------------------------
# Baseline: the scalar kernel of solver 1.1.0 (one case per call, vectorised over the balls), copied
# verbatim apart from its names. Only this benchmark keeps it.


@inline_kernel
def _scalar_bearing_force(k, axial_pos, y, p, cos_t, sin_t, q, q13, cos_a, sin_a, aux):
    h = 5 + 3 * k
    v = N_DOF
    ux = y[0] + axial_pos * y[4] - y[h]
    uy = y[1] - axial_pos * y[3] - y[h + 1]
    uz = y[2] - y[h + 2]
    fx, fy, fz, mx, my, total, q_max, unloaded, sqc, sqs = ball_contacts(
        ux,
        uy,
        uz,
        y[3],
        y[4],
        axial_pos,
        cos_t,
        sin_t,
        p[P_KB],
        p[P_KB13],
        p[P_SR0],
        p[P_A0],
        p[P_RI],
        q,
        q13,
        cos_a,
        sin_a,
    )
    torque = 0.0
    code = int(p[P_FRIC_CODE])
    if code != NO_FRICTION and total > 0.0:
        f_r = math.sqrt(fx * fx + fy * fy)
        torque = friction_torque(code, p, int(p[P_FRIC_OFF]), f_r, abs(fz), q, q13)
        if p[P_OMEGA] > 0.0 and torque != 0.0:
            if p[P_SHARING] > 0.5:
                scale = torque / p[P_RC] / cos_t.shape[0]
                wc = 0.0
                ws = 0.0
                for j in range(cos_t.shape[0]):
                    wc += cos_t[j]
                    ws += sin_t[j]
            else:
                scale = torque / p[P_RC] / total
                wc = sqc
                ws = sqs
            fx += scale * ws
            fy -= scale * wc
            mx += axial_pos * scale * wc
            my += axial_pos * scale * ws
    aux[AUX_TORQUE_L + k] = torque
    aux[AUX_QMAX_L + k] = q_max
    aux[AUX_UNLOADED_L + k] = unloaded
    cb = p[P_CB]
    dux = y[v] + axial_pos * y[v + 4] - y[v + h]
    duy = y[v + 1] - axial_pos * y[v + 3] - y[v + h + 1]
    duz = y[v + 2] - y[v + h + 2]
    fdx = -cb * dux
    fdy = -cb * duy
    fx += fdx
    fy += fdy
    fz -= cb * duz
    mx -= axial_pos * fdy
    my += axial_pos * fdx
    return fx, fy, fz, mx, my


@inline_kernel
def _scalar_rhs(t, y, p, dy, aux, cos_t, sin_t, q, q13, cos_a, sin_a):
    z = int(p[P_Z])
    off = int(p[P_BALL_OFF])
    phase = p[P_THETA0] + p[P_OMEGA_C] * t
    c0 = math.cos(phase)
    s0 = math.sin(phase)
    for j in range(z):
        cp = p[off + j]
        sp = p[off + z + j]
        cos_t[j] = c0 * cp - s0 * sp
        sin_t[j] = s0 * cp + c0 * sp
    v = N_DOF
    for i in range(N_DOF):
        dy[i] = y[v + i]
    mr, it, mh, kh, ch = p[P_MR], p[P_IT], p[P_MH], p[P_KH], p[P_CH]
    omega, a_f, fx_ext, fy_ext = p[P_OMEGA], p[P_AF], p[P_FX], p[P_FY]
    sfx = sfy = sfz = smx = smy = 0.0
    for k in range(2):
        axial_pos = p[P_AL] if k == 0 else p[P_AR]
        fx, fy, fz, mx, my = _scalar_bearing_force(k, axial_pos, y, p, cos_t, sin_t, q, q13, cos_a, sin_a, aux)
        sfx += fx
        sfy += fy
        sfz += fz
        smx += mx
        smy += my
        h = 5 + 3 * k
        dy[v + h] = (-fx - kh * y[h] - ch * y[v + h]) / mh
        dy[v + h + 1] = (-fy - kh * y[h + 1] - ch * y[v + h + 1]) / mh
        dy[v + h + 2] = (-fz - kh * y[h + 2] - ch * y[v + h + 2]) / mh
    gyro = p[P_IZ] * omega
    dy[v] = (sfx + mr * p[P_GX] + fx_ext) / mr
    dy[v + 1] = (sfy + mr * p[P_GY] + fy_ext) / mr
    dy[v + 2] = (sfz + mr * p[P_GZ] + p[P_FZ]) / mr
    dy[v + 3] = (smx - gyro * y[v + 4] - a_f * fy_ext) / it
    dy[v + 4] = (smy + gyro * y[v + 3] + a_f * fx_ext) / it


@kernel
def scalar_rk4(y0, p, dt, n_steps, n_settle, max_disp, channel_index, channels, stats):
    """The scalar integrator of solver 1.1.0 (states not stored); returns (status, step)."""
    z = int(p[P_Z])
    y = y0.copy()
    tmp = np.empty(N_STATE)
    k1 = np.empty(N_STATE)
    k2 = np.empty(N_STATE)
    k3 = np.empty(N_STATE)
    k4 = np.empty(N_STATE)
    aux = np.zeros(N_AUX)
    scratch = np.zeros(N_AUX)
    cos_t, sin_t, q, q13, cos_a, sin_a = (np.empty(z), np.empty(z), np.empty(z), np.empty(z), np.empty(z), np.empty(z))
    for b in range(2):
        stats[b, :] = 0.0
        stats[b, ST_TORQUE_MIN] = np.inf
        stats[b, ST_TORQUE_MAX] = -np.inf
    half = 0.5 * dt
    for n in range(n_steps):
        for i in range(N_DOF):
            if not math.isfinite(y[i]) or not math.isfinite(y[N_DOF + i]):
                return 1, n
            if abs(y[i]) > max_disp:
                return 2, n
        t = n * dt
        _scalar_rhs(t, y, p, k1, aux, cos_t, sin_t, q, q13, cos_a, sin_a)
        if n >= n_settle:
            row = n - n_settle
            for c in range(channel_index.shape[0]):
                channels[row, c] = k1[channel_index[c]]
            for b in range(2):
                m = aux[AUX_TORQUE_L + b]
                accumulate_torque(stats, b, row + 1, m)
                if m < stats[b, ST_TORQUE_MIN]:
                    stats[b, ST_TORQUE_MIN] = m
                if m > stats[b, ST_TORQUE_MAX]:
                    stats[b, ST_TORQUE_MAX] = m
                if aux[AUX_QMAX_L + b] > stats[b, ST_QMAX]:
                    stats[b, ST_QMAX] = aux[AUX_QMAX_L + b]
                stats[b, ST_UNLOADED_SUM] += aux[AUX_UNLOADED_L + b]
        for i in range(N_STATE):
            tmp[i] = y[i] + half * k1[i]
        _scalar_rhs(t + half, tmp, p, k2, scratch, cos_t, sin_t, q, q13, cos_a, sin_a)
        for i in range(N_STATE):
            tmp[i] = y[i] + half * k2[i]
        _scalar_rhs(t + half, tmp, p, k3, scratch, cos_t, sin_t, q, q13, cos_a, sin_a)
        for i in range(N_STATE):
            tmp[i] = y[i] + dt * k3[i]
        _scalar_rhs(t + dt, tmp, p, k4, scratch, cos_t, sin_t, q, q13, cos_a, sin_a)
        for i in range(N_STATE):
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return 0, n_steps


# ----------------------------------------------------------------------------------------------


PARAMETER_SET = "liu2021"  # the cases' parameter set (--parameter-set)


def _cases(model: str, n: int) -> list:
    """``n`` cases of ``model`` on :data:`PARAMETER_SET`: speeds 1000-4000 r/min, radial loads 25-100 N,
    axial 0-100 N."""
    import solver

    system = solver.parameter_set(PARAMETER_SET)
    u = (np.arange(n) + 0.5) / max(n, 1)
    return [
        (
            system,
            solver.OperatingPoint(
                speed_rpm=1000.0 + 3000.0 * u[i],
                force_x=25.0 + 75.0 * u[i],
                force_y=100.0 - 75.0 * u[i],
                force_z=100.0 * ((7 * i) % n) / n,
            ),
            model,
        )
        for i in range(n)
    ]


def _packed(cases, settings):
    from solver.batch import pack_batch, prepare, start_states

    prepared = [prepare(s, o, f, settings) for s, o, f in cases]
    batch = pack_batch(prepared)
    y0, errors = start_states(batch, prepared, settings)
    assert all(e is None for e in errors)
    return batch, y0, prepared


def _best(fn, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _scalar_run(prepared, y0, settings):
    """A callable running the baseline scalar kernel over the prepared cases (one call each)."""
    from solver.integrate import N_STATS
    from solver.layout import CHANNEL_STATE_INDEX, CHANNELS

    channels = np.empty((settings.n_window, len(CHANNELS)))
    stats = np.empty((2, N_STATS))

    def go():
        for k, c in enumerate(prepared):
            status, _ = scalar_rk4(
                y0[:, k].copy(),
                c.p,
                settings.dt,
                settings.n_steps,
                settings.n_settle,
                settings.max_displacement,
                CHANNEL_STATE_INDEX,
                channels,
                stats,
            )
            assert status == 0

    return go


def kernel_part(steps: int, repeats: int, models=None) -> dict:
    """Per model and B: best-of-``repeats`` of the scalar baseline (8 cases), the batched kernel on 1
    and on 2 threads, timed in turn within each repeat (so that a change of machine load hits all three)."""
    import numba

    import solver
    from solver.batch import integrate_batch

    dt = solver.parameter_sets.FAST_DT
    settings = solver.SimulationSettings(dt=dt, t_end=steps * dt, t_settle=steps // 2 * dt)
    threads = min(2, numba.config.NUMBA_NUM_THREADS)
    out = {}
    for model in models or solver.available_models():
        _, y08, prep8 = _packed(_cases(model, 8), settings)
        scalar = _scalar_run(prep8, y08, settings)
        scalar()  # compile / load
        rows = {}
        for b in BATCH_SIZES:
            batch, y0, _ = _packed(_cases(model, b), settings)
            integrate_batch(batch, y0, settings)  # compile / load
            numba.set_num_threads(threads)
            integrate_batch(batch, y0, settings, threads=threads)
            ts = t1 = t2 = math.inf
            for _ in range(repeats):
                ts = min(ts, _best(scalar, 1))
                t1 = min(t1, _best(lambda bt=batch, y=y0: integrate_batch(bt, y, settings, threads=1), 1))
                t2 = min(t2, _best(lambda bt=batch, y=y0: integrate_batch(bt, y, settings, threads=threads), 1))
            ns_s = 1e9 * ts / (8 * settings.n_steps)
            ns1 = 1e9 * t1 / (b * settings.n_steps)
            ns2 = 1e9 * t2 / (b * settings.n_steps)
            rows[b] = {
                "scalar_ns_per_step": ns_s,
                "ns_per_case_step_1t": ns1,
                f"ns_per_case_step_{threads}t": ns2,
                "speedup_vs_scalar_1t": ns_s / ns1,
                "speedup_vs_scalar_2t": ns_s / ns2,
                "gain_2t_over_1t": t1 / t2,
            }
            print(
                f"{model:<11} B={b:<4} scalar {ns_s:7.0f} ns | batched 1 thread {ns1:7.1f} ns (x{ns_s / ns1:5.2f}) | "
                f"{threads} threads {ns2:7.1f} ns (x{ns_s / ns2:5.2f}, {t1 / t2:4.2f} over 1)",
                flush=True,
            )
        out[model] = {"batched": rows}
    return {"steps": settings.n_steps, "dt": settings.dt, "threads": threads, "models": out}


def centrifugal_part(steps: int, repeats: int, models=None, sizes=(8, 64)) -> dict:
    """Per model and B: ns per case and step of the batched kernel (1 thread) with the ball centrifugal
    force (``realism.ball_centrifugal = 1``, physics-spec-realism section 3) against the same cases with
    it off, timed in turn within each repeat in this process; integrator time only."""
    import solver
    from solver.batch import integrate_batch

    dt = solver.parameter_sets.FAST_DT
    settings = solver.SimulationSettings(dt=dt, t_end=steps * dt, t_settle=steps // 2 * dt)
    on = {"realism.ball_centrifugal": 1}
    out = {}
    for model in models or solver.available_models():
        rows = {}
        for b in sizes:
            cases = _cases(model, b)
            runs = {}
            for name, cs in (("off", cases), ("on", [(solver.replace_path(s, on), o, f) for s, o, f in cases])):
                batch, y0, _ = _packed(cs, settings)
                integrate_batch(batch, y0, settings, threads=1)  # compile / load
                runs[name] = (batch, y0)
            best = {"off": math.inf, "on": math.inf}
            for _ in range(repeats):
                for name, (batch, y0) in runs.items():
                    run = lambda bt=batch, y=y0: integrate_batch(bt, y, settings, threads=1)  # noqa: E731
                    best[name] = min(best[name], _best(run, 1))
            ns = {k: 1e9 * v / (b * settings.n_steps) for k, v in best.items()}
            rows[b] = {"ns_per_case_step_off": ns["off"], "ns_per_case_step_on": ns["on"]}
            rows[b]["ratio"] = ns["on"] / ns["off"]
            print(
                f"{model:<11} B={b:<4} ball centrifugal off {ns['off']:7.1f} ns | on {ns['on']:7.1f} ns per case-step "
                f"(x{ns['on'] / ns['off']:4.2f})",
                flush=True,
            )
        out[model] = rows
    return {"steps": settings.n_steps, "dt": settings.dt, "threads": 1, "models": out}


def overhead_part(n_cases: int, repeats: int) -> dict:
    """simulate_batch (everything) against its own kernel time, fast preset, all friction models mixed: the
    kernel's wall time is the one simulate_batch measured around its kernel call in the same call (the sum of
    the results' ``wall_time``), so the ratio does not depend on the machine's speed from one call to the
    next (two separate best-of timings, as before, swung by +-20 % on this host)."""
    import solver

    settings = solver.fast_settings()
    models = solver.available_models()
    cases = [c for m in models for c in _cases(m, n_cases // len(models))]
    solver.simulate_batch(cases[:8], solver.SimulationSettings(dt=5e-5, t_end=0.01, t_settle=0.0))
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        results = solver.simulate_batch(cases, settings)
        total = time.perf_counter() - t0
        failed = [r for r in results if isinstance(r, BaseException)]
        if failed:
            raise RuntimeError(f"overhead: {len(failed)} of the benchmark's cases failed, e.g. {failed[0]!r}")
        runs.append((total, sum(r.wall_time for r in results)))
    total, kern = min(runs)  # the fastest call, and its own kernel time
    fractions = sorted(t / k - 1.0 for t, k in runs)
    res = {
        "cases": len(cases),
        "total_s": total,
        "kernel_s": kern,
        "overhead_fraction": total / kern - 1.0,
        "overhead_fraction_all_runs": fractions,
        "per_case_total_ms": 1e3 * total / len(cases),
        "per_case_kernel_ms": 1e3 * kern / len(cases),
    }
    print(
        f"overhead: {len(cases)} fast cases, simulate_batch {total:.2f} s, its kernel {kern:.2f} s -> "
        f"{100 * res['overhead_fraction']:.1f} % outside the integrator (all runs: "
        f"{', '.join(f'{100 * f:.1f}' for f in fractions)} %; {res['per_case_total_ms']:.2f} ms per case, one thread)",
        flush=True,
    )
    return res


def paper_part(repeats: int, models=None) -> dict:
    import numba

    import solver
    from solver.batch import integrate_batch
    from solver.dynamics import BLOCK

    settings = solver.paper_settings()
    threads = min(2, numba.config.NUMBA_NUM_THREADS)
    out = {}
    for model in models or solver.available_models():
        batch, y0, _ = _packed(_cases(model, BLOCK * threads), settings)
        numba.set_num_threads(threads)
        t1 = _best(lambda bt=batch, y=y0: integrate_batch(bt, y, settings, threads=1), repeats)
        t2 = _best(lambda bt=batch, y=y0: integrate_batch(bt, y, settings, threads=threads), repeats)
        n = BLOCK * threads
        out[model] = {"per_case_s_1t": t1 / n, f"per_case_s_{threads}t": t2 / n}
        print(
            f"paper case {model:<11} {t1 / n:.4f} s per case (1 thread), {t2 / n:.4f} s ({threads} threads), "
            f"batch of {n}",
            flush=True,
        )
    return {"cases_per_batch": BLOCK * threads, "models": out, "target_s": 0.1}


def reference_part(span: float, models=None) -> dict:
    import solver
    from solver.batch import integrate_batch
    from solver.reference import simulate_reference

    settings = solver.SimulationSettings(dt=1e-5, t_end=span, t_settle=span / 2)
    out = {}
    for model in models or solver.available_models():
        case = _cases(model, 1)[0]
        ref = simulate_reference(*case, settings=settings, rtol=1e-6)
        batch, y0, _ = _packed(_cases(model, 8), settings)
        t8 = _best(lambda bt=batch, y=y0: integrate_batch(bt, y, settings), 2) / 8
        one, y1, _ = _packed([case], settings)
        t1 = _best(lambda bt=one, y=y1: integrate_batch(bt, y, settings), 2)
        mine = solver.simulate(*case, settings=settings)
        agree = max(abs(mine.scalars[f"rms_{c}"] / ref.scalars[f"rms_{c}"] - 1.0) for c in solver.CHANNELS)
        out[model] = {
            "reference_s": ref.wall_time,
            "kernel_s_batch_of_one": t1,
            "kernel_s_per_case_in_8": t8,
            "ratio_batch_of_one": ref.wall_time / t1,
            "ratio_in_batch": ref.wall_time / t8,
            "max_rms_rel_diff": agree,
        }
        print(
            f"reference {model:<11} scipy {ref.wall_time:.2f} s, kernel {t1 * 1e3:.1f} ms alone / "
            f"{t8 * 1e3:.1f} ms per case in 8: x{ref.wall_time / t1:.0f} / x{ref.wall_time / t8:.0f}, "
            f"RMS agree {agree:.1e}",
            flush=True,
        )
    return {"span_s": span, "models": out}


def sweep_part(n_cases: int, workers: int) -> dict:
    from rbs_data.generate import generate
    from rbs_data.sweep import load_sweep

    sweep = load_sweep("large")
    n_models = len(sweep.friction_models)
    if n_cases < sweep.design.n_samples * n_models:
        sweep = sweep.with_design(n_samples=max(1, n_cases // n_models))
    root = Path(tempfile.mkdtemp(prefix="rbs_batch_bench_"))
    try:
        s = generate(sweep, root / "ds", workers=workers, progress=False)
    finally:
        shutil.rmtree(root, ignore_errors=True)
    res = {
        "sweep": "large",
        "cases": s.n_computed,
        "failed": s.n_failed,
        "workers": s.n_workers,
        "chunk_size": s.chunk_size,
        "wall_time_s": s.wall_time_s,
        "cases_per_s": s.cases_per_second,
        "target_cases_per_s": 100.0,
        "before_cases_per_s": 15.4,
    }
    print(
        f"sweep: {s.n_computed} fast cases on {s.n_workers} workers in {s.wall_time_s:.1f} s -> "
        f"{s.cases_per_second:.1f} cases/s (chunks of {s.chunk_size}; {s.n_failed} failed)",
        flush=True,
    )
    return res


def main(argv=None) -> int:
    global PARAMETER_SET
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--parts", default="kernel,overhead,paper,reference,sweep")
    ap.add_argument("--models", default=None, help="comma list of friction models (default: all)")
    ap.add_argument("--steps", type=int, default=2000, help="steps per kernel timing")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--overhead-cases", type=int, default=64)
    ap.add_argument("--reference-span", type=float, default=0.05)
    ap.add_argument("--sweep-cases", type=int, default=10000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument(
        "--parameter-set",
        default=PARAMETER_SET,
        help="cases' parameter set, e.g. liu2021_realistic (the scalar 1.1.0 baseline ignores its realism "
        "options, so its ratio is then the cost of the options plus the kernel's gain)",
    )
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    PARAMETER_SET = args.parameter_set
    models = tuple(args.models.split(",")) if args.models else None
    parts = args.parts.split(",")
    res = {"load_average_before": list(os.getloadavg()), "cpus": os.cpu_count(), "parameter_set": PARAMETER_SET}
    if "kernel" in parts:
        res["kernel"] = kernel_part(args.steps, args.repeats, models)
    if "centrifugal" in parts:
        res["centrifugal"] = centrifugal_part(args.steps, args.repeats, models)
    if "overhead" in parts:
        res["overhead"] = overhead_part(args.overhead_cases, args.repeats)
    if "paper" in parts:
        res["paper"] = paper_part(min(args.repeats, 2), models)
    if "reference" in parts:
        res["reference"] = reference_part(args.reference_span, models)
    if "sweep" in parts:
        res["sweep"] = sweep_part(args.sweep_cases, args.workers)
    res["load_average_after"] = list(os.getloadavg())
    print(f"load average before {res['load_average_before']}, after {res['load_average_after']}")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
