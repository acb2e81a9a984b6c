"""Adaptive sampling against space-filling at equal solver budget, on a config's box (issue 12).

    python -m pipelines.benchmarks.adaptive_bench [--config default] [--budgets 256 512 1024]
        [--initial N] [--batch N] [--holdout 64] [--acquisition spread] [--out DIR] [--workers N]

One adaptive loop (:class:`pipelines.adaptive_loop.AdaptiveLoop`, the config's ``[adaptive]`` model)
runs up to the largest budget with no early stop; the space-filling curve trains the same model on
nested prefixes of one Sobol design of the same box at the same case counts. Both are scored on
the same fresh held-out cases. Reported per budget: the held-out p95 and median relative error
(mean over the config's evaluation targets) of each, their ratio, and one PNG with both curves.
``--initial`` / ``--batch`` default to the smallest budget and to the gaps between budgets, so every
budget is a round. Rerunning with the same ``--out`` resumes (no case is computed twice).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="default")
    ap.add_argument("--budgets", type=int, nargs="+", default=[256, 512, 1024])
    ap.add_argument("--initial", type=int, default=None)
    ap.add_argument("--batch", type=int, default=None)
    ap.add_argument("--holdout", type=int, default=64)
    ap.add_argument("--acquisition", default=None)
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--out", default="rbs_outputs/adaptive_bench")
    args = ap.parse_args(argv)

    from pipelines.adaptive_loop import AdaptiveLoop
    from pipelines.config import load_config
    from pipelines.stages.adaptive import plot_curve, uncertain_model

    budgets = sorted(set(args.budgets))
    cfg = load_config(args.config)
    if args.workers is not None:
        cfg = cfg.with_overrides(**{"execution.workers": args.workers})
    a = cfg.adaptive
    gaps = [b - a_ for a_, b in zip(budgets, budgets[1:])]
    batch = args.batch or (math.gcd(*gaps) if gaps else budgets[0])
    a = replace(
        a,
        enabled=True,
        initial=args.initial or budgets[0],
        batch=batch,
        max_cases=budgets[-1],
        max_wall_s=math.inf,
        patience=10_000,
        holdout=args.holdout,
        compare=True,
        acquisition=args.acquisition or a.acquisition,
        seed=a.seed if args.seed is None else args.seed,
    )
    mcfg = uncertain_model(cfg)
    ex = cfg.execution
    out = Path(args.out)
    t0 = time.perf_counter()
    loop = AdaptiveLoop(
        a,
        cfg.train_sweep(),
        mcfg,
        cfg.evaluation.targets,
        out,
        gen_kwargs={"workers": ex.workers, "progress": False},
        say=lambda m: print(m, file=sys.stderr, flush=True),
    )
    res = loop.run()
    wall = time.perf_counter() - t0
    curve = {
        "adaptive": [{"n_cases": r.n_cases, "metrics": r.metrics} for r in res.records],
        "spacefill": [{"n_cases": s["n_cases"], "metrics": s["metrics"]} for s in res.spacefill],
    }
    fig = plot_curve(
        curve, out / "adaptive_vs_spacefill.png", f"{cfg.name}: adaptive ({a.acquisition}) vs Sobol, model {mcfg.name}"
    )
    rows = []
    for b in budgets:
        ad = max((p for p in curve["adaptive"] if p["n_cases"] <= b), key=lambda p: p["n_cases"], default=None)
        sf = max((p for p in curve["spacefill"] if p["n_cases"] <= b), key=lambda p: p["n_cases"], default=None)
        if ad is None or sf is None:
            continue
        rows.append(
            {
                "budget": b,
                "adaptive_cases": ad["n_cases"],
                "spacefill_cases": sf["n_cases"],
                "adaptive_p95": ad["metrics"]["p95_rel_error"],
                "spacefill_p95": sf["metrics"]["p95_rel_error"],
                "adaptive_median": ad["metrics"]["median_rel_error"],
                "spacefill_median": sf["metrics"]["median_rel_error"],
                "p95_ratio": ad["metrics"]["p95_rel_error"] / sf["metrics"]["p95_rel_error"],
            }
        )
    print(
        f"{cfg.name} box, model {mcfg.name}, acquisition {a.acquisition}, initial {a.initial}, batch {a.batch}, "
        f"held-out {a.holdout} cases; solver cases computed this run {res.n_computed}, models trained "
        f"{res.trained}, wall {wall:.0f} s"
    )
    print(f"{'budget':>7} {'adapt p95':>10} {'sobol p95':>10} {'ratio':>6} {'adapt med':>10} {'sobol med':>10}")
    for r in rows:
        print(
            f"{r['budget']:>7} {100 * r['adaptive_p95']:>9.2f}% {100 * r['spacefill_p95']:>9.2f}% "
            f"{r['p95_ratio']:>6.2f} {100 * r['adaptive_median']:>9.2f}% {100 * r['spacefill_median']:>9.2f}%"
        )
    (out / "adaptive_bench.json").write_text(json.dumps({"rows": rows, "curve": curve, "wall_s": wall}, indent=1))
    print(f"plot: {fig}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
