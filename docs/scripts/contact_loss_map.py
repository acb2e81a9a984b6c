"""Figure docs/img/contact_loss_map.png: the solver's RMS of θ̈_x over F_x × F_z where balls lose contact.

Runs the 41 × 41 grid sweep ``contact_loss_map.toml`` beside this file (fast preset, friction "none",
2500 r/min, F_y = 60 N; about 90 s on 2 cores, resumable) and draws the map with the onset of
contact loss, cuts at three axial loads against F_x, and the same cuts against the right bearing's
radial-to-axial load ratio R/A (``surrogates.derived``): the bumps line up in R/A.

    .venv/bin/python docs/scripts/contact_loss_map.py [--data DIR] [--out PNG]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rbs_data  # noqa: E402
from solver.parameter_sets import liu2021  # noqa: E402
from solver.params import flatten  # noqa: E402
from surrogates.derived import BearingLoadRatio  # noqa: E402

HERE = Path(__file__).resolve().parent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default="data/contact_loss_map", help="dataset directory (created; resumes)")
    ap.add_argument("--out", default=str(HERE.parent / "img" / "contact_loss_map.png"))
    args = ap.parse_args(argv)
    rbs_data.generate(rbs_data.load_sweep(HERE / "contact_loss_map.toml"), args.data, workers=2)
    df = rbs_data.read_dataset(args.data, spectra=False).frame
    rms = df.pivot_table(index="operating.force_z", columns="operating.force_x", values="rms_theta_x_ddot")
    unl = df.pivot_table(index="operating.force_z", columns="operating.force_x", values="unloaded_fraction_right")
    fixed = {k: float(v) for k, v in flatten(liu2021()).items() if isinstance(v, (int, float))}

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    im = ax[0].pcolormesh(rms.columns, rms.index, np.log10(rms.to_numpy()), shading="nearest")
    fig.colorbar(im, ax=ax[0], label="log10 RMS θ̈_x [rad/s²]")
    ax[0].contour(unl.columns, unl.index, unl.to_numpy(), levels=[1e-6], colors="w", linewidths=1)
    ax[0].set(xlabel="F_x [N]", ylabel="F_z [N]", title="2500 r/min, F_y = 60 N; white: contact loss begins")
    for fz in (1.0, 3.0, 5.0):
        z = rms.index[np.argmin(np.abs(rms.index - fz))]
        row = rms.loc[z]
        fx = row.index.to_numpy(dtype=float)
        params = {k: np.full(len(fx), v) for k, v in fixed.items()}
        params.update(
            {
                "operating.force_x": fx,
                "operating.force_y": np.full(len(fx), 60.0),
                "operating.force_z": np.full(len(fx), float(z)),
            }
        )
        ratio = BearingLoadRatio.compute(params)[:, 1]
        ax[1].semilogy(fx, row.to_numpy(), ".-", label=f"F_z = {z:g} N")
        ax[2].semilogy(ratio, row.to_numpy(), ".-", label=f"F_z = {z:g} N")
    ax[1].set(xlabel="F_x [N]", ylabel="RMS θ̈_x [rad/s²]", title="cuts at constant F_z")
    ax[2].set(xlabel="right bearing R / A [-]", ylabel="RMS θ̈_x [rad/s²]", title="the same cuts against R / A")
    for a in ax[1:]:
        a.legend()
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=90)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
