"""Histogram gradient-boosting baseline on the scalar targets (scikit-learn), one model per target.

After fitting, the trees are exported as flat node arrays (feature, threshold, children, leaf value)
and predicted by a small numpy traversal that follows scikit-learn's rule (go left when
x[feature] <= threshold). Those arrays are the saved weights, so no estimator object is pickled and
the predictions before and after a save are produced by the same code.
"""

from __future__ import annotations

import numpy as np

from ..data import SurrogateData
from ..targets import Standardizer
from .base import Surrogate, check_derived, check_range
from .registry import register


@register("hgb")
class HGBSurrogate(Surrogate):
    """HistGradientBoostingRegressor per scalar target on standardised ln(target) (baseline).

    Parameters mirror scikit-learn's: ``max_iter``, ``learning_rate``, ``max_leaf_nodes``,
    ``min_samples_leaf``, ``l2_regularization``, ``early_stopping`` (on ``validation_fraction`` of the
    cases, ``n_iter_no_change`` rounds), ``seed`` (random_state); ``targets`` as for the other models.
    """

    def __init__(
        self,
        max_iter=2000,
        learning_rate=0.05,
        max_leaf_nodes=31,
        min_samples_leaf=5,
        l2_regularization=0.0,
        early_stopping=True,
        validation_fraction=0.15,
        n_iter_no_change=50,
        targets=None,
        derived_features=None,
        seed=0,
    ):
        self.max_iter = max_iter
        self.learning_rate = learning_rate
        self.max_leaf_nodes = max_leaf_nodes
        self.min_samples_leaf = min_samples_leaf
        self.l2_regularization = l2_regularization
        self.early_stopping = early_stopping
        self.validation_fraction = validation_fraction
        self.n_iter_no_change = n_iter_no_change
        self.targets = targets
        self.derived_features = derived_features
        self.seed = seed

    def _validate_params(self) -> None:
        owner = type(self).__name__
        check_derived(owner, self.derived_features)
        check_range(owner, "max_iter", self.max_iter, 1, 1e6, integer=True)
        check_range(owner, "learning_rate", self.learning_rate, 0, 10, lo_open=True)
        check_range(owner, "max_leaf_nodes", self.max_leaf_nodes, 2, 1e5, integer=True)
        check_range(owner, "min_samples_leaf", self.min_samples_leaf, 1, 1e6, integer=True)
        check_range(owner, "l2_regularization", self.l2_regularization, 0, 1e6)
        check_range(owner, "validation_fraction", self.validation_fraction, 0, 0.9, lo_open=True)
        check_range(owner, "n_iter_no_change", self.n_iter_no_change, 1, 1e6, integer=True)
        check_range(owner, "seed", self.seed, 0, 2**32 - 1, integer=True)

    def _fit(self, features: np.ndarray, ylog: np.ndarray, data: SurrogateData) -> None:
        from sklearn.ensemble import HistGradientBoostingRegressor

        self.scaler_ = Standardizer.fit(ylog)
        z = self.scaler_.transform(ylog)
        forests = []
        for j in range(z.shape[1]):
            est = HistGradientBoostingRegressor(
                max_iter=int(self.max_iter),
                learning_rate=float(self.learning_rate),
                max_leaf_nodes=int(self.max_leaf_nodes),
                min_samples_leaf=int(self.min_samples_leaf),
                l2_regularization=float(self.l2_regularization),
                early_stopping=bool(self.early_stopping),
                validation_fraction=float(self.validation_fraction),
                n_iter_no_change=int(self.n_iter_no_change),
                random_state=int(self.seed),
            )
            est.fit(features, z[:, j])
            forests.append(export_forest(est))
        self._set_forests(forests)

    def _set_forests(self, forests: list[dict]) -> None:
        self.forests_ = forests
        self.n_trees_ = [len(f["roots"]) for f in forests]

    def _predict_log(self, features: np.ndarray) -> np.ndarray:
        z = np.stack([predict_forest(f, features) for f in self.forests_], axis=1)
        return self.scaler_.inverse(z)

    def _state(self) -> tuple[dict, dict]:
        state = self._base_state()
        state["scaler"] = self.scaler_.to_dict()
        state["n_targets"] = len(self.forests_)
        arrays = {}
        for j, f in enumerate(self.forests_):
            arrays.update({f"t{j}.{k}": v for k, v in f.items()})
        return state, arrays

    def _set_state(self, state: dict, arrays: dict) -> None:
        self._set_base_state(state)
        self.scaler_ = Standardizer.from_dict(state["scaler"])
        forests = []
        for j in range(int(state["n_targets"])):
            prefix = f"t{j}."
            forests.append({k[len(prefix) :]: np.asarray(v) for k, v in arrays.items() if k.startswith(prefix)})
        self._set_forests(forests)


def export_forest(est) -> dict:
    """Flat arrays of a fitted single-output HistGradientBoostingRegressor without categorical features."""
    nodes = [it[0].nodes for it in est._predictors]
    if any(n["is_categorical"].any() for n in nodes):
        raise ValueError("categorical splits are not supported by the exporter")
    sizes = np.array([len(n) for n in nodes], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    cat = np.concatenate(nodes) if nodes else np.zeros(0, dtype=nodes[0].dtype)
    shift = np.repeat(offsets, sizes)
    return {
        "roots": offsets,
        "feature": cat["feature_idx"].astype(np.int64),
        "threshold": cat["num_threshold"].astype(np.float64),
        "missing_left": cat["missing_go_to_left"].astype(bool),
        "left": cat["left"].astype(np.int64) + shift,
        "right": cat["right"].astype(np.int64) + shift,
        "is_leaf": cat["is_leaf"].astype(bool),
        "value": cat["value"].astype(np.float64),
        "baseline": np.asarray(est._baseline_prediction, dtype=np.float64).reshape(-1)[:1],
    }


def predict_forest(f: dict, X: np.ndarray) -> np.ndarray:
    """(n,) raw prediction: baseline plus every tree's leaf value, trees added in order."""
    X = np.asarray(X, dtype=np.float64)
    n, roots = len(X), f["roots"]
    node = np.broadcast_to(roots, (n, len(roots))).copy()  # (n, n_trees) current node per tree
    rows = np.arange(n)[:, None]
    active = ~f["is_leaf"][node]
    while active.any():
        feat = f["feature"][node]
        x = X[rows, feat]
        go_left = np.where(np.isnan(x), f["missing_left"][node], x <= f["threshold"][node])
        nxt = np.where(go_left, f["left"][node], f["right"][node])
        node = np.where(active, nxt, node)
        active = ~f["is_leaf"][node]
    leaf = f["value"][node]
    out = np.full(n, f["baseline"][0])
    for t in range(leaf.shape[1]):
        out += leaf[:, t]
    return out
