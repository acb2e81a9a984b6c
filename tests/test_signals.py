"""Signal statistics against closed forms."""

import numpy as np
import pytest

from solver.signals import amplitude_spectrum, dominant_peak, hann_rms, peak_to_peak, rms, spectrum_bins


def test_rms_and_ptp_of_a_sine_with_offset():
    t = np.arange(100_000) * 1e-5
    x = 3.0 + 2.0 * np.sin(2 * np.pi * 50 * t)
    assert rms(x) == pytest.approx(2.0 / np.sqrt(2), rel=1e-9)
    assert peak_to_peak(x) == pytest.approx(4.0, rel=1e-6)


def test_hann_rms_of_a_sine_with_offset_does_not_depend_on_the_window_start():
    """A sine of amplitude A (plus a harmonic and an offset) over 1 s holding a non-whole number of periods
    (153.79 Hz, the paper's BPFO): the Hann-weighted RMS is sqrt(A^2 + B^2) / sqrt(2) within 1e-6 wherever the
    window starts; the plain RMS misses by up to ~1/(2 pi f T) ~ 1e-3 and moves with the start."""
    dt = 2.5e-5
    t = np.arange(60_000) * dt
    f = 153.79
    x = 3.0 + 2.0 * np.sin(2 * np.pi * f * t + 0.3) + 0.5 * np.sin(4 * np.pi * f * t)
    exact = np.sqrt((2.0**2 + 0.5**2) / 2)
    n = 40_000
    hann = [float(hann_rms(x[i : i + n])) for i in range(0, 20_000, 1_111)]
    plain = [float(rms(x[i : i + n])) for i in range(0, 20_000, 1_111)]
    np.testing.assert_allclose(hann, exact, rtol=1e-6)
    assert (max(plain) - min(plain)) / exact > 1e-4
    assert hann_rms(np.stack([x[:n], 2 * x[:n]]), axis=-1) == pytest.approx([hann[0], 2 * hann[0]], rel=1e-12)
    assert hann_rms(np.stack([x[:n], 2 * x[:n]]).T, axis=0) == pytest.approx([hann[0], 2 * hann[0]], rel=1e-12)


def test_hann_spectrum_is_amplitude_corrected():
    """A sine of amplitude A at a bin frequency shows as A; the axis runs 0..f_max at 1/T."""
    dt = 1e-4
    t = np.arange(10_000) * dt  # 1 s: 1 Hz bins
    x = 0.7 * np.sin(2 * np.pi * 153 * t) + 0.2 * np.cos(2 * np.pi * 410 * t)
    f, a = amplitude_spectrum(x, dt, 1000.0)
    assert f[1] - f[0] == pytest.approx(1.0) and f[-1] == 1000.0 and len(f) == spectrum_bins(1.0, dt, 1000.0)
    assert a[153] == pytest.approx(0.7, rel=1e-9) and a[410] == pytest.approx(0.2, rel=1e-9)
    assert dominant_peak(f, a) == (153.0, pytest.approx(0.7))


def test_spectrum_ignores_the_mean():
    f, a = amplitude_spectrum(np.full(1000, 5.0), 1e-3, 100.0)
    assert np.allclose(a, 0.0)
