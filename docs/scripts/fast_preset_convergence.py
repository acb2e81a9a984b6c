"""The fast preset's convergence study, per channel, with the plain and the Hann-weighted RMS (issue 10.8c).

For each case of tests/test_convergence.py::test_fast_preset_convergence_study: the fast preset
(dt = FAST_DT, t_settle = FAST_SETTLE, 1 s window) against dt = 1e-5 s after a long settling time (the
fine window starting a whole number of ball-pass periods later). Prints the relative RMS error per
channel for both estimators, and for a few (dt, settle) alternatives with the Hann-weighted RMS.
Run: ``python docs/scripts/fast_preset_convergence.py [--wide]`` (a minute, or a few, on one core).
"""

from __future__ import annotations

import numpy as np

import solver
from solver import CHANNELS, OperatingPoint, SimulationSettings, available_models, bearing_constants, simulate
from solver.parameter_sets import FAST_DT, FAST_SETTLE
from solver.signals import hann_rms, rms

PAPER_CASE = OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=50)
CASES = [
    *((PAPER_CASE, m) for m in available_models()),
    (OperatingPoint(speed_rpm=1000, force_z=0.0), "none"),
    (OperatingPoint(speed_rpm=4000, force_z=-20.0), "skf"),
]
# a wider set (``--wide``): 1000 r/min under three axial loads with every model, 2000 r/min with 100 N
WIDE = [
    *((OperatingPoint(speed_rpm=1000, force_z=fz), m) for fz in (0.0, 50.0, -20.0) for m in available_models()),
    (OperatingPoint(speed_rpm=2000, force_x=100.0, force_y=100.0, force_z=0.0), "none"),
    (OperatingPoint(speed_rpm=500, force_z=0.0), "none"),
]
ALTERNATIVES = [(FAST_DT, FAST_SETTLE), (FAST_DT, 0.05), (5e-5, FAST_SETTLE), (FAST_DT, 0.2)]


def both(result):
    x = np.array([result.signals[ch] for ch in CHANNELS])
    return rms(x), hann_rms(x)


def main():
    import sys

    cases = WIDE if "--wide" in sys.argv else CASES
    system = solver.liu2021()
    worst = {alt: 0.0 for alt in ALTERNATIVES}
    print("| case | estimator | " + " | ".join(CHANNELS) + " |")
    print("|---|---|" + "---|" * len(CHANNELS))
    for op, friction in cases:
        period = (
            1.0 / bearing_constants(system.bearing, system.material).characteristic_frequencies(op.speed_rpm)["f_bpfo"]
        )
        t_long = round((FAST_SETTLE + round(0.5 / period) * period) / 1e-5) * 1e-5
        fine = simulate(
            system, op, friction, SimulationSettings(dt=1e-5, t_settle=t_long, t_end=t_long + 1.0, store_signals=True)
        )
        fp, fh = both(fine)
        for dt, settle in ALTERNATIVES:
            fast = simulate(
                system, op, friction, SimulationSettings(dt=dt, t_settle=settle, t_end=settle + 1.0, store_signals=True)
            )
            sp, sh = both(fast)
            ep, eh = np.abs(sp / fp - 1), np.abs(sh / fh - 1)
            worst[(dt, settle)] = max(worst[(dt, settle)], float(eh.max()))
            if (dt, settle) == (FAST_DT, FAST_SETTLE):
                label = f"{op.speed_rpm:g} r/min, F_z {op.force_z:g} N, {friction}"
                print(f"| {label} | plain | " + " | ".join(f"{e:.1e}" for e in ep) + " |")
                print(f"| {label} | Hann | " + " | ".join(f"{e:.1e}" for e in eh) + " |")
    print()
    print("| dt [s] | settle [s] | max relative RMS error (Hann), all cases and channels |")
    print("|---|---|---|")
    for (dt, settle), e in worst.items():
        print(f"| {dt:g} | {settle:g} | {e:.1e} |")


if __name__ == "__main__":
    main()
