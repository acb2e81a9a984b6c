"""Compare a surrogate with fresh physics runs: every figure of the evaluation report.

:func:`evaluate` takes a fitted model and a fresh dataset (other seed and design than the training
set, inside its ranges) and returns an :class:`EvaluationResult`: a JSON-able ``summary`` (per output
and per friction model: R², median and 95th-percentile relative error, interval coverage; per spectrum:
dominant-peak bin agreement, peak frequency and amplitude error, log-spectral distance; regimes of
irregular physics; baselines; the issue's targets with pass/fail), a per-case ``cases`` frame for plots
and the true and predicted spectra. The summary is a typed :class:`EvaluationSummary` (``to_dict`` is
its JSON form, ``metrics.json``; ``from_dict`` validates one read back); the per-output and
per-spectrum blocks inside it are plain ``{figure: value}`` tables of :mod:`surrogates.metrics`.

Regimes (found in the fresh physics, not in the model):
``contact_loss``: some ball of a bearing is unloaded part of the time (``unloaded_fraction`` > 0);
``harmonic_peak``: the dominant peak of θ̈_x is a harmonic k >= 2 of the ball-pass frequency (a
harmonic meets the ~150 Hz tilting mode); ``peak_competition``: the two strongest lines of θ̈_x are
within 3 dB, so which one is "dominant" hangs on a few dB of modelling error; ``non_periodic``: more
than 0.1 % of the θ̈_x spectral energy lies off the lines (sub-harmonics, chaos). "Lines": every line
the characteristic frequencies give (:func:`solver.lines.characteristic_lines`: 1x, cage,
BPFO and BPFI harmonics with their shaft sidebands, ball-waviness tones) where the data has those
columns, else the ball-pass harmonics; without realism options the ball-pass lines carry the energy
either way, with them (waviness, unbalance) only the full set tells a periodic response from another.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from . import metrics
from .data import FRICTION_COLUMN, SurrogateData
from .evaluation_summary import EvaluationSummary, FreshInfo, ModelInfo, TargetCheck
from .models.base import interval_of
from .spectra import HarmonicBasis

HEADLINE = ("rms_theta_x_ddot", "rms_theta_y_ddot", "ptp_theta_x_ddot", "ptp_theta_y_ddot")
REGIME_CHANNEL = "theta_x_ddot"
NON_PERIODIC_SHARE = 1e-3
COMPETITION_DB = 3.0
REGIME_LINES = 64  # lines of the physics' line set the regimes look at (as the spectral head's max_harmonics)
# Nominal levels of the calibration curve (central intervals of the model's Gaussian in ln y)
CALIBRATION_LEVELS = (0.5, 0.6, 0.7, 0.8, 0.9, 0.95)


def standardised_errors(y: np.ndarray, mean_log: np.ndarray, std_log: np.ndarray) -> np.ndarray:
    """|ln y - mean| / std per case: the central level-q interval covers y iff this is <= z((1 + q) / 2)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.abs(np.log(np.asarray(y, dtype=np.float64)) - mean_log) / std_log


def calibration_curve(z: np.ndarray, levels=CALIBRATION_LEVELS) -> list[float]:
    """Observed coverage at each nominal ``level``: the share of cases whose standardised error
    ``z`` (:func:`standardised_errors`) lies inside the central interval (NaN for no cases)."""
    from .models.base import normal_quantile

    z = np.asarray(z, dtype=np.float64)
    if z.size == 0:
        return [float("nan")] * len(levels)
    return [float(np.mean(z <= normal_quantile(0.5 + q / 2))) for q in levels]


@dataclass(frozen=True)
class Targets:
    """The issue's acceptance targets (relative errors as fractions)."""

    rms_median: float = 0.02
    rms_p95: float = 0.08
    ptp_median: float = 0.03
    ptp_p95: float = 0.10
    peak_same_bin: float = 0.95
    coverage_low: float = 0.80
    coverage_high: float = 0.95


@dataclass
class EvaluationResult:
    """``summary``: every figure (:class:`EvaluationSummary`); ``cases``: one row per fresh case;
    ``spectra``: {"frequencies": (M,), channel: {"true": (n, M), "pred": (n, M)}}."""

    summary: EvaluationSummary
    cases: pd.DataFrame = field(repr=False)
    spectra: dict = field(repr=False)


