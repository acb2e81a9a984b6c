"""Model inputs: scale continuous parameters from their declared ranges, one-hot the friction model,
optionally append derived physics features (:mod:`surrogates.derived`).

Every check on what a user passes to ``predict`` lives here: a missing column, a parameter column the
model was not trained on, an unknown friction model and a non-finite value are errors; a value outside
the training range is extrapolation, announced with an :class:`ExtrapolationWarning` (or an error with
``extrapolation="error"``).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from . import derived as derived_features
from .data import FRICTION_COLUMN, SurrogateData

EXTRAPOLATION_POLICIES = ("warn", "error", "ignore")
_RANGE_TOL = 1e-9  # relative to the range width: round-off at the bounds is not extrapolation
_BOX_SAMPLES = 4096  # Sobol points over the declared input box that set a derived feature's scale


class ExtrapolationWarning(UserWarning):
    """A query lies outside the range the model was trained on."""


@dataclass(frozen=True)
class FeatureSpec:
    """How inputs become features: (n, d + m + k) with d scaled inputs in [-1, 1], m one-hot models
    and k derived features.

    ``inputs``: continuous input columns; ``lows``/``highs``: their declared training ranges (input
    units); ``friction_models``: categories of the one-hot block, in order; ``fixed``: (path, value)
    of the parameters held constant in the training data (a query may repeat them, not change them);
    ``derived``: names of :mod:`surrogates.derived` features, mapped [derived_lows, derived_highs]
    -> [-1, 1] (their range over the declared input box, so it does not depend on the sample).
    """

    inputs: tuple[str, ...]
    lows: tuple[float, ...]
    highs: tuple[float, ...]
    friction_models: tuple[str, ...]
    fixed: tuple[tuple[str, float], ...] = ()
    derived: tuple[str, ...] = ()
    derived_lows: tuple[float, ...] = ()
    derived_highs: tuple[float, ...] = ()

    def __post_init__(self):
        if not (len(self.inputs) == len(self.lows) == len(self.highs)):
            raise ValueError("inputs, lows and highs must have the same length")
        for name, lo, hi in zip(self.inputs, self.lows, self.highs):
            if not (np.isfinite(lo) and np.isfinite(hi)) or hi < lo:
                raise ValueError(f"range of input {name!r} is [{lo}, {hi}]; need finite low <= high")
        if not self.friction_models:
            raise ValueError("friction_models must name at least one model")
        k = len(derived_features.feature_names(self.derived))
        if not (len(self.derived_lows) == len(self.derived_highs) == k):
            raise ValueError(
                f"derived features {list(self.derived)} have {k} columns; derived_lows/highs "
                f"have {len(self.derived_lows)}/{len(self.derived_highs)}"
            )

    @classmethod
    def from_data(cls, data: SurrogateData, derived: "str | tuple[str, ...] | None" = None) -> "FeatureSpec":
        """Inputs and declared ranges from the dataset's metadata; friction models present in it.

        ``derived``: None or () for none, "auto" for every registered derived feature whose
        parameters the data varies (at least one) or holds fixed (all), or a tuple of names.
        """
        ranges = data.parameter_ranges
        present = set(data.frame[FRICTION_COLUMN].unique())
        declared = tuple(m for m in data.friction_models if m in present)
        models = declared + tuple(sorted(present - set(declared)))
        spec = cls(
            tuple(data.inputs),
            tuple(ranges[c][0] for c in data.inputs),
            tuple(ranges[c][1] for c in data.inputs),
            models,
            _fixed_parameters(data),
        )
        if not derived:
            return spec
        if isinstance(derived, str) and derived != "auto":
            raise ValueError(
                f"derived = {derived!r}; allowed: 'auto', None or a tuple of names "
                f"from {list(derived_features.DERIVED_FEATURES)}"
            )
        names = derived_features.resolve(
            () if derived == "auto" else tuple(derived), set(spec.inputs), {k for k, _ in spec.fixed}, derived == "auto"
        )
        return spec.with_derived(names)

    def with_derived(self, names: tuple[str, ...]) -> "FeatureSpec":
        """This spec with the named derived features, scaled by their range over the input box."""
        if not names:
            return FeatureSpec(self.inputs, self.lows, self.highs, self.friction_models, self.fixed)
        from scipy.stats import qmc

        lo, hi = np.array(self.lows), np.array(self.highs)
        unit = (
            qmc.Sobol(len(self.inputs), scramble=True, seed=0).random(_BOX_SAMPLES) if self.inputs else np.zeros((1, 0))
        )
        corners = (
            np.array(np.meshgrid(*[[0.0, 1.0]] * len(self.inputs))).reshape(len(self.inputs), -1).T
            if 0 < len(self.inputs) <= 10
            else np.zeros((0, len(self.inputs)))
        )
        box = lo + np.vstack([unit, corners]) * (hi - lo)
        values = derived_features.compute_all(names, self._parameters(box), len(box), self.box)
        return FeatureSpec(
            self.inputs,
            self.lows,
            self.highs,
            self.friction_models,
            self.fixed,
            tuple(names),
            tuple(float(v) for v in values.min(axis=0)),
            tuple(float(v) for v in values.max(axis=0)),
        )

    def _parameters(self, values: np.ndarray) -> dict[str, "np.ndarray | float"]:
        """{path: (n,) column of ``values``} of the inputs and {path: value} of the fixed parameters
        (scalars: ``encode`` is on the prediction path, and numpy broadcasts them)."""
        params: dict[str, np.ndarray | float] = dict(self.fixed)
        params.update({c: values[:, i] for i, c in enumerate(self.inputs)})
        return params

    @property
    def box(self) -> derived_features.Box:
        """The declared input box (what an emulated derived feature is built over)."""
        return derived_features.Box(self.inputs, self.lows, self.highs, self.fixed)

    @property
    def feature_names_in(self) -> tuple[str, ...]:
        """Column order expected of a plain 2-D array passed to ``predict``."""
        return self.inputs + (FRICTION_COLUMN,)

    @property
    def n_features(self) -> int:
        return len(self.inputs) + len(self.friction_models) + len(self.derived_lows)

    @property
    def derived_names(self) -> tuple[str, ...]:
        """Column names of the derived block."""
        return derived_features.feature_names(self.derived)

    def to_dict(self) -> dict:
        out = {
            "inputs": list(self.inputs),
            "lows": list(self.lows),
            "highs": list(self.highs),
            "friction_models": list(self.friction_models),
            "fixed": {k: v for k, v in self.fixed},
        }
        if self.derived:
            out.update(
                derived=list(self.derived), derived_lows=list(self.derived_lows), derived_highs=list(self.derived_highs)
            )
        return out

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "FeatureSpec":
        return cls(
            tuple(d["inputs"]),
            tuple(float(v) for v in d["lows"]),
            tuple(float(v) for v in d["highs"]),
            tuple(d["friction_models"]),
            tuple((k, float(v)) for k, v in d.get("fixed", {}).items()),
            tuple(d.get("derived", ())),
            tuple(float(v) for v in d.get("derived_lows", ())),
            tuple(float(v) for v in d.get("derived_highs", ())),
        )

    # -- validation ---------------------------------------------------------------------------------

    def to_frame(self, X: Any) -> pd.DataFrame:
        """Normalise a DataFrame, a mapping or a 2-D array to a frame of ``feature_names_in`` columns."""
        return pd.DataFrame(self.columns(X))

    def columns(self, X: Any) -> dict[str, np.ndarray]:
        """The checked input columns {name: (n,)} of ``feature_names_in`` from a DataFrame, a mapping
        of scalars or sequences, or a 2-D array (columns in ``feature_names_in`` order)."""
        if isinstance(X, SurrogateData):
            X = X.frame
        if isinstance(X, pd.DataFrame):
            cols = X
            names = list(X.columns)
        elif isinstance(X, Mapping):
            cols = {k: np.atleast_1d(np.asarray(v)) for k, v in X.items()}
            names = list(cols)
            lengths = {len(v) for v in cols.values()}
            if len(lengths) > 1:
                raise ValueError(f"input columns have different lengths {sorted(lengths)}")
        else:
            arr = np.asarray(X, dtype=object)
            if arr.ndim == 1:
                arr = arr[None, :]
            if arr.ndim != 2:
                raise ValueError(f"X must be 2-D (n, {len(self.feature_names_in)}), got shape {arr.shape}")
            names = list(self.feature_names_in)
            if arr.shape[1] == len(self.inputs) and len(self.friction_models) == 1:
                names = list(self.inputs)
            if arr.shape[1] != len(names):
                raise ValueError(
                    f"X has {arr.shape[1]} columns; the model expects {len(self.feature_names_in)}: "
                    f"{list(self.feature_names_in)}"
                )
            cols = {c: arr[:, i] for i, c in enumerate(names)}
        missing = [c for c in self.inputs if c not in names]
        if missing:
            raise ValueError(
                f"missing input column(s) {missing}; the model was trained on {list(self.inputs)} "
                f"and {FRICTION_COLUMN!r}"
            )
        # A parameter column the model does not vary would be silently ignored: accept it only at the
        # value the training data held it at.
        fixed = dict(self.fixed)
        for c in names:
            if not isinstance(c, str) or c in self.inputs or c == FRICTION_COLUMN:
                continue
            if c in fixed:
                v = pd.to_numeric(pd.Series(np.asarray(cols[c])), errors="coerce").to_numpy(dtype=np.float64)
                off = ~np.isclose(v, fixed[c], rtol=1e-9, atol=0.0)
                if off.any():
                    raise ValueError(
                        f"column {c!r} = {v[off][0]:g} differs from the value the model was trained "
                        f"at ({fixed[c]:g}); the model does not vary {c!r} (inputs: {list(self.inputs)})"
                    )
            elif "." in c:
                raise ValueError(
                    f"column {c!r} was not an input of the model (trained on {list(self.inputs)}); "
                    "drop it or train a model on a dataset that varies it"
                )
        out = {c: np.asarray(cols[c]) for c in self.inputs}
        n = len(out[self.inputs[0]]) if self.inputs else len(np.atleast_1d(cols.get(FRICTION_COLUMN, [])))
        if FRICTION_COLUMN in names:
            out[FRICTION_COLUMN] = np.asarray(cols[FRICTION_COLUMN]).astype(str)
        elif len(self.friction_models) == 1:
            out[FRICTION_COLUMN] = np.full(n, self.friction_models[0])
        else:
            raise ValueError(f"missing column {FRICTION_COLUMN!r}; the model knows {list(self.friction_models)}")
        return out

    def check(self, X: Any, extrapolation: str = "warn") -> tuple[np.ndarray, np.ndarray]:
        """Validated (continuous values (n, d) float64 in input units, friction model index (n,) int)."""
        if extrapolation not in EXTRAPOLATION_POLICIES:
            raise ValueError(f"extrapolation={extrapolation!r}; allowed: {list(EXTRAPOLATION_POLICIES)}")
        cols = self.columns(X)
        try:
            values = np.column_stack([np.asarray(cols[c], dtype=np.float64) for c in self.inputs])
        except (TypeError, ValueError) as exc:
            raise ValueError(f"input columns must be numeric: {exc}") from None
        bad = ~np.isfinite(values)
        if bad.any():
            r, c = np.argwhere(bad)[0]
            raise ValueError(f"input {self.inputs[c]!r} has a non-finite value {values[r, c]!r} (row {r})")
        uniq, inverse = np.unique(cols[FRICTION_COLUMN], return_inverse=True)
        known = {m: i for i, m in enumerate(self.friction_models)}
        unknown = sorted(str(m) for m in uniq if m not in known)
        if unknown:
            raise ValueError(
                f"friction model(s) {unknown} not in the training data; the model knows {list(self.friction_models)}"
            )
        if extrapolation != "ignore":
            self._check_ranges(values, extrapolation)
        return values, np.array([known[m] for m in uniq], dtype=np.int64)[inverse.reshape(-1)]

    def _check_ranges(self, values: np.ndarray, policy: str) -> None:
        lo, hi = np.array(self.lows), np.array(self.highs)
        tol = _RANGE_TOL * np.maximum(hi - lo, np.abs(hi) + np.abs(lo) + 1e-300)
        outside = (values < lo - tol) | (values > hi + tol)
        if not outside.any():
            return
        parts = []
        for c in np.flatnonzero(outside.any(axis=0)):
            v = values[outside[:, c], c]
            parts.append(
                f"{self.inputs[c]} = {_fmt(v)} outside the training range [{lo[c]:g}, {hi[c]:g}] "
                f"({int(outside[:, c].sum())} row(s))"
            )
        msg = "extrapolating: " + "; ".join(parts)
        if policy == "error":
            raise ValueError(msg)
        warnings.warn(msg, ExtrapolationWarning, stacklevel=4)

    # -- features -----------------------------------------------------------------------------------

    def transform(self, X: Any, extrapolation: str = "warn") -> np.ndarray:
        """Features (n, d + m) float64: inputs mapped [low, high] -> [-1, 1], then the one-hot block."""
        values, model_idx = self.check(X, extrapolation)
        return self.encode(values, model_idx)

    def parameters_of(self, features: np.ndarray) -> dict[str, "np.ndarray | float"]:
        """{path: values} of the rows of ``features`` (n, d + m) from :meth:`transform`: the inputs
        mapped back from [-1, 1] to their units (an input with low == high is its low) and the
        fixed parameters."""
        f = np.asarray(features, dtype=np.float64)[:, : len(self.inputs)]
        lo, hi = np.array(self.lows, dtype=np.float64), np.array(self.highs, dtype=np.float64)
        return self._parameters(lo + 0.5 * (f + 1.0) * (hi - lo))

    def encode(self, values: np.ndarray, model_idx: np.ndarray) -> np.ndarray:
        """Features from already validated values (n, d) and model indices (n,)."""
        onehot = np.zeros((len(values), len(self.friction_models)))
        onehot[np.arange(len(values)), model_idx] = 1.0
        blocks = [_scale(values, self.lows, self.highs), onehot]
        if self.derived:
            extra = derived_features.compute_all(self.derived, self._parameters(values), len(values), self.box)
            blocks.append(_scale(extra, self.derived_lows, self.derived_highs))
        return np.hstack(blocks)


def _scale(values: np.ndarray, lows, highs) -> np.ndarray:
    """Map [low, high] -> [-1, 1] per column (a column with low == high maps to 0)."""
    lo, hi = np.array(lows, dtype=np.float64), np.array(highs, dtype=np.float64)
    width = np.where(hi > lo, hi - lo, 1.0)
    return np.where(hi > lo, 2.0 * (values - lo) / width - 1.0, 0.0)


def _fixed_parameters(data: SurrogateData) -> tuple[tuple[str, float], ...]:
    """Numeric parameter columns that are constant in the training data (not inputs)."""
    frame = data.frame
    declared = data.metadata.get("input_columns")
    candidates = declared if declared is not None else [c for c in frame.columns if isinstance(c, str) and "." in c]
    out = []
    for c in candidates:
        if c in data.inputs or c == FRICTION_COLUMN or c not in frame.columns:
            continue
        v = pd.to_numeric(frame[c], errors="coerce").to_numpy(dtype=np.float64)
        if len(v) and np.all(np.isfinite(v)) and np.all(v == v[0]):
            out.append((c, float(v[0])))
    return tuple(out)


def _fmt(v: np.ndarray) -> str:
    if len(v) == 1:
        return f"{v[0]:g}"
    return f"{v.min():g}..{v.max():g}"
