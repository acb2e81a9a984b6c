"""``rbs reproduce-paper``: the studies of LIU Jing (2021), section 3, with the four friction models.

* Figures 2 and 3: time signals and spectra (BPFO marked) of θ̈_x, θ̈_y at 3000 r/min, F_x = F_y = F_z = 50 N.
* Figure 4: RMS and PTP against speed 1000–4000 r/min at 50 N (rbs_data sweep ``paper_speed``).
* Figure 5: RMS and PTP against F_x 25–100 N at 2000 r/min, F_y = F_z = 50 N (sweep ``paper_load``).
* ``summary.md``: every claim of the paper's section 3 beside what this model shows, with the
  numbers and a verdict (agrees / partly / disagrees), and ``claims.json``.

The studies run with the ``paper`` settings preset (dt = 1e-5 s, 2 s, first 1 s discarded) or the
``fast`` one; the sweeps are generated through ``rbs_data`` (resumable, into ``<out>/data``).
Orderings are read as the paper writes them: "as follows: A, B, C, D" means A > B > C > D.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from solver.friction import get_model
from solver.friction.none import CODE as NO_FRICTION_CODE

STATS = ("rms_theta_x_ddot", "rms_theta_y_ddot", "ptp_theta_x_ddot", "ptp_theta_y_ddot")
PEAKS = ("peak_amp_theta_x_ddot", "peak_amp_theta_y_ddot")  # dominant spectral peak amplitudes
# The paper's four models (its section 3 compares exactly these), each checked against the solver's
# friction registry at import (an unknown name fails listing the registered ones); labels and the
# no-friction model come from the registry.
MODELS = tuple(get_model(m).name for m in ("none", "palmgren", "skf", "analytical"))
FRICTION = tuple(m for m in MODELS if get_model(m).code != NO_FRICTION_CODE)
NAMES = {m: get_model(m).display_name for m in MODELS}
PRESETS = ("fast", "paper")
CASE = {"speed_rpm": 3000.0, "force_x": 50.0, "force_y": 50.0, "force_z": 50.0}
SIMILAR_WAVEFORM = 0.9  # correlation of θ̈_x waveforms counted as "similar"
VERY_DIFFERENT = 0.2  # (max - min) / min of the RMS counted as "very different" amplitudes
PAPER_MAGNITUDE = (2.0, 4.0)  # rad/s², the θ̈ RMS range read off the paper's Figures 2 and 4


@dataclass(frozen=True)
class Claim:
    """One statement of the paper with this model's measurement. ``held``/``total``: how many of the
    checked instances (statistics × points) bear it out."""

    id: str
    figure: str
    paper: str
    measured: str
    held: int
    total: int

    @property
    def verdict(self) -> str:
        if self.held == self.total:
            return "agrees"
        return "disagrees" if self.held == 0 else f"partly ({self.held}/{self.total})"

    def to_dict(self) -> dict:
        return {**asdict(self), "verdict": self.verdict}


# --------------------------------------------------------------------------- running the studies


def study_sweep(name: str, preset: str, parameter_set: str = "liu2021"):
    """The shipped sweep ``name`` (paper_speed or paper_load) with the settings ``preset``, on the named
    ``parameter_set`` (``liu2021``, or e.g. ``liu2021_realistic`` of physics-spec-realism section 7)."""
    import rbs_data
    import solver

    if preset not in PRESETS:
        raise ValueError(f"preset = {preset!r} is not allowed; expected one of {', '.join(PRESETS)}")
    solver.parameter_set(parameter_set)  # an unknown name fails here, listing the known sets
    d = rbs_data.load_sweep(name).to_dict()
    d["settings"] = {"preset": preset}
    d["name"] = f"{name}-{preset}" if parameter_set == "liu2021" else f"{name}-{preset}-{parameter_set}"
    d["parameter_set"] = parameter_set
    return rbs_data.SweepDefinition.from_dict(d, source=f"{name} with preset {preset}")


def run_case(preset: str, parameter_set: str = "liu2021") -> dict:
    """The paper's case (3000 r/min, 50 N) with time signals, {friction model: SimulationResult}."""
    import solver

    settings = solver.settings_preset(preset, store_signals=True)
    system, op = solver.parameter_set(parameter_set), solver.OperatingPoint(**CASE)
    return {m: solver.simulate(system, op, friction=m, settings=settings) for m in MODELS}