def evaluate(
    model,
    fresh: SurrogateData,
    *,
    name: str | None = None,
    level: float = 0.9,
    floor_db: float = -60.0,
    baselines: Mapping[str, Any] | None = None,
    targets: Targets = Targets(),
) -> EvaluationResult:
    """Evaluate ``model`` (and optional ``baselines`` {name: model}) on the fresh dataset."""
    if len(fresh) == 0:
        raise ValueError("the fresh dataset has no successful cases to evaluate on")
    frame = fresh.frame
    inputs = fresh.input_frame()
    name = name or model.architecture
    t0 = time.perf_counter()
    pred = model.predict(inputs)
    t_pred = time.perf_counter() - t0
    log_std = model.predict_log_std(inputs) if model.supports_std else None
    interval = interval_of(*log_std, level) if log_std is not None else None  # = predict_interval, once

    cases = {c: inputs[c].to_numpy() for c in inputs.columns}  # per-case columns, framed at the end
    summary: dict[str, Any] = {
        "model": {"name": name, "architecture": model.architecture, "n_train_cases": int(model.n_train_cases_)},
        "fresh": _fresh_info(fresh),
        "level": level,
        "floor_db": floor_db,
        "predict_seconds": t_pred,
        "scalars": {},
        "spectra": {},
    }
    models = frame[FRICTION_COLUMN].astype(str).to_numpy()
    for j, tname in enumerate(model.target_names_):
        if tname not in frame.columns:
            continue
        y = frame[tname].to_numpy(dtype=np.float64)
        cases[f"true_{tname}"] = y
        cases[f"pred_{tname}"] = pred[:, j]
        cases[f"relerr_{tname}"] = metrics.relative_error(y, pred[:, j])
        lo = hi = None
        if interval is not None:
            lo, hi = interval[0][:, j], interval[1][:, j]
            cases[f"low_{tname}"], cases[f"high_{tname}"] = lo, hi
        summary["scalars"][tname] = _scalar_block(y, pred[:, j], lo, hi, models)
        if log_std is not None:
            z = cases[f"zerr_{tname}"] = standardised_errors(y, log_std[0][:, j], log_std[1][:, j])
            summary["scalars"][tname]["calibration"] = {
                "levels": list(CALIBRATION_LEVELS),
                "observed": calibration_curve(z),
            }

    spectra_out: dict[str, Any] = {"frequencies": fresh.frequencies}
    if model.supports_spectra:
        spectra_out.update(_spectral(model, fresh, inputs, models, cases, summary, floor_db))

    regimes = _regimes(fresh, model)
    for k, v in regimes.items():
        cases[f"regime_{k}"] = v

    if baselines:
        summary["baselines"] = {}
        for bname, bmodel in baselines.items():
            bpred = bmodel.predict(inputs)
            block = {}
            for j, tname in enumerate(bmodel.target_names_):
                if tname in frame.columns:
                    y = frame[tname].to_numpy(dtype=np.float64)
                    cases[f"pred_{bname}_{tname}"] = bpred[:, j]
                    block[tname] = metrics.error_summary(y, bpred[:, j])
            summary["baselines"][bname] = {"architecture": bmodel.architecture, "scalars": block}
    cases = pd.DataFrame(cases)
    summary["regimes"] = _regime_summary(cases, regimes, model)
    summary["targets"] = check_targets(summary, targets)
    return EvaluationResult(EvaluationSummary.from_dict(summary), cases, spectra_out)


def _fresh_info(fresh: SurrogateData) -> dict:
    frame = fresh.frame
    info = {
        "n_cases": int(len(fresh)),
        "per_friction_model": {str(k): int(v) for k, v in frame[FRICTION_COLUMN].value_counts().sort_index().items()},
        "input_ranges": {c: [float(frame[c].min()), float(frame[c].max())] for c in fresh.inputs},
    }
    sweep = fresh.metadata.get("sweep")
    if isinstance(sweep, Mapping):
        info["design"] = sweep.get("design")
        info["sweep"] = sweep.get("name")
    return info


def _scalar_block(y, p, lo, hi, models) -> dict:
    block = {"all": metrics.error_summary(y, p), "by_friction_model": {}}
    if lo is not None:
        block["all"]["coverage"] = metrics.interval_coverage(y, lo, hi)
    for m in sorted(set(models)):
        sel = models == m
        b = metrics.error_summary(y[sel], p[sel])
        if lo is not None:
            b["coverage"] = metrics.interval_coverage(y[sel], lo[sel], hi[sel])
        block["by_friction_model"][m] = b
    return block


