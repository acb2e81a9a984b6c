"""Figures of a dataset in the style of the paper's Figures 4 and 5: RMS and peak-to-peak of
theta_x'' and theta_y'' [rad/s^2] against speed or load, one line per friction model (PNG, Agg)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

PANELS = (
    ("rms_theta_x_ddot", "RMS of θ̈x"),
    ("rms_theta_y_ddot", "RMS of θ̈y"),
    ("ptp_theta_x_ddot", "PTP of θ̈x"),
    ("ptp_theta_y_ddot", "PTP of θ̈y"),
)
AXIS_LABELS = {
    "operating.speed_rpm": "speed n [r/min]",
    "operating.force_x": "load F_x [N]",
    "operating.force_y": "load F_y [N]",
    "operating.force_z": "axial load F_z [N]",
}
YSCALES = ("auto", "linear", "log")


def plot_axes(dataset) -> list[str]:
    """The varied numeric inputs of a dataset (candidate x axes), operating point first."""
    return [c for c in dataset.varied_columns if c != "friction_model"]


def plot_response(dataset, x: str, out_path: "str | Path", yscale: str = "auto") -> Path:
    """One 2x2 figure of the four responses against input ``x``; returns the PNG path.

    Lines join the points of each friction model sorted by ``x`` when ``x`` is the only varied
    input; when other inputs vary too the points are scattered (a line would zigzag).
    ``yscale``: "linear", "log", or "auto" (log when a panel's positive values span > 2 decades).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if yscale not in YSCALES:
        raise ValueError(f"yscale = {yscale!r} is not allowed; expected one of {', '.join(YSCALES)}")
    frame = dataset.frame
    if x not in frame.columns:
        raise KeyError(f"x = {x!r} is not a column of the dataset; varied inputs: {', '.join(plot_axes(dataset))}")
    if frame.empty:
        raise ValueError(f"dataset {dataset.path} has no successful cases to plot")
    others = [c for c in plot_axes(dataset) if c != x and frame[c].nunique() > 1]
    units = dataset.units
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5), constrained_layout=True)
    for ax, (col, title) in zip(axes.flat, PANELS):
        for model, g in frame.groupby("friction_model", sort=True):
            g = g.sort_values(x)
            style = dict(marker="o", markersize=3)
            if others:
                ax.plot(g[x], g[col], linestyle="none", label=model, **style)
            else:
                ax.plot(g[x], g[col], label=model, **style)
        vals = frame[col].to_numpy(dtype=float)
        pos = vals[vals > 0]
        log = yscale == "log" or (yscale == "auto" and pos.size and pos.max() / pos.min() > 100)
        if log and pos.size:
            ax.set_yscale("log")
        ax.set_title(title)
        ax.set_xlabel(AXIS_LABELS.get(x, f"{x} [{units.get(x, '-')}]"))
        ax.set_ylabel(f"{col} [{units.get(col, '-')}]")
        ax.grid(True, alpha=0.3)
        ax.legend(title="friction model", fontsize=8)
    sweep_name = dataset.metadata.sweep.name
    note = f" (other inputs vary: {', '.join(others)})" if others else ""
    fig.suptitle(f"{sweep_name}: response against {x}{note}", fontsize=10)
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def plot_dataset(dataset, out_dir: "str | Path", x: Iterable[str] | None = None, yscale: str = "auto") -> list[Path]:
    """One figure per x axis (default: every varied input) as ``<out_dir>/response_vs_<x>.png``."""
    axes = list(x) if x else plot_axes(dataset)
    if not axes:
        raise ValueError(f"dataset {dataset.path} varies no numeric input; pass x explicitly")
    out_dir = Path(out_dir)
    return [plot_response(dataset, a, out_dir / f"response_vs_{a.replace('.', '_')}.png", yscale) for a in axes]


__all__ = ["plot_dataset", "plot_response", "plot_axes"]