def reproduce_paper(
    out_dir: "str | Path" = "rbs_outputs/paper",
    preset: str = "fast",
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    dask_workers: int | None = None,
    progress: bool = True,
    tracking_uri: str | None = None,
    track: bool = False,
    workdir: "str | Path | None" = None,
    parameter_set: str = "liu2021",
) -> dict:
    """Run the three studies, write figure2..5 PNGs, ``summary.md`` and ``claims.json`` into ``out_dir``.
    With ``track`` the run is logged to MLflow (experiment ``rbs-paper``). Returns a JSON-able summary.
    ``parameter_set``: the named set the studies run on (``liu2021_realistic``: the realism options of
    physics-spec-realism section 7; its summary says which claims that version supports)."""
    import rbs_data

    from .dataset_plots import plot_response
    from .solver_plots import plot_spectra, plot_time_signals

    if preset not in PRESETS:
        raise ValueError(f"preset = {preset!r} is not allowed; expected one of {', '.join(PRESETS)}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sweeps = {
        "speed": study_sweep("paper_speed", preset, parameter_set),
        "load": study_sweep("paper_load", preset, parameter_set),
    }
    data = {}
    for key, sweep in sweeps.items():
        path = out / "data" / sweep.name
        rbs_data.generate(
            sweep, path, workers=workers, scheduler=scheduler, dask_workers=dask_workers, progress=progress
        )
        data[key] = rbs_data.read_dataset(path, spectra=False)
        if len(data[key]) < sweep.n_cases():
            raise ValueError(
                f"{len(data[key])} of the {sweep.n_cases()} cases of {sweep.name} succeeded; see "
                f"`rbs dataset info {path}`"
            )
    case = run_case(preset, parameter_set)
    figures = {
        "figure2_time_signals.png": plot_time_signals(case, out / "figure2_time_signals.png"),
        "figure3_spectra.png": plot_spectra(case, out / "figure3_spectra.png"),
        "figure4_speed.png": plot_response(data["speed"], "operating.speed_rpm", out / "figure4_speed.png"),
        "figure5_load.png": plot_response(data["load"], "operating.force_x", out / "figure5_load.png"),
    }
    claims = evaluate_claims(case, data["speed"].frame, data["load"].frame)
    summary = {
        "preset": preset,
        "parameter_set": parameter_set,
        "claims": [c.to_dict() for c in claims],
        "n_agree": sum(c.held == c.total for c in claims),
        "n_claims": len(claims),
        "case": {m: {s: r.scalars[s] for s in STATS + ("peak_freq_theta_x_ddot", "f_bpfo")} for m, r in case.items()},
        "figures": {k: str(v) for k, v in figures.items()},
    }
    (out / "claims.json").write_text(json.dumps(summary, indent=1))
    (out / "summary.md").write_text(render_summary(claims, case, preset, sweeps, parameter_set))
    if track:
        _track(out, summary, preset, tracking_uri, workdir)
    return summary


def _track(out: Path, summary: dict, preset: str, tracking_uri: str | None, workdir) -> None:
    import mlflow

    from . import tracking

    tracking.configure(tracking_uri, "rbs-paper", workdir)
    repro = tracking.reproducibility_info()
    tags = {
        "rbs.stage": "reproduce-paper",
        "rbs.version": repro["rbs_version"],
        "rbs.solver_version": repro["solver_version"],
    }
    if repro["git_commit"] != "none":
        tags["mlflow.source.git.commit"] = repro["git_commit"]
    with mlflow.start_run(run_name=f"reproduce-paper-{preset}", tags=tags):
        mlflow.log_params({"preset": preset, "out": str(out.resolve())})
        mlflow.log_metrics({"claims_agree": summary["n_agree"], "claims_total": summary["n_claims"]})
        mlflow.log_dict(repro, "reproducibility.json")
        for f in ("summary.md", "claims.json", *summary["figures"]):
            mlflow.log_artifact(str(out / f))


