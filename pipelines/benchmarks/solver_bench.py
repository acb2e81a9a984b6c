"""Solver benchmark: the numba RK4 kernel against the scipy ``solve_ivp`` reference, same process.

For each friction model, on the paper's case (3000 r/min, 50 N loads):

* fast kernel at the paper's settings (dt = 1e-5 s, 2 s simulated): wall seconds, and per
  simulated second;
* scipy reference (numpy right-hand side, RK45, rtol 1e-6) on a shorter span (``--reference-span``,
  wall time grows linearly with simulated time), per simulated second;
* their ratio, and their RMS agreement on that span (the kernel rerun on the same span);
* the fast preset (``solver.fast_settings``): wall seconds for its 1.1 s.

Targets (issue #2): kernel >= 100x the reference; paper case < 0.5 s; fast preset < 0.1 s.

    python -m pipelines.benchmarks.solver_bench [--reference-span 0.2] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import time


def run(reference_span: float = 0.2, models: tuple[str, ...] | None = None, repeats: int = 3) -> dict:
    import solver
    from solver.reference import simulate_reference

    system = solver.liu2021()
    op = solver.OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=50)
    paper = solver.paper_settings()
    fast = solver.fast_settings()
    short = solver.SimulationSettings(dt=1e-5, t_end=reference_span, t_settle=reference_span / 2)
    models = models or solver.available_models()
    t0 = time.perf_counter()  # any model compiles the whole kernel (the dispatch holds every model)
    solver.simulate(system, op, models[0], solver.SimulationSettings(dt=1e-5, t_end=0.01, t_settle=0.0))
    warmup = time.perf_counter() - t0
    rows = {}
    for model in models:
        kernel = min(solver.simulate(system, op, model, paper).wall_time for _ in range(repeats))
        fast_wall = min(solver.simulate(system, op, model, fast).wall_time for _ in range(repeats))
        mine = solver.simulate(system, op, model, short)
        ref = simulate_reference(system, op, model, short, rtol=1e-6)
        chans = [f"rms_{c}" for c in solver.CHANNELS]
        agree = max(abs(mine.scalars[c] / ref.scalars[c] - 1.0) for c in chans)
        kernel_per_s = kernel / paper.t_end
        ref_per_s = ref.wall_time / short.t_end
        rows[model] = {
            "kernel_paper_case_s": kernel,
            "kernel_s_per_sim_s": kernel_per_s,
            "reference_s_per_sim_s": ref_per_s,
            "speedup": ref_per_s / kernel_per_s,
            "max_rms_rel_diff": agree,
            "fast_preset_s": fast_wall,
            "rms_theta_x_ddot": mine.scalars["rms_theta_x_ddot"],
        }
    return {
        "first_call_s (compile or cache load)": warmup,
        "reference_span_s": reference_span,
        "models": rows,
        "targets": {"speedup": ">= 100", "kernel_paper_case_s": "< 0.5", "fast_preset_s": "< 0.1"},
    }


def report(result: dict) -> str:
    lines = [
        f"first call (compile / cache load): {result['first_call_s (compile or cache load)']:.2f} s",
        f"{'model':<11}{'kernel 2 s [s]':>15}{'kernel s/s':>12}{'scipy s/s':>11}{'ratio':>8}"
        f"{'RMS diff':>10}{'fast [s]':>10}",
    ]
    for m, r in result["models"].items():
        lines.append(
            f"{m:<11}{r['kernel_paper_case_s']:>15.3f}{r['kernel_s_per_sim_s']:>12.4f}"
            f"{r['reference_s_per_sim_s']:>11.2f}{r['speedup']:>8.0f}{r['max_rms_rel_diff']:>10.1e}"
            f"{r['fast_preset_s']:>10.4f}"
        )
    lines.append("targets: ratio >= 100, kernel 2 s < 0.5 s, fast preset < 0.1 s (one core, compiled)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reference-span", type=float, default=0.2, help="simulated seconds for the scipy run")
    ap.add_argument("--models", default=None, help="comma list of friction models (default: all)")
    ap.add_argument("--repeats", type=int, default=3, help="kernel timings take the best of this many")
    ap.add_argument("--json", default=None, help="also write the figures to this JSON file")
    args = ap.parse_args(argv)
    models = tuple(args.models.split(",")) if args.models else None
    result = run(args.reference_span, models, args.repeats)
    print(report(result))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(result, fh, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
