"""Signal statistics: RMS, peak-to-peak, amplitude spectrum, dominant peak."""

from __future__ import annotations

import numpy as np


def rms(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """Root mean square of the signal less its mean, along ``axis``."""
    x = np.asarray(x, dtype=np.float64)
    return np.sqrt(np.mean((x - x.mean(axis=axis, keepdims=True)) ** 2, axis=axis))


def peak_to_peak(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """max - min along ``axis``."""
    return np.ptp(np.asarray(x), axis=axis)


def amplitude_spectrum(x: np.ndarray, dt: float, f_max: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided, Hann-windowed, amplitude-corrected spectrum of ``x`` (..., N) sampled every ``dt`` [s].

    A sine of amplitude A at a bin frequency shows as A. Returns (frequencies (M,) [Hz], amplitudes
    (..., M)) for the bins 0 .. f_max at resolution 1 / (N dt).
    """
    x = np.asarray(x, dtype=np.float64)
    n = x.shape[-1]
    window = np.hanning(n + 1)[:-1]     # periodic Hann: exact amplitude at bin frequencies
    xw = x - x.mean(axis=-1, keepdims=True)
    xw *= window                        # in place: one temporary of the size of x, not two
    spec = np.abs(np.fft.rfft(xw, axis=-1))
    spec *= 2.0 / window.sum()
    freqs = np.fft.rfftfreq(n, dt)
    keep = freqs <= f_max * (1.0 + 1e-12)
    return freqs[keep], spec[..., keep]


def dominant_peak(freqs: np.ndarray, amplitudes: np.ndarray) -> tuple[float, float]:
    """(frequency [Hz], amplitude) of the largest bin above DC."""
    i = int(np.argmax(amplitudes[1:])) + 1
    return float(freqs[i]), float(amplitudes[i])


def spectrum_bins(t_window: float, dt: float, f_max: float) -> int:
    """Number of spectrum bins for an analysis window of ``t_window`` [s]."""
    n = int(round(t_window / dt))
    return int(np.sum(np.fft.rfftfreq(n, dt) <= f_max * (1.0 + 1e-12)))
