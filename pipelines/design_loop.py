"""Design loop on a surrogate: where in (speed, load) does a vibration output stay below a limit,
per friction model, with the surrogate's uncertainty, and does the solver agree at a few points?

The surrogate (one with uncertainty: ensemble or gp) predicts ln(target) with a standard deviation
on a speed × load grid inside its training ranges, the other inputs held fixed. A grid cell is
*safe* when the upper end of the central ``level`` interval lies below the limit, *unsafe* when the
lower end lies above it, and *uncertain* otherwise. A few cells per friction model, near the safe
boundary, are re-computed with the solver (as cases of the training sweep: ``rbs_data.point_cases``) to
check the map. Output: ``region.png`` (one panel per friction model), ``region.json``, ``checks.csv``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .config import DesignLoopConfig

SPEED = "operating.speed_rpm"
FRICTION = "friction_model"
LABELS = {
    SPEED: "speed n [r/min]",
    "operating.force_x": "radial load F_x [N]",
    "operating.force_y": "radial load F_y [N]",
    "operating.force_z": "axial load F_z [N]",
}


@dataclass(frozen=True)
class RegionMap:
    """Predictions on the grid: ``speeds`` (S,) [r/min], ``loads`` (L,) [load unit], per friction
    model arrays (L, S) of the median, lower and upper interval ends of ``target``."""

    target: str
    load: str
    limit: float
    level: float
    speeds: np.ndarray
    loads: np.ndarray
    fixed: dict
    median: dict
    lower: dict
    upper: dict

    @property
    def friction_models(self) -> tuple[str, ...]:
        return tuple(self.median)

    def status(self, model: str) -> np.ndarray:
        """(L, S) int: 1 safe, -1 unsafe, 0 uncertain."""
        return np.where(self.upper[model] < self.limit, 1, np.where(self.lower[model] > self.limit, -1, 0))

    def fractions(self) -> dict[str, dict[str, float]]:
        out = {}
        for m in self.friction_models:
            s = self.status(m)
            out[m] = {
                "safe": float(np.mean(s == 1)),
                "uncertain": float(np.mean(s == 0)),
                "unsafe": float(np.mean(s == -1)),
            }
        return out


def check_request(model, dl: DesignLoopConfig) -> dict[str, float]:
    """Validate ``dl`` against the model; returns the fixed values of the other inputs (given or the
    middle of the training range)."""
    spec = model.feature_spec_
    if not model.supports_std:
        raise ValueError(
            f"the {model.architecture!r} model gives no uncertainty; the design loop needs an ensemble or gp model"
        )
    if dl.target not in model.target_names_:
        raise ValueError(
            f"target = {dl.target!r} is not predicted by the model; it predicts: {', '.join(model.target_names_)}"
        )
    if SPEED not in spec.inputs:
        raise ValueError(f"the model was not trained on {SPEED}; its inputs: {', '.join(spec.inputs)}")
    if dl.load == SPEED or dl.load not in spec.inputs:
        raise ValueError(
            f"load = {dl.load!r} must be an input of the model besides speed; allowed: "
            f"{', '.join(i for i in spec.inputs if i != SPEED)}"
        )
    ranges = dict(zip(spec.inputs, zip(spec.lows, spec.highs)))
    fixed = dict(dl.fixed)
    for k, v in fixed.items():
        if k in (SPEED, dl.load) or k not in ranges:
            raise ValueError(
                f"fixed {k!r} is not an input held fixed by the map; allowed: "
                f"{', '.join(i for i in spec.inputs if i not in (SPEED, dl.load))}"
            )
        lo, hi = ranges[k]
        if not lo <= v <= hi:
            raise ValueError(f"fixed {k} = {v!r} lies outside the training range [{lo:g}, {hi:g}]")
    for k in spec.inputs:
        if k not in (SPEED, dl.load) and k not in fixed:
            lo, hi = ranges[k]
            fixed[k] = 0.5 * (lo + hi)
    if not (dl.limit > 0 and math.isfinite(dl.limit)):
        raise ValueError(f"limit = {dl.limit!r} must be a finite number > 0")
    if not 0 < dl.level < 1:
        raise ValueError(f"level = {dl.level!r} must lie in (0, 1)")
    return fixed


def operating_map(model, dl: DesignLoopConfig) -> RegionMap:
    """Predict ``dl.target`` with its interval on the speed × load grid for every friction model."""
    from scipy.special import ndtri

    fixed = check_request(model, dl)
    spec = model.feature_spec_
    ranges = dict(zip(spec.inputs, zip(spec.lows, spec.highs)))
    speeds = np.linspace(*ranges[SPEED], dl.speed_points)
    loads = np.linspace(*ranges[dl.load], dl.load_points)
    sg, lg = np.meshgrid(speeds, loads)  # (L, S)
    j = list(model.target_names_).index(dl.target)
    z = float(ndtri(0.5 + dl.level / 2))
    med, low, up = {}, {}, {}
    for m in spec.friction_models:
        frame = pd.DataFrame({SPEED: sg.ravel(), dl.load: lg.ravel(), **{k: v for k, v in fixed.items()}})
        frame[FRICTION] = m
        mean, std = model.predict_log_std(frame[list(spec.inputs) + [FRICTION]], extrapolation="error")
        mu, sd = mean[:, j].reshape(sg.shape), std[:, j].reshape(sg.shape)
        med[m], low[m], up[m] = np.exp(mu), np.exp(mu - z * sd), np.exp(mu + z * sd)
    return RegionMap(dl.target, dl.load, dl.limit, dl.level, speeds, loads, fixed, med, low, up)


def choose_checks(region: RegionMap, n_check: int, seed: int = 0) -> list[tuple[str, int, int]]:
    """(friction model, load index, speed index) of ``n_check`` cells per friction model: about half
    on each side of the safe boundary, drawn (seeded) among the quarter of cells nearest to it."""
    rng = np.random.default_rng(seed)
    out = []
    for m in region.friction_models:
        margin = np.abs(np.log(region.upper[m] / region.limit)).ravel()
        safe = (region.status(m) == 1).ravel()
        groups = [np.flatnonzero(safe), np.flatnonzero(~safe)]
        want = [n_check - n_check // 2, n_check // 2]
        if not len(groups[0]) or not len(groups[1]):
            groups, want = [np.arange(margin.size)], [n_check]
        for idx, k in zip(groups, want):
            near = idx[np.argsort(margin[idx], kind="stable")][: max(k, math.ceil(len(idx) / 4))]
            for flat in sorted(rng.choice(near, size=min(k, len(near)), replace=False)):
                li, si = np.unravel_index(flat, region.median[m].shape)
                out.append((m, int(li), int(si)))
    return out


def solver_checks(region: RegionMap, sweep, cells: list[tuple[str, int, int]]) -> pd.DataFrame:
    """Run the solver at ``cells`` as cases of the training sweep (``rbs_data.point_cases``: its
    parameter set, fixed values and settings); one row per cell: inputs, the prediction, its
    interval, the solver's value and the verdicts."""
    import rbs_data

    context = rbs_data.CaseContext(sweep)
    points = [
        (m, {SPEED: float(region.speeds[si]), region.load: float(region.loads[li]), **region.fixed})
        for m, li, si in cells
    ]
    rows = []
    for (m, li, si), (_, point), case in zip(cells, points, rbs_data.point_cases(sweep, points, context)):
        res = context.simulate(case)
        true = float(res.scalars[region.target])
        status = int(region.status(m)[li, si])
        pred_safe = {1: "safe", 0: "uncertain", -1: "unsafe"}[status]
        lo, hi, med = region.lower[m][li, si], region.upper[m][li, si], region.median[m][li, si]
        below = true < region.limit
        agrees = (status == 0) or (status == 1) == below
        rows.append(
            {
                FRICTION: m,
                **point,
                "predicted": float(med),
                "lower": float(lo),
                "upper": float(hi),
                "solver": true,
                "rel_error": abs(med - true) / true,
                "in_interval": bool(lo <= true <= hi),
                "predicted_region": pred_safe,
                "solver_below_limit": bool(below),
                "agrees": bool(agrees),
                "solver_seconds": float(res.wall_time),
            }
        )
    return pd.DataFrame(rows)


