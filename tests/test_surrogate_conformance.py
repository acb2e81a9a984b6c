"""Conformance of every registered surrogate architecture to the one interface, scikit-learn style.

Parametrised over ``surrogates.models.available_architectures()``: an architecture registered
tomorrow is tested here without anyone writing a test. What every model must do: store its
hyperparameters untouched in ``__init__`` (and leave them untouched by ``fit``), survive
``clone`` / ``get_params`` / ``set_params``, refuse to predict before ``fit``, answer with the
documented shapes (scalars always; intervals and spectra where it says it supports them), refit
bit-identically under the same seed and differently under another, save and load bit-exactly
(intervals and spectra included), be silent with ``progress=False`` and beat a constant predictor
on the known-answer data of :mod:`surrogates.synthetic`.

Each architecture trains with the small settings of :data:`FAST` (an unknown architecture gets
:data:`GENERIC_FAST` for whichever of those parameter names it has); each model is fitted once per
module (twice with the same seed, once with another).
"""

from __future__ import annotations

import inspect
import json

import numpy as np
import pytest
from sklearn.base import clone

from surrogates import load_model, make_model
from surrogates.io import encode_params
from surrogates.models import NotFittedError, Surrogate, available_architectures, get_architecture
from surrogates.synthetic import synthetic_dataset, truth

ARCHITECTURES = available_architectures()
TINY = dict(hidden=(32, 32), max_epochs=150, batch_size=32, patience=150, progress=False)


def _mlp(**changes):
    return make_model("mlp", **{**TINY, **changes})


# Fast settings per architecture, as factories (nested templates are fresh objects each time).
FAST = {
    "mlp": lambda: dict(TINY),
    "ensemble": lambda: dict(estimator=_mlp(), n_members=2),
    "distilled": lambda: dict(
        teacher=make_model("ensemble", estimator=_mlp(), n_members=2),
        student=_mlp(batch_size=64),
        spread_student=_mlp(hidden=(16, 16), batch_size=64),
        n_synthetic=320,
    ),
    "gp": lambda: dict(max_train_cases=100),  # < the 160 training cases: the seed picks the subset
    "hgb": lambda: dict(max_iter=100),
}
# For an architecture without an entry: these values for whichever of the names it has.
GENERIC_FAST = dict(
    hidden=(32, 32),
    max_epochs=150,
    patience=150,
    batch_size=32,
    progress=False,
    n_members=2,
    max_iter=100,
    n_estimators=50,
    max_train_cases=100,
    n_synthetic=400,
)


def fast_params(name: str) -> dict:
    if name in FAST:
        return FAST[name]()
    valid = get_architecture(name)._get_param_names()
    return {k: v for k, v in GENERIC_FAST.items() if k in valid}


@pytest.fixture(scope="module")
def data():
    return synthetic_dataset(160, seed=1)


@pytest.fixture(scope="module")
def test_data():
    return synthetic_dataset(80, seed=2)


_FITTED: dict = {}


def fitted(name: str, data, seed_offset: int = 0, again: bool = False) -> Surrogate:
    """The architecture fitted with its fast settings (cached per module); ``again``: a second,
    independent fit with the same settings; ``seed_offset``: another seed."""
    key = (name, seed_offset, again)
    if key not in _FITTED:
        model = make_model(name, **fast_params(name))
        if seed_offset:
            model.set_params(seed=model.get_params()["seed"] + seed_offset)
        _FITTED[key] = model.fit(data)
    return _FITTED[key]


def _params_json(model) -> str:
    return json.dumps(encode_params(model.get_params(deep=False)), sort_keys=True, default=repr)


