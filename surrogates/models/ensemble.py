"""Deep ensemble: independently seeded copies of a torch surrogate; mean and spread of their answers.

Each member gets its own seed (initial weights, validation split, batch order). The prediction is the
mean of the members' ln(y); the uncertainty is their standard deviation, scaled per target on a
calibration split that no member trains on, so that the central ``level`` interval covers ``level`` of
the calibration cases (members trained by MSE share their approximation error; without the scaling
their spread is too narrow). With ``calibrate=False`` the raw spread is used. The scale is the
split-conformal quantile (the ceil((n + 1) level)-th smallest standardised error of the n calibration
cases, :func:`~surrogates.calibration_groups.conformal_factor`). With ``calibration_groups`` (a
grouping of :mod:`surrogates.calibration_groups`, e.g. "contact_loss") each group of cases gets the
quantile of its own calibration cases, so that the level holds inside each regime and not only on
average; a group with too few calibration cases for the level takes the pooled scale. ``fit(data,
calibration_data=fresh)`` calibrates on ``fresh`` instead (cases drawn like those the intervals are
for, e.g. when ``data`` was chosen adaptively), and every member trains on all of ``data``.

The members train side by side, one batched step for all of them (:func:`~surrogates.models.mlp.fit_stack`),
each with its own seed, validation split, batch order, schedule and early stopping. Fitting with
``checkpoint_dir`` saves every member as its stack finishes; fitting again with the same data,
parameters and directory reuses the finished members, so an interrupted fit loses at most one stack
(with ``n_jobs`` > 1 the members are split into that many stacks).
"""

from __future__ import annotations

import hashlib
import json
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.base import clone

from ..calibration_groups import conformal_factor, get_grouping
from ..data import SurrogateData, as_surrogate_data
from ..targets import log_targets
from .base import Surrogate, check_choice, check_range, normal_quantile
from .mlp import MLPSurrogate, fit_stack
from .registry import register
from .spectral import SpectralMixin