def plot_region(region: RegionMap, path: Path, checks: pd.DataFrame | None = None) -> Path:
    """One panel per friction model: log10 of the predicted median (colour), the limit contour of the
    median (solid), of the upper interval end (dashed, the safe boundary) and of the lower end
    (dotted); solver checks as circles (below the limit) or crosses (above)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    models = region.friction_models
    fig, axes = plt.subplots(
        1, len(models), figsize=(4.2 * len(models) + 1, 4.2), squeeze=False, constrained_layout=True
    )
    allv = np.log10(np.concatenate([region.median[m].ravel() for m in models]))
    levels = np.arange(np.floor(allv.min() * 4) / 4, np.ceil(allv.max() * 4) / 4 + 0.125, 0.25)
    lim = math.log10(region.limit)
    cs = None
    for ax, m in zip(axes[0], models):
        sp, ld = region.speeds, region.loads
        cs = ax.contourf(sp, ld, np.log10(region.median[m]), levels=levels, cmap="viridis")
        for arr, style in ((region.median[m], "-"), (region.upper[m], "--"), (region.lower[m], ":")):
            if arr.min() < region.limit < arr.max():
                ax.contour(sp, ld, np.log10(arr), levels=[lim], colors="w", linestyles=style, linewidths=1.4)
        safe = region.status(m) == 1
        ax.contourf(sp, ld, safe.astype(float), levels=[0.5, 1.5], colors="none", hatches=["//"])
        if checks is not None and len(checks):
            c = checks[checks[FRICTION] == m]
            for _, r in c.iterrows():
                ax.plot(
                    r[SPEED],
                    r[region.load],
                    "o" if r["solver_below_limit"] else "X",
                    ms=8,
                    mfc="none" if r["solver_below_limit"] else "r",
                    mec="r" if not r["agrees"] else "w",
                    mew=1.5,
                )
        frac = region.fractions()[m]
        ax.set_title(f"{m}: safe {frac['safe']:.0%}, uncertain {frac['uncertain']:.0%}", fontsize=9)
        ax.set_xlabel(LABELS.get(SPEED, SPEED))
        ax.set_ylabel(LABELS.get(region.load, region.load))
    cb = fig.colorbar(
        cs, ax=axes[0].tolist(), shrink=0.9, ticks=np.arange(np.ceil(levels[0]), np.floor(levels[-1]) + 0.5, 1.0)
    )
    cb.set_label(f"log10 predicted {region.target}")
    fixed = ", ".join(f"{k.split('.')[-1]}={v:g}" for k, v in region.fixed.items())
    fig.suptitle(
        f"{region.target} < {region.limit:g}: hatched = safe at the upper end of the {region.level:.0%} "
        f"interval (dashed); solid = median at the limit; {fixed}",
        fontsize=9,
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def run_design_loop(model, dl: DesignLoopConfig, sweep, out_dir: "str | Path") -> dict[str, Any]:
    """Map, check and plot; writes ``region.png``, ``region.json`` and ``checks.csv`` into ``out_dir``.
    ``sweep``: the model's training sweep (for the solver checks). Returns a JSON-able summary with
    ``metrics`` (safe fractions, check agreement) and the file paths."""
    out = Path(out_dir)
    region = operating_map(model, dl)
    checks = solver_checks(region, sweep, choose_checks(region, dl.n_check)) if dl.n_check else pd.DataFrame()
    out.mkdir(parents=True, exist_ok=True)  # only once the map and its checks exist: nothing left on error
    png = plot_region(region, out / "region.png", checks)
    checks.to_csv(out / "checks.csv", index=False)
    metrics: dict[str, float] = {}
    for m, f in region.fractions().items():
        metrics.update({f"{k}_fraction.{m}": v for k, v in f.items()})
    if len(checks):
        metrics.update(
            check_agreement=float(checks["agrees"].mean()),
            check_in_interval=float(checks["in_interval"].mean()),
            check_median_rel_error=float(checks["rel_error"].median()),
            n_checks=float(len(checks)),
        )
    summary = {
        "target": dl.target,
        "limit": dl.limit,
        "load": dl.load,
        "level": dl.level,
        "fixed": region.fixed,
        "speed_range": [float(region.speeds[0]), float(region.speeds[-1])],
        "load_range": [float(region.loads[0]), float(region.loads[-1])],
        "grid": [dl.load_points, dl.speed_points],
        "fractions": region.fractions(),
        "metrics": metrics,
        "checks": json.loads(checks.to_json(orient="records")) if len(checks) else [],
        "figure": str(png),
        "checks_csv": str(out / "checks.csv"),
    }
    (out / "region.json").write_text(json.dumps(summary, indent=1))
    return summary


def report_lines(loop: Mapping[str, Any], rel=lambda p: p) -> list[str]:
    """Markdown section of a design-loop summary (``rel`` maps a path to a link target)."""
    unit = "rad/s²" if "theta" in loop["target"] else "m/s²"
    lines = [
        "## Design loop",
        "",
        f"Where does the predicted `{loop['target']}` stay below {loop['limit']:g} {unit}? Speed "
        f"{loop['speed_range'][0]:g}–{loop['speed_range'][1]:g} r/min × `{loop['load']}` "
        f"{loop['load_range'][0]:g}–{loop['load_range'][1]:g} N"
        + (
            "".join([", other inputs at ", ", ".join(f"`{k}` = {v:g}" for k, v in loop["fixed"].items())])
            if loop["fixed"]
            else ""
        )
        + f". A cell is safe when the upper end of the {loop['level']:.0%} interval is below the limit.",
        "",
        "| friction model | safe | uncertain | unsafe |",
        "|---|---|---|---|",
    ]
    for m, f in loop["fractions"].items():
        lines.append(f"| {m} | {f['safe']:.0%} | {f['uncertain']:.0%} | {f['unsafe']:.0%} |")
    lines += ["", f"![operating region]({rel(loop['figure'])})", ""]
    if loop["checks"]:
        lines += [
            "Solver check of cells near the boundary:",
            "",
            "| friction | speed [r/min] | load [N] | predicted | interval | solver | rel. err | in interval | "
            "map says | agrees |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for c in loop["checks"]:
            lines.append(
                f"| {c[FRICTION]} | {c[SPEED]:.0f} | {c[loop['load']]:.1f} | {c['predicted']:.3g} | "
                f"[{c['lower']:.3g}, {c['upper']:.3g}] | {c['solver']:.3g} | {100 * c['rel_error']:.1f} % | "
                f"{'yes' if c['in_interval'] else 'no'} | {c['predicted_region']} | "
                f"{'yes' if c['agrees'] else '**no**'} |"
            )
        m = loop["metrics"]
        lines += [
            "",
            f"The map agrees with the solver at {m['check_agreement']:.0%} of the checked cells; "
            f"the solver's value lies inside the interval at {m['check_in_interval']:.0%}.",
            "",
        ]
    return lines