# --------------------------------------------------------------------------- measuring claims


def _at(frame, column: str, value: float):
    """Rows of ``frame`` at ``column`` = ``value`` (one per friction model), indexed by model."""
    rows = frame[np.isclose(frame[column].to_numpy(dtype=float), value)]
    if rows.empty:
        raise ValueError(f"the study has no point at {column} = {value:g}")
    return rows.set_index("friction_model")


def _order(values: dict[str, float]) -> list[str]:
    return sorted(values, key=lambda m: -values[m])


def _fmt_order(order: Sequence[str]) -> str:
    return " > ".join(NAMES[m] for m in order)


def _ordering(
    table: Callable[[str], dict[str, float]],
    points: Sequence[Any],
    expected: Sequence[str],
    label: Callable[[Any], str],
) -> tuple[str, int, int]:
    held, parts = 0, []
    for p in points:
        for s in STATS:
            got = _order({m: table(p)[s][m] for m in expected})
            held += got == list(expected)
        got = _order({m: table(p)[STATS[0]][m] for m in expected})
        parts.append(f"{label(p)}: {_fmt_order(got)} (RMS θ̈x)")
    return "; ".join(parts), held, len(points) * len(STATS)


def evaluate_claims(case: dict, speed, load) -> list[Claim]:
    """Every claim of section 3 against the case results and the speed and load study frames."""
    claims: list[Claim] = []
    sc = {m: r.scalars for m, r in case.items()}
    case_tbl = {s: {m: sc[m][s] for m in MODELS} for s in STATS}

    def speed_tbl(v):
        rows = _at(speed, "operating.speed_rpm", v)
        return {s: {m: float(rows.loc[m, s]) for m in MODELS} for s in STATS}

    def load_tbl(v):
        rows = _at(load, "operating.force_x", v)
        return {s: {m: float(rows.loc[m, s]) for m in MODELS} for s in STATS}

    rpm = lambda v: f"{v:.0f} r/min"  # noqa: E731
    newton = lambda v: f"{v:.0f} N"  # noqa: E731

    # -- 3.1, Figures 2 and 3
    held = sum(case_tbl[s][m] < case_tbl[s]["none"] for s in STATS for m in FRICTION)
    claims.append(
        Claim(
            "fig2-none-largest",
            "Fig. 2",
            "At 3000 r/min and 50 N the amplitudes without friction are larger than with any friction model.",
            "RMS θ̈x " + ", ".join(f"{NAMES[m]} {case_tbl[STATS[0]][m]:.4g}" for m in MODELS) + " rad/s²",
            held,
            len(STATS) * len(FRICTION),
        )
    )
    want = ["analytical", "palmgren", "skf"]
    got = {s: _order({m: case_tbl[s][m] for m in want}) for s in STATS}
    claims.append(
        Claim(
            "fig2-order",
            "Fig. 2",
            "Among the friction models the amplitudes rank analytical > Palmgren > SKF (3000 r/min, 50 N).",
            "; ".join(f"{s}: {_fmt_order(got[s])}" for s in STATS[:2]),
            sum(got[s] == want for s in STATS),
            len(STATS),
        )
    )
    sig = {m: r.signals["theta_x_ddot"] - np.mean(r.signals["theta_x_ddot"]) for m, r in case.items()}
    corr = {m: float(np.corrcoef(sig["none"], sig[m])[0, 1]) for m in FRICTION}
    claims.append(
        Claim(
            "fig2-waveform",
            "Fig. 2",
            "The waveforms of all models are similar.",
            "correlation of θ̈x with the no-friction waveform: "
            + ", ".join(f"{NAMES[m]} {c:.3f}" for m, c in corr.items())
            + f" (similar: ≥ {SIMILAR_WAVEFORM})",
            sum(c >= SIMILAR_WAVEFORM for c in corr.values()),
            len(corr),
        )
    )
    spread = {s: (max(case_tbl[s].values()) - min(case_tbl[s].values())) / min(case_tbl[s].values()) for s in STATS}
    claims.append(
        Claim(
            "fig2-amplitude",
            "Fig. 2",
            "The amplitudes differ greatly between the friction models.",
            "(max − min) / min over the four models: "
            + ", ".join(f"{s} {100 * v:.1f} %" for s, v in spread.items())
            + f" (very different: ≥ {100 * VERY_DIFFERENT:.0f} %)",
            sum(v >= VERY_DIFFERENT for v in spread.values()),
            len(STATS),
        )
    )
    first = next(iter(case.values()))
    df = float(first.frequencies[1] - first.frequencies[0])
    bpfo = sc["none"]["f_bpfo"]
    peaks = {(m, ch): sc[m][f"peak_freq_{ch}"] for m in MODELS for ch in ("theta_x_ddot", "theta_y_ddot")}
    claims.append(
        Claim(
            "fig3-peak",
            "Fig. 3",
            "The spectra peak at 153.3 Hz, close to BPFO = 154.06 Hz, in both directions.",
            f"dominant peaks {sorted(set(round(v, 2) for v in peaks.values()))} Hz, BPFO {bpfo:.2f} Hz "
            f"(bin width {df:g} Hz)",
            sum(abs(v - bpfo) <= df for v in peaks.values()),
            len(peaks),
        )
    )
    claims.append(
        Claim(
            "fig3-frequency",
            "Fig. 3",
            "Friction changes the spectral amplitudes but not the characteristic frequency.",
            "BPFO " + ", ".join(f"{sc[m]['f_bpfo']:.2f}" for m in MODELS) + " Hz and dominant-peak "
            f"frequencies {sorted(set(peaks.values()))} Hz for the four models",
            int(len(set(peaks.values())) == 1 and len({sc[m]["f_bpfo"] for m in MODELS}) == 1),
            1,
        )
    )
    peak_tbl = {p: {m: sc[m][p] for m in MODELS} for p in PEAKS}
    same = [p for p, s in zip(PEAKS, STATS) if _order(peak_tbl[p]) == _order(case_tbl[s])]
    claims.append(
        Claim(
            "fig3-amplitudes",
            "Fig. 3",
            "The amplitude relations between the models in the spectra are those of Figure 2.",
            "BPFO-peak amplitude ranking θ̈x: "
            + _fmt_order(_order(peak_tbl[PEAKS[0]]))
            + "; θ̈y: "
            + _fmt_order(_order(peak_tbl[PEAKS[1]]))
            + " (the RMS rankings: "
            + _fmt_order(_order(case_tbl[STATS[0]]))
            + "; "
            + _fmt_order(_order(case_tbl[STATS[1]]))
            + ")",
            len(same),
            len(PEAKS),
        )
    )
    claims.append(
        _closer(
            "fig3-closer",
            "Fig. 3",
            "In the spectra the analytical model is closer to Palmgren's than to SKF's (3000 r/min).",
            [peak_tbl],
            "palmgren",
            "skf",
            PEAKS,
        )
    )

    # -- 3.2, Figure 4
    speeds = [1000.0, 2000.0, 3000.0, 4000.0]
    tbls = {v: speed_tbl(v) for v in speeds}
    inc = [
        (m, s) for m in MODELS for s in STATS if all(tbls[a][s][m] < tbls[b][s][m] for a, b in zip(speeds, speeds[1:]))
    ]
    peak_rpm = {
        m: float(speed.loc[speed["friction_model"] == m].set_index("operating.speed_rpm")[STATS[0]].idxmax())
        for m in MODELS
    }
    claims.append(
        Claim(
            "fig4-increase",
            "Fig. 4",
            "RMS and PTP increase with speed, with and without friction (1000, 2000, 3000, 4000 r/min).",
            "RMS θ̈x at 1000/2000/3000/4000 r/min, no friction: "
            + " / ".join(f"{tbls[v][STATS[0]]['none']:.3g}" for v in speeds)
            + " rad/s²; the RMS peaks at "
            + ", ".join(f"{NAMES[m]} {v:.0f}" for m, v in peak_rpm.items())
            + " r/min (the tilting mode near 150 Hz meets BPFO there)",
            len(inc),
            len(MODELS) * len(STATS),
        )
    )
    grid = sorted(speed["operating.speed_rpm"].unique())
    low = [v for v in grid if v < 2000]
    high = [v for v in grid if v > 2000]

    def below_none(points, sign):
        held = total = 0
        for v in points:
            t = speed_tbl(v)
            for s in STATS:
                for m in FRICTION:
                    total += 1
                    held += (t[s][m] - t[s]["none"]) * sign > 0
        return held, total

    h, n = below_none(low, -1)
    claims.append(
        Claim(
            "fig4-low",
            "Fig. 4",
            "Below 2000 r/min the friction models give smaller amplitudes than no friction.",
            f"{h} of {n} (speed, statistic, model) triples below no friction at {low[0]:.0f}–{low[-1]:.0f} r/min",
            h,
            n,
        )
    )
    h, n = below_none(high, +1)
    claims.append(
        Claim(
            "fig4-high",
            "Fig. 4",
            "Above 2000 r/min the friction models give larger amplitudes than no friction.",
            f"{h} of {n} (speed, statistic, model) triples above no friction at {high[0]:.0f}–{high[-1]:.0f} r/min",
            h,
            n,
        )
    )
    for cid, pts, order, text in (
        (
            "fig4-order-1000",
            [1000.0],
            ["palmgren", "skf", "analytical", "none"],
            "At 1000 r/min: Palmgren > SKF > analytical > no friction.",
        ),
        (
            "fig4-order-2000",
            [2000.0],
            ["skf", "analytical", "palmgren", "none"],
            "At 2000 r/min: SKF > analytical > Palmgren > no friction.",
        ),
        (
            "fig4-order-3000",
            [3000.0, 4000.0],
            ["none", "analytical", "palmgren", "skf"],
            "At 3000 r/min and "
            "above: no friction > analytical > Palmgren > SKF (this contradicts the claim above that friction "
            "raises the amplitudes above 2000 r/min; both are checked as written).",
        ),
    ):
        measured, h, n = _ordering(speed_tbl, pts, order, rpm)
        claims.append(Claim(cid, "Fig. 4", text, measured, h, n))
    claims.append(
        _growing(
            "fig4-spread",
            "Fig. 4",
            "The differences between the friction models grow with speed.",
            [tbls[v] for v in speeds],
            [rpm(v) for v in speeds],
        )
    )
    claims.append(
        _closer(
            "fig4-closer",
            "Fig. 4",
            "The analytical model is closer to Palmgren's than to SKF's (1000–4000 r/min).",
            [tbls[v] for v in speeds],
            "palmgren",
            "skf",
        )
    )

    # -- 3.3, Figure 5
    loads = [25.0, 50.0, 75.0, 100.0]
    ltbl = {v: load_tbl(v) for v in loads}
    inc = [
        (m, s) for m in MODELS for s in STATS if all(ltbl[a][s][m] < ltbl[b][s][m] for a, b in zip(loads, loads[1:]))
    ]
    claims.append(
        Claim(
            "fig5-increase",
            "Fig. 5",
            "RMS and PTP increase with the load F_x (25, 50, 75, 100 N at 2000 r/min).",
            "RMS θ̈x at 25/50/75/100 N, no friction: "
            + " / ".join(f"{ltbl[v][STATS[0]]['none']:.3g}" for v in loads)
            + " rad/s²",
            len(inc),
            len(MODELS) * len(STATS),
        )
    )
    h = sum(ltbl[v][s][m] > ltbl[v][s]["none"] for v in loads for s in STATS for m in FRICTION)
    claims.append(
        Claim(
            "fig5-above",
            "Fig. 5",
            "The friction models give larger amplitudes than no friction at every load.",
            f"{h} of {len(loads) * len(STATS) * 3} (load, statistic, model) triples above no friction",
            h,
            len(loads) * len(STATS) * 3,
        )
    )
    for cid, pts, order, text in (
        (
            "fig5-order-small",
            [25.0, 50.0],
            ["skf", "analytical", "palmgren", "none"],
            "At 25–50 N: SKF > analytical > Palmgren > no friction.",
        ),
        (
            "fig5-order-large",
            [75.0, 100.0],
            ["analytical", "skf", "palmgren", "none"],
            "At 75–100 N: analytical > SKF > Palmgren > no friction.",
        ),
    ):
        measured, h, n = _ordering(load_tbl, pts, order, newton)
        claims.append(Claim(cid, "Fig. 5", text, measured, h, n))
    claims.append(
        _growing(
            "fig5-spread",
            "Fig. 5",
            "The differences between the friction models grow with the load.",
            [ltbl[v] for v in loads],
            [newton(v) for v in loads],
        )
    )
    claims.append(
        _closer(
            "fig5-closer-small",
            "Fig. 5",
            "At 25–50 N the analytical model is closer to Palmgren's than to SKF's.",
            [ltbl[25.0], ltbl[50.0]],
            "palmgren",
            "skf",
        )
    )
    claims.append(
        _closer(
            "fig5-closer-large",
            "Fig. 5",
            "At 75–100 N the analytical model is closer to SKF's than to Palmgren's.",
            [ltbl[75.0], ltbl[100.0]],
            "skf",
            "palmgren",
        )
    )

    # -- magnitude
    rms = [case_tbl[s][m] for s in STATS[:2] for m in MODELS]
    lo, hi = PAPER_MAGNITUDE
    claims.append(
        Claim(
            "magnitude",
            "Figs. 2, 4",
            f"θ̈ RMS at 3000 r/min and 50 N is of order {lo:g}–{hi:g} rad/s².",
            f"this model gives {min(rms):.3g}–{max(rms):.3g} rad/s²"
            + (
                ": with 20 N preload plus 50 N axial load every ball stays loaded and the varying-compliance "
                "excitation nearly vanishes (physics spec section 9)"
                if max(rms) < lo / 10
                else " (within a decade of the paper's)"
            ),
            sum(lo / 10 <= v <= hi * 10 for v in rms),
            len(rms),
        )
    )
    return claims


