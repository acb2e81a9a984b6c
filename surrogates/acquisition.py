"""Acquisition functions and batch selection for adaptive sampling (numpy + a model's predict interface).

An acquisition maps a fitted surrogate and candidate inputs (a DataFrame of the model's input columns
and ``friction_model``) to one score per candidate, larger = more worth a solver run. They are
plug-ins in :data:`ACQUISITIONS`, chosen by name (:func:`get_acquisition`; an unknown name lists
the known ones):

* ``spread`` — the model's predictive standard deviation of ln(RMS) (for a deep ensemble: the
  members' spread, calibrated), the maximum over the RMS targets. ln-space so every target and
  every operating point counts by its *relative* uncertainty, which is what the accuracy targets
  (relative error) measure.
* ``spread_all`` — the same over every scalar target (RMS and PTP).
* ``spread_distance`` — ``spread`` × sqrt(distance to the nearest training case in the scaled input
  space). Justification: an ensemble of MSE-trained networks can be confidently wrong far from its
  data (the members agree on an extrapolation); the distance factor keeps exploring empty regions
  of the box while still preferring uncertain ones, and drives the score of an already-sampled
  point to zero.
* ``random`` — a uniform draw (the control: adaptive sampling with no information).

:func:`select_batch` picks a batch from scored candidates keeping the points apart: greedy max-min
distance (in the unit-scaled input space, friction models one-hot) among the high-scoring candidates.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

FRICTION_COLUMN = "friction_model"
AcquisitionFn = Callable[..., np.ndarray]
ACQUISITIONS: dict[str, AcquisitionFn] = {}


def register_acquisition(name: str):
    """Decorator adding ``fn(model, candidates, *, train=None, scaler=None, rng=None) -> (n,) scores``."""

    def deco(fn: AcquisitionFn) -> AcquisitionFn:
        ACQUISITIONS[name] = fn
        return fn

    return deco


def get_acquisition(name: str) -> AcquisitionFn:
    """The acquisition called ``name``; an unknown name lists the known ones."""
    try:
        return ACQUISITIONS[name]
    except KeyError:
        raise KeyError(f"unknown acquisition {name!r}; known: {', '.join(sorted(ACQUISITIONS))}") from None


def available_acquisitions() -> tuple[str, ...]:
    return tuple(sorted(ACQUISITIONS))


class InputScaler:
    """Maps input frames to the unit-scaled space: each continuous input to [0, 1] over ``ranges``
    {column: (low, high)} (log inputs on a log scale when ``log`` names them), friction models one-hot
    (a different model is at distance 1 per coordinate pair, i.e. sqrt(2))."""

    def __init__(self, ranges: Mapping[str, Sequence[float]], friction_models: Sequence[str], log: Sequence[str] = ()):
        self.columns = tuple(ranges)
        self.ranges = {k: (float(v[0]), float(v[1])) for k, v in ranges.items()}
        self.models = tuple(friction_models)
        self.log = frozenset(log)

    def transform(self, frame: pd.DataFrame) -> np.ndarray:
        cols = []
        for c in self.columns:
            lo, hi = self.ranges[c]
            x = frame[c].to_numpy(dtype=float)
            if c in self.log:
                x, lo, hi = np.log(x), np.log(lo), np.log(hi)
            cols.append((x - lo) / (hi - lo) if hi > lo else np.zeros_like(x))
        if len(self.models) > 1 and FRICTION_COLUMN in frame:
            fm = frame[FRICTION_COLUMN].to_numpy()
            cols += [(fm == m).astype(float) for m in self.models]
        return np.column_stack(cols) if cols else np.zeros((len(frame), 0))


def _log_std(model, candidates: pd.DataFrame, prefix: tuple[str, ...]) -> np.ndarray:
    if not getattr(model, "supports_std", False):
        raise ValueError(
            f"the {getattr(model, 'architecture', type(model).__name__)!r} model gives no "
            "uncertainty; adaptive sampling needs an ensemble or a gp"
        )
    _, std = model.predict_log_std(candidates, extrapolation="ignore")
    names = list(model.target_names_)
    cols = [i for i, n in enumerate(names) if n.startswith(prefix)] or list(range(len(names)))
    return np.max(np.asarray(std)[:, cols], axis=1)


@register_acquisition("spread")
def spread(model, candidates, **_) -> np.ndarray:
    """Max over the RMS targets of the predictive std of ln(y) (see the module docstring)."""
    return _log_std(model, candidates, ("rms_",))


@register_acquisition("spread_all")
def spread_all(model, candidates, **_) -> np.ndarray:
    """Max over every scalar target of the predictive std of ln(y)."""
    return _log_std(model, candidates, ("rms_", "ptp_"))


def nearest_distance(points: np.ndarray, others: np.ndarray, chunk: int = 2048) -> np.ndarray:
    """(n,) Euclidean distance of each row of ``points`` to its nearest row of ``others`` (inf if none)."""
    points, others = np.atleast_2d(points), np.atleast_2d(others)
    if len(others) == 0 or others.shape[1] == 0:
        return np.full(len(points), np.inf)
    out = np.empty(len(points))
    for s in range(0, len(points), chunk):
        d2 = ((points[s : s + chunk, None, :] - others[None, :, :]) ** 2).sum(-1)
        out[s : s + chunk] = np.sqrt(d2.min(axis=1))
    return out


@register_acquisition("spread_distance")
def spread_distance(
    model, candidates, *, train: "pd.DataFrame | None" = None, scaler: "InputScaler | None" = None, **_
) -> np.ndarray:
    """``spread`` × sqrt(distance to the nearest training case) in the scaled space (module docstring)."""
    s = spread(model, candidates)
    if train is None or scaler is None:
        return s
    return s * np.sqrt(nearest_distance(scaler.transform(candidates), scaler.transform(train)))


@register_acquisition("random")
def random_scores(model, candidates, *, rng: "np.random.Generator | None" = None, **_) -> np.ndarray:
    """Uniform scores (the control)."""
    return (rng or np.random.default_rng(0)).random(len(candidates))


def select_batch(
    scores: np.ndarray, points: np.ndarray, k: int, *, existing: "np.ndarray | None" = None, pool_factor: float = 4.0
) -> np.ndarray:
    """Indices of ``k`` candidates: the highest score first, then greedily the one farthest (max-min
    Euclidean distance in ``points``, the scaled space) from those chosen and from ``existing``
    (the training cases), among the ``pool_factor * k`` highest-scoring candidates. Ties and
    duplicates: a candidate at distance 0 from the chosen set is only taken when nothing else is left."""
    scores = np.asarray(scores, dtype=float)
    points = np.asarray(points, dtype=float)
    if len(scores) != len(points):
        raise ValueError(f"{len(scores)} scores for {len(points)} candidate points")
    if k < 0:
        raise ValueError(f"k = {k}; must be >= 0")
    k = min(int(k), len(scores))
    if k == 0:
        return np.empty(0, dtype=np.int64)
    order = np.argsort(-np.nan_to_num(scores, nan=-np.inf), kind="stable")
    pool = order[: max(k, min(len(order), int(np.ceil(pool_factor * k))))]
    P = points[pool]
    dmin = nearest_distance(P, existing) if existing is not None and len(existing) else np.full(len(pool), np.inf)
    chosen = [0]  # the best-scoring candidate
    dmin = np.minimum(dmin, np.sqrt(((P - P[0]) ** 2).sum(1)))
    dmin[0] = -1.0
    while len(chosen) < k:
        j = int(np.argmax(dmin))  # first maximum: the higher score among equals
        chosen.append(j)
        dmin = np.minimum(dmin, np.sqrt(((P - P[j]) ** 2).sum(1)))
        dmin[chosen] = -1.0
    return pool[np.asarray(chosen, dtype=np.int64)]


def acquisition_figures(scores: np.ndarray, chosen: np.ndarray) -> dict[str, Any]:
    """Summary numbers of one round's acquisition: max, mean and median score over the candidates,
    mean over the chosen batch (step metrics in MLflow)."""
    scores = np.asarray(scores, dtype=float)
    sel = scores[np.asarray(chosen, dtype=np.int64)] if len(chosen) else np.array([np.nan])
    return {
        "acq_max": float(np.max(scores)),
        "acq_mean": float(np.mean(scores)),
        "acq_median": float(np.median(scores)),
        "acq_batch_mean": float(np.mean(sel)),
    }


__all__ = [
    "ACQUISITIONS",
    "InputScaler",
    "acquisition_figures",
    "available_acquisitions",
    "get_acquisition",
    "nearest_distance",
    "register_acquisition",
    "select_batch",
]
