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


# -- line sets from the characteristic frequencies (issue 12.5) --------------------------------------


def test_line_set_of_the_paper_bearing_at_3000_rpm_is_the_specs():
    """physics-spec-realism section 2.3, the 6308 of liu2021 at 3000 r/min: f_c = 19.2240 Hz,
    BPFO 153.792, BPFI 246.208, f_b 101.9998 Hz; waviness tones BPFI -+ f_s = 196.21 / 296.21 Hz,
    2 f_b -+ f_c = 184.78 / 223.22 Hz, 4 f_b -+ f_c = 388.78 / 427.22 Hz."""
    from solver.geometry import bearing_constants
    from solver.parameter_sets import liu2021
    from surrogates.spectra import characteristic_lines

    system = liu2021()
    f = bearing_constants(system.bearing, system.material).characteristic_frequencies(3000.0)
    assert f["f_cage"] == pytest.approx(19.2240, abs=1e-4)
    assert f["f_bpfo"] == pytest.approx(153.792, abs=1e-3)
    assert f["f_bpfi"] == pytest.approx(246.208, abs=1e-3)
    assert f["f_ball_spin"] == pytest.approx(101.9998, abs=1e-4)
    lines = dict(characteristic_lines(f, 500.0))
    expected = {
        "1x": 50.0, "cage1": 19.224, "bpfo1": 153.792, "bpfo2": 307.584, "bpfi1": 246.208,
        "bpfi1-1x": 196.208, "bpfi1+1x": 296.208, "ball2": 204.0, "ball2-fc": 184.776, "ball2+fc": 223.224,
        "ball4-fc": 388.775, "ball4+fc": 427.223, "bpfi2-1x": 442.416, "bpfo3": 461.377, "bpfi2": 492.416,
    }  # fmt: skip
    for name, hz in expected.items():
        assert lines[name] == pytest.approx(hz, abs=2e-3), name
    assert all(0 < v <= 500.0 for v in lines.values()) and "bpfi2+1x" not in lines
    freqs = sorted(lines.values())
    assert all(b > a for a, b in zip(freqs, freqs[1:]))  # one line per frequency


def test_joint_fit_recovers_lines_that_share_a_bin():
    """Two lines 0.4 bins apart and a distant one. Two close tones interfere (the magnitude of a sum is
    not the sum of magnitudes), so no magnitude model is exact there; the joint fit shares the bin
    between them, so the decoded peak is the measured one, where fitting each line on its own gives
    both the whole bin (a peak near twice as high). The distant line is recovered exactly."""
    f0 = 100.0
    orders = (1.0, 1.004, 2.5)
    amps = [0.2, 0.1, 0.05]
    freqs, spec = amplitude_spectrum(tones([f0 * o for o in orders], amps), DT, 1000.0)
    basis = HarmonicBasis.for_lines(freqs, ("a", "b", "c"), orders)
    enc = basis.encode(spec[None], np.array([f0]))
    rec = basis.decode(enc, np.array([f0]))[0]
    assert rec.max() == pytest.approx(spec.max(), rel=0.05)
    assert enc[0, 2] == pytest.approx(amps[2], rel=5e-3)
    alone = [HarmonicBasis.for_lines(freqs, ("x",), (o,)) for o in orders[:2]]
    naive = sum(b.decode(b.encode(spec[None], np.array([f0])), np.array([f0]))[0] for b in alone)
    assert naive.max() > 1.5 * spec.max()
    assert HarmonicBasis.from_dict(basis.to_dict()) == basis


def test_line_orders_need_one_bearing_geometry():
    from surrogates.spectra import line_orders

    fs = np.array([20.0, 50.0])
    frame = pd.DataFrame({"f_shaft": fs, "f_cage": 0.38 * fs, "f_bpfo": 3.07 * fs, "f_bpfi": 4.9 * fs,
                          "f_ball_spin": 2.04 * fs})  # fmt: skip
    names, orders = line_orders(frame, 300.0, 1.0)
    assert names[0] == "cage1" and orders[0] == pytest.approx(0.38 / 3.07)
    rng = np.random.default_rng(0)  # the same bearing gives the same orders from any rows (warm refits)
    fs_many = rng.uniform(15.0, 70.0, 50)
    many = pd.DataFrame({c: r * fs_many for c, r in zip(frame.columns, (1.0, 0.38, 3.07, 4.9, 2.04))})
    for rows in (slice(0, 20), slice(10, 50)):
        sub = many.iloc[rows].reset_index(drop=True)
        assert line_orders(sub, 300.0, 20.0 / sub["f_shaft"][0]) == line_orders(many, 300.0, 20.0 / fs_many[0])
    frame.loc[1, "f_cage"] *= 1.01
    with pytest.raises(ValueError, match="f_cage / f_bpfo varies"):
        line_orders(frame, 300.0, 1.0)


def test_line_set_holds_the_peak_of_a_realistic_case_that_the_harmonics_miss():
    """liu2021_realistic (unbalance, waviness, ball-diameter variation) at 2400 r/min: the dominant
    θ̈_x line is the inner-race waviness tone BPFI - f_s = 157 Hz (near the ~150 Hz tilting mode),
    not a ball-pass harmonic (physics-spec-realism 2.3), so the harmonic
    basis decodes the peak elsewhere and leaves most of the energy unexplained, while the
    characteristic line set puts it in the right bin and explains nearly all of it."""
    import solver
    from solver.parameter_sets import fast_settings, liu2021_realistic
    from surrogates import metrics
    from surrogates.spectra import CHARACTERISTIC_COLUMNS, characteristic_lines

    r = solver.simulate(liu2021_realistic(), solver.OperatingPoint(speed_rpm=2400.0), "skf", fast_settings())
    f, s = r.frequencies, r.spectra["theta_x_ddot"][None]
    fb = np.array([r.scalars["f_bpfo"]])
    lines = characteristic_lines({c: r.scalars[c] for c in CHARACTERISTIC_COLUMNS}, float(f[-1]))
    sets = {
        "harmonics": HarmonicBasis.for_axis(f, fb[0]),
        "lines": HarmonicBasis.for_lines(f, tuple(n for n, _ in lines), tuple(v / fb[0] for _, v in lines)),
    }
    peak = {k: metrics.dominant_peak_index(b.decode(b.encode(s, fb), fb))[0] for k, b in sets.items()}
    true = metrics.dominant_peak_index(s)[0]
    assert peak["lines"] == true and peak["harmonics"] != true
    assert f[true] == pytest.approx(r.scalars["f_bpfi"] - r.scalars["f_shaft"], abs=1.0)
    assert sets["lines"].residual_fraction(s, fb)[0] < 0.1 < 0.5 < sets["harmonics"].residual_fraction(s, fb)[0]
