"""Generation benchmark: cases per second with 1 and 2 local workers and with Dask on 2 workers
(a 40-case sweep), and a 10,000-case fast-preset sweep (wall time, rate, size on disk, driver memory).

    python -m pipelines.benchmarks.generate_bench scaling [--preset paper] [--json out.json]
    python -m pipelines.benchmarks.generate_bench large --out out/bench_large [--workers 2] [--json out.json]
    python -m pipelines.benchmarks.generate_bench large --sweep large100k --out DIR [--dask-local 2] [--limit N]

``scaling`` reports, per backend, the start-up time (spawning workers / the cluster and loading the
numba kernels) and the time for the 40 cases with the workers warm, so that both the end-to-end and
the steady-state figures are visible. ``large`` is resumable: run it again after an interruption and
it computes only the missing cases (the figures then cover the cases computed by that run).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rbs_data.backends import DaskBackend, ProcessBackend
from rbs_data.generate import generate
from rbs_data.reader import read_dataset
from rbs_data.storage import disk_usage
from rbs_data.sweep import SweepDefinition, load_sweep


def sweep40(preset: str) -> SweepDefinition:
    """10 speeds from 1000 to 4000 r/min x every registered friction model (4: 40 cases)."""
    from solver import available_models

    return SweepDefinition.from_dict(
        {
            "name": "bench40",
            "settings": {"preset": preset},
            "design": {"kind": "grid"},
            "parameters": {"operating.speed_rpm": {"low": 1000.0, "high": 4000.0, "n": 10}},
            "friction_models": list(available_models()),
        }
    )


def _run(label: str, make_backend, sweep: SweepDefinition, root: Path) -> dict:
    out = root / label
    t0 = time.perf_counter()
    backend = make_backend()
    t_start = time.perf_counter() - t0
    try:
        s = generate(sweep, out, backend=backend, progress=False)
    finally:
        backend.close()
    total = time.perf_counter() - t0
    rec = {
        "backend": label,
        "cases": s.n_computed,
        "startup_s": t_start,
        "compute_s": s.wall_time_s,
        "total_s": total,
        "cases_per_s_warm": s.n_computed / s.wall_time_s,
        "cases_per_s_end_to_end": s.n_computed / total,
        "chunk_size": s.chunk_size,
    }
    print(
        f"{label:<10} startup {t_start:6.2f} s  compute {s.wall_time_s:6.2f} s  "
        f"-> {rec['cases_per_s_warm']:.3f} cases/s warm, {rec['cases_per_s_end_to_end']:.3f} end to end",
        flush=True,
    )
    return rec


def scaling(args) -> dict:
    sweep = sweep40(args.preset)
    backends = {
        "local-1": lambda: ProcessBackend(1),
        "local-2": lambda: ProcessBackend(2),
        "dask-2": lambda: DaskBackend(n_workers=2),
    }
    all_runs, identical = [], True
    for rep in range(args.repeat):
        root = Path(tempfile.mkdtemp(prefix="rbs_bench_"))
        try:
            runs = [_run(label, make, sweep, root) for label, make in backends.items()]
            frames = [read_dataset(root / r["backend"]).frame.drop(columns=["wall_time_s"]) for r in runs]
            identical &= all(f.equals(frames[0]) for f in frames[1:])
        finally:
            shutil.rmtree(root, ignore_errors=True)
        for r in runs:
            r["repeat"] = rep
        all_runs += runs
    # best of the repeats per backend: the machine is shared, the fastest run is the least disturbed
    by = {
        label: min((r for r in all_runs if r["backend"] == label), key=lambda r: r["compute_s"]) for label in backends
    }
    runs = list(by.values())
    res = {
        "sweep": "bench40",
        "preset": args.preset,
        "repeats": args.repeat,
        "best_runs": runs,
        "all_runs": all_runs,
        "identical_rows": identical,
        "load_average_after": list(os.getloadavg()),
        "speedup_1_to_2_warm": by["local-2"]["cases_per_s_warm"] / by["local-1"]["cases_per_s_warm"],
        "speedup_1_to_2_end_to_end": by["local-2"]["cases_per_s_end_to_end"] / by["local-1"]["cases_per_s_end_to_end"],
        "dask_overhead_warm": by["dask-2"]["compute_s"] / by["local-2"]["compute_s"] - 1.0,
        "dask_overhead_end_to_end": by["dask-2"]["total_s"] / by["local-2"]["total_s"] - 1.0,
    }
    print(
        f"speed-up 1 -> 2 workers: {res['speedup_1_to_2_warm']:.2f}x warm, "
        f"{res['speedup_1_to_2_end_to_end']:.2f}x end to end (target >= 1.8x)"
    )
    print(
        f"Dask overhead vs local processes: {100 * res['dask_overhead_warm']:+.1f}% warm, "
        f"{100 * res['dask_overhead_end_to_end']:+.1f}% end to end (target <= 10%)"
    )
    print(f"rows identical across backends: {identical}")
    return res


def large(args) -> dict:
    sweep = load_sweep(args.sweep)
    out = Path(args.out)
    backend = {"workers": args.workers} if args.dask_local is None else {"dask_workers": args.dask_local}
    s = generate(sweep, out, progress=not args.quiet, limit=args.limit, **backend)
    peak_rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    size = disk_usage(out)
    t = time.perf_counter()
    full = read_dataset(out, status="all")
    read_full_s = time.perf_counter() - t
    del full
    t = time.perf_counter()
    data = read_dataset(out, status="all", spectra=False)
    read_frame_s = time.perf_counter() - t
    res = {
        "sweep": sweep.name,
        "cases_in_sweep": s.n_cases,
        "computed_this_run": s.n_computed,
        "failed_this_run": s.n_failed,
        "already_present": s.n_existing,
        "wall_time_s": s.wall_time_s,
        "cases_per_s": s.cases_per_second,
        "backend": s.backend,
        "workers": s.n_workers,
        "chunk_size": s.chunk_size,
        "chunks_this_run": -(-s.n_computed // s.chunk_size),
        "wall_per_chunk_per_worker_s": s.wall_time_s * s.n_workers / max(1, -(-s.n_computed // s.chunk_size)),
        "read_back_frame_s": read_frame_s,
        "read_back_frame_and_spectra_s": read_full_s,
        "load_average_after": list(os.getloadavg()),
        "rows_in_dataset": len(data),
        "unique_ids": int(data.frame["case_id"].nunique()),
        "bytes_on_disk": size,
        "bytes_per_case": size / max(1, len(data)),
        "driver_peak_rss_mb": peak_rss_mb,
        "status_counts": {k: int(v) for k, v in data.frame["status"].value_counts().items()},
        "rms_theta_x_ddot_range": [
            float(np.nanmin(data.frame["rms_theta_x_ddot"])),
            float(np.nanmax(data.frame["rms_theta_x_ddot"])),
        ],
    }
    print(json.dumps(res, indent=2))
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("scaling", help="40 cases: local 1 and 2 workers, Dask 2 workers")
    a.add_argument("--preset", default="paper", help="settings preset of the 40 cases (paper: ~1 s per case)")
    a.add_argument("--repeat", type=int, default=1, help="repeat and report the best run per backend")
    b = sub.add_parser("large", help="the 10,000-case fast-preset sweep")
    b.add_argument("--sweep", default="large")
    b.add_argument("--out", required=True)
    b.add_argument("--workers", type=int, default=None)
    b.add_argument("--dask-local", type=int, default=None, help="a Dask LocalCluster of this many workers instead")
    b.add_argument("--limit", type=int, default=None, help="compute at most this many missing cases")
    b.add_argument("--quiet", action="store_true")
    for p in (a, b):
        p.add_argument("--json", help="also write the figures to this JSON file")
    args = ap.parse_args(argv)
    res = scaling(args) if args.cmd == "scaling" else large(args)
    res["python"] = sys.version.split()[0]
    res["pandas"] = pd.__version__
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
