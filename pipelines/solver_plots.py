"""Plots of single simulations: time signals (paper Fig. 2) and spectra with the bearing's characteristic
lines marked (Fig. 3; the waviness and unbalance lines of physics-spec-realism section 2.3 and 1)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from solver.lines import CHARACTERISTIC_COLUMNS, characteristic_lines  # noqa: E402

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


# line families of :func:`solver.lines.characteristic_lines` by name prefix: (label, colour, line style)
LINE_STYLES = (
    ("bpfi", "k·BPFI ± 1× (inner race)", "tab:blue", "-."),
    ("bpfo", "k·BPFO (outer race)", "k", ":"),
    ("ball", "2k·f_b ± f_c (ball)", "tab:purple", ":"),
    ("cage", "cage and harmonics", "tab:green", "-."),
    ("", "1×, 2× shaft", "tab:red", "--"),
)


def spectral_lines(scalars: dict, f_top: float) -> dict[str, list[float]]:
    """The characteristic lines [Hz] up to ``f_top`` [Hz] (:func:`solver.lines.characteristic_lines`, from a
    result's ``f_shaft``, ``f_cage``, ``f_bpfo``, ``f_bpfi``, ``f_ball_spin`` scalars), grouped by the
    families of :data:`LINE_STYLES` (keyed by their name prefix; "" the shaft lines)."""
    lines = characteristic_lines({c: scalars[c] for c in CHARACTERISTIC_COLUMNS}, f_top)
    groups: dict[str, list[float]] = {prefix: [] for prefix, *_ in LINE_STYLES}
    for name, f in lines:
        prefix = next(p for p, *_ in LINE_STYLES if name.startswith(p))
        groups[prefix].append(f)
    return groups


def plot_spectra(results: dict, path: Path, f_max: float | None = None) -> Path:
    """Amplitude spectra of theta_x'' and theta_y'' (log scale) with the characteristic lines of
    :func:`spectral_lines` marked: 1×, cage, BPFO harmonics, BPFI ± 1× sidebands and the ball lines."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), constrained_layout=True)
    any_res = next(iter(results.values()))
    top = f_max or any_res.frequencies[-1]
    lines = spectral_lines(any_res.scalars, top)
    for (ch, label), ax in zip(PLOT_CHANNELS, axes):
        for model, res in results.items():
            ax.semilogy(res.frequencies[1:], np.maximum(res.spectra[ch][1:], 1e-300), lw=0.9, label=model)
        for prefix, name, colour, style in LINE_STYLES:
            for i, f in enumerate(lines[prefix]):
                ax.axvline(f, color=colour, ls=style, lw=0.7, alpha=0.6, label=name if i == 0 else None)
        ax.set_xlim(0, top)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"|{label}| [rad/s²]")
        ax.grid(alpha=0.3, which="both")
    handles, labels = axes[0].get_legend_handles_labels()
    n_models = len(results)
    axes[0].legend(handles[:n_models], labels[:n_models], title="friction model", fontsize=8)
    axes[1].legend(handles[n_models:], labels[n_models:], title="lines", fontsize=7, loc="upper right")
    fig.suptitle(_title(results))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _title(results: dict) -> str:
    res = next(iter(results.values()))
    sc = res.scalars
    return (
        f"shaft {sc['f_shaft'] * 60:.0f} r/min: 1× {sc['f_shaft']:.2f} Hz, cage {sc['f_cage']:.2f} Hz, "
        f"BPFO {sc['f_bpfo']:.2f} Hz, BPFI {sc['f_bpfi']:.2f} Hz, ball spin {sc['f_ball_spin']:.2f} Hz"
    )
