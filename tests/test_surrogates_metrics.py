"""Metrics against values computed by hand."""

import numpy as np
import pytest

from surrogates import metrics


def test_r2_by_hand():
    # residuals 0, 0, 1 -> 1; deviations from the mean 2: -1, 0, 1 -> 2
    assert metrics.r2_score([1, 2, 3], [1, 2, 4]) == pytest.approx(0.5)
    assert np.isnan(metrics.r2_score([2, 2], [1, 3]))


def test_relative_error_summary_by_hand():
    y = np.ones(5)
    p = np.array([1.1, 0.9, 1.0, 1.2, 1.0])
    s = metrics.error_summary(y, p)
    # sorted errors 0, 0, 0.1, 0.1, 0.2: median 0.1; p95 at rank 3.8 -> 0.1 + 0.8 * 0.1
    assert s["median_rel_error"] == pytest.approx(0.1)
    assert s["p95_rel_error"] == pytest.approx(0.18)
    assert s["max_rel_error"] == pytest.approx(0.2)
    assert s["n"] == 5


def test_log_r2_is_computed_on_log10_values():
    y = np.array([1e-6, 1e-3, 1.0])
    p = np.array([1e-6, 1e-2, 1.0])  # log10: -6, -2, 0 against -6, -3, 0
    ss_res, ss_tot = 1.0, ((-6 + 3) ** 2 + 0 + 3**2)
    assert metrics.error_summary(y, p)["r2_log10"] == pytest.approx(1 - ss_res / ss_tot)


def test_interval_coverage_by_hand():
    assert metrics.interval_coverage([1, 2, 3, 4], [0, 2.5, 2, 3], [2, 3, 4, 5]) == 0.75


def test_peak_errors_by_hand():
    f = np.arange(6) * 10.0
    true = np.array([[9, 1, 5, 2, 0, 0], [0, 1, 2, 8, 1, 0]], dtype=float)  # DC ignored: peaks at 20 and 30 Hz
    pred = np.array([[0, 1, 4, 2, 0, 0], [0, 9, 2, 6, 1, 0]], dtype=float)  # peaks at 20 and 10 Hz
    e = metrics.peak_errors(f, true, pred)
    assert e["same_bin"].tolist() == [True, False]
    np.testing.assert_allclose(e["freq_error_hz"], [0.0, 20.0])
    np.testing.assert_allclose(e["amp_rel_error"], [1 / 5, 1 / 8])


def test_log_spectral_distance_by_hand():
    true = np.array([[0.0, 1.0, 0.5, 0.25]])
    assert metrics.log_spectral_distance(true, 2 * true)[0] == pytest.approx(20 * np.log10(2))
    # below the floor (here -6.02 dB under the peak) nothing counts: only bin 1 differs by 6.02 dB
    pred = np.array([[0.0, 2.0, 0.5, 0.0]])
    got = metrics.log_spectral_distance(true, pred, floor_db=-20 * np.log10(2))
    assert got[0] == pytest.approx(np.sqrt((20 * np.log10(2)) ** 2 / 3))


def test_distribution():
    d = metrics.distribution(np.arange(101.0))
    assert (d["median"], d["p95"], d["max"], d["n"]) == (50.0, 95.0, 100.0, 101)
