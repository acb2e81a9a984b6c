"""Speed of the quasi-static feature set (issue 12.4), against the plain inputs, in one run.

    python -m pipelines.benchmarks.feature_bench [--points 4096] [--batch 100000] [--epochs 5]

Reported, on the default box (speed 1000-4000 r/min, F_x, F_y 25-100 N, F_z 0-100 N, liu2021 set):

* the exact batched features (:func:`solver.static_features.operating_features`: batched Newton,
  stiffness differences, 22 x 22 eigenproblems) in points/s, after compilation;
* the emulator's table build [s] (:mod:`surrogates.quasi_static`, once per input box and process)
  and its accuracy against the exact features on ``--check`` random in-box points (relative error
  median / p95 / max per feature);
* batched predictions/s of an MLP (``--hidden``, default 64,64 as in the default config) with
  ``derived_features`` = none,
  ``bearing_load_ratio`` and ``quasi_static`` (validated DataFrame in, numpy out; a few epochs: the
  speed does not depend on how well it is trained), and the ratio quasi_static / none.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np
import pandas as pd

BOX = {
    "operating.speed_rpm": (1000.0, 4000.0),
    "operating.force_x": (25.0, 100.0),
    "operating.force_y": (25.0, 100.0),
    "operating.force_z": (0.0, 100.0),
}
MODELS = ("none", "skf", "palmgren", "analytical")


def _box_rows(n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {k: rng.uniform(lo, hi, n) for k, (lo, hi) in BOX.items()}


def exact_rate(points: int, seed: int = 0) -> float:
    import solver
    from solver.batch import prepare
    from solver.static_features import operating_features

    base = prepare(solver.RotorBearingSystem(), solver.OperatingPoint(), "none", solver.SimulationSettings())
    operating_features(base, [3000.0], [50.0], [50.0], [50.0])  # compile
    rows = _box_rows(points, seed)
    t0 = time.perf_counter()
    operating_features(base, *rows.values())
    return points / (time.perf_counter() - t0)


def dataset(n: int, seed: int = 1):
    """A synthetic training set over BOX with every liu2021 parameter recorded as fixed."""
    from solver.parameter_sets import liu2021
    from solver.params import flatten
    from surrogates.data import from_arrays

    fixed = {k: float(v) for k, v in flatten(liu2021()).items() if isinstance(v, (int, float))}
    rows = _box_rows(n, seed)
    frame = pd.DataFrame({**rows, **{k: np.full(n, v) for k, v in fixed.items()}})
    frame["friction_model"] = np.random.default_rng(seed).choice(np.array(MODELS), n)
    for t in ("rms_theta_x_ddot", "rms_theta_y_ddot", "ptp_theta_x_ddot", "ptp_theta_y_ddot"):
        frame[t] = np.exp(1e-3 * rows["operating.speed_rpm"] - 2e-2 * rows["operating.force_z"])
    meta = {
        "inputs": list(BOX),
        "parameter_ranges": {k: list(v) for k, v in BOX.items()},
        "friction_models": list(MODELS),
        "input_columns": list(BOX) + list(fixed),
    }
    return from_arrays(frame, None, None, meta)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=4096, help="operating points of the exact batch")
    ap.add_argument("--batch", type=int, default=100_000, help="queries of the batched prediction")
    ap.add_argument("--check", type=int, default=1000, help="points of the emulator accuracy check")
    ap.add_argument("--epochs", type=int, default=5, help="training epochs of the timed MLPs")
    ap.add_argument("--hidden", default="64,64", help="MLP widths (default: the default config's MLP)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    import surrogates.quasi_static as qs
    from surrogates import make_model
    from surrogates.features import FeatureSpec

    out: dict = {"exact_points_per_s": exact_rate(args.points)}
    data = dataset(256)
    spec = FeatureSpec.from_data(data)
    qs._table.cache_clear()
    t0 = time.perf_counter()
    qs._table(spec.box)
    out["table_build_s"] = time.perf_counter() - t0
    rows = _box_rows(args.check, 7)
    params = dict(spec.fixed) | rows
    exact = qs.QuasiStatic.compute(params)
    emu = qs.QuasiStatic.compute_in_box(params, spec.box)
    rel = np.abs(emu - exact) / np.maximum(np.abs(exact), 1e-300)
    out["emulator_rel_error"] = {
        n: {"median": float(np.median(r)), "p95": float(np.percentile(r, 95)), "max": float(r.max())}
        for n, r in zip(qs.QuasiStatic.names, rel.T)
    }
    friction = np.random.default_rng(3).choice(np.array(MODELS), args.batch)
    queries = pd.DataFrame(_box_rows(args.batch, 3) | {"friction_model": friction})
    rates = {}
    hidden = tuple(int(w) for w in args.hidden.split(","))
    for entry in ("none", "bearing_load_ratio", "quasi_static"):
        derived = None if entry == "none" else [entry]
        m = make_model(
            "mlp", hidden=hidden, max_epochs=args.epochs, progress=False, spectra=False,
            derived_features=derived,
        ).fit(data)  # fmt: skip
        m.predict(queries.head(256))
        best = min(_timed(m.predict, queries) for _ in range(3))
        rates[entry] = args.batch / best
    out["predictions_per_s"] = rates
    out["quasi_static_over_none"] = rates["quasi_static"] / rates["none"]
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f"exact quasi-static features: {out['exact_points_per_s']:.0f} points/s ({args.points} points, 1 thread)")
    print(f"emulator table: built in {out['table_build_s']:.1f} s; relative error on {args.check} in-box points:")
    for n, e in out["emulator_rel_error"].items():
        print(f"  {n:22s} median {e['median']:.2e}  p95 {e['p95']:.2e}  max {e['max']:.2e}")
    for k, v in rates.items():
        print(f"MLP {args.hidden}, derived {k:20s}: {v:.3g} predictions/s batched ({args.batch} rows)")
    print(f"quasi_static / none: {out['quasi_static_over_none']:.2f}")
    return 0


def _timed(fn, *args) -> float:
    t0 = time.perf_counter()
    fn(*args)
    return time.perf_counter() - t0


if __name__ == "__main__":
    sys.exit(main())
