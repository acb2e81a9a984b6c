"""The one interface every surrogate architecture implements (scikit-learn style).

``fit(data)`` learns from a dataset; ``predict(X)`` answers (n, T) scalar targets in their physical
units for a DataFrame / mapping / 2-D array of inputs; ``save(path)`` / ``load(path)`` persist weights
plus a JSON config. Hyperparameters are stored untouched by ``__init__`` and validated in ``fit``;
learned state ends in ``_``.

A subclass sets ``architecture`` and implements ``_fit``, ``_predict_log``, ``_state`` and
``_set_state``; it may also implement ``_predict_log_std`` (uncertainty) and ``_predict_spectra_log``.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import pandas as pd
from sklearn.base import BaseEstimator

from ..data import FRICTION_COLUMN, SurrogateData, as_surrogate_data, from_arrays
from ..features import FeatureSpec
from ..io import json_safe
from ..targets import default_targets, log_targets


class NotFittedError(ValueError):
    """The model is used before ``fit`` (or ``load``)."""


class Surrogate(BaseEstimator):
    """Base of all surrogates. See the module docstring for the contract."""

    architecture: ClassVar[str] = ""
    weights_format: ClassVar[str] = "npz"  # "pt" (torch state dict) or "npz" (numpy arrays)
    # True when fit(data, checkpoint_dir=DIR) saves finished parts (ensemble members) to resume from
    resumable: ClassVar[bool] = False

    # -- fitting --------------------------------------------------------------------------------------

    def fit(self, X: Any, y: Any = None, **fit_params) -> "Surrogate":
        """Learn from a dataset (``SurrogateData``, ``rbs_data`` Dataset or path), or from frames X, y.

        With frames, ``X`` holds the input columns plus ``friction_model`` and ``y`` the target columns;
        the training ranges are then X's own minimum and maximum.
        """
        data = as_training_data(X, y)
        features, ylog = self._begin_fit(data)
        self._fit(features, ylog, data, **fit_params)
        return self

    def _begin_fit(self, data: SurrogateData) -> tuple[np.ndarray, np.ndarray]:
        """Validate the hyperparameters, fix inputs and targets from ``data``: (features (n, d), ln targets (n, T))."""
        self._validate_params()
        self.feature_spec_ = FeatureSpec.from_data(data, derived=self._derived_features())
        self.target_names_ = tuple(self.targets) if getattr(self, "targets", None) else default_targets(data.frame)
        self.training_metadata_ = json_safe(dict(data.metadata))
        self.n_train_cases_ = len(data)
        features = self.feature_spec_.transform(data.frame, extrapolation="warn")
        return features, log_targets(data.frame, self.target_names_)

    def _validate_params(self) -> None:
        """Check hyperparameters (raise ValueError naming field, value and allowed range)."""

    def _derived_features(self):
        """None, "auto" or names of the derived features (:mod:`surrogates.derived`) this model uses."""
        return getattr(self, "derived_features", None)

    def _fit(self, features: np.ndarray, ylog: np.ndarray, data: SurrogateData, **fit_params) -> None:
        raise NotImplementedError

    # -- prediction -----------------------------------------------------------------------------------

    @property
    def is_fitted(self) -> bool:
        return hasattr(self, "feature_spec_")

    def _check_fitted(self) -> None:
        if not self.is_fitted:
            raise NotFittedError(f"this {type(self).__name__} is not fitted yet; call fit() or load() first")

    def _features(self, X: Any, extrapolation: str) -> np.ndarray:
        self._check_fitted()
        return self.feature_spec_.transform(X, extrapolation=extrapolation)

    def predict(self, X: Any, extrapolation: str = "warn") -> np.ndarray:
        """(n, T) predicted targets in physical units, columns ``target_names_``."""
        return np.exp(self.predict_log(X, extrapolation))

    def predict_log(self, X: Any, extrapolation: str = "warn") -> np.ndarray:
        """(n, T) natural log of the predicted targets."""
        return self._predict_log(self._features(X, extrapolation))

    def predict_frame(self, X: Any, extrapolation: str = "warn") -> pd.DataFrame:
        """Pandas in, pandas out (what an MLflow pyfunc wrapper needs): one column per target."""
        return pd.DataFrame(self.predict(X, extrapolation), columns=list(self.target_names_))

    @property
    def supports_std(self) -> bool:
        return type(self)._predict_log_std is not Surrogate._predict_log_std

    @property
    def supports_spectra(self) -> bool:
        return False

    @property
    def takes_calibration_data(self) -> bool:
        """True when ``fit(data, calibration_data=fresh)`` calibrates the intervals on ``fresh``."""
        return False

    def predict_log_std(self, X: Any, extrapolation: str = "warn") -> tuple[np.ndarray, np.ndarray]:
        """(mean of ln y (n, T), standard deviation of ln y (n, T)) for models with uncertainty."""
        if not self.supports_std:
            raise ValueError(f"the {self.architecture!r} model gives no uncertainty; use 'ensemble' or 'gp'")
        return self._predict_log_std(self._features(X, extrapolation))

    def predict_interval(
        self, X: Any, level: float = 0.9, extrapolation: str = "warn"
    ) -> tuple[np.ndarray, np.ndarray]:
        """Central ``level`` predictive interval (low (n, T), high (n, T)) in physical units."""
        return interval_of(*self.predict_log_std(X, extrapolation), level)

    def predict_spectra(self, X: Any, extrapolation: str = "warn") -> np.ndarray:
        """(n, C, M) amplitude spectra of ``spectral_channels_`` on ``frequencies_`` [Hz]."""
        raise ValueError(f"the {self.architecture!r} model predicts scalars only; use 'mlp' or 'ensemble' for spectra")

    def _predict_log(self, features: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _predict_log_std(self, features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    # -- persistence ----------------------------------------------------------------------------------

    def save(self, path) -> None:
        """Write ``config.json`` and the weights file into the directory ``path``."""
        from ..io import save_model

        save_model(self, path)

    @classmethod
    def load(cls, path) -> "Surrogate":
        """Read a model written by :meth:`save` (no training data needed)."""
        from ..io import load_model

        model = load_model(path)
        if not isinstance(model, cls):
            raise ValueError(f"{path} holds a {type(model).__name__}, not a {cls.__name__}")
        return model

    def _base_state(self) -> dict:
        return {
            "feature_spec": self.feature_spec_.to_dict(),
            "target_names": list(self.target_names_),
            "training_metadata": self.training_metadata_,
            "n_train_cases": int(self.n_train_cases_),
        }

    def _set_base_state(self, state: dict) -> None:
        self.feature_spec_ = FeatureSpec.from_dict(state["feature_spec"])
        self.target_names_ = tuple(state["target_names"])
        self.training_metadata_ = state.get("training_metadata", {})
        self.n_train_cases_ = int(state.get("n_train_cases", 0))

    def _state(self) -> tuple[dict, dict]:
        """(JSON-able state, {name: array or tensor}) of everything learned."""
        raise NotImplementedError

    def _set_state(self, state: dict, arrays: dict) -> None:
        raise NotImplementedError


def as_training_data(X: Any, y: Any = None) -> SurrogateData:
    """A :class:`SurrogateData` from a dataset-like ``X``, or from input and target frames."""
    if y is None:
        return as_surrogate_data(X)
    if not isinstance(X, pd.DataFrame):
        raise TypeError("fit(X, y) needs X as a pandas DataFrame of inputs (with friction_model)")
    y = y if isinstance(y, pd.DataFrame) else pd.DataFrame(np.asarray(y))
    if len(X) != len(y):
        raise ValueError(f"X has {len(X)} rows but y has {len(y)}")
    inputs = [c for c in X.columns if c != FRICTION_COLUMN]
    frame = pd.concat([X.reset_index(drop=True), y.reset_index(drop=True)], axis=1)
    if FRICTION_COLUMN not in frame.columns:
        raise ValueError(f"X needs a {FRICTION_COLUMN!r} column")
    ranges = {c: [float(X[c].min()), float(X[c].max())] for c in inputs}
    return from_arrays(frame, None, None, {"inputs": inputs, "parameter_ranges": ranges})


def check_range(
    owner: str, name: str, value: Any, lo: float, hi: float, integer: bool = False, lo_open: bool = False
) -> None:
    """Raise ValueError naming ``owner.name``, the value and the allowed range when out of it."""
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    if ok and integer:
        ok = float(value).is_integer()
    if ok:
        ok = (value > lo if lo_open else value >= lo) and value <= hi
    if not ok:
        kind = "an integer" if integer else "a number"
        left = "(" if lo_open else "["
        raise ValueError(f"{owner}.{name} = {value!r}; must be {kind} in {left}{lo:g}, {hi:g}]")


def check_derived(owner: str, value: Any) -> None:
    """``derived_features`` must be None, "auto" or a sequence of registered names."""
    from ..derived import DERIVED_FEATURES

    if value is None or value == "auto":
        return
    if isinstance(value, str) or not all(v in DERIVED_FEATURES for v in value):
        raise ValueError(
            f"{owner}.derived_features = {value!r}; allowed: None, 'auto' or a list of {list(DERIVED_FEATURES)}"
        )


def check_choice(owner: str, name: str, value: Any, choices) -> None:
    if value not in choices:
        raise ValueError(f"{owner}.{name} = {value!r}; allowed: {list(choices)}")


def interval_of(mean: np.ndarray, std: np.ndarray, level: float) -> tuple[np.ndarray, np.ndarray]:
    """Central ``level`` interval (low, high) in physical units of a normal in ln y with ``mean``, ``std``."""
    if not 0 < level < 1:
        raise ValueError(f"level={level} must lie in (0, 1)")
    z = normal_quantile(0.5 + level / 2)
    return np.exp(mean - z * std), np.exp(mean + z * std)


def normal_quantile(p: float) -> float:
    """Standard normal quantile Φ⁻¹(p)."""
    from scipy.special import ndtri

    return float(ndtri(p))