def _closer(cid, fig, text, tables, near, far, stats=STATS) -> Claim:
    held = total = 0
    gaps = []
    for t in tables:
        for s in stats:
            a, n, f = t[s]["analytical"], t[s][near], t[s][far]
            total += 1
            held += abs(a - n) < abs(a - f)
        s = stats[0]
        gaps.append(
            f"Δ(analytical, {NAMES[near]}) {abs(t[s]['analytical'] - t[s][near]):.3g} vs "
            f"Δ(analytical, {NAMES[far]}) {abs(t[s]['analytical'] - t[s][far]):.3g}"
        )
    return Claim(
        cid, fig, text, f"{held} of {total} (point, statistic) pairs; {stats[0]}: " + "; ".join(gaps), held, total
    )


def _growing(cid, fig, text, tables, labels) -> Claim:
    """Spread of the three friction models, (max − min) / mean, increasing from point to point."""
    spreads = {
        s: [
            (max(t[s][m] for m in FRICTION) - min(t[s][m] for m in FRICTION)) / np.mean([t[s][m] for m in FRICTION])
            for t in tables
        ]
        for s in STATS
    }
    held = sum(all(a < b for a, b in zip(v, v[1:])) for v in spreads.values())
    return Claim(
        cid,
        fig,
        text,
        "spread (max − min)/mean of the friction models, RMS θ̈x: "
        + ", ".join(f"{lab} {100 * v:.2f} %" for lab, v in zip(labels, spreads[STATS[0]])),
        held,
        len(STATS),
    )


