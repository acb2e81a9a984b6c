"""Per-case cost of the EHL film (issue 10 point 4, physics-spec-realism section 4) in the batched kernel:
ns per case and RK4 step with the film off, on, and on with squeeze damping, optionally with waviness or
the ball centrifugal force (dry, and with the film inside the per-ball equilibrium), for
one friction model, at B = 8 and 64 cases per kernel call on 1 thread. The cases are batch_bench's
(liu2021, speeds 1000-4000 r/min, radial 25-100 N, axial 0-100 N); the variants are timed in turn within
each repeat (best of ``--repeats``), integrator time only, so that a change of machine load hits all
alike. Not a test: prints a table (and ``--json``).

    PYTHONPATH=. python -m pipelines.benchmarks.ehl_bench [--model none] [--steps 2000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import math

from pipelines.benchmarks.batch_bench import _best, _cases, _packed

VARIANTS = {
    "off": {},
    "film": {"realism.ehl_film": 1},
    "film + damping": {"realism.ehl_film": 1, "realism.film_damping": 1},
    "waviness": {"realism.waviness.race_amplitude": 2e-7, "realism.waviness.ball_diameter_max": 2.5e-7},
    "waviness + film": {
        "realism.waviness.race_amplitude": 2e-7,
        "realism.waviness.ball_diameter_max": 2.5e-7,
        "realism.ehl_film": 1,
    },
    # the ball centrifugal force (section 3), dry and with the per-contact film inside the ball equilibrium
    # (section 4.3 "with section 3")
    "centrifugal": {"realism.ball_centrifugal": 1},
    "film + centrifugal": {"realism.ehl_film": 1, "realism.ball_centrifugal": 1},
}


def run(model: str, steps: int, repeats: int, sizes=(8, 64), variants=None) -> dict:
    import solver
    from solver.batch import integrate_batch

    dt = solver.parameter_sets.FAST_DT
    settings = solver.SimulationSettings(dt=dt, t_end=steps * dt, t_settle=steps // 2 * dt)
    out = {}
    for b in sizes:
        batches = {}
        chosen = {k: VARIANTS[k] for k in (variants or VARIANTS)}
        for name, updates in chosen.items():
            cases = [(solver.replace_path(s, updates), o, f) for s, o, f in _cases(model, b)]
            batch, y0, _ = _packed(cases, settings)
            integrate_batch(batch, y0, settings)  # compile / load
            batches[name] = (batch, y0)
        best = dict.fromkeys(chosen, math.inf)
        for _ in range(repeats):
            for name, (batch, y0) in batches.items():
                best[name] = min(best[name], _best(lambda bt=batch, y=y0: integrate_batch(bt, y, settings), 1))
        ns = {name: 1e9 * t / (b * settings.n_steps) for name, t in best.items()}
        out[b] = {name: {"ns_per_case_step": v, "ratio_to_off": v / ns["off"]} for name, v in ns.items()}
        for name, v in ns.items():
            print(f"{model:<10} B={b:<3} {name:<16} {v:8.1f} ns per case-step (x{v / ns['off']:.2f})", flush=True)
    return {"model": model, "steps": settings.n_steps, "dt": dt, "threads": 1, "sizes": out}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", default="none")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--sizes", default="8,64", help="comma list of cases per kernel call")
    ap.add_argument("--variants", default=",".join(VARIANTS), help=f"comma list of: {', '.join(VARIANTS)}")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    import numba

    numba.set_num_threads(1)
    names = [v.strip() for v in args.variants.split(",")]
    unknown = [v for v in names if v not in VARIANTS]
    if unknown or "off" not in names:
        ap.error(f"variants {unknown} unknown (or 'off' missing); known: {', '.join(VARIANTS)}")
    res = run(args.model, args.steps, args.repeats, tuple(int(b) for b in args.sizes.split(",")), names)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=1)


if __name__ == "__main__":
    main()
