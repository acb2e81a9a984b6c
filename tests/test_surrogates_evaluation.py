"""Evaluation against known predictions, target checks and the written report."""

import json

import numpy as np
import pytest

from surrogates.evaluation import EvaluationSummary, Targets, check_targets, evaluate
from surrogates.models.base import Surrogate
from surrogates.synthetic import synthetic_dataset

from .test_surrogates_common import tiny_mlp


class Scaled(Surrogate):
    """A stand-in 'model' that answers truth × factor: every relative error is |factor - 1|."""

    architecture = "scaled"

    def __init__(self, data, factor=1.1):
        self.data = data
        self.factor = factor

    def _fit(self, features, ylog, data):
        pass

    def _predict_log(self, features):
        return np.log(self.data.frame[list(self.target_names_)].to_numpy()) + np.log(self.factor)

    def _predict_log_std(self, features):
        return self._predict_log(features), np.full((len(features), len(self.target_names_)), 0.05)


@pytest.fixture(scope="module")
def data():
    return synthetic_dataset(40, seed=4)


def test_metrics_of_a_known_prediction(data):
    m = Scaled(data, 1.1).fit(data)
    r = evaluate(m, data, level=0.9)
    s = r.summary.scalars["rms_theta_x_ddot"]
    assert s["all"]["median_rel_error"] == pytest.approx(0.1)
    assert s["all"]["p95_rel_error"] == pytest.approx(0.1)
    # the interval is mean ± 1.645 · 0.05 in ln: ln 1.1 = 0.0953 > 0.0822, so nothing is covered
    assert s["all"]["coverage"] == 0.0
    assert set(s["by_friction_model"]) == {"none", "skf"}
    assert s["by_friction_model"]["skf"]["n"] == 20
    assert r.cases["relerr_rms_theta_x_ddot"].to_numpy() == pytest.approx(0.1)


def test_coverage_when_the_truth_is_inside(data):
    m = Scaled(data, 1.05).fit(data)  # ln 1.05 = 0.0488 < 0.0822
    assert evaluate(m, data).summary.scalars["ptp_theta_x_ddot"]["all"]["coverage"] == 1.0


def test_targets_pass_and_fail():
    summary = {
        "level": 0.9,
        "spectra": {"theta_x_ddot": {"all": {"peak_same_bin_rate": 0.96}}},
        "scalars": {"rms_theta_x_ddot": {"all": {"median_rel_error": 0.019, "p95_rel_error": 0.081, "coverage": 0.97}}},
        "baselines": {"gp": {"scalars": {"rms_theta_x_ddot": {"median_rel_error": 0.02, "p95_rel_error": 0.05}}}},
    }
    got = {t["target"]: t["pass"] for t in check_targets(summary, Targets())}
    assert got == {
        "rms_theta_x_ddot median relative error": True,
        "rms_theta_x_ddot 95th percentile relative error": False,
        "rms_theta_x_ddot 90% interval coverage": False,
        "theta_x_ddot dominant peak in the right bin": True,
        "rms_theta_x_ddot median rel error vs gp": True,
        "rms_theta_x_ddot p95 rel error vs gp": False,
    }


def test_spectral_metrics_regimes_baselines_and_report(tmp_path, data):
    from pipelines.evaluation_report import write_report
    from surrogates import make_model

    model = tiny_mlp(max_epochs=60).fit(data)
    base = make_model("hgb", max_iter=20).fit(data)
    r = evaluate(model, data, baselines={"hgb": base})
    spec = r.summary.spectra["theta_x_ddot"]
    # the synthetic spectra are pure lines: their own encoding reproduces them
    assert spec["representation"]["peak_same_bin_rate"] == 1.0
    assert spec["representation"]["lsd_db"]["max"] < 0.5
    assert r.summary.regimes["contact_loss"]["n"] == 0
    assert r.summary.regimes["non_periodic"]["n"] == 0
    assert "hgb" in r.summary.baselines
    assert any("vs hgb" in t.target for t in r.summary.targets)

    path = write_report(r, tmp_path)
    text = path.read_text()
    assert "## Targets" in text and "## Spectra" in text and "## Irregular physics" in text
    for png in ("scatter.png", "error_vs_inputs.png", "spectra_theta_x_ddot.png"):
        assert (tmp_path / png).stat().st_size > 1000 and png in text
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["scalars"]["rms_theta_x_ddot"]["all"]["median_rel_error"] == pytest.approx(
        r.summary.scalars["rms_theta_x_ddot"]["all"]["median_rel_error"]
    )
    assert len((tmp_path / "cases.csv").read_text().splitlines()) == len(data) + 1


def test_summary_is_typed_and_round_trips(data):
    """Issue 9.5: the evaluation summary is a typed contract; its plain form validates back to it."""
    m = Scaled(data, 1.1).fit(data)
    s = evaluate(m, data, name="scaled-1.1").summary
    assert isinstance(s, EvaluationSummary) and s.model.name == "scaled-1.1" and s.model.n_train_cases == 40
    assert s.fresh.n_cases == 40 and s.fresh.per_friction_model == {"none": 20, "skf": 20}
    assert s.figure("rms_theta_x_ddot", "median_rel_error") == pytest.approx(0.1)
    assert s.figure("rms_theta_x_ddot", "n", "skf") == 20 and s.figure("nothing", "n") is None
    assert s.mean_figure(["rms_theta_x_ddot", "ptp_theta_x_ddot"], "p95_rel_error") == pytest.approx(0.1)
    assert s.mean_figure(["rms_theta_x_ddot", "nothing"], "p95_rel_error") is None
    rms = next(t for t in s.targets if t.target == "rms_theta_x_ddot median relative error")
    assert rms.rule == "<=" and rms.threshold == 0.02 and not rms.passed
    plain = s.to_dict()
    again = EvaluationSummary.from_dict(json.loads(json.dumps(plain)))  # NaN != NaN: compare the JSON
    assert again.model == s.model and again.targets == s.targets and json.dumps(again.to_dict()) == json.dumps(plain)
    assert s["targets"] == plain["targets"] and plain["targets"][0]["pass"] in (True, False)
    del plain["regimes"]
    with pytest.raises(ValueError, match="evaluation summary lacks regimes"):
        EvaluationSummary.from_dict(plain)
    with pytest.raises(ValueError, match="level = 1.5 must lie in"):
        EvaluationSummary.from_dict({**s.to_dict(), "level": 1.5})