# --------------------------------------------------------------------------- the summary

REALISTIC_NOTE = (
    "Parameter set `{name}`: the ideal model plus the physics of a real machine (physics-spec-realism.md section "
    "7: G2.5 unbalance, race waviness of orders 2-10 and ball-diameter variation, 'split' friction sharing). Its "
    "theta RMS at the paper's case is {rms:.2g} rad/s^2, the order of the paper's few rad/s^2, set by the waviness "
    "lines (153.8 Hz on the tilting mode, 196.2, 246.2, 296.2 Hz) rather than by the varying compliance. Under "
    "'split' sharing the load-independent friction torque is a pure torque, so Palmgren's and the analytical "
    "model's large drag terms no longer push the rotor sideways: the friction models then differ mainly through "
    "SKF's load-dependent part, and the paper's claims that friction changes the amplitudes are claims about "
    "'load' sharing (the default of `liu2021`)."
)
FILM_NOTE = (
    " This set also carries the EHL oil film in the contact law (physics-spec-realism.md section 4: "
    "Hamrock-Dowson central film, isothermal, fully flooded, load floor {floor:g} N): with the paper's viscous "
    "oil the film is thicker than the radial play and preloads every ball (about 100 N at 3000 r/min), so the "
    "response hardly depends on the external axial load; that rests on one formula extrapolated beyond its "
    "fitted range and is not yet checked against measurement."
)


