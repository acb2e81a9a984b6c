"""How much of the spectra each spectral line set can represent, on the realistic sweep (issue 12.5).

    python -m pipelines.benchmarks.line_set_bench [--points 24] [--out /tmp/rbs_line_set_bench]

Generates (resumable) ``--points`` Latin-hypercube points x four friction models of the shipped sweep
``realistic`` (liu2021_realistic: unbalance, race waviness, ball-diameter variation), then encodes the
true θ̈_x, θ̈_y spectra on each line set of :data:`surrogates.targets.LINE_SETS` ("harmonics": k BPFO;
"characteristic": :func:`solver.lines.characteristic_lines`) and decodes them again: the best
any model of that form can do. Reported per set and channel: lines, the share of cases whose decoded
dominant peak is in the true peak's bin, and the spectral energy off the lines (median, p95).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=24, help="design points (x 4 friction models)")
    ap.add_argument("--out", default="/tmp/rbs_line_set_bench", help="dataset directory (resumed)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)

    import rbs_data
    from surrogates import load_dataset, metrics
    from surrogates.targets import SpectralTargets

    sweep = rbs_data.load_sweep("realistic").with_design(n_samples=args.points)
    rbs_data.generate(sweep, args.out, workers=args.workers, progress=False)
    data = load_dataset(args.out)
    print(f"{len(data)} cases of {sweep.name} ({args.points} points x {len(sweep.friction_models)} models)")
    for lines in ("harmonics", "characteristic"):
        st = SpectralTargets.build(data, None, 64, (), lines)
        fb = st.base(data.frame)
        for ch in st.channels:
            s = data.spectra[ch]
            rec = st.basis.decode(st.basis.encode(s, fb), fb)
            same = metrics.dominant_peak_index(s) == metrics.dominant_peak_index(rec)
            off = st.basis.residual_fraction(s, fb)
            print(
                f"{lines:15s} {ch}: {st.basis.n_harmonics:3d} lines, peak in the right bin {same.mean():6.1%}, "
                f"energy off the lines median {np.median(off):.2%} p95 {np.percentile(off, 95):.2%}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
