"""Distilled ensemble: one MLP trained to answer what a deep ensemble answers, five times faster.

A deep ensemble's mean is more accurate than any of its members (their errors partly cancel), but
it costs ``n_members`` networks per query. :class:`DistilledSurrogate` fits the ensemble (the
*teacher*), queries it at ``n_synthetic`` extra input points, and trains one MLP (the *student*)
on the teacher's mean ln y there plus the true values at the training cases; a second, smaller MLP learns the
teacher's calibrated standard deviation of ln y at the same points. ``predict`` runs one network;
``predict_interval`` two. Spectra come from the teacher (they are not the hot path).

Synthetic points: ``box_share`` of them on a scrambled Sobol sequence over the declared input box
(friction models in turn), the rest near the training cases (a random case's inputs moved
uniformly by up to ``jitter`` of each input's range, reflected at the box edges, with that case's
friction model), so that the student sees most points where the training design put them (e.g. a
densely sampled hard region) and still covers the whole box.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.base import clone

from ..data import FRICTION_COLUMN, SurrogateData, from_arrays
from .base import Surrogate, check_choice, check_range
from .ensemble import EnsembleSurrogate
from .mlp import MLPSurrogate
from .registry import register
from .spectral import SpectralMixin

STD_SUFFIX = "__std"  # student target column of a target's standard deviation of ln y


@register("distilled")
class DistilledSurrogate(SpectralMixin, Surrogate):
    """One MLP trained on a deep ensemble's answers (see the module docstring).

    Parameters
    ----------
    teacher : the ensemble template (default: ``EnsembleSurrogate()``), fitted by ``fit``; or an
        ensemble already fitted on the same data (e.g. the pipeline's own ``ensemble`` model), which
        ``fit`` then uses as it is instead of training a second one. A fitted teacher must have seen
        the same inputs, targets and number of cases as the distilled model (checked). ``clone``
        gives, as always, an unfitted copy: a clone trains its teacher.
    student : the MLP template (default: ``MLPSurrogate(batch_size=512, learning_rate=2e-3,
        schedule="cosine", max_epochs=200, patience=200)``: warm-started from a teacher member, it only
        fine-tunes; 18 000 rows make large batches cheap per row); its ``targets`` and ``spectra`` are
        set by the fit (the scalar targets and their spreads; no spectra).
    spread_student : the MLP template of the spread (default: ``MLPSurrogate(hidden=(64, 64),
        batch_size=512, learning_rate=6e-3, schedule="cosine", max_epochs=400, patience=400)``); trained
        apart from the mean (see ``_fit``), from random weights; only ``predict_log_std`` /
        ``predict_interval`` run it.
    n_synthetic : teacher queries added to the training cases (>= 0). Chosen by the student's
        distance from its teacher at 4000 other queries (not by any physics run): against a
        5-member ensemble on 2000 cases, 8000 queries (patience 200) leave |Δ ln y| 0.49 % median,
        4.1 % p95; 16000 (patience 400) 0.29 % and 2.8 %.
    box_share : share of them spread over the whole input box, in [0, 1].
    jitter : how far the other ones move from a training case, as a share of each input's range,
        in [0, 0.5].
    warm_start : start the student from the teacher's first member's scalar head (mapped to the
        student's target scaling) instead of random weights, when their widths and activation match;
        the student then only has to move from one member's answer to the ensemble's mean. Measured
        on the ``large`` data (2000 cases, 1024 fresh): from random weights, 200 cosine epochs at batch
        512 leave RMS θ̈x at 1.52 / 8.78 % (median / p95 relative error; still improving); warm, 100
        epochs at a fifth of the rate give 1.12 / 6.82 % in a quarter less time, 200 epochs at a
        third 1.15 / 6.69 %, and the old recipe (random start, batch 128, patience 400) 1.15 / 7.25 %
        in about ten times the time (the same teacher for all four).
    seed : seeds the synthetic points and the student.
    progress : progress bars of everything this model trains (the teacher's members and both
        students): None leaves each template's own ``progress``, True / False sets it on all of them.
    """

    weights_format = "pt"
    resumable = True  # the teacher's finished members

    def __init__(
        self,
        teacher=None,
        student=None,
        spread_student=None,
        n_synthetic=16000,
        box_share=0.5,
        jitter=0.05,
        warm_start=True,
        seed=0,
        progress=None,
    ):
        self.teacher = teacher
        self.student = student
        self.spread_student = spread_student
        self.n_synthetic = n_synthetic
        self.box_share = box_share
        self.jitter = jitter
        self.warm_start = warm_start
        self.seed = seed
        self.progress = progress

    def _teacher(self) -> EnsembleSurrogate:
        return EnsembleSurrogate() if self.teacher is None else self.teacher

    def _student(self) -> MLPSurrogate:
        if self.student is None:
            return MLPSurrogate(batch_size=512, learning_rate=2e-3, schedule="cosine", max_epochs=200, patience=200)
        return self.student

    def _spread_student(self) -> MLPSurrogate:
        if self.spread_student is None:
            return MLPSurrogate(
                hidden=(64, 64), batch_size=512, learning_rate=6e-3, schedule="cosine", max_epochs=400, patience=400
            )
        return self.spread_student

    def _derived_features(self):
        return self._teacher()._derived_features()

    def _validate_params(self) -> None:
        owner = type(self).__name__
        if not isinstance(self._teacher(), EnsembleSurrogate):
            raise ValueError(f"{owner}.teacher must be an EnsembleSurrogate, got {type(self._teacher()).__name__}")
        for name, model in (("student", self._student()), ("spread_student", self._spread_student())):
            if not isinstance(model, MLPSurrogate):
                raise ValueError(f"{owner}.{name} must be an MLPSurrogate, got {type(model).__name__}")
        check_range(owner, "n_synthetic", self.n_synthetic, 0, 1e7, integer=True)
        check_range(owner, "box_share", self.box_share, 0, 1)
        check_range(owner, "jitter", self.jitter, 0, 0.5)
        check_choice(owner, "warm_start", self.warm_start, (True, False))
        check_range(owner, "seed", self.seed, 0, 2**32 - 1, integer=True)
        check_choice(owner, "progress", self.progress, (None, True, False))
        self._teacher()._validate_params()
        self._student()._validate_params()
        self._spread_student()._validate_params()

    # -- fitting --------------------------------------------------------------------------------------

    def _sub_model(self, template: Surrogate, **params) -> Surrogate:
        """An unfitted copy of ``template`` with ``params`` and the distilled model's ``progress`` (when set)."""
        model = clone(template).set_params(**params)
        if self.progress is not None:
            model.set_params(progress=bool(self.progress))
        return model

    def accepts_teacher(self, model) -> bool:
        """True when ``model`` is a fitted ensemble with this model's teacher hyperparameters (``progress``
        aside), i.e. what ``fit`` would train as the teacher on the same data: pass it as ``teacher``
        (``set_params(teacher=model)``) and it is used instead of a second, identical training."""
        from ..io import encode_params

        def params(m):
            return {k: v for k, v in encode_params(m.get_params(deep=False)).items() if k != "progress"}

        template = self._teacher()
        return (
            isinstance(model, EnsembleSurrogate)
            and model.is_fitted
            and not template.is_fitted
            and params(model) == params(template)
        )

    def _fitted_teacher(self, data: SurrogateData, checkpoint_dir=None) -> EnsembleSurrogate:
        """The given teacher when it is fitted (checked against this fit's data), else a fitted copy."""
        given = self._teacher()
        if not given.is_fitted:
            return self._sub_model(given).fit(data, checkpoint_dir=checkpoint_dir)
        mismatch = [
            name
            for name, mine, theirs in (
                ("inputs", self.feature_spec_, given.feature_spec_),
                ("targets", self.target_names_, given.target_names_),
                ("number of cases", self.n_train_cases_, given.n_train_cases_),
            )
            if mine != theirs
        ]
        if mismatch:
            raise ValueError(
                f"{type(self).__name__}.teacher is fitted on other data than this fit's: its "
                f"{', '.join(mismatch)} differ; pass an unfitted teacher to train one here"
            )
        return given

    def _fit(self, features: np.ndarray, ylog: np.ndarray, data: SurrogateData, checkpoint_dir=None) -> None:
        teacher = self._fitted_teacher(data, checkpoint_dir)
        if teacher.feature_spec_ != self.feature_spec_ or teacher.target_names_ != self.target_names_:
            raise ValueError("the teacher saw different inputs or targets than the distilled model")
        synthetic = self._synthetic_inputs(data)
        syn_mean, syn_std = teacher._predict_log_std(self.feature_spec_.transform(synthetic, extrapolation="error"))
        _, real_std = teacher._predict_log_std(features)
        names = list(self.target_names_)
        std_names = [t + STD_SUFFIX for t in names]
        fixed = {k: v for k, v in self.feature_spec_.fixed}
        real = data.frame[list(self.feature_spec_.inputs) + [FRICTION_COLUMN]].reset_index(drop=True)
        real = real.assign(**fixed, **dict(zip(names, np.exp(ylog).T)), **dict(zip(std_names, real_std.T)))
        syn = synthetic.assign(**fixed, **dict(zip(names, np.exp(syn_mean).T)), **dict(zip(std_names, syn_std.T)))
        frame = pd.concat([real, syn], ignore_index=True)
        meta = dict(data.metadata)
        meta["input_columns"] = list(self.feature_spec_.inputs) + list(fixed)
        table = from_arrays(frame, None, None, meta)
        # Two students, each with its own early stopping: the spread is a noisy function of the
        # inputs, and sharing a loss with it stops the mean's training far too early.
        student = self._sub_model(self._student(), targets=tuple(names), spectra=False, seed=int(self.seed))
        init = self._warm_member(teacher, student)
        student.fit(table, description="student (mean)", **({"init": init} if init is not None else {}))
        spread = self._sub_model(self._spread_student(), targets=tuple(std_names), spectra=False, seed=int(self.seed))
        spread.fit(table, description="student (spread)")
        for m in (student, spread):
            if m.feature_spec_ != self.feature_spec_:
                raise ValueError("a student saw different inputs than the distilled model")
        self.teacher_ = teacher
        self.student_ = student
        self.spread_student_ = spread
        self.n_synthetic_ = len(synthetic)

    def _warm_member(self, teacher: EnsembleSurrogate, student: MLPSurrogate):
        """The teacher member the student starts from (``warm_start``), or None."""
        if not self.warm_start:
            return None
        member = teacher.members_[0]
        same = (
            isinstance(member, MLPSurrogate)
            and tuple(member.hidden) == tuple(student.hidden)
            and member.activation == student.activation
        )
        return member if same else None

    def _synthetic_inputs(self, data: SurrogateData) -> pd.DataFrame:
        """(n_synthetic rows) inputs and friction model of the teacher queries."""
        import warnings

        from scipy.stats import qmc

        spec = self.feature_spec_
        lo, hi = np.array(spec.lows), np.array(spec.highs)
        n = int(self.n_synthetic)
        n_box = int(round(float(self.box_share) * n))
        rng = np.random.default_rng(int(self.seed))
        d = len(spec.inputs)
        with warnings.catch_warnings():  # any n is fine here: the points only need to cover the box
            warnings.filterwarnings("ignore", message=".*balance properties of Sobol")
            unit_box = qmc.Sobol(d, scramble=True, seed=rng).random(n_box) if n_box else np.zeros((0, d))
        models_box = np.array(spec.friction_models)[np.arange(n_box) % len(spec.friction_models)]
        rows = rng.integers(0, len(data), n - n_box)
        width = np.where(hi > lo, hi - lo, 1.0)
        start = (data.frame[list(spec.inputs)].to_numpy(dtype=np.float64)[rows] - lo) / width
        moved = start + rng.uniform(-1.0, 1.0, start.shape) * float(self.jitter)
        moved = np.abs(moved)  # reflect at 0 ...
        moved = 1.0 - np.abs(1.0 - moved)  # ... and at 1
        unit = np.vstack([unit_box, moved])
        frame = pd.DataFrame(lo + unit * (hi - lo), columns=list(spec.inputs))
        frame[FRICTION_COLUMN] = np.concatenate([models_box, data.frame[FRICTION_COLUMN].to_numpy()[rows]])
        return frame

    # -- prediction -----------------------------------------------------------------------------------

    def _predict_log(self, features: np.ndarray) -> np.ndarray:
        return self.student_._predict_log(features)

    def _predict_log_std(self, features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.student_._predict_log(features), np.exp(self.spread_student_._predict_log(features))

    @property
    def spectral_(self):
        return self.teacher_.spectral_

    def _spectral_log(self, features: np.ndarray) -> np.ndarray:
        return self.teacher_._spectral_log(features)

    # -- persistence ----------------------------------------------------------------------------------

    def _state(self) -> tuple[dict, dict]:
        state = self._base_state()
        state["n_synthetic"] = int(self.n_synthetic_)
        arrays = {}
        for name, model in (
            ("teacher", self.teacher_),
            ("student", self.student_),
            ("spread_student", self.spread_student_),
        ):
            s, a = model._state()
            state[name] = s
            arrays.update({f"{name}.{k}": v for k, v in a.items()})
        return state, arrays

    def _set_state(self, state: dict, arrays: dict) -> None:
        self._set_base_state(state)
        self.n_synthetic_ = int(state.get("n_synthetic", 0))
        for name, template in (
            ("teacher", self._teacher()),
            ("student", self._student()),
            ("spread_student", self._spread_student()),
        ):
            model = (
                self._sub_model(template)
                if name == "teacher"
                else self._sub_model(template, spectra=False, seed=int(self.seed))
            )
            prefix = f"{name}."
            model._set_state(state[name], {k[len(prefix) :]: v for k, v in arrays.items() if k.startswith(prefix)})
            setattr(self, f"{name}_", model)
