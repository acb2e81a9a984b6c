"""Order-domain spectra: the Hann kernel, encoding lines and mapping them back onto the axis."""

import numpy as np
import pandas as pd
import pytest

from solver.signals import amplitude_spectrum
from surrogates.data import from_arrays
from surrogates.spectra import BaseFrequency, HarmonicBasis, hann_kernel

DT, N = 5e-5, 20000  # 1 s window: 1 Hz bins, as the solver's fast preset


def tones(freqs, amps):
    t = np.arange(N) * DT
    return sum(a * np.sin(2 * np.pi * f * t + 0.3 * i) for i, (f, a) in enumerate(zip(freqs, amps)))


def test_hann_kernel_by_hand():
    np.testing.assert_allclose(hann_kernel(np.array([0.0, 1.0, -1.0, 2.0, 3.0])), [1, 0.5, 0.5, 0, 0], atol=1e-15)
    np.testing.assert_allclose(hann_kernel(np.array([0.5])), [(2 / np.pi) / 0.75])


@pytest.mark.parametrize("f_base", [51.26, 153.79, 100.0])
def test_lines_between_bins_are_recovered_and_mapped_back(f_base):
    amps = [0.3, 0.05, 0.01]
    freqs, spec = amplitude_spectrum(tones([f_base, 2 * f_base, 3 * f_base], amps), DT, 1000.0)
    basis = HarmonicBasis.for_axis(freqs, f_base)
    enc = basis.encode(spec[None], np.array([f_base]))
    np.testing.assert_allclose(enc[0, :3], amps, rtol=2e-3)
    rec = basis.decode(enc, np.array([f_base]))[0]
    # everything but the DC leakage of the finite window is reproduced
    assert np.max(np.abs(rec[2:] - spec[2:])) < 1e-3 * amps[0]
    assert np.argmax(rec[1:]) == np.argmax(spec[1:])


def test_lines_off_the_axis_are_nan_and_ignored():
    basis = HarmonicBasis(1.0, 1001, 8)
    fb = np.array([300.0])
    assert basis.valid(fb).tolist() == [[True, True, True, False, False, False, False, False]]
    enc = basis.encode(np.zeros((1, 1001)), fb)
    assert np.isnan(enc[0, 3:]).all()
    assert np.isfinite(basis.decode(enc, fb)).all()


def test_residual_fraction_tells_harmonic_from_non_harmonic_content():
    fb = 120.0
    freqs, harmonic = amplitude_spectrum(tones([fb, 2 * fb], [1.0, 0.2]), DT, 1000.0)
    _, off = amplitude_spectrum(tones([fb, 1.5 * fb], [1.0, 0.5]), DT, 1000.0)
    basis = HarmonicBasis.for_axis(freqs, fb)
    r = basis.residual_fraction(np.stack([harmonic, off]), np.array([fb, fb]))
    assert r[0] < 1e-5
    assert r[1] == pytest.approx(0.25 / 1.25, rel=0.05)


def test_axis_must_be_uniform_from_zero():
    with pytest.raises(ValueError, match="uniform"):
        HarmonicBasis.for_axis(np.array([1.0, 2.0, 3.0]), 10.0)
    with pytest.raises(ValueError, match="> 0"):
        HarmonicBasis.for_axis(np.arange(11.0), 0.0)


def _data(speed, fb):
    frame = pd.DataFrame({"operating.speed_rpm": speed, "friction_model": "none", "f_bpfo": fb})
    return from_arrays(
        frame,
        None,
        None,
        {"inputs": ["operating.speed_rpm"], "parameter_ranges": {"operating.speed_rpm": [1000, 4000]}},
    )


def test_base_frequency_is_the_exact_bpfo_order():
    speed = np.array([1000.0, 2500.0, 4000.0])
    base = BaseFrequency.fit(_data(speed, 3.0758 * speed / 60))
    assert base.ratio == pytest.approx(3.0758, rel=1e-12)
    assert base.minimum({"operating.speed_rpm": (1000.0, 4000.0)}) == pytest.approx(3.0758 * 1000 / 60)
    np.testing.assert_allclose(base({"operating.speed_rpm": np.array([3000.0])}), [3.0758 * 50])


def test_base_frequency_refuses_a_varying_order():
    speed = np.array([1000.0, 2500.0, 4000.0])
    with pytest.raises(ValueError, match="not proportional to speed"):
        BaseFrequency.fit(_data(speed, np.array([3.0, 3.1, 3.2]) * speed / 60))
