"""Plots of single simulations: time signals (paper Fig. 2) and spectra with BPFO marked (Fig. 3)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PLOT_CHANNELS = (("theta_x_ddot", r"$\ddot\theta_x$"), ("theta_y_ddot", r"$\ddot\theta_y$"))


def plot_time_signals(results: dict, path: Path, span: float = 0.05) -> Path:
    """theta_x'' and theta_y'' of each result (by friction model) over the last ``span`` seconds [s]."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    for (ch, label), ax in zip(PLOT_CHANNELS, axes):
        for model, res in results.items():
            t = res.signals["time"]
            keep = t >= t[-1] - span
            ax.plot(t[keep], res.signals[ch][keep], lw=0.9, label=model)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{label} [rad/s²]")
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
        ax.grid(alpha=0.3)
    axes[0].legend(title="friction model")
    fig.suptitle(_title(results))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_spectra(results: dict, path: Path, f_max: float | None = None) -> Path:
    """Amplitude spectra of theta_x'' and theta_y'' (log scale) with BPFO and its harmonics marked."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    any_res = next(iter(results.values()))
    bpfo = any_res.scalars["f_bpfo"]
    for (ch, label), ax in zip(PLOT_CHANNELS, axes):
        for model, res in results.items():
            ax.semilogy(res.frequencies[1:], np.maximum(res.spectra[ch][1:], 1e-300), lw=0.9, label=model)
        top = f_max or any_res.frequencies[-1]
        for k in range(1, int(top // bpfo) + 1):
            ax.axvline(k * bpfo, color="k", ls=":", lw=0.7, alpha=0.6)
        ax.set_xlim(0, top)
        ax.text(bpfo, 1.0, f" BPFO {bpfo:.1f} Hz", transform=ax.get_xaxis_transform(), va="top", fontsize=8)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"|{label}| [rad/s²]")
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(title="friction model")
    fig.suptitle(_title(results))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _title(results: dict) -> str:
    res = next(iter(results.values()))
    return f"shaft {res.scalars['f_shaft'] * 60:.0f} r/min, BPFO {res.scalars['f_bpfo']:.2f} Hz"
