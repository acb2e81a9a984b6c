"""Measure how much window statistics depend on where the analysis window starts (issue 10.8b).

Simulates a few settled cases once with a long stored window, then evaluates the statistics on
1 s sub-windows starting at several shifts, for each candidate estimator:

* ``plain``: RMS of the signal less its mean over the window (the estimator up to SOLVER_VERSION 1.1.0);
* ``hann``: Hann-weighted RMS, sqrt(sum w (x - xbar_w)^2 / sum w), xbar_w the Hann-weighted mean;
* ``periods``: plain RMS over the largest whole number of ball-pass periods in the window;
* ``hann_periods``: both.

Prints, per case and estimator, the largest relative spread (max - min) / min over the shifts and the
channels, for RMS, peak-to-peak (whole window and whole periods) and the Hann spectrum's peak amplitude.
Run: ``python docs/scripts/window_stats.py`` (about a minute on one core).
"""

from __future__ import annotations

import numpy as np

import solver
from solver import CHANNELS, OperatingPoint, SimulationSettings, simulate
from solver.signals import amplitude_spectrum

DT = 2.5e-5
SETTLE = 0.2
WINDOW = 1.0
SHIFTS = (0.0, 3.7e-4, 1.3e-3, 3.1e-3, 7.7e-3, 0.02, 0.05, 0.1, 0.25)
CASES = [
    ("3000 r/min, F = (50, 50, 50) N, none", OperatingPoint(speed_rpm=3000), "none"),
    ("3000 r/min, F = (50, 50, 0) N, none", OperatingPoint(speed_rpm=3000, force_z=0.0), "none"),
    ("1000 r/min, F = (50, 50, 0) N, none", OperatingPoint(speed_rpm=1000, force_z=0.0), "none"),
    ("4000 r/min, F = (50, 50, -20) N, skf", OperatingPoint(speed_rpm=4000, force_z=-20.0), "skf"),
    ("3000 r/min, F = (50, 50, 50) N, analytical", OperatingPoint(speed_rpm=3000), "analytical"),
]


def hann_rms(x):
    w = np.hanning(x.shape[-1] + 1)[:-1]
    mean = (x * w).sum(-1, keepdims=True) / w.sum()
    return np.sqrt(((x - mean) ** 2 * w).sum(-1) / w.sum())


def plain_rms(x):
    return np.sqrt(((x - x.mean(-1, keepdims=True)) ** 2).mean(-1))


def spread(values):
    v = np.array(values)  # (shifts, channels)
    return float(np.max((v.max(0) - v.min(0)) / np.abs(v).min(0)))


def main():
    system = solver.liu2021()
    settings = SimulationSettings(
        dt=DT, t_settle=SETTLE, t_end=SETTLE + WINDOW + max(SHIFTS) + 0.01, store_signals=True
    )
    n_w = int(round(WINDOW / DT))
    rows = []
    for name, op, friction in CASES:
        res = simulate(system, op, friction, settings)
        x = np.array([res.signals[ch] for ch in CHANNELS])
        f_bp = res.scalars["f_bpfo"]
        n_per = int(np.floor(WINDOW * f_bp)) / f_bp  # whole ball-pass periods in the window [s]
        n_p = int(round(n_per / DT))
        stats = {k: [] for k in ("plain", "hann", "periods", "hann_periods", "ptp", "ptp_periods", "peak_amp")}
        for s in SHIFTS:
            i0 = int(round(s / DT))
            seg, segp = x[:, i0 : i0 + n_w], x[:, i0 : i0 + n_p]
            stats["plain"].append(plain_rms(seg))
            stats["hann"].append(hann_rms(seg))
            stats["periods"].append(plain_rms(segp))
            stats["hann_periods"].append(hann_rms(segp))
            stats["ptp"].append(np.ptp(seg, -1))
            stats["ptp_periods"].append(np.ptp(segp, -1))
            _, spec = amplitude_spectrum(seg, DT, 1000.0)
            stats["peak_amp"].append(spec[:, 1:].max(-1))
        rows.append((name, {k: spread(v) for k, v in stats.items()}))
    keys = list(rows[0][1])
    print("| case | " + " | ".join(keys) + " |")
    print("|---|" + "---|" * len(keys))
    for name, r in rows:
        print(f"| {name} | " + " | ".join(f"{r[k]:.1e}" for k in keys) + " |")


if __name__ == "__main__":
    main()
