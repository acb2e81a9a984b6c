"""The Campbell diagram of liu2021 (docs/img/campbell_liu2021.png) and the table of the tilting mode against
the housing stiffness in docs/solver.md. Run: ``python docs/scripts/campbell_liu2021.py`` (~10 s)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import solver
from pipelines.campbell_plot import plot_campbell
from solver.geometry import ball_angles, bearing_constants
from solver.layout import P_AL
from solver.modes import campbell, modes
from solver.static import _contacts

OUT = Path(__file__).resolve().parents[1] / "img" / "campbell_liu2021.png"
PAPER = solver.OperatingPoint(speed_rpm=3000.0, force_x=50.0, force_y=50.0, force_z=50.0)
HOUSING = (1e7, 2.9911e7, 1e8, 1e9)


def bearing_radial_stiffness(system) -> float:
    """Left bearing's k_xx = -dF_x/du_x [N/m] at the static state of the modal analysis (the spec's u)."""
    from solver.batch import prepare
    from solver.static import solve_system

    case = prepare(system, PAPER, "none", solver.SimulationSettings())
    q = solve_system(case.p, case.bc).q
    a = case.p[P_AL]
    bc = bearing_constants(system.bearing, system.material)
    u = np.array([q[0] + a * q[4] - q[5], q[1] - a * q[3] - q[6], q[2] - q[7], q[3], q[4]])
    th = ball_angles(8)
    c, s = np.cos(th), np.sin(th)
    r = math.hypot(u[0], u[1])
    d = np.array([u[0], u[1], 0, 0, 0]) / r  # along the load
    h = 1e-5 * r
    f = [np.dot(_contacts(u + sgn * h * d, bc, c, s)[3][:2], d[:2]) for sgn in (1, -1)]
    return -(f[0] - f[1]) / (2 * h)


def main():
    base = solver.liu2021()
    speeds = np.linspace(0.0, 6000.0, 61)
    c = campbell(base, speeds, PAPER)
    plot_campbell(c, OUT, title="Campbell diagram, liu2021, F = (50, 50, 50) N (rbs modes --speeds 0:6000:61)")
    print(f"wrote {OUT}")
    print(
        "| k_h [N/m] | bearing k_r at the static state [N/m] | tilting modes at 3000 r/min [Hz] (backward / "
        "forward) | damping ratio | BPFO at 3000 r/min [Hz] | crossing with BPFO [r/min] | "
        "sqrt(k_eq (l1^2 + l2^2) / I_t) [Hz] |"
    )
    print("|---|---|---|---|---|---|---|")
    r = base.rotor
    for k_h in HOUSING:
        system = solver.replace_path(base, {"housing.stiffness": k_h})
        m = modes(system, PAPER)
        b, f = m.find("rotor tilt", "backward")[0], m.find("rotor tilt", "forward")[0]
        k_r = bearing_radial_stiffness(system)
        grid = np.linspace(1000.0, 12000.0, 45)
        cc = campbell(system, grid, PAPER)
        cross = [x["speed_rpm"] for x in cc.crossings if x["excitation"] == "BPFO" and "tilt" in x["mode"]]
        k_eq = 1.0 / (1.0 / k_r + 1.0 / k_h)
        est = math.sqrt(k_eq * (r.left_bearing_distance**2 + r.right_bearing_distance**2) / r.inertia_transverse) / (
            2 * math.pi
        )
        print(
            f"| {k_h:.4g} | {k_r:.3g} | {m.frequencies[b]:.1f} / {m.frequencies[f]:.1f} | "
            f"{m.damping_ratios[b]:.3f} | {m.excitations['f_bpfo']:.1f} | "
            f"{' / '.join(f'{x:.0f}' for x in sorted(cross))} | {est:.0f} |"
        )


if __name__ == "__main__":
    main()