# -- hyperparameters ---------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ARCHITECTURES)
def test_registered_under_its_name_and_unknown_parameters_are_named(name):
    cls = get_architecture(name)
    assert issubclass(cls, Surrogate) and cls.architecture == name
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['no_such_param'\].*valid: \["):
        make_model(name, no_such_param=1)


@pytest.mark.parametrize("name", ARCHITECTURES)
def test_init_stores_hyperparameters_untouched(name):
    cls = get_architecture(name)
    defaults = {p.name: p.default for p in inspect.signature(cls.__init__).parameters.values() if p.name != "self"}
    assert all(v is not inspect.Parameter.empty for v in defaults.values()), "every hyperparameter needs a default"
    assert make_model(name).get_params(deep=False) == defaults
    params = fast_params(name)
    model = make_model(name, **params)
    got = model.get_params(deep=False)
    for k, v in params.items():
        assert got[k] is v, k  # the very object passed, not a copy or a conversion
    assert not [k for k in vars(model) if k.endswith("_")], "learned state before fit"
    assert not model.is_fitted


@pytest.mark.parametrize("name", ARCHITECTURES)
def test_clone_get_params_set_params_round_trip(name, data):
    model = make_model(name, **fast_params(name))
    twin = clone(model)
    assert type(twin) is type(model) and _params_json(twin) == _params_json(model)
    for k, v in model.get_params(deep=False).items():
        if isinstance(v, Surrogate):
            assert twin.get_params(deep=False)[k] is not v  # nested templates are copied
    assert model.set_params(**model.get_params(deep=False)) is model
    assert _params_json(model) == _params_json(twin)
    deep = model.get_params(deep=True)
    nested = [k for k in deep if "__" in k and k.endswith("__seed")]
    for k in nested:  # nested hyperparameters are reachable by path
        model.set_params(**{k: 12345})
        assert model.get_params(deep=True)[k] == 12345
    fit = fitted(name, data)
    assert not clone(fit).is_fitted and _params_json(clone(fit)) == _params_json(fit)


@pytest.mark.parametrize("name", ARCHITECTURES)
def test_fit_leaves_the_hyperparameters_alone(name, data):
    model = make_model(name, **fast_params(name))
    before = _params_json(model)
    fit = fitted(name, data)
    assert _params_json(fit) == before


# -- before fit --------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ARCHITECTURES)
def test_not_fitted_error_before_fit(name, data, tmp_path):
    model = make_model(name, **fast_params(name))
    X = data.input_frame().head(3)
    for call in (model.predict, model.predict_log, model.predict_frame):
        with pytest.raises(NotFittedError, match="not fitted"):
            call(X)
    if model.supports_std:
        with pytest.raises(NotFittedError, match="not fitted"):
            model.predict_interval(X)
    with pytest.raises(ValueError):  # NotFittedError, or "scalars only"
        model.predict_spectra(X)
    with pytest.raises(NotFittedError, match="not fitted"):
        model.save(tmp_path / "m")


# -- after fit ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ARCHITECTURES)
def test_output_shapes(name, data, test_data):
    model = fitted(name, data)
    X = test_data.input_frame()
    n, T = len(X), len(model.target_names_)
    assert T >= 1 and set(model.target_names_) <= set(data.frame.columns)
    pred = model.predict(X)
    assert pred.shape == (n, T) and np.all(np.isfinite(pred)) and np.all(pred > 0)
    np.testing.assert_allclose(np.log(pred), model.predict_log(X), rtol=0, atol=1e-12)
    frame = model.predict_frame(X)
    assert list(frame.columns) == list(model.target_names_) and frame.shape == (n, T)
    if model.supports_std:
        mean, std = model.predict_log_std(X)
        assert mean.shape == std.shape == (n, T) and np.all(np.isfinite(std)) and np.all(std > 0)
        lo90, hi90 = model.predict_interval(X, 0.9)
        lo50, hi50 = model.predict_interval(X, 0.5)
        assert lo90.shape == hi90.shape == (n, T)
        assert np.all(lo90 <= lo50) and np.all(lo50 <= pred) and np.all(pred <= hi50) and np.all(hi50 <= hi90)
    else:
        with pytest.raises(ValueError, match="no uncertainty"):
            model.predict_interval(X)
    if model.supports_spectra:
        spectra = model.predict_spectra(X)
        C, M = len(model.spectral_channels_), len(model.frequencies_)
        assert spectra.shape == (n, C, M) and np.all(np.isfinite(spectra)) and np.all(spectra >= 0)
        assert set(model.spectral_channels_) <= set(data.spectra)
        np.testing.assert_allclose(model.frequencies_, data.frequencies, rtol=0, atol=1e-9)
        if hasattr(model, "predict_harmonics"):
            _, fb = model.predict_harmonics(X)  # the ball-pass frequency is known, not learned
            np.testing.assert_allclose(fb, test_data.frame["f_bpfo"], rtol=1e-12)
    else:
        with pytest.raises(ValueError, match="scalars only|without spectra"):
            model.predict_spectra(X)


def _answers(model, X) -> dict:
    out = {"predict": model.predict(X)}
    if model.supports_std:
        out["mean"], out["std"] = model.predict_log_std(X)
        out["low"], out["high"] = model.predict_interval(X, 0.9)
    if model.supports_spectra:
        out["spectra"] = model.predict_spectra(X)
    return out


@pytest.mark.parametrize("name", ARCHITECTURES)
def test_deterministic_under_a_seed(name, data, test_data):
    """The same seed refits bit-identically; another seed gives another model."""
    X = test_data.input_frame()
    first, again = _answers(fitted(name, data), X), _answers(fitted(name, data, again=True), X)
    assert first.keys() == again.keys()
    for k in first:
        np.testing.assert_array_equal(again[k], first[k], err_msg=k)
    if "seed" in get_architecture(name)._get_param_names():
        other = fitted(name, data, seed_offset=1).predict(X)
        assert not np.array_equal(other, first["predict"]), "the seed changes nothing"


@pytest.mark.parametrize("name", ARCHITECTURES)
def test_save_load_is_bit_exact(name, data, test_data, tmp_path):
    model = fitted(name, data)
    model.save(tmp_path / "m")
    config = json.loads((tmp_path / "m" / "config.json").read_text())
    assert config["architecture"] == name and (tmp_path / "m" / config["weights"]).is_file()
    assert config["weights"] == f"weights.{model.weights_format}"
    back = load_model(tmp_path / "m")
    assert type(back) is type(model) and back.is_fitted
    assert _params_json(back) == _params_json(model)
    assert back.target_names_ == model.target_names_ and back.feature_spec_ == model.feature_spec_
    X = test_data.input_frame()
    first, loaded = _answers(model, X), _answers(back, X)
    assert first.keys() == loaded.keys()
    for k in first:
        np.testing.assert_array_equal(loaded[k], first[k], err_msg=k)
    back.save(tmp_path / "again")  # and the loaded model saves the same state
    assert json.loads((tmp_path / "again" / "config.json").read_text())["state"] == config["state"]


@pytest.mark.parametrize("name", ARCHITECTURES)
def test_beats_a_constant_predictor_on_the_known_answer(name, data, test_data):
    """Known answer (surrogates/synthetic.py): log-space MSE below 5 % of the training mean's, and the
    dominant spectral line in the right bin for >= 90 % of the fresh cases."""
    model = fitted(name, data)
    f = test_data.frame
    exact = truth(f["operating.speed_rpm"], f["operating.force_z"], f["friction_model"])
    pred = model.predict(test_data.input_frame())
    for j, t in enumerate(model.target_names_):
        err = np.log(pred[:, j]) - np.log(exact[t])
        const = np.log(exact[t]) - np.log(data.frame[t]).mean()
        assert np.mean(err**2) < 0.05 * np.mean(const**2), t
    if model.supports_spectra:
        spectra = model.predict_spectra(test_data.input_frame())
        for c, ch in enumerate(model.spectral_channels_):
            true = test_data.spectra[ch]
            hit = np.argmax(spectra[:, c, 1:], axis=1) == np.argmax(true[:, 1:], axis=1)
            assert hit.mean() >= 0.9, ch


def _tiny_training(model) -> None:
    """A few epochs for every network a model trains (its own and its nested templates')."""
    deep = model.get_params(deep=True)
    model.set_params(**{k: 3 for k in deep if k == "max_epochs" or k.endswith("__max_epochs")})


@pytest.mark.parametrize("name", [n for n in ARCHITECTURES if "progress" in get_architecture(n)._get_param_names()])
@pytest.mark.parametrize("outer", [False, True])
def test_progress_reaches_everything_the_model_trains(name, outer, data, capfd):
    """``progress`` set on the model wins over what its nested templates say: False draws nothing on
    stderr (issue 9.8: the distilled model's teacher and students still drew bars), True draws."""
    model = make_model(name, **fast_params(name))
    _tiny_training(model)
    nested = [k for k in model.get_params(deep=True) if k.endswith("__progress")]
    model.set_params(progress=outer, **{k: not outer for k in nested})
    capfd.readouterr()
    model.fit(data)
    err = capfd.readouterr().err
    if outer:
        assert "it/s" in err or "s/it" in err, err[-300:]
    else:
        assert err == ""
