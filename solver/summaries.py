"""Window statistics of a batch's stored channels: one compiled pass per case and channel, then the FFT.

For each case and channel (``channels`` (B, C, N), as the integrator stores them),
:func:`window_pass` reads the window twice:

1. the plain sum and the Hann-weighted sum;
2. the Hann-weighted squared deviation about the Hann-weighted mean (the RMS output), and the windowed
   signal (x - mean) w, written over the samples, with its DFT at the case's own 1x frequency.

The spectrum is then the FFT of the overwritten rows, and the peak-to-peak is taken before, by numpy
(its min/max reductions vectorise; numba's do not without the ``nnan`` flag the kernels leave out).

The definitions are those of :mod:`solver.signals` (:func:`~solver.signals.hann_rms`,
:func:`~solver.signals.peak_to_peak`, :func:`~solver.signals.hann_windowed`,
:func:`~solver.signals.windowed_line`), which stay the numpy re-statement the tests compare with. Done
there, the statistics took four passes and temporaries the size of the channels, and the 1x line two
trigonometric calls per sample: 0.25 s of a 64-case fast batch whose kernel takes 1.2 s. Here the sums
are taken per tile of :data:`SUMMARY_TILE` samples and then added (a tile's error growth, not the
window's), and the line's phase is advanced by rotation between exact values every
:data:`LINE_ANCHOR` samples (error ~ LINE_ANCHOR ulp), as the kernel advances the cage phase.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.fft

from .jit import kernel
from .signals import hann_window

SUMMARY_CASES = 8  # cases whose spectra are computed together (the FFT's temporaries; memory, not numbers)
SUMMARY_TILE = 512  # samples per partial sum
LINE_ANCHOR = 64  # samples between exact evaluations of the 1x line's phase

# the statistics of ``out`` (K, C, N_SUMMARY)
SUM_RMS = 0  # Hann-weighted RMS about the Hann-weighted mean [channel unit]
SUM_RE = 1  # sum (x - mean) w cos(2 pi f t)
SUM_IM = 2  # -sum (x - mean) w sin(2 pi f t)
N_SUMMARY = 3


@kernel
def window_pass(x, window, dt, t0, freq, out):
    """Statistics of every row of ``x`` (K, C, N), which is overwritten by the windowed signal less its
    plain mean, (x - mean) w.

    ``window`` (N,) the periodic Hann window; ``dt`` [s] the sampling step, ``t0`` [s] the time of the
    first sample; ``freq`` (K,) [Hz] each case's line frequency. Writes ``out`` (K, C, N_SUMMARY)."""
    n = x.shape[2]
    nt = n // SUMMARY_TILE
    w_total = 0.0
    for i in range(n):
        w_total += window[i]
    cs = np.empty(n)
    sn = np.empty(n)
    for k in range(x.shape[0]):
        omega = 2.0 * math.pi * freq[k]
        cr = math.cos(omega * dt)
        sr = math.sin(omega * dt)
        a = 1.0
        b = 0.0
        for i in range(n):
            if i % LINE_ANCHOR == 0:
                phase = omega * (t0 + i * dt)
                a = math.cos(phase)
                b = math.sin(phase)
            cs[i] = a
            sn[i] = b
            a, b = a * cr - b * sr, b * cr + a * sr
        for ch in range(x.shape[1]):
            row = x[k, ch]
            total = 0.0
            w_sum = 0.0
            for t in range(nt + 1):
                # slices with a start >= 0 and a counted loop: no negative-index wraparound, so LLVM vectorises
                o = t * SUMMARY_TILE
                m = SUMMARY_TILE if t < nt else n - o
                xs = row[o : o + m]
                ws = window[o : o + m]
                part = 0.0
                w_part = 0.0
                for i in range(m):
                    part += xs[i]
                    w_part += ws[i] * xs[i]
                total += part
                w_sum += w_part
            mean = total / n
            w_mean = w_sum / w_total
            sq = 0.0
            re = 0.0
            im = 0.0
            for t in range(nt + 1):
                o = t * SUMMARY_TILE
                m = SUMMARY_TILE if t < nt else n - o
                xs = row[o : o + m]
                ws = window[o : o + m]
                cst = cs[o : o + m]
                snt = sn[o : o + m]
                sq_part = 0.0
                re_part = 0.0
                im_part = 0.0
                for i in range(m):
                    d = xs[i] - w_mean
                    sq_part += ws[i] * d * d
                    v = (xs[i] - mean) * ws[i]
                    xs[i] = v
                    re_part += v * cst[i]
                    im_part -= v * snt[i]
                sq += sq_part
                re += re_part
                im += im_part
            out[k, ch, SUM_RMS] = math.sqrt(sq / w_total)
            out[k, ch, SUM_RE] = re
            out[k, ch, SUM_IM] = im


def window_summaries(
    channels: np.ndarray, rows: np.ndarray, dt: float, t0: float, f_line: np.ndarray, f_max: float
) -> tuple[np.ndarray, ...]:
    """Spectra and statistics of the cases ``channels[rows]`` (``channels`` (B, C, N) float64, C-contiguous;
    ``rows`` (K,)). **Those rows are scratch afterwards** (a run of consecutive rows is windowed in place);
    the other rows are not touched.

    ``f_line`` (K,) [Hz] each case's 1x frequency. Returns (frequencies (M,) [Hz] of the bins 0 .. f_max,
    amplitude spectra (K, C, M) as :func:`solver.signals.amplitude_spectrum`, Hann RMS (K, C), peak-to-peak
    (K, C), 1x line amplitude (K, C) and phase (K, C) [rad] as :func:`solver.signals.line_at`)."""
    rows = np.asarray(rows, dtype=np.int64)
    f_line = np.asarray(f_line, dtype=np.float64)
    n_ch, n = channels.shape[1], channels.shape[2]
    window = hann_window(n)
    w_total = window.sum()
    freqs = np.fft.rfftfreq(n, dt)
    m = int(np.count_nonzero(freqs <= f_max * (1.0 + 1e-12)))  # a prefix of the bins
    k = rows.size
    spectra = np.empty((k, n_ch, m))
    ptp = np.empty((k, n_ch))
    stats = np.empty((k, n_ch, N_SUMMARY))
    for a in range(0, k, SUMMARY_CASES):
        part = rows[a : a + SUMMARY_CASES]
        b = a + part.size
        contiguous = bool(np.all(np.diff(part) == 1))
        x = channels[part[0] : part[-1] + 1] if contiguous else channels[part]  # a view, or a copy
        ptp[a:b] = x.max(axis=-1) - x.min(axis=-1)
        window_pass(x, window, dt, t0, f_line[a:b], stats[a:b])
        # scipy's pocketfft: numpy's numbers (the same transform), 25-35 % faster over a batch's rows
        spectra[a:b] = np.abs(scipy.fft.rfft(x, axis=-1)[..., :m])
    spectra *= 2.0 / w_total
    amp = 2.0 * np.hypot(stats[..., SUM_RE], stats[..., SUM_IM]) / w_total
    phase = np.arctan2(stats[..., SUM_IM], stats[..., SUM_RE])
    return freqs[:m], spectra, stats[..., SUM_RMS].copy(), ptp, amp, phase
