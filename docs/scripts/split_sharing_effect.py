"""How each friction model's effect on the vibration changes between 'load' and 'split' sharing
(physics-spec-realism section 5), on the paper's case (3000 r/min, F = 50, 50, 50 N) and on the same case
without the 50 N axial load (F_z = 0: the 20 N preload only, where the ideal model vibrates at the
paper's magnitude). Prints the markdown table kept in docs/solver.md ('Realism options').

    PYTHONPATH=. python docs/scripts/split_sharing_effect.py
"""

from __future__ import annotations

from solver import FrictionSpec, OperatingPoint, available_models, fast_settings, liu2021, simulate_batch

CASES = {
    "F = (50, 50, 50) N": OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=50),
    "F = (50, 50, 0) N": OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=0),
}
CHANNELS = ("theta_x_ddot", "theta_y_ddot", "rotor_x_ddot")


def main() -> None:
    system = liu2021()
    runs = [(label, m, s) for label in CASES for m in available_models() for s in ("load", "split")]
    res = simulate_batch([(system, CASES[label], FrictionSpec(m, sharing=s)) for label, m, s in runs], fast_settings())
    table = {(label, m, s): r.scalars for (label, m, s), r in zip(runs, res)}
    print(
        "| case | model | "
        + " | ".join(f"RMS {c} load / split" for c in CHANNELS)
        + " | change vs 'none', load / split (theta_x) |"
    )
    print("|---|---|" + "---|" * (len(CHANNELS) + 1))
    for label in CASES:
        base = table[(label, "none", "load")]["rms_theta_x_ddot"]
        for m in available_models():
            cells = [
                f"{table[(label, m, 'load')][f'rms_{c}']:.3g} / {table[(label, m, 'split')][f'rms_{c}']:.3g}"
                for c in CHANNELS
            ]
            rel = [table[(label, m, s)]["rms_theta_x_ddot"] / base - 1 for s in ("load", "split")]
            print(f"| {label} | {m} | " + " | ".join(cells) + f" | {rel[0]:+.1%} / {rel[1]:+.1%} |")


if __name__ == "__main__":
    main()