def _spectral(model, fresh, inputs, models, cases, summary, floor_db) -> dict:
    out = {}
    pred_all = model.predict_spectra(inputs)  # (n, C, M)
    freqs = np.asarray(model.frequencies_)
    if len(freqs) != len(fresh.frequencies) or not np.allclose(freqs, fresh.frequencies):
        raise ValueError(
            f"the fresh dataset's frequency axis ({len(fresh.frequencies)} bins to "
            f"{fresh.frequencies[-1]:g} Hz) differs from the model's ({len(freqs)} bins to "
            f"{freqs[-1]:g} Hz): generate it with the training settings"
        )
    spec = model.spectral_
    for c, ch in enumerate(model.spectral_channels_):
        if ch not in fresh.spectra:
            continue
        true = np.asarray(fresh.spectra[ch], dtype=np.float64)
        pred = pred_all[:, c, :]
        pk = metrics.peak_errors(freqs, true, pred)
        lsd = metrics.log_spectral_distance(true, pred, floor_db)
        fb = spec.base(inputs)
        rep = spec.basis.decode(spec.basis.encode(true, fb), fb)
        rep_pk = metrics.peak_errors(freqs, true, rep)
        cases[f"peak_true_hz_{ch}"] = pk["true_peak_hz"]
        cases[f"peak_pred_hz_{ch}"] = pk["pred_peak_hz"]
        cases[f"peak_same_bin_{ch}"] = pk["same_bin"]
        cases[f"peak_amp_relerr_{ch}"] = pk["amp_rel_error"]
        cases[f"lsd_db_{ch}"] = lsd
        block = {
            "all": _spectral_block(pk, lsd),
            "by_friction_model": {},
            "representation": {
                "peak_same_bin_rate": float(np.mean(rep_pk["same_bin"])),
                "lsd_db": metrics.distribution(metrics.log_spectral_distance(true, rep, floor_db)),
            },
        }
        for m in sorted(set(models)):
            sel = models == m
            block["by_friction_model"][m] = _spectral_block({k: v[sel] for k, v in pk.items()}, lsd[sel])
        summary["spectra"][ch] = block
        out[ch] = {"true": true, "pred": pred}
    return out


def _spectral_block(pk: dict, lsd: np.ndarray) -> dict:
    return {
        "n": int(len(lsd)),
        "peak_same_bin_rate": float(np.mean(pk["same_bin"])) if len(lsd) else float("nan"),
        "peak_freq_error_hz": metrics.distribution(pk["freq_error_hz"]),
        "peak_amp_rel_error": metrics.distribution(pk["amp_rel_error"]),
        "lsd_db": metrics.distribution(lsd),
    }


def _physics_lines(fresh: SurrogateData, fb: np.ndarray) -> HarmonicBasis:
    """The lines the physics has in the fresh cases: the characteristic line set
    (:func:`solver.lines.characteristic_lines`, at most :data:`REGIME_LINES`) where the data
    has the characteristic-frequency columns of one bearing geometry, else the ball-pass harmonics."""
    from .spectra import CHARACTERISTIC_COLUMNS, line_orders

    if all(c in fresh.frame.columns for c in CHARACTERISTIC_COLUMNS):
        try:
            names, orders = line_orders(fresh.frame, float(fresh.frequencies[-1]), float(fb.min() / fb[0]))
            return HarmonicBasis.for_lines(fresh.frequencies, names[:REGIME_LINES], orders[:REGIME_LINES])
        except ValueError:
            pass  # a swept geometry: no one line set
    return HarmonicBasis.for_axis(fresh.frequencies, float(fb.min()))


def _regimes(fresh: SurrogateData, model) -> dict[str, np.ndarray]:
    frame = fresh.frame
    n = len(frame)
    out: dict[str, np.ndarray] = {}
    unl = [c for c in ("unloaded_fraction_left", "unloaded_fraction_right") if c in frame.columns]
    if unl:
        out["contact_loss"] = (frame[unl].to_numpy(dtype=np.float64) > 0).any(axis=1)
    pk_col = f"peak_freq_{REGIME_CHANNEL}"
    if pk_col in frame.columns and "f_bpfo" in frame.columns:
        order = frame[pk_col].to_numpy(dtype=np.float64) / frame["f_bpfo"].to_numpy(dtype=np.float64)
        out["harmonic_peak"] = np.rint(order) >= 2
    if REGIME_CHANNEL in fresh.spectra and "f_bpfo" in frame.columns and len(fresh.frequencies) > 1:
        fb = frame["f_bpfo"].to_numpy(dtype=np.float64)
        basis = _physics_lines(fresh, fb)
        s = fresh.spectra[REGIME_CHANNEL]
        amps = np.nan_to_num(basis.encode(s, fb), nan=0.0)
        top2 = -np.sort(-amps, axis=1)[:, :2]
        if top2.shape[1] == 2:
            with np.errstate(divide="ignore", invalid="ignore"):
                out["peak_competition"] = top2[:, 1] / top2[:, 0] >= 10 ** (-COMPETITION_DB / 20)
        out["non_periodic"] = basis.residual_fraction(s, fb) > NON_PERIODIC_SHARE
    return {k: np.asarray(v, dtype=bool).reshape(n) for k, v in out.items()}


