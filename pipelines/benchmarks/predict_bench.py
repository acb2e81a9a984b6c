"""Prediction speed of a surrogate against the solver, side by side, in one run.

    python -m pipelines.benchmarks.predict_bench [--model MODEL_DIR] [--batch 100000] [--solver-cases 5]

Without ``--model`` a network of the default architecture is fitted for a few epochs on the synthetic
dataset (speed does not depend on how well it is trained). Reported: scalar predictions per second
batched (validated DataFrame in, numpy out, and the bare network on prepared features), the latency of
one validated query, spectra per second, and the solver's seconds per case with the fast preset (after
compilation), with the speed-up of each surrogate path over the solver.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np
import pandas as pd


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def queries(model, n: int, seed: int = 0) -> pd.DataFrame:
    """n random queries inside the model's training ranges."""
    spec = model.feature_spec_
    rng = np.random.default_rng(seed)
    cols = {c: rng.uniform(lo, hi, n) for c, lo, hi in zip(spec.inputs, spec.lows, spec.highs)}
    cols["friction_model"] = rng.choice(np.array(spec.friction_models), n)
    return pd.DataFrame(cols)


def solver_seconds_per_case(model, n_cases: int) -> tuple[float, str]:
    """Median wall time of ``simulate`` at the model's training settings (fast preset if unknown)."""
    import solver

    meta = model.training_metadata_
    settings = solver.fast_settings()
    label = "fast preset"
    sweep = meta.get("sweep")
    if isinstance(sweep, dict) and "settings" in sweep:
        st = dict(sweep["settings"])
        preset = st.pop("preset", "paper")
        settings = solver.settings_preset(preset, **st)
        label = f"training settings ({preset} preset{', overrides ' + str(st) if st else ''})"
    system = solver.liu2021()
    q = queries(model, n_cases + 1, seed=1)
    ops = [
        solver.OperatingPoint(**{k.split(".", 1)[1]: float(r[k]) for k in q.columns if k.startswith("operating.")})
        for _, r in q.iterrows()
    ]
    solver.simulate(system, ops[0], q["friction_model"].iloc[0], settings)  # compile / load the cache
    times = []
    for op, fm in zip(ops[1:], q["friction_model"].iloc[1:]):
        t = time.perf_counter()
        solver.simulate(system, op, fm, settings)
        times.append(time.perf_counter() - t)
    return statistics.median(times), label


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", help="saved model directory (default: a quickly fitted default MLP)")
    ap.add_argument("--batch", type=int, default=100_000, help="queries in the batched run")
    ap.add_argument("--spectra-batch", type=int, default=10_000, help="queries in the batched spectra run")
    ap.add_argument("--single", type=int, default=2000, help="repetitions of the single query")
    ap.add_argument("--solver-cases", type=int, default=5, help="solver runs to time")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = ap.parse_args(argv)

    import torch

    from surrogates import load_model, make_model
    from surrogates.synthetic import synthetic_dataset

    if args.model:
        model = load_model(args.model)
        name = args.model
    else:
        model = make_model("mlp", max_epochs=3, progress=False).fit(synthetic_dataset(400, df=1.0))
        name = "default MLP on the synthetic dataset"
    X = queries(model, args.batch)
    one = X.iloc[[0]].to_dict("list")
    model.predict(X.iloc[:1000])

    t_batch = _best(lambda: model.predict(X), 3)
    feats = model.feature_spec_.transform(X)
    t_net = _best(lambda: model._predict_log(feats), 3)
    t_one = _best(lambda: [model.predict(one) for _ in range(args.single)], 3) / args.single
    res = {
        "model": name,
        "architecture": model.architecture,
        "torch_threads": torch.get_num_threads(),
        "batch": args.batch,
        "batched_per_s": args.batch / t_batch,
        "network_only_per_s": args.batch / t_net,
        "single_query_s": t_one,
    }
    if model.supports_spectra:
        Xs = X.iloc[: args.spectra_batch]
        t_spec = _best(lambda: model.predict_spectra(Xs), 2)
        res["spectra_per_s"] = len(Xs) / t_spec
        res["spectra_bins"] = int(len(model.frequencies_)) * len(model.spectral_channels_)
    t_solver, label = solver_seconds_per_case(model, args.solver_cases)
    res.update(
        solver_s_per_case=t_solver,
        solver_settings=label,
        speedup_batched=t_solver * res["batched_per_s"],
        speedup_single=t_solver / t_one,
    )
    if "spectra_per_s" in res:
        res["speedup_spectra_batched"] = t_solver * res["spectra_per_s"]
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print(f"model: {name} ({model.architecture}), torch threads {res['torch_threads']}")
    print(f"{'path':<44}{'time per case':>16}{'per second':>14}{'speed-up vs solver':>20}")
    rows = [
        ("solver.simulate, " + label[:26], t_solver, 1.0),
        (f"predict, batched ({args.batch} validated rows)", 1 / res["batched_per_s"], res["speedup_batched"]),
        (
            "network only, batched (prepared features)",
            1 / res["network_only_per_s"],
            t_solver * res["network_only_per_s"],
        ),
        ("predict, single validated query", t_one, res["speedup_single"]),
    ]
    if "spectra_per_s" in res:
        rows.append(
            (
                f"predict_spectra, batched ({res['spectra_bins']} bins)",
                1 / res["spectra_per_s"],
                res["speedup_spectra_batched"],
            )
        )
    for label_, t, sp in rows:
        print(f"{label_:<44}{t * 1e6:>13.2f} us{1 / t:>14.3g}{sp:>19.3g}x")
    target = res["batched_per_s"] >= 1e5
    print(f"target >= 1e5 batched predictions/s: {'met' if target else 'MISSED'} ({res['batched_per_s']:.3g}/s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
