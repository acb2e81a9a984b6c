"""Calibration curves per regime (issue 12.6): observed coverage at nominal levels, checked by hand."""

from dataclasses import replace

import numpy as np
import pytest

from surrogates.evaluation import CALIBRATION_LEVELS, calibration_curve, evaluate
from surrogates.models.base import Surrogate
from surrogates.synthetic import synthetic_dataset

OFFSETS = np.array([0.1, -0.5, 1.0, -1.5, 2.0])  # ln(pred) - ln(true) per case, cycled; std = 1


class Offset(Surrogate):
    """A stand-in model: ln y + OFFSETS[i % 5], predictive std of ln y 1, so case i's standardised
    error is |OFFSETS[i % 5]|."""

    architecture = "offset"

    def __init__(self, data=None):
        self.data = data

    def _fit(self, features, ylog, data):
        pass

    def _predict_log(self, features):
        off = np.resize(OFFSETS, len(features))[:, None]
        return np.log(self.data.frame[list(self.target_names_)].to_numpy()) + off

    def _predict_log_std(self, features):
        return self._predict_log(features), np.ones((len(features), len(self.target_names_)))


def test_calibration_curve_by_hand():
    # z quantiles of the central intervals: 50 % 0.674, 60 % 0.842, 70 % 1.036, 80 % 1.282, 90 % 1.645, 95 % 1.960
    z = np.array([0.1, 0.5, 1.0, 1.5, 2.0])
    assert CALIBRATION_LEVELS == (0.5, 0.6, 0.7, 0.8, 0.9, 0.95)
    assert calibration_curve(z) == pytest.approx([0.4, 0.4, 0.6, 0.6, 0.8, 0.8])
    assert np.isnan(calibration_curve(np.array([]))).all()


def test_evaluation_reports_the_calibration_per_regime(tmp_path):
    data = synthetic_dataset(40, seed=4)
    frame = data.frame.copy()
    loss = np.arange(len(frame)) % 5 >= 3  # contact loss exactly where |offset| is 1.5 or 2.0
    frame["unloaded_fraction_left"] = np.where(loss, 0.2, 0.0)
    frame["unloaded_fraction_right"] = 0.0
    data = replace(data, frame=frame)
    r = evaluate(Offset(data).fit(data), data, level=0.9)
    t = "rms_theta_x_ddot"
    c = r.summary.scalars[t]["calibration"]
    assert c["levels"] == list(CALIBRATION_LEVELS)
    assert c["observed"] == pytest.approx([0.4, 0.4, 0.6, 0.6, 0.8, 0.8])
    assert r.summary.scalars[t]["all"]["coverage"] == pytest.approx(0.8)  # the same as the 90 % level
    cl = r.summary.regimes["contact_loss"]
    assert cl["n"] == 16
    assert cl["calibration"][t]["inside"] == pytest.approx([0, 0, 0, 0, 0.5, 0.5])  # z 1.5, 2.0
    assert cl["calibration"][t]["outside"] == pytest.approx([2 / 3, 2 / 3, 1, 1, 1, 1])  # z 0.1, 0.5, 1.0

    from pipelines.evaluation_report import binned_p95, write_report

    report = write_report(r, tmp_path / "ev")
    text = report.read_text()
    assert "calibration.png" in text and (tmp_path / "ev" / "calibration.png").is_file()
    assert "| contact_loss | 16 | 0.00 % | 0.00 % | 0.00 % | 0.00 % | 50.00 % | 50.00 % |" in text
    assert (tmp_path / "ev" / "error_vs_inputs.png").is_file()
    edges, p95 = binned_p95(np.arange(12.0), np.r_[np.ones(6), 3 * np.ones(6)], n_bins=2)
    assert edges.tolist() == [0.0, 5.5, 11.0] and p95.tolist() == [1.0, 3.0]
