"""Accuracy metrics, pure numpy, each small enough to check by hand.

Shapes: ``y`` arrays are (n,); spectra are (n, M) on a shared axis ``frequencies`` (M,) [Hz].
Relative errors are fractions (0.02 = 2 %); spectral distances in dB.
"""

from __future__ import annotations

import numpy as np


def r2_score(y_true: np.ndarray, y_pred: np.ndarray) -> float:
    """Coefficient of determination 1 - Σ(y - ŷ)² / Σ(y - ȳ)²; NaN when y is constant."""
    y, p = np.asarray(y_true, dtype=np.float64), np.asarray(y_pred, dtype=np.float64)
    ss_tot = np.sum((y - y.mean()) ** 2)
    if ss_tot == 0:
        return float("nan")
    return float(1.0 - np.sum((y - p) ** 2) / ss_tot)


def relative_error(y_true: np.ndarray, y_pred: np.ndarray) -> np.ndarray:
    """|ŷ - y| / |y| per case."""
    y, p = np.asarray(y_true, dtype=np.float64), np.asarray(y_pred, dtype=np.float64)
    return np.abs(p - y) / np.abs(y)


def error_summary(y_true: np.ndarray, y_pred: np.ndarray) -> dict:
    """R² in log10 space and linear, median / 95th-percentile / max relative error, n.

    Values spanning decades make the linear R² a statement about the largest cases only, so the
    log10 R² is the headline; both are given.
    """
    y, p = np.asarray(y_true, dtype=np.float64), np.asarray(y_pred, dtype=np.float64)
    if len(y) == 0:
        return {"n": 0}
    rel = relative_error(y, p)
    out = {
        "n": int(len(y)),
        "median_rel_error": float(np.median(rel)),
        "p95_rel_error": float(np.percentile(rel, 95)),
        "max_rel_error": float(np.max(rel)),
        "r2": r2_score(y, p),
    }
    if np.all(y > 0) and np.all(p > 0):
        out["r2_log10"] = r2_score(np.log10(y), np.log10(p))
    return out


def interval_coverage(y_true: np.ndarray, low: np.ndarray, high: np.ndarray) -> float:
    """Share of cases with low <= y <= high."""
    y = np.asarray(y_true, dtype=np.float64)
    return float(np.mean((y >= low) & (y <= high)))


def dominant_peak_index(spectra: np.ndarray) -> np.ndarray:
    """(n,) index of the largest bin above DC (bin 0 is skipped, as in the solver)."""
    s = np.asarray(spectra, dtype=np.float64)
    return np.argmax(s[:, 1:], axis=1) + 1


def peak_errors(frequencies: np.ndarray, true_spectra: np.ndarray, pred_spectra: np.ndarray) -> dict:
    """Dominant-peak comparison per case.

    ``same_bin`` (n,) bool: the predicted dominant peak is in the true peak's bin;
    ``freq_error_hz`` (n,): |f̂_peak - f_peak|; ``amp_rel_error`` (n,): |Â_peak - A_peak| / A_peak
    with each amplitude read at its own spectrum's dominant bin.
    """
    f = np.asarray(frequencies, dtype=np.float64)
    t, p = np.asarray(true_spectra, dtype=np.float64), np.asarray(pred_spectra, dtype=np.float64)
    it, ip = dominant_peak_index(t), dominant_peak_index(p)
    rows = np.arange(len(t))
    at, ap = t[rows, it], p[rows, ip]
    return {
        "same_bin": it == ip,
        "freq_error_hz": np.abs(f[ip] - f[it]),
        "amp_rel_error": np.abs(ap - at) / at,
        "true_peak_hz": f[it],
        "pred_peak_hz": f[ip],
    }


def log_spectral_distance(true_spectra: np.ndarray, pred_spectra: np.ndarray, floor_db: float = -60.0) -> np.ndarray:
    """(n,) RMS over bins 1..M-1 of 20·log10(max(Â, ε) / max(A, ε)) [dB].

    ε = 10^(floor_db/20) · max(A) per case: differences below the floor (relative to the true peak)
    are not counted, so bins the window leaves at numerical noise do not dominate.
    """
    t = np.asarray(true_spectra, dtype=np.float64)[:, 1:]
    p = np.asarray(pred_spectra, dtype=np.float64)[:, 1:]
    eps = np.max(t, axis=1, keepdims=True) * 10.0 ** (floor_db / 20.0)
    eps = np.maximum(eps, 1e-300)
    d = 20.0 * np.log10(np.maximum(p, eps) / np.maximum(t, eps))
    return np.sqrt(np.mean(d * d, axis=1))


def distribution(x: np.ndarray) -> dict:
    """Median, 95th percentile and max of a per-case metric."""
    x = np.asarray(x, dtype=np.float64)
    if len(x) == 0:
        return {"n": 0}
    return {
        "n": int(len(x)),
        "median": float(np.median(x)),
        "p95": float(np.percentile(x, 95)),
        "max": float(np.max(x)),
    }
