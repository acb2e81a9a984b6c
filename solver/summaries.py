"""Window statistics of a batch's stored channels: one compiled pass per case and channel, then the FFT.

For each case and channel (``channels`` (B, C, N), as the integrator stores them),
:func:`window_pass` reads the window twice:

1. the plain sum and the Hann-weighted sum, and the maximum and minimum (the peak-to-peak output);
2. the Hann-weighted squared deviation about the Hann-weighted mean (the RMS output), and the windowed
   signal (x - mean) w, written to a scratch row, with its DFT at the case's own 1x frequency.

The spectrum is then the FFT of the scratch rows. The channels are only read.

Each pass reads a row tile by tile (:data:`SUMMARY_TILE` samples, 4 kB): the sums of a tile are one
vectorised loop, its maximum and minimum a second, scalar loop over the same tile, from the first-level
cache (numba's min/max reductions do not vectorise without the ``nnan`` flag the kernels leave out). Taken by
numpy after the kernel, the peak-to-peak was two more passes over the batch's channels from memory: for a
64-case fast batch the pass and numpy's peak-to-peak took 44-49 ms, the pass with its own 34-36 ms.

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

SUMMARY_CASES = 1  # cases windowed and transformed together (a fast case: 2.5 MB of scratch, in the cache)
SUMMARY_TILE = 512  # samples per partial sum
LINE_ANCHOR = 64  # samples between exact evaluations of the 1x line's phase

# the statistics of ``out`` (K, C, N_SUMMARY)
SUM_RMS = 0  # Hann-weighted RMS about the Hann-weighted mean [channel unit]
SUM_RE = 1  # sum (x - mean) w cos(2 pi f t)
SUM_IM = 2  # -sum (x - mean) w sin(2 pi f t)
SUM_PTP = 3  # max - min [channel unit] (NaN if the row holds a NaN, as numpy.ptp)
N_SUMMARY = 4


@kernel
def window_pass(x, rows, window, dt, t0, freq, out, xw):
    """Statistics of the cases ``x[rows]`` (``x`` (B, C, N), N >= 1; ``rows`` (K,)), and their windowed signal
    less its plain mean, (x - mean) w, into ``xw`` (K, C, N); ``x`` is only read.

    ``window`` (N,) the periodic Hann window; ``dt`` [s] the sampling step, ``t0`` [s] the time of the
    first sample; ``freq`` (K,) [Hz] each case's line frequency. Writes ``out`` (K, C, N_SUMMARY)."""
    n = x.shape[2]
    nt = n // SUMMARY_TILE
    w_total = 0.0
    for i in range(n):
        w_total += window[i]
    cs = np.empty(n)
    sn = np.empty(n)
    for k in range(rows.shape[0]):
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
            row = x[rows[k], ch]
            dst = xw[k, ch]
            total = 0.0
            w_sum = 0.0
            hi = -math.inf
            lo = math.inf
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
                for i in range(m):  # a loop of its own: in the loop above it would keep the sums from vectorising
                    v = xs[i]
                    hi = v if v > hi else hi
                    lo = v if v < lo else lo
                total += part
                w_sum += w_part
            ptp = hi - lo
            if total != total:  # a NaN in the row (or +inf and -inf): numpy's max - min is NaN only for a NaN
                for i in range(n):
                    if row[i] != row[i]:
                        ptp = math.nan
            mean = total / n
            w_mean = w_sum / w_total
            sq = 0.0
            re = 0.0
            im = 0.0
            for t in range(nt + 1):
                o = t * SUMMARY_TILE
                m = SUMMARY_TILE if t < nt else n - o
                xs = row[o : o + m]
                ds = dst[o : o + m]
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
                    ds[i] = v
                    re_part += v * cst[i]
                    im_part -= v * snt[i]
                sq += sq_part
                re += re_part
                im += im_part
            out[k, ch, SUM_RMS] = math.sqrt(sq / w_total)
            out[k, ch, SUM_RE] = re
            out[k, ch, SUM_IM] = im
            out[k, ch, SUM_PTP] = ptp


def window_summaries(
    channels: np.ndarray, rows: np.ndarray, dt: float, t0: float, f_line: np.ndarray, f_max: float
) -> tuple[np.ndarray, ...]:
    """Spectra and statistics of the cases ``channels[rows]`` (``channels`` (B, C, N) float64, C-contiguous,
    only read; ``rows`` (K,)).

    ``f_line`` (K,) [Hz] each case's 1x frequency. Returns (frequencies (M,) [Hz] of the bins 0 .. f_max,
    amplitude spectra (K, C, M) as :func:`solver.signals.amplitude_spectrum`, Hann RMS (K, C), peak-to-peak
    (K, C), 1x line amplitude (K, C) and phase (K, C) [rad] as :func:`solver.signals.line_at`).

    The windowed signals go to a scratch array of :data:`SUMMARY_CASES` cases, reused for every chunk, so
    that it stays in the cache for the FFT: windowed in place, the channels (164 MB for 64 fast cases) were
    all written back to memory."""
    rows = np.asarray(rows, dtype=np.int64)
    f_line = np.asarray(f_line, dtype=np.float64)
    n_ch, n = channels.shape[1], channels.shape[2]
    window = hann_window(n)
    w_total = window.sum()
    freqs = np.fft.rfftfreq(n, dt)
    m = int(np.count_nonzero(freqs <= f_max * (1.0 + 1e-12)))  # a prefix of the bins
    k = rows.size
    spectra = np.empty((k, n_ch, m))
    stats = np.empty((k, n_ch, N_SUMMARY))
    scratch = np.empty((min(k, SUMMARY_CASES), n_ch, n))
    for a in range(0, k, SUMMARY_CASES):
        part = rows[a : a + SUMMARY_CASES]
        b = a + part.size
        xw = scratch[: part.size]
        window_pass(channels, part, window, dt, t0, f_line[a:b], stats[a:b], xw)
        # scipy's pocketfft: numpy's numbers (the same transform)
        spectra[a:b] = np.abs(scipy.fft.rfft(xw, axis=-1)[..., :m])
    spectra *= 2.0 / w_total
    amp = 2.0 * np.hypot(stats[..., SUM_RE], stats[..., SUM_IM]) / w_total
    phase = np.arctan2(stats[..., SUM_IM], stats[..., SUM_RE])
    return freqs[:m], spectra, stats[..., SUM_RMS].copy(), stats[..., SUM_PTP].copy(), amp, phase
