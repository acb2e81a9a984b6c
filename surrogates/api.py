"""Workflows callable without the CLI: train a model from a dataset, evaluate it on fresh physics,
answer a query from a saved model.

* :func:`train_model` (:class:`TrainJob`) reads a dataset, fits the named architecture, saves it.
* :func:`fresh_sweep` / :func:`generate_fresh` draw new operating points inside the training ranges
  with another seed and design and run the solver on them through ``rbs_data`` (resumable).
* :func:`evaluate_model` compares a saved model (and baselines) with such a fresh dataset.
* :func:`predict` answers for given conditions, JSON-able.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .data import FRICTION_COLUMN, SurrogateData, load_dataset
from .evaluation import EvaluationResult, evaluate
from .io import load_model, save_model
from .models import Surrogate, make_model


@dataclass(frozen=True)
class TrainJob:
    """One training run: ``dataset`` (path, or several joined by :func:`~surrogates.data.concat`)
    -> ``architecture`` with ``params`` -> saved at ``out``.

    ``seed`` overrides the model's seed; ``max_cases`` keeps a seeded random subset of the dataset;
    ``checkpoint`` lets an ensemble resume from finished members (kept in ``out/checkpoints``).
    """

    dataset: str | tuple[str, ...]
    out: str
    architecture: str = "mlp"
    params: Mapping[str, Any] = field(default_factory=dict)
    seed: int | None = None
    max_cases: int | None = None
    checkpoint: bool = True

    def __post_init__(self):
        from .models import available_architectures

        if self.architecture not in available_architectures():
            raise KeyError(
                f"unknown surrogate architecture {self.architecture!r}; known: {list(available_architectures())}"
            )
        if self.seed is not None and (not isinstance(self.seed, int) or not 0 <= self.seed < 2**32):
            raise ValueError(f"TrainJob.seed = {self.seed!r}; must be an integer in [0, 4294967295]")
        if self.max_cases is not None and (not isinstance(self.max_cases, int) or self.max_cases < 2):
            raise ValueError(f"TrainJob.max_cases = {self.max_cases!r}; must be an integer >= 2")


def build_model(architecture: str, params: Mapping[str, Any] | None = None, seed: int | None = None) -> Surrogate:
    """An unfitted model; ``seed`` (if given) is set on it (an ensemble derives its members' seeds from it)."""
    params = dict(params or {})
    if seed is not None:
        params["seed"] = seed
    return make_model(architecture, **params)


def train_model(job: TrainJob, data: SurrogateData | None = None) -> tuple[Surrogate, dict]:
    """Fit and save; returns (model, info with timings and sizes)."""
    t0 = time.perf_counter()
    data = data if data is not None else load_dataset(job.dataset)
    if job.max_cases is not None and len(data) > job.max_cases:
        rows = np.sort(np.random.default_rng(job.seed or 0).choice(len(data), job.max_cases, replace=False))
        data = data.subset(rows)
    model = build_model(job.architecture, job.params, job.seed)
    t_read = time.perf_counter() - t0
    fit_kw = {}
    if model.resumable and job.checkpoint:
        fit_kw["checkpoint_dir"] = os.path.join(job.out, "checkpoints")
    t1 = time.perf_counter()
    model.fit(data, **fit_kw)
    t_fit = time.perf_counter() - t1
    save_model(model, job.out)
    info = {
        "architecture": job.architecture,
        "out": str(job.out),
        "n_cases": len(data),
        "read_seconds": t_read,
        "fit_seconds": t_fit,
        "targets": list(model.target_names_),
        "spectra": model.supports_spectra,
    }
    if hasattr(model, "train_result_"):
        info["training"] = model.train_result_
    return model, info


# -- fresh physics ---------------------------------------------------------------------------------


def fresh_sweep(training_metadata: Mapping[str, Any], n_cases: int, seed: int | None = None, design: str | None = None):
    """A fresh evaluation sweep for a model trained on ``training_metadata`` (a model's
    ``training_metadata_`` or a ``SurrogateData.metadata``): :func:`rbs_data.fresh_sweep` of its
    ``sweep``, refusing the design of each of its ``sources`` (the sweeps joined into it) and seed."""
    import rbs_data

    sweep_dict = training_metadata.get("sweep")
    if not isinstance(sweep_dict, Mapping):
        raise ValueError(
            "the model's training metadata has no sweep definition; evaluate it on a fresh "
            "dataset you generated (--dataset PATH)"
        )
    train = rbs_data.SweepDefinition.from_dict(sweep_dict, source="training sweep")
    used = [(s.get("design") or {}) for s in training_metadata.get("sources", [])]
    return rbs_data.fresh_sweep(train, n_cases, seed, design, used_designs=used or None)


def generate_fresh(
    training_metadata: Mapping[str, Any],
    n_cases: int,
    out_dir: str | os.PathLike,
    seed: int | None = None,
    design: str | None = None,
    workers: int | None = None,
    progress: bool = True,
) -> SurrogateData:
    """Run the solver on a fresh sweep (resumable in ``out_dir``) and read it back."""
    import rbs_data

    sweep = fresh_sweep(training_metadata, n_cases, seed, design)
    rbs_data.generate(sweep, out_dir, workers=workers, progress=progress)
    return load_dataset(out_dir)


def evaluate_model(
    model: Surrogate | str | os.PathLike,
    *,
    fresh: int | None = None,
    dataset: str | os.PathLike | None = None,
    out_dir: str | os.PathLike | None = None,
    seed: int | None = None,
    design: str | None = None,
    workers: int | None = None,
    baselines: Sequence[str | os.PathLike] | Mapping[str, Surrogate] = (),
    level: float = 0.9,
    progress: bool = True,
) -> EvaluationResult:
    """Evaluate a model (object or saved directory) against fresh physics.

    Either ``fresh`` (number of new cases, generated into ``out_dir/fresh_data``) or ``dataset`` (an
    existing fresh dataset). ``baselines``: saved model directories or {name: model}.
    """
    if (fresh is None) == (dataset is None):
        raise ValueError("give exactly one of fresh (a number of new cases) or dataset (a path)")
    mdl = load_model(model) if isinstance(model, (str, os.PathLike)) else model
    if dataset is not None:
        data = load_dataset(dataset)
    else:
        if out_dir is None:
            raise ValueError("out_dir is needed to hold the fresh dataset")
        data = generate_fresh(
            mdl.training_metadata_, fresh, Path(out_dir) / "fresh_data", seed, design, workers, progress
        )
    base = {}
    if isinstance(baselines, Mapping):
        base = dict(baselines)
    else:
        for b in baselines:
            bm = load_model(b)
            key = Path(b).name
            base[key if key not in base else f"{key} ({len(base)})"] = bm
    name = Path(model).name if isinstance(model, (str, os.PathLike)) else None
    return evaluate(mdl, data, name=name, level=level, baselines=base)


# -- queries ---------------------------------------------------------------------------------------


def predict(
    model: Surrogate | str | os.PathLike,
    conditions: Mapping[str, Any] | pd.DataFrame,
    *,
    spectra: bool = False,
    interval: float | None = None,
    extrapolation: str = "warn",
) -> list[dict]:
    """Answers for the given conditions, one dict per row: inputs, targets (with units where known),
    optionally the ``interval`` (e.g. 0.9) bounds and the spectra (frequencies in Hz)."""
    mdl = load_model(model) if isinstance(model, (str, os.PathLike)) else model
    frame = mdl.feature_spec_.to_frame(conditions)
    values = mdl.predict(frame, extrapolation=extrapolation)
    units = mdl.training_metadata_.get("units", {})
    bounds = mdl.predict_interval(frame, interval, extrapolation="ignore") if interval else None
    spec = mdl.predict_spectra(frame, extrapolation="ignore") if spectra else None
    out = []
    for i in range(len(frame)):
        row = {
            "inputs": {
                c: (frame[c].iloc[i] if c == FRICTION_COLUMN else float(frame[c].iloc[i])) for c in frame.columns
            },
            "outputs": {t: float(values[i, j]) for j, t in enumerate(mdl.target_names_)},
            "units": {t: units.get(t, "") for t in mdl.target_names_},
        }
        if bounds is not None:
            row["interval"] = {
                "level": interval,
                **{t: [float(bounds[0][i, j]), float(bounds[1][i, j])] for j, t in enumerate(mdl.target_names_)},
            }
        if spec is not None:
            row["spectra"] = {
                "frequencies_hz": mdl.frequencies_.tolist(),
                **{ch: spec[i, c].tolist() for c, ch in enumerate(mdl.spectral_channels_)},
            }
        out.append(row)
    return out