@register("ensemble")
class EnsembleSurrogate(SpectralMixin, Surrogate):
    """Ensemble of ``n_members`` clones of ``estimator`` (default: an :class:`MLPSurrogate`).

    Parameters
    ----------
    estimator : the member template (a torch surrogate); its ``seed`` is replaced per member.
    n_members : number of members (>= 2).
    calibrate : scale the spread on the calibration split (see the module docstring).
    calibration_fraction : share of cases held out for calibration (0 with ``calibrate=False``).
    calibration_groups : None (one scale per target) or the name of a calibration grouping
        (:mod:`surrogates.calibration_groups`): one scale per group and target.
    level : interval level the calibration targets.
    seed : seeds the calibration split and the members' seeds.
    n_jobs : processes the members are trained in, as that many stacks of at least two members
        (1: one stack in this process). A member's weights do not depend on where it was trained.
    progress : progress bars of the members' training: None leaves the template's own ``progress``,
        True / False sets it on every member (so ``set_params(progress=False)`` silences the whole fit).
    warm_start : refit each member from its own previous weights (:class:`MLPSurrogate` ``warm_start``)
        when the ensemble is already fitted with as many members; members then train in this process.
    """

    resumable = True

    def __init__(
        self,
        estimator=None,
        n_members=5,
        calibrate=True,
        calibration_fraction=0.1,
        calibration_groups=None,
        level=0.9,
        seed=0,
        n_jobs=1,
        progress=None,
        warm_start=False,
    ):
        self.estimator = estimator
        self.n_members = n_members
        self.calibrate = calibrate
        self.calibration_fraction = calibration_fraction
        self.calibration_groups = calibration_groups
        self.level = level
        self.seed = seed
        self.n_jobs = n_jobs
        self.progress = progress
        self.warm_start = warm_start

    @property
    def weights_format(self) -> str:
        return self._template().weights_format

    def _template(self) -> Surrogate:
        return MLPSurrogate() if self.estimator is None else self.estimator

    def _member_template(self) -> Surrogate:
        """A fresh copy of the template with the ensemble's ``progress`` (when set) applied."""
        member = clone(self._template())
        if self.progress is not None:
            member.set_params(progress=bool(self.progress))
        return member

    def _validate_params(self) -> None:
        owner = type(self).__name__
        check_range(owner, "n_members", self.n_members, 2, 1000, integer=True)
        check_range(owner, "level", self.level, 0, 1, lo_open=True)
        check_range(owner, "seed", self.seed, 0, 2**32 - 1, integer=True)
        check_range(owner, "n_jobs", self.n_jobs, 1, 1024, integer=True)
        check_choice(owner, "progress", self.progress, (None, True, False))
        check_choice(owner, "warm_start", self.warm_start, (True, False))
        if self.calibrate:
            check_range(owner, "calibration_fraction", self.calibration_fraction, 0, 0.5, lo_open=True)
        if self.calibration_groups is not None:
            try:
                get_grouping(self.calibration_groups)
            except ValueError as e:
                raise ValueError(f"{owner}.calibration_groups: {e}") from None
            if not self.calibrate:
                raise ValueError(f"{owner}.calibration_groups = {self.calibration_groups!r} needs calibrate=True")
        if not isinstance(self._template(), MLPSurrogate):
            raise ValueError(
                f"{owner}.estimator must be a torch surrogate (MLPSurrogate), got {type(self._template()).__name__}"
            )
        self._template()._validate_params()

    def _derived_features(self):
        return self._template()._derived_features()

    def member_seeds(self) -> list[int]:
        """The members' seeds, derived from ``seed``."""
        ss = np.random.SeedSequence(int(self.seed)).spawn(int(self.n_members))
        return [int(s.generate_state(1)[0]) for s in ss]

    @property
    def takes_calibration_data(self) -> bool:
        return bool(self.calibrate)

    def _fit(
        self, features: np.ndarray, ylog: np.ndarray, data: SurrogateData, checkpoint_dir=None, calibration_data=None
    ) -> None:
        n = len(data)
        cal = np.zeros(0, dtype=np.int64)
        if calibration_data is not None and not self.calibrate:
            raise ValueError(f"{type(self).__name__}: calibration_data given, but calibrate=False")
        if self.calibration_groups is not None:  # before training: a wrong grouping fails at once
            grouping = get_grouping(self.calibration_groups)
            if not grouping.applies_to(self.feature_spec_.inputs):
                raise ValueError(
                    f"{type(self).__name__}.calibration_groups = {self.calibration_groups!r} needs one of the inputs "
                    f"{list(grouping.requires)}; the training data vary {list(self.feature_spec_.inputs)}"
                )
        if self.calibrate and calibration_data is None:
            cal = _stratified_holdout(data, float(self.calibration_fraction), int(self.seed))
        train_rows = np.setdiff1d(np.arange(n), cal)
        train = data.subset(train_rows)
        fingerprint = _fingerprint(train, self._template())
        seeds = self.member_seeds()
        members: dict[int, Surrogate] = {}
        for i, seed in enumerate(seeds):
            m = self._load_checkpoint(checkpoint_dir, i, fingerprint, seed)
            if m is not None:
                members[i] = m
        todo = [i for i in range(len(seeds)) if i not in members]
        for i, member in self._train_members(train, todo, seeds):
            self._save_checkpoint(checkpoint_dir, i, fingerprint, member)
            members[i] = member
        members = [members[i] for i in range(len(seeds))]
        for member in members:
            if member.feature_spec_ != self.feature_spec_ or member.target_names_ != self.target_names_:
                raise ValueError(
                    "an ensemble member saw different inputs or targets than the ensemble "
                    "(a friction model with too few cases for the calibration split?)"
                )
        self.members_ = members
        if calibration_data is None:
            self._calibrate(features[cal], ylog[cal])
        else:
            cdata = as_surrogate_data(calibration_data)
            features_cal = self.feature_spec_.transform(cdata.frame, extrapolation="warn")
            self._calibrate(features_cal, log_targets(cdata.frame, self.target_names_))

    def _calibrate(self, features: np.ndarray, ylog: np.ndarray) -> None:
        """The scales of the spread from the calibration cases (features (n, d), ln targets (n, T))."""
        t = ylog.shape[1]
        self.calibration_factors_ = np.ones(t)
        self.calibration_cases_ = int(len(features))
        self.group_factors_ = np.ones((1, t))
        self.group_cases_ = np.array([len(features)], dtype=np.int64)
        if not self.calibrate:
            return
        mean, std = self._member_stats(features)
        z = (ylog - mean) / np.maximum(std, 1e-12)
        reference = normal_quantile(0.5 + self.level / 2)
        pooled = conformal_factor(z, float(self.level), reference)
        if np.isnan(pooled).any():
            need = int(np.ceil(self.level / (1 - self.level) - 1e-9))  # ceil((n + 1) level) <= n from here
            warnings.warn(
                f"{len(z)} calibration cases are too few for the conformal scale at level {self.level} "
                f"(at least {need}); the spread is scaled by the largest standardised error instead "
                "(raise calibration_fraction or the number of cases)",
                stacklevel=3,
            )
            pooled = np.abs(z).max(axis=0) / reference
        self.calibration_factors_ = pooled
        if self.calibration_groups is None:
            self.group_factors_ = pooled[None, :]
            return
        grouping = get_grouping(self.calibration_groups)
        g = self._groups(features)
        factors = np.empty((len(grouping.groups), t))
        counts = np.zeros(len(grouping.groups), dtype=np.int64)
        for k in range(len(grouping.groups)):
            counts[k] = int((g == k).sum())
            f = conformal_factor(z[g == k], float(self.level), reference)
            factors[k] = np.where(np.isnan(f), pooled, f)  # too few cases in the group: the pooled scale
        self.group_factors_, self.group_cases_ = factors, counts

    def _groups(self, features: np.ndarray) -> np.ndarray:
        """(n,) calibration group of each row of ``features`` (zeros without ``calibration_groups``)."""
        if self.calibration_groups is None:
            return np.zeros(len(features), dtype=np.int64)
        grouping = get_grouping(self.calibration_groups)
        return grouping.assign(self.feature_spec_.parameters_of(features), len(features))

    def _train_members(self, train: SurrogateData, todo: list[int], seeds: list[int]):
        """Yield (index, fitted member) for the members in ``todo``: trained side by side in one batched
        training (:func:`~surrogates.models.mlp.fit_stack`), in this process or split into ``n_jobs``
        stacks of at least two members in other processes. A member's weights depend neither on where
        it was trained nor on which members shared its stack."""
        jobs = min(int(self.n_jobs), max(1, len(todo) // 2))
        previous = getattr(self, "members_", None) if self.warm_start else None
        if previous is not None and len(previous) != len(seeds):
            previous = None
        if jobs <= 1 or previous is not None:
            members = []
            for i in todo:
                if previous is not None:  # warm: member i refits from its own previous weights
                    member = previous[i].set_params(seed=seeds[i], warm_start=True)
                    if self.progress is not None:
                        member.set_params(progress=bool(self.progress))
                else:
                    member = self._member_template().set_params(seed=seeds[i])
                members.append(member)
            fit_stack(members, train, [f"member {i + 1}/{self.n_members}" for i in todo])
            if previous is not None:  # the members' hyperparameters back to the template's
                for member in members:
                    member.set_params(warm_start=self._template().warm_start)
            yield from zip(todo, members)
            return
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        from tqdm.auto import tqdm

        from ..io import encode_params

        template = self._member_template()
        params = encode_params(clone(template).set_params(progress=False).get_params(deep=False))
        groups = [list(g) for g in np.array_split(np.asarray(todo), jobs)]
        with ProcessPoolExecutor(jobs, mp_context=mp.get_context("spawn")) as pool:
            futures = {
                pool.submit(_fit_members, self._template().architecture, params, [seeds[i] for i in g], train): g
                for g in groups
            }
            bar = tqdm(
                total=len(todo),
                desc=f"members ({jobs} processes)",
                leave=False,
                disable=not getattr(template, "progress", False),
            )
            for fut in as_completed(futures):
                for i, (state, arrays) in zip(futures[fut], fut.result()):
                    member = clone(template).set_params(seed=seeds[i])
                    member._set_state(state, arrays)
                    bar.update()
                    yield int(i), member
            bar.close()

    # -- checkpoints ----------------------------------------------------------------------------------

    @staticmethod
    def _member_dir(checkpoint_dir, i: int) -> Path:
        return Path(checkpoint_dir) / f"member-{i:03d}"

    def _load_checkpoint(self, checkpoint_dir, i: int, fingerprint: str, seed: int):
        if checkpoint_dir is None:
            return None
        from ..io import load_model

        d = self._member_dir(checkpoint_dir, i)
        tag = d / "fingerprint.json"
        if not tag.is_file():
            return None
        try:
            stored = json.loads(tag.read_text())
        except (OSError, UnicodeDecodeError, json.JSONDecodeError):
            return None  # a tag cut short by a kill during its write: the member is retrained, not trusted
        if stored != {"fingerprint": fingerprint, "seed": seed}:
            return None
        return load_model(d)

    def _save_checkpoint(self, checkpoint_dir, i: int, fingerprint: str, member) -> None:
        if checkpoint_dir is None:
            return
        from ..io import save_model, write_text_atomic

        d = self._member_dir(checkpoint_dir, i)
        save_model(member, d)
        write_text_atomic(json.dumps({"fingerprint": fingerprint, "seed": member.seed}), d / "fingerprint.json")

    # -- prediction -----------------------------------------------------------------------------------

    def _member_stats(self, features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        preds = np.stack([m._predict_log(features) for m in self.members_])  # (m, n, T)
        return preds.mean(axis=0), preds.std(axis=0, ddof=1)

    def _predict_log(self, features: np.ndarray) -> np.ndarray:
        return self._member_stats(features)[0]

    def _predict_log_std(self, features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        mean, std = self._member_stats(features)
        if self.calibration_groups is None:
            return mean, std * self.calibration_factors_
        return mean, std * self.group_factors_[self._groups(features)]

    @property
    def spectral_(self):
        """The members' spectral representation (shared: same data, same basis)."""
        return self.members_[0].spectral_

    def _spectral_log(self, features: np.ndarray) -> np.ndarray:
        """(n, C·K) mean over members of the ln line amplitudes (a geometric mean of amplitudes)."""
        return np.mean([m._spectral_log(features) for m in self.members_], axis=0)

    # -- persistence ----------------------------------------------------------------------------------

    def _state(self) -> tuple[dict, dict]:
        state = self._base_state()
        state["calibration_factors"] = self.calibration_factors_.tolist()
        state["calibration_cases"] = self.calibration_cases_
        state["group_factors"] = self.group_factors_.tolist()
        state["group_cases"] = self.group_cases_.tolist()
        state["members"] = []
        arrays = {}
        for i, m in enumerate(self.members_):
            s, a = m._state()
            state["members"].append({"seed": m.seed, "state": s})
            arrays.update({f"member{i}.{k}": v for k, v in a.items()})
        return state, arrays

    def _set_state(self, state: dict, arrays: dict) -> None:
        self._set_base_state(state)
        self.calibration_factors_ = np.asarray(state["calibration_factors"], dtype=np.float64)
        self.calibration_cases_ = int(state.get("calibration_cases", 0))
        self.group_factors_ = np.asarray(state.get("group_factors", [state["calibration_factors"]]), dtype=np.float64)
        self.group_cases_ = np.asarray(state.get("group_cases", [self.calibration_cases_]), dtype=np.int64)
        members = []
        for i, entry in enumerate(state["members"]):
            m = self._member_template().set_params(seed=entry["seed"])
            prefix = f"member{i}."
            m._set_state(entry["state"], {k[len(prefix) :]: v for k, v in arrays.items() if k.startswith(prefix)})
            members.append(m)
        self.members_ = members


def _fit_members(architecture: str, params: dict, seeds: list[int], train: SurrogateData) -> list[tuple[dict, dict]]:
    """Worker: fit one stack of members, return their saved states (JSON-able dict, arrays)."""
    from ..io import decode_params
    from .registry import get_architecture

    members = [get_architecture(architecture)(**decode_params(params)).set_params(seed=s) for s in seeds]
    return [m._state() for m in fit_stack(members, train)]


def _stratified_holdout(data: SurrogateData, fraction: float, seed: int) -> np.ndarray:
    """Row indices of a seeded holdout with ``fraction`` of each friction model's cases (at least one)."""
    from ..data import FRICTION_COLUMN

    rng = np.random.default_rng(seed + 7919)
    models = data.frame[FRICTION_COLUMN].to_numpy()
    rows = []
    for m in sorted(set(models)):
        idx = np.flatnonzero(models == m)
        k = int(round(len(idx) * fraction))
        if len(idx) >= 3:
            rows.append(rng.choice(idx, size=max(1, k), replace=False))
    return np.sort(np.concatenate(rows)) if rows else np.zeros(0, dtype=np.int64)


def _fingerprint(data: SurrogateData, template: Surrogate) -> str:
    """Hash of the training cases and the member hyperparameters (seed excluded)."""
    from ..io import encode_params

    h = hashlib.sha256()
    cols = list(data.frame.columns)
    h.update(json.dumps(cols).encode())
    h.update(pd.util.hash_pandas_object(data.frame, index=False).to_numpy().tobytes())
    for k in sorted(data.spectra):
        h.update(k.encode())
        h.update(np.ascontiguousarray(data.spectra[k]).tobytes())
    params = {k: v for k, v in template.get_params(deep=False).items() if k not in ("seed", "progress")}
    h.update(json.dumps(encode_params(params), sort_keys=True, default=repr).encode())
    return h.hexdigest()[:32]
