"""The surrogate evaluation report: markdown with PNG figures beside it, and every figure as JSON.

``write_report(result, out_dir)`` writes ``report.md``, ``metrics.json`` (the evaluation summary),
``cases.csv`` (one row per fresh case) and the plots: predicted against true (log-log), relative error
against each input (speed, loads), and true/predicted spectra of a few chosen cases.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from surrogates.evaluation import HEADLINE, EvaluationResult, EvaluationSummary
from surrogates.io import json_safe

PLOT_TARGETS = HEADLINE
FRICTION_COLUMN = "friction_model"


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _colors(models):
    palette = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    return {m: palette[i % len(palette)] for i, m in enumerate(sorted(set(models)))}


def plot_scatter(result: EvaluationResult, path: Path) -> Path:
    """Predicted against true for the headline targets, log-log, one colour per friction model."""
    plt = _plt()
    cases = result.cases
    targets = [t for t in PLOT_TARGETS if f"true_{t}" in cases]
    fig, axes = plt.subplots(1, len(targets), figsize=(4.2 * len(targets), 4.2), squeeze=False)
    colors = _colors(cases[FRICTION_COLUMN])
    for ax, t in zip(axes[0], targets):
        y, p = cases[f"true_{t}"].to_numpy(), cases[f"pred_{t}"].to_numpy()
        if f"low_{t}" in cases:
            lo, hi = cases[f"low_{t}"].to_numpy(), cases[f"high_{t}"].to_numpy()
            ax.errorbar(y, p, yerr=[p - lo, hi - p], fmt="none", ecolor="0.8", elinewidth=0.6, zorder=1)
        for m, c in colors.items():
            sel = (cases[FRICTION_COLUMN] == m).to_numpy()
            ax.scatter(y[sel], p[sel], s=6, color=c, label=m, zorder=2)
        lims = [min(y.min(), p.min()), max(y.max(), p.max())]
        ax.plot(lims, lims, "k-", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"true {t}")
        ax.set_ylabel(f"predicted {t}")
        ax.set_title(t, fontsize=9)
    axes[0][0].legend(fontsize=7, markerscale=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_error_vs_inputs(result: EvaluationResult, path: Path, inputs: list[str]) -> Path:
    """Relative error of the headline targets against each input (log y), contact-loss cases marked."""
    plt = _plt()
    cases = result.cases
    targets = [t for t in PLOT_TARGETS if f"relerr_{t}" in cases]
    fig, axes = plt.subplots(len(targets), len(inputs), figsize=(3.6 * len(inputs), 2.6 * len(targets)), squeeze=False)
    loss = cases["regime_contact_loss"].to_numpy() if "regime_contact_loss" in cases else np.zeros(len(cases), bool)
    for i, t in enumerate(targets):
        err = np.maximum(cases[f"relerr_{t}"].to_numpy(), 1e-6)
        for j, c in enumerate(inputs):
            ax = axes[i][j]
            x = cases[c].to_numpy(dtype=float)
            ax.scatter(x[~loss], err[~loss], s=5, color="tab:blue", label="contact kept")
            ax.scatter(x[loss], err[loss], s=7, color="tab:red", label="contact loss")
            edges, p95 = binned_p95(x, err)
            if len(p95):
                ax.step(edges, np.append(p95, p95[-1]), where="post", color="k", lw=0.9, label="p95 per bin")
            ax.set_yscale("log")
            ax.axhline(0.02 if t.startswith("rms") else 0.03, color="k", lw=0.6, ls="--")
            if i == len(targets) - 1:
                ax.set_xlabel(c)
            if j == 0:
                ax.set_ylabel(f"rel. error\n{t}", fontsize=8)
    axes[0][0].legend(fontsize=7, markerscale=2)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def binned_p95(x: np.ndarray, err: np.ndarray, n_bins: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """(bin edges (b + 1,), p95 of ``err`` per bin (b,)) over equal-width bins of ``x`` with at least
    3 cases each (fewer bins for few cases): where along an input the error grows, e.g. at its edges."""
    x, err = np.asarray(x, dtype=float), np.asarray(err, dtype=float)
    n_bins = int(min(n_bins, len(x) // 3))
    if n_bins < 1 or not np.isfinite(x).all() or x.min() == x.max():
        return np.empty(0), np.empty(0)
    edges = np.linspace(x.min(), x.max(), n_bins + 1)
    idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, n_bins - 1)
    p95 = np.array([np.percentile(err[idx == b], 95) if (idx == b).any() else np.nan for b in range(n_bins)])
    return edges, p95


def plot_calibration(result: EvaluationResult, path: Path) -> "Path | None":
    """Nominal against observed coverage of the central intervals, one panel per headline target:
    all fresh cases, and inside each irregular-physics regime that has cases. None for a model without
    intervals."""
    s = result.summary
    targets = [t for t in PLOT_TARGETS if t in s.scalars and "calibration" in s.scalars[t]]
    if not targets:
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, len(targets), figsize=(3.3 * len(targets), 3.4), squeeze=False)
    for ax, t in zip(axes[0], targets):
        c = s.scalars[t]["calibration"]
        ax.plot([0, 1], [0, 1], color="0.6", lw=0.8, ls=":")
        ax.plot(c["levels"], c["observed"], "o-", color="k", label=f"all ({s.fresh.n_cases})")
        for i, (name, r) in enumerate(s.regimes.items()):
            cal = r.get("calibration", {}).get(t)
            if cal and r["n"]:
                ax.plot(cal["levels"], cal["inside"], "s--", ms=4, color=f"C{i}", label=f"{name} ({r['n']})")
        ax.set_xlim(0.4, 1.0)
        ax.set_ylim(0.0, 1.02)
        ax.set_xlabel("nominal coverage")
        ax.set_title(t, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("observed coverage")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def choose_spectrum_cases(result: EvaluationResult, channel: str, k: int = 4) -> list[tuple[int, str]]:
    """(row, why) for a few telling cases: median and worst log-spectral distance, a contact-loss case,
    a harmonic-peak case, a missed dominant peak."""
    cases = result.cases
    lsd = cases[f"lsd_db_{channel}"].to_numpy()
    order = np.argsort(lsd)
    picks = [(int(order[len(order) // 2]), "median LSD"), (int(order[-1]), "worst LSD")]
    for flag, why in (("regime_contact_loss", "contact loss"), ("regime_harmonic_peak", "harmonic peak")):
        if flag in cases and cases[flag].any():
            rows = np.flatnonzero(cases[flag].to_numpy())
            picks.append((int(rows[np.argsort(lsd[rows])[len(rows) // 2]]), why))
    miss = np.flatnonzero(~cases[f"peak_same_bin_{channel}"].to_numpy())
    if len(miss):
        picks.append((int(miss[0]), "missed peak"))
    seen, out = set(), []
    for r, why in picks:
        if r not in seen:
            seen.add(r)
            out.append((r, why))
    return out[: max(k, 2)]


def plot_spectra(result: EvaluationResult, path: Path, channel: str, inputs: list[str]) -> Path:
    """True and predicted spectra of a few cases (log amplitude)."""
    plt = _plt()
    picks = choose_spectrum_cases(result, channel, 5)
    f = np.asarray(result.spectra["frequencies"])
    true, pred = result.spectra[channel]["true"], result.spectra[channel]["pred"]
    fig, axes = plt.subplots(len(picks), 1, figsize=(8, 2.3 * len(picks)), squeeze=False)
    for ax, (r, why) in zip(axes[:, 0], picks):
        ax.semilogy(f[1:], np.maximum(true[r, 1:], 1e-30), color="k", lw=1.0, label="physics")
        ax.semilogy(f[1:], np.maximum(pred[r, 1:], 1e-30), color="tab:orange", lw=0.9, ls="--", label="surrogate")
        top = max(true[r, 1:].max(), pred[r, 1:].max())
        ax.set_ylim(top * 1e-6, top * 3)
        row = result.cases.iloc[r]
        desc = ", ".join(f"{c.split('.')[-1]}={row[c]:.4g}" for c in inputs) + f", {row[FRICTION_COLUMN]}"
        ax.set_title(f"{why}: {desc}; LSD {row[f'lsd_db_{channel}']:.1f} dB", fontsize=8)
        ax.set_ylabel(channel, fontsize=8)
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("frequency [Hz]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


# -- markdown --------------------------------------------------------------------------------------


def _pct(v: Any) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{100 * v:.2f} %"


def _num(v: Any, fmt: str = ".4f") -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, fmt)


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


def render_markdown(result: EvaluationResult, figures: dict[str, str]) -> str:
    s = result.summary
    lines = [f"# Surrogate evaluation: {s.model.name} ({s.model.architecture})", ""]
    fr = s.fresh
    lines += [
        f"Trained on {s.model.n_train_cases} cases; evaluated on {fr.n_cases} fresh physics runs "
        f"(design {None if fr.design is None else dict(fr.design)}, per friction model "
        f"{dict(fr.per_friction_model)}). "
        f"Relative errors are |predicted - true| / true. R² (log10) is computed on log10 values.",
        "",
    ]
    lines += ["## Targets", ""]
    rows = []
    for t in s.targets:
        thr = t.threshold
        thr_s = (
            f"[{_pct(thr[0])}, {_pct(thr[1])}]"
            if isinstance(thr, tuple)
            else (_pct(thr) if "error" in t.target or "coverage" in t.target or "bin" in t.target else _num(thr))
        )
        rows.append([t.target, _pct(t.value), f"{t.rule} {thr_s}", "pass" if t.passed else "**FAIL**"])
    lines += _table(["target", "measured", "required", ""], rows) + [""]

    lines += ["## Scalars (all friction models)", ""]
    rows = []
    for t, b in s.scalars.items():
        a = b["all"]
        rows.append(
            [
                t,
                _num(a.get("r2_log10")),
                _num(a.get("r2")),
                _pct(a["median_rel_error"]),
                _pct(a["p95_rel_error"]),
                _pct(a["max_rel_error"]),
                _pct(a.get("coverage")),
            ]
        )
    lines += _table(
        ["output", "R² (log10)", "R²", "median rel. err", "p95 rel. err", "max rel. err", f"{s.level:.0%} coverage"],
        rows,
    ) + [""]

    lines += ["## Per friction model (θ̈ RMS and PTP)", ""]
    rows = []
    for t in HEADLINE:
        if t not in s.scalars:
            continue
        for m, b in s.scalars[t]["by_friction_model"].items():
            rows.append(
                [
                    t,
                    m,
                    str(b["n"]),
                    _num(b.get("r2_log10")),
                    _pct(b["median_rel_error"]),
                    _pct(b["p95_rel_error"]),
                    _pct(b.get("coverage")),
                ]
            )
    lines += _table(["output", "friction", "n", "R² (log10)", "median", "p95", "coverage"], rows) + [""]

    if s.spectra:
        lines += [
            "## Spectra",
            "",
            f"Dominant peak = largest bin above DC. Log-spectral distance (LSD) = RMS over bins of the dB "
            f"difference, floored at {s.floor_db:g} dB below the true peak. 'Representation' is the "
            "ball-pass-line encoding of the true spectrum decoded again: the best any model of this form "
            "can do.",
            "",
        ]
        rows = []
        for ch, b in s.spectra.items():
            a = b["all"]
            rows.append(
                [
                    ch,
                    "all",
                    _pct(a["peak_same_bin_rate"]),
                    _num(a["peak_freq_error_hz"]["median"], ".2f"),
                    _num(a["peak_freq_error_hz"]["p95"], ".2f"),
                    _pct(a["peak_amp_rel_error"]["median"]),
                    _pct(a["peak_amp_rel_error"]["p95"]),
                    _num(a["lsd_db"]["median"], ".2f"),
                    _num(a["lsd_db"]["p95"], ".2f"),
                ]
            )
            for m, bm in b["by_friction_model"].items():
                rows.append(
                    [
                        ch,
                        m,
                        _pct(bm["peak_same_bin_rate"]),
                        _num(bm["peak_freq_error_hz"]["median"], ".2f"),
                        _num(bm["peak_freq_error_hz"]["p95"], ".2f"),
                        _pct(bm["peak_amp_rel_error"]["median"]),
                        _pct(bm["peak_amp_rel_error"]["p95"]),
                        _num(bm["lsd_db"]["median"], ".2f"),
                        _num(bm["lsd_db"]["p95"], ".2f"),
                    ]
                )
            r = b["representation"]
            rows.append(
                [
                    ch,
                    "representation",
                    _pct(r["peak_same_bin_rate"]),
                    "",
                    "",
                    "",
                    "",
                    _num(r["lsd_db"]["median"], ".2f"),
                    _num(r["lsd_db"]["p95"], ".2f"),
                ]
            )
        lines += _table(
            [
                "channel",
                "friction",
                "peak in right bin",
                "peak Δf median [Hz]",
                "peak Δf p95 [Hz]",
                "peak amp. err median",
                "p95",
                "LSD median [dB]",
                "LSD p95 [dB]",
            ],
            rows,
        ) + [""]

    lines += ["## Irregular physics", "", _regime_text(s), ""]
    rows = []
    for name, r in s.regimes.items():
        for t in ("rms_theta_x_ddot", "ptp_theta_x_ddot"):
            if t in r["inside"]:
                ins, out = r["inside"][t], r["outside"][t]
                rows.append(
                    [
                        name,
                        f"{r['n']} ({_pct(r['share'])})",
                        t,
                        _pct(ins.get("median_rel_error")),
                        _pct(ins.get("p95_rel_error")),
                        _pct(out.get("median_rel_error")),
                        _pct(out.get("p95_rel_error")),
                        _pct(ins.get("coverage")),
                        _pct(r["inside"].get("peak_same_bin_rate")),
                        _pct(r["outside"].get("peak_same_bin_rate")),
                    ]
                )
    lines += _table(
        [
            "regime",
            "cases",
            "output",
            "median inside",
            "p95 inside",
            "median outside",
            "p95 outside",
            "coverage inside",
            "peak bin inside",
            "peak bin outside",
        ],
        rows,
    ) + [""]
    calib_rows = []
    t = "rms_theta_x_ddot"
    if t in s.scalars and "calibration" in s.scalars[t]:
        c = s.scalars[t]["calibration"]
        calib_rows.append(["all", str(s.fresh.n_cases)] + [_pct(v) for v in c["observed"]])
        for name, r in s.regimes.items():
            cal = r.get("calibration", {}).get(t)
            if cal and r["n"]:
                calib_rows.append([name, str(r["n"])] + [_pct(v) for v in cal["inside"]])
        lines += [f"Calibration of {t} (observed coverage of the central interval at each nominal level):", ""]
        lines += _table(["cases", "n"] + [f"{q:.0%}" for q in c["levels"]], calib_rows) + [""]

    if s.baselines:
        lines += ["## Against the baselines", ""]
        rows = []
        for t in HEADLINE:
            if t not in s.scalars:
                continue
            a = s.scalars[t]["all"]
            rows.append(
                [t, s.model.name, _num(a.get("r2_log10")), _pct(a["median_rel_error"]), _pct(a["p95_rel_error"])]
            )
            for bname, b in s.baselines.items():
                if t in b["scalars"]:
                    bb = b["scalars"][t]
                    rows.append(
                        [t, bname, _num(bb.get("r2_log10")), _pct(bb["median_rel_error"]), _pct(bb["p95_rel_error"])]
                    )
        lines += _table(["output", "model", "R² (log10)", "median", "p95"], rows) + [""]

    lines += ["## Figures", ""]
    for title, fname in figures.items():
        lines += [f"### {title}", "", f"![{title}]({fname})", ""]
    lines += ["Every number above is in `metrics.json`; per-case values in `cases.csv`.", ""]
    return "\n".join(lines)


def _regime_text(s: EvaluationSummary) -> str:
    parts = []
    reg = s.regimes
    t = "rms_theta_x_ddot"
    if "contact_loss" in reg and reg["contact_loss"]["n"] and t in reg["contact_loss"]["inside"]:
        r = reg["contact_loss"]
        where = ", ".join(f"{c} {lo:.4g}..{hi:.4g}" for c, (lo, hi) in r.get("input_ranges", {}).items())
        parts.append(
            f"Balls lose contact in {r['n']} of the fresh cases ({_pct(r['share'])}; inputs there: {where}). "
            f"The bearing force then switches on and off as the balls pass: the response is strongly "
            f"nonlinear and varies non-monotonically with the loads. "
            f"The surrogate's median RMS error is {_pct(r['inside'][t]['median_rel_error'])} there against "
            f"{_pct(r['outside'][t]['median_rel_error'])} elsewhere (p95 {_pct(r['inside'][t]['p95_rel_error'])} "
            f"against {_pct(r['outside'][t]['p95_rel_error'])})."
        )
        if "coverage" in r["inside"][t]:
            parts.append(f"Its {s.level:.0%} interval covers {_pct(r['inside'][t]['coverage'])} of those cases.")
    if "harmonic_peak" in reg and reg["harmonic_peak"]["n"]:
        r = reg["harmonic_peak"]
        parts.append(
            f"In {r['n']} cases ({_pct(r['share'])}) the dominant peak is a ball-pass harmonic k >= 2 "
            f"(a harmonic meets the tilting mode); the dominant peak is placed right in "
            f"{_pct(r['inside'].get('peak_same_bin_rate'))} of them."
        )
    if "peak_competition" in reg and reg["peak_competition"]["n"]:
        r = reg["peak_competition"]
        parts.append(
            f"In {r['n']} cases ({_pct(r['share'])}) the two strongest lines are within 3 dB, so the "
            f"dominant bin flips with a few dB of error; the model picks the right one in "
            f"{_pct(r['inside'].get('peak_same_bin_rate'))} of them and in "
            f"{_pct(r['outside'].get('peak_same_bin_rate'))} of the others."
        )
    if "non_periodic" in reg:
        r = reg["non_periodic"]
        parts.append(
            f"{r['n']} cases ({_pct(r['share'])}) carry more than 0.1 % of their θ̈_x spectral energy "
            "off the ball-pass harmonics (sub-harmonic or chaotic response)."
        )
    return " ".join(parts) if parts else "No irregular regime was detected in the fresh cases."


def write_report(result: EvaluationResult, out_dir: str | Path) -> Path:
    """Write report.md, metrics.json, cases.csv and the PNGs into ``out_dir``; returns report.md's path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    inputs = list(result.summary.fresh.input_ranges)
    figures = {
        "Predicted against true": plot_scatter(result, out / "scatter.png").name,
        "Relative error against the inputs": plot_error_vs_inputs(result, out / "error_vs_inputs.png", inputs).name,
    }
    calibration = plot_calibration(result, out / "calibration.png")
    if calibration is not None:
        figures["Calibration: nominal against observed coverage, per regime"] = calibration.name
    for ch in result.summary.spectra:
        figures[f"Spectra of {ch}"] = plot_spectra(result, out / f"spectra_{ch}.png", ch, inputs).name
    (out / "metrics.json").write_text(json.dumps(json_safe(result.summary.to_dict()), indent=1))
    result.cases.to_csv(out / "cases.csv", index=False)
    path = out / "report.md"
    path.write_text(render_markdown(result, figures))
    return path
