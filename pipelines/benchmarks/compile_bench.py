"""Cold-compile benchmark: how long numba takes to compile the solver's kernels from an empty cache.

Each measurement runs in a fresh process with ``NUMBA_CACHE_DIR`` pointing at an empty temporary
directory, so nothing is loaded from disk; the figures are that process's own wall time per step, its
CPU time and its peak resident memory. The steps, in order (each compiles what the earlier ones did not):

* ``start_state``: the batched start-state Newton of one case (``integrate.run_blocks`` in its
  derivative-only mode: the one compiled copy of the right-hand side, with every sub-kernel it calls);
* ``integrate``: the RK4 integration of that case (``rk4_batch``, a Python call of ``run_blocks``);
* ``evaluate_rhs``: the single-case right-hand side (``rbs modes``, the static checks);
* ``static`` (``--static``): the quasi-static single-bearing solver with and without the film and the
  ball centrifugal force (``solver.static.solve_bearing``), a separate set of kernels.

    python -m pipelines.benchmarks.compile_bench [--static] [--json out.json]

docs/solver.md ("One inlined right-hand side in the solver") lists the figures per solver version.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PROBE = r"""
import json, sys, time
t0 = time.perf_counter()
import numpy as np
from solver import OperatingPoint, fast_settings, liu2021, parameter_set
from solver.batch import integrate_batch, pack_batch, prepare, start_states
from solver.integrate import evaluate_rhs
out = {"import_s": time.perf_counter() - t0}
s = fast_settings()
cases = [prepare(liu2021(), OperatingPoint(speed_rpm=3000.0), "skf", s)]
batch = pack_batch(cases)
t = time.perf_counter(); y0, _ = start_states(batch, cases, s); out["start_state_s"] = time.perf_counter() - t
t = time.perf_counter(); integrate_batch(batch, y0, s); out["integrate_s"] = time.perf_counter() - t
t = time.perf_counter(); evaluate_rhs(0.0, y0[:, 0].copy(), cases[0].p); out["evaluate_rhs_s"] = time.perf_counter() - t
if "--static" in sys.argv:
    from solver.static import solve_bearing
    t = time.perf_counter()
    for name in ("liu2021", "liu2021_realistic", "liu2021_realistic_ehl"):
        solve_bearing(parameter_set(name), 50.0, 50.0, speed_rpm=3000.0)
    out["static_s"] = time.perf_counter() - t
print(json.dumps(out))
"""


def measure(static: bool) -> dict:
    """Run the probe in a fresh process on an empty numba cache; its step times, CPU time and peak memory."""
    with tempfile.TemporaryDirectory(prefix="rbs_compile_") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, OMP_NUM_THREADS="1")
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-c", PROBE] + (["--static"] if static else []),
            env=env,
            capture_output=True,
            text=True,
            cwd=Path(__file__).resolve().parents[2],
        )
        wall = time.perf_counter() - t
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"compile probe failed:\n{proc.stderr[-4000:]}")
    res = json.loads(proc.stdout.strip().splitlines()[-1])
    res.update(
        wall_s=wall,
        cpu_s=(after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
        peak_rss_mb=after.ru_maxrss / 1024,  # the largest child so far: this probe, the only child
    )
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--static", action="store_true", help="also compile the quasi-static solver's kernels")
    ap.add_argument("--json", help="also write the figures to this JSON file")
    args = ap.parse_args(argv)
    from solver import SOLVER_VERSION

    res = measure(args.static)
    res["solver_version"] = SOLVER_VERSION
    res["load_average_after"] = list(os.getloadavg())
    for key in ("import_s", "start_state_s", "integrate_s", "evaluate_rhs_s", "static_s"):
        if key in res:
            print(f"{key:<16} {res[key]:8.1f} s")
    print(f"{'total wall':<16} {res['wall_s']:8.1f} s, CPU {res['cpu_s']:.1f} s, peak {res['peak_rss_mb']:.0f} MB")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