def _regime_summary(cases: pd.DataFrame, regimes: dict[str, np.ndarray], model) -> dict:
    inputs = list(model.feature_spec_.inputs)
    out = {}
    for name, flag in regimes.items():
        entry: dict[str, Any] = {
            "n": int(flag.sum()),
            "share": float(flag.mean()),
            "inside": {},
            "outside": {},
            "input_ranges": {},
        }
        for c in inputs:
            if flag.any():
                entry["input_ranges"][c] = [float(cases.loc[flag, c].min()), float(cases.loc[flag, c].max())]
        for side, sel in (("inside", flag), ("outside", ~flag)):
            for t in HEADLINE:
                if f"true_{t}" in cases:
                    entry[side][t] = metrics.error_summary(
                        cases.loc[sel, f"true_{t}"].to_numpy(), cases.loc[sel, f"pred_{t}"].to_numpy()
                    )
                    if f"low_{t}" in cases:
                        y = cases.loc[sel, f"true_{t}"].to_numpy()
                        entry[side][t]["coverage"] = (
                            metrics.interval_coverage(
                                y, cases.loc[sel, f"low_{t}"].to_numpy(), cases.loc[sel, f"high_{t}"].to_numpy()
                            )
                            if sel.any()
                            else float("nan")
                        )
            col = f"peak_same_bin_{REGIME_CHANNEL}"
            if col in cases and sel.any():
                entry[side]["peak_same_bin_rate"] = float(cases.loc[sel, col].mean())
        calib = {
            t: {
                "levels": list(CALIBRATION_LEVELS),
                "inside": calibration_curve(cases.loc[flag, f"zerr_{t}"].to_numpy()),
                "outside": calibration_curve(cases.loc[~flag, f"zerr_{t}"].to_numpy()),
            }
            for t in HEADLINE
            if f"zerr_{t}" in cases
        }
        if calib:  # nominal vs observed coverage of the central intervals, per side
            entry["calibration"] = calib
        out[name] = entry
    return out


def check_targets(summary: "Mapping[str, Any] | EvaluationSummary", targets: Targets = Targets()) -> list[dict]:
    """Each acceptance target with its measured value and pass/fail, in the plain form of
    :meth:`TargetCheck.to_dict` (``summary``: a summary or its plain form, targets not needed)."""
    if isinstance(summary, EvaluationSummary):
        summary = summary.to_dict()
    rows = []

    def add(name, value, rule, threshold, ok):
        rows.append({"target": name, "value": value, "rule": rule, "threshold": threshold, "pass": bool(ok)})

    for t in HEADLINE:
        block = summary["scalars"].get(t)
        if block is None:
            continue
        kind = "rms" if t.startswith("rms_") else "ptp"
        med, p95 = getattr(targets, f"{kind}_median"), getattr(targets, f"{kind}_p95")
        a = block["all"]
        add(f"{t} median relative error", a["median_rel_error"], "<=", med, a["median_rel_error"] <= med)
        add(f"{t} 95th percentile relative error", a["p95_rel_error"], "<=", p95, a["p95_rel_error"] <= p95)
        if "coverage" in a:
            lo, hi = targets.coverage_low, targets.coverage_high
            add(
                f"{t} {summary['level']:.0%} interval coverage",
                a["coverage"],
                "in",
                [lo, hi],
                lo <= a["coverage"] <= hi,
            )
    for ch, block in summary["spectra"].items():
        r = block["all"]["peak_same_bin_rate"]
        add(f"{ch} dominant peak in the right bin", r, ">=", targets.peak_same_bin, r >= targets.peak_same_bin)
    for bname, b in summary.get("baselines", {}).items():
        for t in HEADLINE:
            if t in b["scalars"] and t in summary["scalars"]:
                mine, theirs = summary["scalars"][t]["all"], b["scalars"][t]
                for stat in ("median_rel_error", "p95_rel_error"):
                    add(
                        f"{t} {stat.replace('_', ' ')} vs {bname}",
                        mine[stat],
                        "<=",
                        theirs[stat],
                        mine[stat] <= theirs[stat],
                    )
    return rows


__all__ = [
    "COMPETITION_DB",
    "HEADLINE",
    "EvaluationResult",
    "EvaluationSummary",
    "FreshInfo",
    "ModelInfo",
    "NON_PERIODIC_SHARE",
    "TargetCheck",
    "Targets",
    "check_targets",
    "evaluate",
]
