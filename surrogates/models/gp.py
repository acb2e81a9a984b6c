"""Gaussian-process baseline on the scalar targets (scikit-learn): shared or per-target hyperparameters.

Kernel: C · Matérn(ν, one length scale per feature) + white noise, on the scaled features and the
standardised ln(target). The training inputs, the dual coefficients α and the kernel
hyperparameters θ are the weights (a GP keeps its data); the predictive mean is k(x, X) α for every
target, computed by the same code before and after saving, so a round trip is exact. The Cholesky
factor for the standard deviation is rebuilt from X and θ on first use.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_solve, cholesky, solve_triangular

from ..data import SurrogateData
from ..targets import Standardizer
from .base import Surrogate, check_choice, check_derived, check_range
from .registry import register

KERNELS = ("matern52", "matern32", "rbf")


@register("gp")
class GPSurrogate(Surrogate):
    """Gaussian-process regression per scalar target (baseline, scalars only).

    Parameters
    ----------
    kernel : "matern52", "matern32" or "rbf" (with ARD length scales, constant amplitude, white noise).
    n_restarts : extra optimiser restarts of the marginal likelihood.
    max_train_cases : cap on training cases (a seeded random subset beyond it; GP cost grows as n³).
    per_target : one set of kernel hyperparameters per target (slow: scikit-learn's likelihood gradient
        costs O(n² p) per step) instead of one set shared by all standardised targets.
    targets : scalar target columns (None: every rms_* and ptp_* column).
    derived_features : physics features appended to the inputs (:mod:`surrogates.derived`): None
        (default: the baseline sees the operating conditions only), "auto" or a list of names.
    seed : seeds the subset and the restarts.
    """

    def __init__(
        self,
        kernel="matern52",
        n_restarts=0,
        max_train_cases=1000,
        per_target=False,
        targets=None,
        derived_features=None,
        seed=0,
    ):
        self.kernel = kernel
        self.n_restarts = n_restarts
        self.max_train_cases = max_train_cases
        self.per_target = per_target
        self.targets = targets
        self.derived_features = derived_features
        self.seed = seed

    def _validate_params(self) -> None:
        owner = type(self).__name__
        check_derived(owner, self.derived_features)
        check_choice(owner, "kernel", self.kernel, KERNELS)
        check_range(owner, "n_restarts", self.n_restarts, 0, 100, integer=True)
        check_range(owner, "max_train_cases", self.max_train_cases, 2, 1e5, integer=True)
        check_range(owner, "seed", self.seed, 0, 2**32 - 1, integer=True)

    def _make_kernel(self, n_features: int):
        from sklearn.gaussian_process.kernels import RBF, ConstantKernel, Matern, WhiteKernel

        ls = np.ones(n_features)
        if self.kernel == "rbf":
            core = RBF(ls, length_scale_bounds=(1e-2, 1e3))
        else:
            core = Matern(ls, length_scale_bounds=(1e-2, 1e3), nu=2.5 if self.kernel == "matern52" else 1.5)
        return ConstantKernel(1.0, (1e-3, 1e3)) * core + WhiteKernel(1e-4, (1e-10, 1e0))

    def _fit(self, features: np.ndarray, ylog: np.ndarray, data: SurrogateData) -> None:
        import warnings

        from sklearn.exceptions import ConvergenceWarning
        from sklearn.gaussian_process import GaussianProcessRegressor

        rows = np.arange(len(features))
        if len(rows) > self.max_train_cases:
            rows = np.sort(np.random.default_rng(self.seed).choice(rows, int(self.max_train_cases), replace=False))
        X = features[rows]
        self.scaler_ = Standardizer.fit(ylog[rows])
        z = self.scaler_.transform(ylog[rows])
        groups = [[j] for j in range(z.shape[1])] if self.per_target else [list(range(z.shape[1]))]
        theta = np.empty((z.shape[1], len(self._make_kernel(X.shape[1]).theta)))
        notes = set()
        for cols in groups:
            gp = GaussianProcessRegressor(
                self._make_kernel(X.shape[1]),
                normalize_y=False,
                n_restarts_optimizer=int(self.n_restarts),
                random_state=int(self.seed),
            )
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", ConvergenceWarning)
                gp.fit(X, z[:, cols] if len(cols) > 1 else z[:, cols[0]])
            notes |= {str(w.message).split(". ")[0] for w in caught if issubclass(w.category, ConvergenceWarning)}
            theta[cols] = gp.kernel_.theta
        # Hyperparameters at their bounds are expected (e.g. inputs without influence); kept, not shouted.
        self.convergence_notes_ = sorted(notes)
        self.X_train_ = X
        self.theta_ = theta
        self._chol = {}
        self.alpha_ = np.empty_like(z)
        for cols in self._groups():
            self.alpha_[:, cols] = cho_solve((self._cholesky(cols[0]), True), z[:, cols], check_finite=False)

    def _groups(self) -> list[list[int]]:
        """Targets sharing identical hyperparameters (one kernel matrix per group)."""
        groups: dict[bytes, list[int]] = {}
        for j, th in enumerate(self.theta_):
            groups.setdefault(th.tobytes(), []).append(j)
        return list(groups.values())

    def _kernel_for(self, j: int):
        return self._make_kernel(self.X_train_.shape[1]).clone_with_theta(self.theta_[j])

    def _cholesky(self, j: int) -> np.ndarray:
        key = self.theta_[j].tobytes()
        if key not in self._chol:
            K = self._kernel_for(j)(self.X_train_)
            K[np.diag_indices_from(K)] += 1e-10
            self._chol[key] = cholesky(K, lower=True, check_finite=False)
        return self._chol[key]

    def _predict_z(self, features: np.ndarray, with_std: bool) -> tuple[np.ndarray, np.ndarray | None]:
        T = self.alpha_.shape[1]
        mean = np.empty((len(features), T))
        std = np.empty((len(features), T)) if with_std else None
        for cols in self._groups():
            k = self._kernel_for(cols[0])
            Ks = k(features, self.X_train_)
            mean[:, cols] = Ks @ self.alpha_[:, cols]
            if with_std:
                v = solve_triangular(self._cholesky(cols[0]), Ks.T, lower=True, check_finite=False)
                std[:, cols] = np.sqrt(np.maximum(k.diag(features) - np.sum(v * v, axis=0), 0.0))[:, None]
        return mean, std

    def _predict_log(self, features: np.ndarray) -> np.ndarray:
        return self.scaler_.inverse(self._predict_z(features, False)[0])

    def _predict_log_std(self, features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        mean, std = self._predict_z(features, True)
        return self.scaler_.inverse(mean), std * self.scaler_.std

    def _state(self) -> tuple[dict, dict]:
        state = self._base_state()
        state["scaler"] = self.scaler_.to_dict()
        state["convergence_notes"] = self.convergence_notes_
        return state, {"X_train": self.X_train_, "theta": self.theta_, "alpha": self.alpha_}

    def _set_state(self, state: dict, arrays: dict) -> None:
        self._set_base_state(state)
        self.scaler_ = Standardizer.from_dict(state["scaler"])
        self.X_train_ = np.asarray(arrays["X_train"], dtype=np.float64)
        self.theta_ = np.asarray(arrays["theta"], dtype=np.float64)
        self.alpha_ = np.asarray(arrays["alpha"], dtype=np.float64)
        self.convergence_notes_ = state.get("convergence_notes", [])
        self._chol = {}