def render_summary(
    claims: Sequence[Claim], case: dict, preset: str, sweeps: dict, parameter_set: str = "liu2021"
) -> str:
    """``summary.md``: the claims table with verdicts, the figures and what this model is and is not."""
    n_agree = sum(c.held == c.total for c in claims)
    sc = {m: r.scalars for m, r in case.items()}
    title = "# LIU (2021), section 3, reproduced with this model"
    if parameter_set != "liu2021":
        title += f" (parameter set `{parameter_set}`)"
    lines = [
        title,
        "",
        f"Settings preset `{preset}`; case study at 3000 r/min, F_x = F_y = F_z = 50 N (20 N preload); speed "
        f"study `{sweeps['speed'].name}` ({sweeps['speed'].n_cases()} cases), load study "
        f'`{sweeps["load"].name}` ({sweeps["load"].n_cases()} cases). Orderings "as follows: A, B, C, D" are read '
        "as A > B > C > D; a claim is checked on RMS and PTP of θ̈x and θ̈y at each point it names.",
        "",
        f"**{n_agree} of {len(claims)} claims agree fully.** The main disagreement is the size of the "
        f"response: at the paper's case this model's θ̈ RMS is about {sc['none'][STATS[0]]:.2g} rad/s², some "
        "six orders of magnitude below the paper's few rad/s². With a 20 N preload plus a 50 N axial load every "
        "ball of both bearings stays loaded, so the bearing force hardly changes as the balls pass and the "
        "varying-compliance excitation almost vanishes (physics spec section 9; with the preload alone the RMS is "
        "1e-2–1e-1 rad/s²). The differences between the friction models are then differences of a very small "
        "response, and rankings hang on fractions of a percent: they are reported as measured, not tuned.",
        "",
        "| # | figure | the paper says | this model shows | verdict |",
        "|---|---|---|---|---|",
    ]
    if parameter_set != "liu2021":
        # the ideal model's explanation of the size of the response does not apply to the realistic set
        lines[4] = f"**{n_agree} of {len(claims)} claims agree fully.** " + REALISTIC_NOTE.format(
            name=parameter_set, rms=sc["none"][STATS[0]]
        )
        import solver

        realism = solver.parameter_set(parameter_set).realism
        if realism.ehl_film:
            lines[4] += FILM_NOTE.format(floor=realism.film_floor)
    for i, c in enumerate(claims, 1):
        v = c.verdict if c.verdict != "agrees" else "**agrees**"
        lines.append(f"| {i} | {c.figure} | {c.paper} | {c.measured} | {v} |")
    lines += [
        "",
        "## Figures",
        "",
        "Figure 2 analogue: θ̈x and θ̈y over the last 0.05 s at 3000 r/min and 50 N.",
        "",
        "![Figure 2](figure2_time_signals.png)",
        "",
        "Figure 3 analogue: amplitude spectra with the characteristic lines marked (1×, cage, BPFO harmonics, "
        "BPFI ± 1×, ball tones).",
        "",
        "![Figure 3](figure3_spectra.png)",
        "",
        "Figure 4 analogue: RMS and PTP against speed (50 N).",
        "",
        "![Figure 4](figure4_speed.png)",
        "",
        "Figure 5 analogue: RMS and PTP against F_x (2000 r/min, F_y = F_z = 50 N).",
        "",
        "![Figure 5](figure5_load.png)",
        "",
        "Every number is in `claims.json`; the study datasets are under `data/` (`rbs dataset info`).",
        "",
    ]
    return "\n".join(lines)
