"""The paper's case (3000 r/min, F = 50, 50, 50 N, friction 'none', fast preset) under liu2021 and
liu2021_realistic (physics-spec-realism section 7): RMS and PTP of the theta channels, the rotor and the
left housing, the 1x line and the three largest spectral lines. Prints the table kept in docs/solver.md.

    PYTHONPATH=. python docs/scripts/realism_paper_case.py [friction]
"""

from __future__ import annotations

import sys

from solver import OperatingPoint, fast_settings, parameter_set, simulate_batch

CASES = {
    "F = (50, 50, 50) N": OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=50),
    "F = (50, 50, -20) N (zero net axial load)": OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=-20),
}
SETS = ("liu2021", "liu2021_realistic")
CHANNELS = ("theta_x_ddot", "theta_y_ddot", "rotor_x_ddot", "housing_left_x_ddot")


def lines(freqs, spec, n=3):
    """The n largest local maxima of an amplitude spectrum, as 'f Hz (A)'."""
    peaks = [i for i in range(1, spec.size - 1) if spec[i] >= spec[i - 1] and spec[i] >= spec[i + 1]]
    top = sorted(peaks, key=lambda i: -spec[i])[:n]
    return ", ".join(f"{freqs[i]:.0f} ({spec[i]:.2g})" for i in sorted(top, key=lambda i: -spec[i]))


def main(friction: str = "none") -> None:
    runs = [(label, s) for label in CASES for s in SETS]
    res = simulate_batch([(parameter_set(s), CASES[label], friction) for label, s in runs], fast_settings())
    print(f"friction {friction!r}, fast preset")
    print(
        "| case | set | "
        + " | ".join(f"{c} RMS / PTP" for c in CHANNELS)
        + " | theta_x 1x | theta_x lines Hz (amp) | theta_y lines Hz (amp) |"
    )
    print("|---|---|" + "---|" * (len(CHANNELS) + 3))
    for (label, s), r in zip(runs, res):
        sc = r.scalars
        cells = [f"{sc[f'rms_{c}']:.3g} / {sc[f'ptp_{c}']:.3g}" for c in CHANNELS]
        lx, ly = lines(r.frequencies, r.spectra["theta_x_ddot"]), lines(r.frequencies, r.spectra["theta_y_ddot"])
        print(f"| {label} | {s} | " + " | ".join(cells) + f" | {sc['line1x_amp_theta_x_ddot']:.3g} | {lx} | {ly} |")


if __name__ == "__main__":
    main(*sys.argv[1:])
