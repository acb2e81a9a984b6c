"""Signal statistics: RMS (plain and Hann-weighted), peak-to-peak, amplitude spectrum, dominant peak.

The simulation's RMS outputs are Hann-weighted (:func:`hann_rms`, since SOLVER_VERSION 1.2.0): the plain
RMS of a periodic response over a window that holds a non-whole number of its periods depends on where
the window starts (up to 6e-3 relative over a 1 s window at 1000 r/min); the Hann weight tapers the
partial period at the ends away, leaving <= 2e-6 (measured by ``docs/scripts/window_stats.py``, see
docs/solver.md), without needing to know the period (it also holds for incommensurate lines).
"""

from __future__ import annotations

import numpy as np


def rms(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """Root mean square of the signal less its mean, along ``axis``."""
    x = np.asarray(x, dtype=np.float64)
    return np.sqrt(np.mean((x - x.mean(axis=axis, keepdims=True)) ** 2, axis=axis))


def hann_window(n: int) -> np.ndarray:
    """Periodic Hann window of ``n`` samples, 0.5 (1 - cos(2 pi k / n)) (exact amplitude at bin frequencies)."""
    return np.hanning(n + 1)[:-1]


def hann_rms(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """Hann-weighted RMS about the Hann-weighted mean along ``axis``: sqrt(sum w (x - xbar_w)^2 / sum w).

    For a stationary signal it estimates the same RMS as :func:`rms` (a sine of amplitude A gives
    A / sqrt(2) once the window holds several periods), but the edges, where a partial period sits,
    weigh nothing: the estimate no longer depends on where the window starts. The leakage of a line at
    frequency f into the estimate falls like the Hann window's side lobes, ~ (f T)^-3."""
    x = np.moveaxis(np.asarray(x, dtype=np.float64), axis, -1)
    w = hann_window(x.shape[-1])
    total = w.sum()
    mean = (x @ w) / total
    return np.sqrt(((x - mean[..., None]) ** 2) @ w / total)


def peak_to_peak(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """max - min along ``axis``."""
    return np.ptp(np.asarray(x), axis=axis)


def hann_windowed(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x less its mean, times the periodic Hann window, along the last axis; the window (N,)): what
    :func:`amplitude_spectrum` and :func:`line_at` both transform (computed once by
    :func:`solver.api.summarise_batch` for both, the same numbers)."""
    x = np.asarray(x, dtype=np.float64)
    window = hann_window(x.shape[-1])  # periodic Hann: exact amplitude at bin frequencies
    xw = x - x.mean(axis=-1, keepdims=True)
    xw *= window  # in place: one temporary of the size of x, not two
    return xw, window


def amplitude_spectrum(x: np.ndarray, dt: float, f_max: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided, Hann-windowed, amplitude-corrected spectrum of ``x`` (..., N) sampled every ``dt`` [s].

    A sine of amplitude A at a bin frequency shows as A. Returns (frequencies (M,) [Hz], amplitudes
    (..., M)) for the bins 0 .. f_max at resolution 1 / (N dt).
    """
    return windowed_spectrum(*hann_windowed(x), dt, f_max)


def windowed_spectrum(xw: np.ndarray, window: np.ndarray, dt: float, f_max: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`amplitude_spectrum` of an already windowed signal ``xw`` (..., N) (:func:`hann_windowed`).
    Magnitudes are taken of the kept bins only (elementwise: the same numbers as of all bins, then cut)."""
    n = xw.shape[-1]
    freqs = np.fft.rfftfreq(n, dt)
    keep = freqs <= f_max * (1.0 + 1e-12)
    m = int(np.count_nonzero(keep))  # keep is a prefix of the bins
    spec = np.abs(np.fft.rfft(xw, axis=-1)[..., :m])
    spec *= 2.0 / window.sum()
    return freqs[:m], spec


def line_at(x: np.ndarray, dt: float, t0: float, freq: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude and phase of the line at exactly ``freq`` [Hz] of ``x`` (..., N) sampled every ``dt`` [s]
    from time ``t0`` [s]: the Hann-weighted DFT at that frequency (physics-spec-realism, outputs),

        A = 2 |sum (x - mean) w e^{-i 2 pi f t}| / sum w,  phase = arg(sum (x - mean) w e^{-i 2 pi f t}),

    so that x = A cos(2 pi f t + phase) gives (A, phase) within the window's leakage. It equals the
    amplitude spectrum of :func:`amplitude_spectrum` at a bin frequency and has no scalloping loss off the
    bins. ``freq`` scalar or broadcastable to ``x.shape[:-1]``.
    """
    return windowed_line(*hann_windowed(x), dt, t0, freq)


def windowed_line(
    xw: np.ndarray, window: np.ndarray, dt: float, t0: float, freq: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`line_at` of an already windowed signal ``xw`` (..., N) (:func:`hann_windowed`).

    The real and imaginary sums are taken apart (two real contractions against cos and sin of the phase,
    shaped like ``freq``) rather than as one complex product the size of ``xw``: 2.5x faster on a batch of 8
    fast-preset cases x 8 channels (42 -> 17 ms), the same numbers to the summation order (~1e-14)."""
    t = t0 + dt * np.arange(xw.shape[-1])
    phase = 2.0 * np.pi * np.asarray(freq, dtype=np.float64)[..., None] * t
    re = np.einsum("...n,...n->...", xw, np.cos(phase))
    im = -np.einsum("...n,...n->...", xw, np.sin(phase))
    return 2.0 * np.hypot(re, im) / window.sum(), np.arctan2(im, re)


def dominant_peak(freqs: np.ndarray, amplitudes: np.ndarray) -> tuple[float, float]:
    """(frequency [Hz], amplitude) of the largest bin above DC."""
    i = int(np.argmax(amplitudes[1:])) + 1
    return float(freqs[i]), float(amplitudes[i])


def spectrum_bins(t_window: float, dt: float, f_max: float) -> int:
    """Number of spectrum bins for an analysis window of ``t_window`` [s]."""
    n = int(round(t_window / dt))
    return int(np.sum(np.fft.rfftfreq(n, dt) <= f_max * (1.0 + 1e-12)))
