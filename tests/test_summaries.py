"""The compiled window statistics (solver.summaries) against the numpy re-statement of solver.signals and
closed forms."""

import numpy as np
import pytest

from solver.signals import amplitude_spectrum, hann_rms, line_at, peak_to_peak
from solver.summaries import LINE_ANCHOR, SUMMARY_CASES, SUMMARY_TILE, window_summaries

DT = 2.5e-5
T0 = 0.1  # time of the first sample [s], as after the fast preset's settling


def _signals(n_cases: int, n: int, seed: int = 5) -> np.ndarray:
    """(n_cases, 3, n): lines at non-bin frequencies, an offset and noise, different in every case and channel."""
    rng = np.random.default_rng(seed)
    t = T0 + DT * np.arange(n)
    x = np.empty((n_cases, 3, n))
    for k in range(n_cases):
        for ch in range(3):
            f = rng.uniform(20.0, 400.0)
            x[k, ch] = (
                rng.normal(0.0, 3.0)
                + rng.uniform(0.5, 2.0) * np.sin(2 * np.pi * f * t + rng.uniform(0, 6))
                + 0.3 * np.cos(2 * np.pi * 2.37 * f * t)
                + 0.05 * rng.normal(size=n)
            )
    return x


@pytest.mark.parametrize("n", [8 * SUMMARY_TILE, 4000 + SUMMARY_TILE // 2 + 3])  # whole tiles, a partial last tile
def test_summaries_equal_the_numpy_statistics(n):
    """Every output equals solver.signals' definition (same formulas, other summation order) to 1e-12, for
    rows picked in any order (more than one chunk of SUMMARY_CASES), contiguous runs among them; the channels
    are only read."""
    x = _signals(13, n)
    lanes = np.array([10, 0, 3, 4, 5, 6, 8, 7, 11, 12])
    assert lanes.size > SUMMARY_CASES
    f_line = np.linspace(13.7, 300.0, lanes.size)
    work = x.copy()
    freqs, spec, rms, ptp, amp, phase = window_summaries(work, lanes, DT, T0, f_line, 1000.0)
    np.testing.assert_array_equal(work, x)
    for k, e in enumerate(lanes):
        f_ref, s_ref = amplitude_spectrum(x[e], DT, 1000.0)
        np.testing.assert_array_equal(freqs, f_ref)
        np.testing.assert_allclose(spec[k], s_ref, rtol=1e-9, atol=1e-12 * s_ref.max())
        np.testing.assert_allclose(rms[k], hann_rms(x[e]), rtol=1e-12)
        np.testing.assert_array_equal(ptp[k], peak_to_peak(x[e]))
        a_ref, p_ref = line_at(x[e], DT, T0, f_line[k])
        np.testing.assert_allclose(amp[k], a_ref, rtol=1e-10)
        np.testing.assert_allclose(phase[k], p_ref, atol=1e-10)


def test_line_of_a_pure_sine_over_many_anchors():
    """x = A cos(2 pi f t + phi) over 1 s (625 phase anchors): the line gives (A, phi) within the Hann window's
    leakage of the line onto itself (exact at a bin frequency: 1e-12; 1e-6 off the bins at 153.79 Hz)."""
    n = 40_000
    assert n // LINE_ANCHOR > 100
    t = T0 + DT * np.arange(n)
    for f, tol in ((150.0, 1e-12), (153.79, 1e-6)):
        x = np.zeros((1, 1, n))
        x[0, 0] = 0.8 * np.cos(2 * np.pi * f * t + 0.4)
        _, _, _, _, amp, phase = window_summaries(x, np.array([0]), DT, T0, np.array([f]), 1000.0)
        assert amp[0, 0] == pytest.approx(0.8, rel=max(tol, 1e-12))
        assert phase[0, 0] == pytest.approx(0.4, abs=max(tol, 1e-12))


@pytest.mark.parametrize(
    "special",
    [
        {5: np.nan},  # a NaN: numpy's max - min is NaN
        {5: np.inf, 900: -np.inf},  # both infinities: the sum is NaN, the peak-to-peak infinite
        {SUMMARY_TILE + 7: np.inf},  # one infinity in the second tile
        {3: np.inf, 4: np.inf},  # only +inf: inf - inf
    ],
)
def test_peak_to_peak_of_non_finite_rows_is_numpys(special):
    """The peak-to-peak, taken tile by tile inside the compiled pass, keeps numpy.ptp's answer for rows holding
    NaN or infinities (a case's channels are finite when it succeeded; this keeps the definition exact)."""
    x = _signals(1, 3 * SUMMARY_TILE)
    for i, v in special.items():
        x[0, 1, i] = v
    ref = peak_to_peak(x[0])
    with np.errstate(invalid="ignore"):
        _, _, _, ptp, _, _ = window_summaries(x.copy(), np.array([0]), DT, T0, np.array([50.0]), 1000.0)
    np.testing.assert_array_equal(ptp[0], ref)
