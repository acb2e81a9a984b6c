"""The Campbell diagram as a PNG: natural frequencies against speed with the 1x, BPFO and BPFI lines and
their crossings marked (from :class:`solver.modes.Campbell`)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

EXCITATION_STYLE = {"1x": ("k", ":"), "BPFO": ("tab:red", "--"), "BPFI": ("tab:purple", "--")}
WHIRL_STYLE = {"forward": "-", "backward": "-.", "": "-"}


def plot_campbell(campbell, path: Path, title: str = "", f_max: float | None = None) -> Path:
    """Write the Campbell diagram of ``campbell`` to ``path`` (PNG) and return it.

    ``f_max`` [Hz]: top of the frequency axis (default: 1.15 x the largest of BPFI at the top speed and
    the lowest mode's frequency); modes above it are listed in the legend with their frequency range.
    """
    speeds = campbell.speeds
    exc = campbell.excitations
    lines = campbell.lines
    if f_max is None:
        lowest = min(np.nanmax(v) for v in lines.values()) if lines else 0.0
        f_max = 1.15 * max(float(np.nanmax(exc["BPFI"])), lowest, 1.0)
    fig, ax = plt.subplots(figsize=(9, 6), constrained_layout=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    shown = 0
    for name, f in lines.items():
        if np.nanmin(f) > f_max:
            ax.plot([], [], " ", label=f"{name}: {np.nanmin(f):.0f}-{np.nanmax(f):.0f} Hz (above)")
            continue
        whirl = "forward" if "(forward)" in name else "backward" if "(backward)" in name else ""
        over = " (overdamped)" if np.nanmin(campbell.damping[name]) >= 1.0 else ""
        ax.plot(
            speeds,
            f,
            WHIRL_STYLE[whirl],
            marker=".",
            ms=4,
            lw=1.5,
            color=colours[shown % len(colours)],
            label=name + over,
        )
        shown += 1
    for key, f in exc.items():
        colour, style = EXCITATION_STYLE.get(key, ("grey", ":"))
        ax.plot(speeds, f, style, color=colour, lw=1.2, label=key)
    # crossings: a circle each; one label per cluster (a split pair crosses a line at nearly one speed)
    marked: list = []
    for x in sorted(campbell.crossings, key=lambda c: (c["excitation"], c["speed_rpm"])):
        if x["frequency_hz"] > f_max:
            continue
        colour = EXCITATION_STYLE.get(x["excitation"], ("grey", ":"))[0]
        ax.plot(x["speed_rpm"], x["frequency_hz"], "o", mfc="none", mec=colour, ms=9, mew=1.5)
        near = [m for m in marked if m[0] == x["excitation"] and abs(m[1] - x["speed_rpm"]) <= 0.02 * m[1]]
        if near:
            near[0][2].append(x["speed_rpm"])
        else:
            marked.append((x["excitation"], x["speed_rpm"], [x["speed_rpm"]], x["frequency_hz"], colour))
    for _, _, group, freq, colour in marked:
        text = f"{min(group):.0f}" + (f"-{max(group):.0f}" if max(group) - min(group) >= 1 else "") + " r/min"
        ax.annotate(text, (group[0], freq), textcoords="offset points", xytext=(6, -12), fontsize=8, color=colour)
    ax.set_xlim(speeds.min(), speeds.max())
    ax.set_ylim(0.0, f_max)
    ax.set_xlabel("shaft speed [r/min]")
    ax.set_ylabel("frequency [Hz]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(title or "Campbell diagram (circles: crossings with the excitation lines)")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
