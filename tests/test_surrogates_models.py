"""Models: determinism under a seed, exact save/load, a known answer, the interface's errors."""

import numpy as np
import pandas as pd
import pytest
from sklearn.base import clone

from surrogates import ExtrapolationWarning, make_model
from surrogates.models import available_architectures, get_architecture
from surrogates.models.ensemble import EnsembleSurrogate
from surrogates.models.hgb import export_forest, predict_forest
from surrogates.synthetic import synthetic_dataset

from .test_surrogates_common import tiny_mlp


@pytest.fixture(scope="module")
def data():
    return synthetic_dataset(160, seed=1)


@pytest.fixture(scope="module")
def test_data():
    return synthetic_dataset(80, seed=2)


@pytest.fixture(scope="module")
def mlp(data):
    return tiny_mlp(seed=3).fit(data)


def test_registry_knows_the_four_architectures_and_names_them_on_error():
    assert set(available_architectures()) >= {"mlp", "ensemble", "gp", "hgb"}
    with pytest.raises(KeyError, match=r"unknown surrogate architecture 'cnn'; known: \['mlp'"):
        get_architecture("cnn")
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['depth'\].*valid: \[.*'hidden'"):
        make_model("mlp", depth=3)


def test_init_stores_hyperparameters_untouched_and_fit_validates_them(data):
    m = make_model("mlp", hidden=[8, 8], learning_rate=-1.0)
    assert m.get_params()["hidden"] == [8, 8] and m.get_params()["learning_rate"] == -1.0
    assert not any(k.endswith("_") for k in vars(m))
    with pytest.raises(ValueError, match=r"MLPSurrogate.learning_rate = -1.0; must be a number in \(0, 10\]"):
        m.fit(data)
    with pytest.raises(ValueError, match="MLPSurrogate.activation = 'swish'"):
        tiny_mlp(activation="swish").fit(data)
    with pytest.raises(ValueError, match="EnsembleSurrogate.n_members = 1"):
        make_model("ensemble", n_members=1).fit(data)


def test_training_is_deterministic_under_a_seed(data, mlp):
    again = tiny_mlp(seed=3).fit(data)
    other = tiny_mlp(seed=4).fit(data)
    X = data.input_frame()
    np.testing.assert_array_equal(again.predict(X), mlp.predict(X))
    np.testing.assert_array_equal(again.predict_spectra(X), mlp.predict_spectra(X))
    assert not np.array_equal(other.predict(X), mlp.predict(X))
    assert again.history_ == mlp.history_


def test_training_leaves_the_global_torch_rng_alone(data):
    import torch

    torch.manual_seed(123)
    expected = torch.rand(3)
    torch.manual_seed(123)
    tiny_mlp(max_epochs=2).fit(data)
    assert torch.equal(torch.rand(3), expected)


def test_history_has_losses_learning_rate_and_early_stopping(data):
    m = tiny_mlp(max_epochs=400, patience=5, learning_rate=0.05).fit(data)
    h = m.history_
    assert {"epoch", "train_loss", "lr", "val_loss_scalar", "val_loss_spectral"} <= set(h[0])
    assert m.train_result_["stopped_early"] and m.train_result_["epochs_run"] < 400
    best = m.train_result_["best_epoch"]["scalar"]
    assert h[best - 1]["val_loss_scalar"] == min(r["val_loss_scalar"] for r in h)


def test_hgb_export_matches_scikit_learn(data):
    from sklearn.ensemble import HistGradientBoostingRegressor

    from surrogates.features import FeatureSpec

    X = FeatureSpec.from_data(data).transform(data.frame)
    y = np.log(data.frame["rms_theta_x_ddot"].to_numpy())
    est = HistGradientBoostingRegressor(max_iter=40, random_state=0).fit(X, y)
    np.testing.assert_allclose(predict_forest(export_forest(est), X), est.predict(X), rtol=0, atol=1e-12)


def test_predict_checks_inputs(mlp, data):
    X = data.input_frame().head(3).copy()
    with pytest.warns(ExtrapolationWarning, match="operating.speed_rpm"):
        mlp.predict(X.assign(**{"operating.speed_rpm": 9000.0}))
    with pytest.raises(ValueError, match="'analytical'.*knows"):
        mlp.predict(X.assign(friction_model="analytical"))
    with pytest.raises(ValueError, match="operating.force_x.*not an input"):
        mlp.predict(X.assign(**{"operating.force_x": 10.0}))
    out = mlp.predict_frame(X)
    assert list(out.columns) == list(mlp.target_names_) and len(out) == 3


def test_non_positive_target_is_refused(data):
    frame = data.frame.copy()
    frame.loc[0, "ptp_theta_x_ddot"] = 0.0
    from surrogates.data import from_arrays

    bad = from_arrays(frame, data.spectra, data.frequencies, data.metadata)
    with pytest.raises(ValueError, match="ptp_theta_x_ddot.*log space"):
        tiny_mlp().fit(bad)


def test_fit_on_frames(data):
    X = data.input_frame()
    y = data.frame[["rms_theta_x_ddot"]]
    m = make_model("hgb", max_iter=20).fit(X, y)
    assert m.target_names_ == ("rms_theta_x_ddot",) and m.predict(X).shape == (len(X), 1)


def test_ensemble_mean_std_and_interval(data):
    ens = make_model("ensemble", estimator=tiny_mlp(), n_members=3, seed=5).fit(data)
    X = data.input_frame()
    mean, std = ens.predict_log_std(X)
    members = np.stack([m.predict_log(X) for m in ens.members_])
    np.testing.assert_allclose(mean, members.mean(axis=0))
    np.testing.assert_allclose(std, members.std(axis=0, ddof=1) * ens.calibration_factors_)
    lo, hi = ens.predict_interval(X, 0.9)
    assert np.all(lo <= ens.predict(X)) and np.all(ens.predict(X) <= hi)
    assert len({m.seed for m in ens.members_}) == 3


def test_ensemble_calibration_hits_its_level_on_the_calibration_split(data):
    ens = EnsembleSurrogate(tiny_mlp(), n_members=3, calibration_fraction=0.3, level=0.8).fit(data)
    from surrogates.models.ensemble import _stratified_holdout

    cal = _stratified_holdout(data, 0.3, 0)
    sub = data.subset(cal)
    lo, hi = ens.predict_interval(sub.input_frame(), 0.8)
    y = sub.frame[list(ens.target_names_)].to_numpy()
    covered = np.sum((y >= lo) & (y <= hi), axis=0)
    k = int(np.ceil((len(cal) + 1) * 0.8))  # split-conformal rank: the k-th smallest error is the edge
    assert np.all((covered == k) | (covered == k - 1))  # k - 1: the edge case itself, by rounding


def test_ensemble_resumes_from_finished_members(tmp_path, data, monkeypatch):
    first = EnsembleSurrogate(tiny_mlp(), n_members=2, seed=1).fit(data, checkpoint_dir=tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["member-000", "member-001"]
    from surrogates.models import mlp as mlp_module

    def no_training(*a, **k):
        raise AssertionError("a finished member was trained again")

    monkeypatch.setattr(mlp_module, "train_networks", no_training)
    again = EnsembleSurrogate(tiny_mlp(), n_members=2, seed=1).fit(data, checkpoint_dir=tmp_path)
    X = data.input_frame()
    np.testing.assert_array_equal(again.predict(X), first.predict(X))
    # other hyperparameters: the checkpoints do not match and training is attempted
    with pytest.raises(AssertionError, match="trained again"):
        EnsembleSurrogate(tiny_mlp(hidden=(8,)), n_members=2, seed=1).fit(data, checkpoint_dir=tmp_path)
    # a fingerprint cut short (kill -9 during its write) marks the member stale: it is trained again
    (tmp_path / "member-001" / "fingerprint.json").write_bytes(b"")
    with pytest.raises(AssertionError, match="trained again"):
        EnsembleSurrogate(tiny_mlp(), n_members=2, seed=1).fit(data, checkpoint_dir=tmp_path)


def test_ensemble_members_trained_in_other_processes_are_the_same(data):
    """Four members as one stack here, or as two stacks of two in two processes: the same weights."""
    X = data.input_frame()
    local = EnsembleSurrogate(tiny_mlp(), n_members=4, seed=4).fit(data)
    pooled = EnsembleSurrogate(tiny_mlp(), n_members=4, seed=4, n_jobs=2).fit(data)
    np.testing.assert_array_equal(pooled.predict(X), local.predict(X))
    np.testing.assert_array_equal(pooled.predict_spectra(X), local.predict_spectra(X))


def test_a_member_of_a_stack_trains_as_it_would_in_any_other_stack(data):
    """Side-by-side training (surrogates.models.mlp.fit_stack, surrogates.training.train_networks) keeps
    the networks apart: a member trained with two others, or alone (beside a stand-in copy), has the same
    weights, history and early stopping; the members stop at their own epochs."""
    from surrogates.models.mlp import fit_stack

    def member(seed):
        return tiny_mlp(max_epochs=300, patience=8, learning_rate=0.03, seed=seed)

    three = fit_stack([member(s) for s in (11, 12, 13)], data)
    alone = fit_stack([member(12)], data)[0]
    X = data.input_frame()
    np.testing.assert_array_equal(alone.predict(X), three[1].predict(X))
    np.testing.assert_array_equal(alone.predict_spectra(X), three[1].predict_spectra(X))
    assert alone.history_ == three[1].history_ and alone.train_result_ == three[1].train_result_
    assert len({m.train_result_["epochs_run"] for m in three}) > 1
    single = member(12).fit(data)  # MLPSurrogate.fit: a stack of one, the same training to rounding
    np.testing.assert_allclose(single.predict(X), alone.predict(X), rtol=1e-3)
    with pytest.raises(ValueError, match="same hyperparameters but the seed"):
        fit_stack([member(1), member(2).set_params(activation="tanh")], data)


def test_heads_are_independent_each_with_its_own_schedule(data, mlp):
    """The scalar head trains exactly as it would alone: own optimiser, schedule and stopping."""
    alone = tiny_mlp(seed=3, spectra=False).fit(data)
    X = data.input_frame()
    np.testing.assert_array_equal(alone.predict(X), mlp.predict(X))
    assert {"lr_scalar", "lr_spectral", "val_loss_scalar", "val_loss_spectral"} <= set(mlp.history_[0])


def test_spectral_lines_are_referred_to_the_predicted_rms(data, mlp):
    assert mlp.spectral_.reference == ("rms_theta_x_ddot",)
    absolute = tiny_mlp(seed=3, spectra_relative=False).fit(data)
    assert absolute.spectral_.reference == (None,)
    X = data.input_frame().head(5)
    amps, _ = mlp.predict_harmonics(X)
    rel = mlp.spectral_scaler_.inverse(mlp._head("spectral", mlp.feature_spec_.transform(X)))
    rms = mlp.predict(X)[:, list(mlp.target_names_).index("rms_theta_x_ddot")]
    np.testing.assert_allclose(np.log(amps[:, 0, 0]), rel[:, 0] + np.log(rms), rtol=1e-12)


@pytest.fixture(scope="module")
def distilled(data):
    teacher = make_model("ensemble", estimator=tiny_mlp(max_epochs=200, patience=200), n_members=3, seed=2)
    student = tiny_mlp(hidden=(32, 32), max_epochs=300, patience=300)
    return make_model(
        "distilled", teacher=teacher, student=student, spread_student=student, n_synthetic=600, seed=4
    ).fit(data)


def test_distilled_student_answers_what_its_teacher_answers(distilled, test_data):
    """The student is trained on the teacher's mean and calibrated spread of ln y: on fresh inputs
    it must reproduce both far closer than the teacher's own uncertainty, and its interval must hold
    its prediction."""
    X = test_data.input_frame()
    t_mean, t_std = distilled.teacher_.predict_log_std(X)
    s_mean, s_std = distilled.predict_log_std(X)
    assert np.median(np.abs(s_mean - t_mean)) < 0.5 * np.median(t_std)
    assert np.median(np.abs(np.log(s_std / t_std))) < np.log(1.5)
    lo, hi = distilled.predict_interval(X, 0.9)
    assert np.all(lo <= distilled.predict(X)) and np.all(distilled.predict(X) <= hi)
    np.testing.assert_array_equal(distilled.predict_spectra(X), distilled.teacher_.predict_spectra(X))
    assert distilled.n_synthetic_ == 600 and len(distilled.teacher_.members_) == 3


def test_distilled_validates(data):
    with pytest.raises(ValueError, match=r"DistilledSurrogate.jitter = 0.9; must be a number in \[0, 0.5\]"):
        make_model("distilled", jitter=0.9).fit(data)
    with pytest.raises(ValueError, match="DistilledSurrogate.teacher must be an EnsembleSurrogate"):
        make_model("distilled", teacher=tiny_mlp()).fit(data)


def test_distilled_synthetic_points_stay_in_the_box_and_follow_the_data(distilled, data):
    pts = distilled._synthetic_inputs(data)
    spec = distilled.feature_spec_
    values = pts[list(spec.inputs)].to_numpy()
    assert np.all(values >= np.array(spec.lows)) and np.all(values <= np.array(spec.highs))
    assert len(pts) == 600 and set(pts["friction_model"]) == set(spec.friction_models)
    again = distilled._synthetic_inputs(data)
    pd.testing.assert_frame_equal(pts, again)  # seeded


def test_progress_on_a_composite_reaches_every_sub_model(data, capfd):
    """Issue 9.8: ``progress=False`` on the distilled model silences its teacher's members and both
    students, whatever their templates say; ``progress=True`` draws a bar for each of them."""
    loud = tiny_mlp(max_epochs=2, progress=True)
    model = make_model(
        "distilled",
        teacher=make_model("ensemble", estimator=loud, n_members=2),
        student=loud,
        spread_student=loud,
        n_synthetic=40,
        progress=False,
    )
    capfd.readouterr()
    model.fit(data)
    assert capfd.readouterr().err == ""
    quiet = tiny_mlp(max_epochs=2, progress=False)
    model = make_model(
        "distilled",
        teacher=make_model("ensemble", estimator=quiet, n_members=2),
        student=quiet,
        spread_student=quiet,
        n_synthetic=40,
        progress=True,
    )
    model.fit(data)
    err = capfd.readouterr().err
    for bar in ("member 1/2", "member 2/2", "student (mean)", "student (spread)"):
        assert bar in err, bar
    assert make_model("ensemble").progress is None  # default: the template's own setting


@pytest.mark.slow  # 6 s; the pipeline-level handover is tested in test_pipeline_config.py
def test_distilled_uses_a_fitted_teacher_as_it_is(data, distilled, monkeypatch):
    """A fitted ensemble passed as ``teacher`` is not trained again, and the students come out as
    they do when the distilled model trains that same teacher itself."""
    from surrogates.models.ensemble import EnsembleSurrogate as Ens

    teacher = distilled.teacher_
    params = {k: v for k, v in distilled.get_params(deep=False).items() if k != "teacher"}

    def no_training(*a, **k):
        raise AssertionError("the fitted teacher was trained again")

    monkeypatch.setattr(Ens, "_fit", no_training)
    reused = make_model("distilled", teacher=teacher, **params).fit(data)
    assert reused.teacher_ is teacher
    X = data.input_frame()
    np.testing.assert_array_equal(reused.predict(X), distilled.predict(X))
    np.testing.assert_array_equal(reused.predict_interval(X)[0], distilled.predict_interval(X)[0])
    with pytest.raises(ValueError, match="teacher is fitted on other data.*number of cases"):
        make_model("distilled", teacher=teacher, **params).fit(data.subset(np.arange(100)))


def test_lbfgs_phase_starts_from_the_best_adam_weights_and_keeps_its_best(data):
    """The second phase starts where the AdamW phase ended (same seed: the same first phase), so each
    head's validation loss can only go down; it is the minimum over the L-BFGS history."""
    adam = tiny_mlp(seed=3, max_epochs=40, patience=40).fit(data)
    both = tiny_mlp(seed=3, max_epochs=40, patience=40, lbfgs_iterations=60, lbfgs_patience=40).fit(data)
    assert both.history_[:40] == adam.history_
    rows = both.history_[40:]
    assert rows and all("lbfgs_iteration" in r for r in rows)
    for h in ("scalar", "spectral"):
        before, after = adam.train_result_["best_val_loss"][h], both.train_result_["best_val_loss"][h]
        assert after < 0.5 * before, h  # a smooth known answer: curvature information pays
        assert after == min([before] + [r[f"val_loss_{h}"] for r in rows if f"val_loss_{h}" in r])
        ran, best_it = both.train_result_["lbfgs_iterations"][h]
        assert 0 < best_it <= ran <= 60
    with pytest.raises(ValueError, match=r"MLPSurrogate.lbfgs_iterations = -1; must be an integer"):
        tiny_mlp(lbfgs_iterations=-1).fit(data)


def test_distilled_accepts_as_teacher_only_an_identical_fitted_ensemble(distilled):
    template = make_model("distilled", teacher=clone(distilled.teacher))
    assert template.accepts_teacher(distilled.teacher_)
    assert not template.accepts_teacher(clone(distilled.teacher))  # not fitted
    other = make_model("distilled", teacher=clone(distilled.teacher).set_params(seed=99))
    assert not other.accepts_teacher(distilled.teacher_)  # another ensemble
    assert not make_model("distilled").accepts_teacher(distilled.student_)  # not an ensemble


def test_distilled_warm_start_begins_at_the_teachers_first_member(data, distilled):
    """With ``warm_start`` the student starts as the teacher's member 0 (its output layer mapped to
    the student's target scaling): after one epoch at a negligible learning rate it still answers
    what that member answers, a randomly started one does not."""
    X = data.input_frame()
    teacher = distilled.teacher_
    member = teacher.members_[0]
    still = dict(max_epochs=1, patience=1, learning_rate=1e-5)
    out = {}
    for warm in (True, False):
        student = clone(member).set_params(**still)
        m = make_model(
            "distilled",
            teacher=teacher,
            student=student,
            spread_student=tiny_mlp(max_epochs=1),
            n_synthetic=40,
            warm_start=warm,
        ).fit(data)
        out[warm] = np.abs(m.predict_log(X) - member.predict_log(X)).max()
    assert out[True] < 0.01 < 0.5 < out[False]


def test_warm_start_refits_from_the_fitted_weights(data):
    """warm_start (scikit-learn's meaning): a refit starts from the model's own weights, the output
    layers mapped exactly to the new target standardisation. With a vanishing learning rate a warm
    refit on other rows predicts what the first fit predicted; a cold refit starts from scratch."""
    kw = dict(hidden=(16,), max_epochs=30, progress=False, seed=3)
    first = make_model("mlp", warm_start=True, **kw).fit(data)
    assert first.warm_start is True and first.warm_started_ is False  # nothing to start from
    before = first.predict(data.frame)
    other = data.subset(np.random.default_rng(0).permutation(len(data))[:100])  # other target scaling
    first.set_params(learning_rate=1e-5, max_epochs=1).fit(other)
    assert first.warm_started_
    np.testing.assert_allclose(first.predict(data.frame), before, rtol=2e-3)
    cold = make_model("mlp", **{**kw, "learning_rate": 1e-5, "max_epochs": 1}).fit(other)
    assert not cold.warm_started_ and np.max(np.abs(cold.predict(data.frame) / before - 1)) > 0.1
    ens = make_model("ensemble", n_members=2, estimator=make_model("mlp", **kw), warm_start=True).fit(data)
    ens.fit(data)
    assert all(m.warm_started_ for m in ens.members_)
    assert not any(m.warm_start for m in ens.members_)  # warm for the refit only: the template's settings
