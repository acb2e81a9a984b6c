"""Stage ``train``: fit (or reuse) every configured surrogate on the training data.

A model whose fingerprint (training data digest, architecture, hyperparameters, seeds, library
versions) matches the one saved beside it in ``models/<name>.fingerprint.json`` is loaded instead of
refitted; ``retrain`` refits, to the same weights. The exception is the adaptive stage's model: that
stage saves its last round there (:func:`adopt_model`: fitted on the same training cases, but warm-started
round after round, which the fingerprint file's ``source`` says), so it is loaded, not fitted a second
time; ``retrain`` (or a run killed between the last round and the hand-over) fits it cold, to other
weights. A model that takes a calibration set (an ensemble) is calibrated on the adaptive stage's
fresh calibration cases when the run has them (``[adaptive] calibration``); its fingerprint includes
them. Training curves go to ``figures/training_<name>.png``.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from rbs_data.jsonfile import read_json_object, write_json_atomic
from rbs_data.paths import inside, remove_tree

from ..results import DatasetInfo, ModelOutcome, digest
from .base import Stage, StageContext, register_stage, run_tags, tracked_run
from .data import model_frame


def model_fingerprint(model_cfg, train: DatasetInfo, calibration: "DatasetInfo | None" = None) -> str:
    """sha256 (16 hex) of what determines a trained model: training data, architecture, params
    (seeds included), the versions of the numerical libraries and, for a model that takes one, the
    calibration data."""
    from ..tracking import library_versions

    words = [
        train.digest,
        model_cfg.architecture,
        json.dumps(model_cfg.params_dict(), sort_keys=True),
        json.dumps(library_versions(("torch", "scikit-learn", "numpy")), sort_keys=True),
    ]
    if calibration is not None and model_cfg.build().takes_calibration_data:
        words.append(f"calibration:{calibration.digest}")
    return digest(words)


def train_model(
    model_cfg,
    train_data,
    fingerprint: str,
    out: Path,
    retrain: bool = False,
    progress: bool = True,
    earlier: "Mapping[str, Any] | None" = None,
    calibration_data=None,
):
    """Fit (or reuse) one model; returns (model, reused, fit_seconds). The model is saved in
    ``out/models/<name>`` and its fingerprint written beside it after the save completed.

    ``earlier``: models already fitted on the same data in this run; a model that can take one of them
    as its teacher (``accepts_teacher``: the distilled model and an ensemble of its teacher's settings)
    gets it instead of training an identical copy. ``calibration_data``: the run's calibration cases,
    given to a model that takes them."""
    from surrogates import load_model

    model_dir = inside(out / "models", model_cfg.name)
    tag = inside(out / "models", f"{model_cfg.name}.fingerprint.json")
    if not retrain and tag.is_file() and (model_dir / "config.json").is_file():
        saved = read_json_object(tag, "model fingerprint")
        if saved.get("fingerprint") == fingerprint:
            return load_model(model_dir), True, float(saved.get("fit_seconds", float("nan")))
    model = model_cfg.build()
    if not progress:
        _quiet(model)
    teacher = next(
        (m for m in (earlier or {}).values() if hasattr(model, "accepts_teacher") and model.accepts_teacher(m)), None
    )
    if teacher is not None:
        model.set_params(teacher=teacher)
    fit_kw = {}
    if model.resumable:  # finished members survive an interruption
        fit_kw["checkpoint_dir"] = str(inside(out / "checkpoints", model_cfg.name))
    if calibration_data is not None and model.takes_calibration_data:
        fit_kw["calibration_data"] = calibration_data
    t0 = time.perf_counter()
    model.fit(train_data, **fit_kw)
    fit_seconds = time.perf_counter() - t0
    _save_tagged(model, model_dir, tag, {"fingerprint": fingerprint, "fit_seconds": fit_seconds})
    if "checkpoint_dir" in fit_kw:  # the saved model now holds every member
        remove_tree(fit_kw["checkpoint_dir"], out / "checkpoints")
    return model, False, fit_seconds


def adopt_model(model_cfg, model, fingerprint: str, out: Path, fit_seconds: float, source: str) -> None:
    """Save a model fitted elsewhere in this run on the train stage's training data (the adaptive stage's
    last round) as this stage's ``model_cfg.name``: :func:`train_model` then finds its fingerprint and
    loads it instead of fitting the same model again. ``source`` says where it was fitted (kept in the
    fingerprint file)."""
    model_dir = inside(out / "models", model_cfg.name)
    tag = inside(out / "models", f"{model_cfg.name}.fingerprint.json")
    _save_tagged(model, model_dir, tag, {"fingerprint": fingerprint, "fit_seconds": fit_seconds, "source": source})


def _save_tagged(model, model_dir: Path, tag: Path, payload: dict) -> None:
    """Save ``model``, then its fingerprint file (removed first: a kill in between leaves no stale tag)."""
    from surrogates import save_model

    if tag.exists():
        tag.unlink()
    save_model(model, model_dir)
    write_json_atomic(payload, tag, allow_nan=True)


def _quiet(model) -> None:
    """No progress bars: composite models (ensemble, distilled) pass ``progress`` on to what they train."""
    if "progress" in model.get_params(deep=False):
        model.set_params(progress=False)


def training_histories(model) -> dict[str, list]:
    """{prefix: per-epoch history} of a torch model ("" for one network, "member<i>." per ensemble member)."""
    if getattr(model, "history_", None):
        return {"": list(model.history_)}
    members = getattr(model, "members_", None) or []
    return {f"member{i}.": list(m.history_) for i, m in enumerate(members) if getattr(m, "history_", None)}


def plot_training_curves(histories: Mapping[str, list], path: Path, title: str) -> Path:
    """Training and validation loss (standardised MSE, log scale) against epoch, one colour per network."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 4.2), constrained_layout=True)
    for i, (prefix, hist) in enumerate(histories.items()):
        color = f"C{i}"
        epochs = [h["epoch"] for h in hist]
        ax.semilogy(
            epochs,
            [h["train_loss"] for h in hist],
            color=color,
            lw=0.9,
            label=f"{prefix.rstrip('.') or 'network'} train",
        )
        for key, ls in (("val_loss_scalar", "--"), ("val_loss_spectral", ":")):
            if key in hist[0]:
                ax.semilogy(
                    epochs,
                    [h[key] for h in hist],
                    color=color,
                    lw=0.9,
                    ls=ls,
                    label=f"{prefix.rstrip('.') or 'network'} {key.replace('_', ' ')}",
                )
    ax.set_xlabel("epoch")
    ax.set_ylabel("loss (standardised MSE)")
    ax.set_title(f"training curves: {title}")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


@register_stage
class TrainStage(Stage):
    """Fit or reuse each configured model, in config order."""

    name = "train"
    order = 30
    requires = ("datasets", "train_data", "calibration_data")
    provides = ("models", "outcomes", "histories")

    def fit_one(self, ctx: StageContext, i: int, mcfg, inputs: Mapping[str, Any], earlier=None):
        """(model, outcome, histories, curve figure or None) of the ``i``-th configured model; ``earlier``:
        the models fitted before it (a distilled model takes a matching ensemble as its teacher)."""
        cfg, out = ctx.config, ctx.out
        fp = model_fingerprint(mcfg, inputs["datasets"]["train"], inputs["datasets"].get("calibration"))
        ctx.say(self.name, f"train {mcfg.name} ({mcfg.architecture}) [{i}/{len(cfg.models)}]")
        model, reused, fit_s = train_model(
            mcfg,
            inputs["train_data"],
            fp,
            out,
            ctx.retrain,
            cfg.execution.progress,
            earlier,
            calibration_data=inputs["calibration_data"],
        )
        histories = training_histories(model)
        fig = (
            plot_training_curves(histories, out / "figures" / f"training_{mcfg.name}.png", mcfg.name)
            if histories
            else None
        )
        outcome = ModelOutcome(mcfg.name, mcfg.architecture, str(out / "models" / mcfg.name), fp, reused, fit_s)
        return model, outcome, histories, fig

    def run(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        models, outcomes, histories = {}, {}, {}
        for i, mcfg in enumerate(ctx.config.models, 1):
            models[mcfg.name], outcomes[mcfg.name], histories[mcfg.name], _ = self.fit_one(
                ctx, i, mcfg, inputs, dict(models)
            )
        return {"models": models, "outcomes": outcomes, "histories": histories}

    def run_tracked(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        import mlflow

        from .. import tracking

        train, data = inputs["datasets"]["train"], inputs["train_data"]
        example = data.input_frame().head(5)
        models, outcomes, histories = {}, {}, {}
        for i, mcfg in enumerate(ctx.config.models, 1):
            fp = model_fingerprint(mcfg, train, inputs["datasets"].get("calibration"))
            tags = {**run_tags(ctx, "train"), "rbs.model_name": mcfg.name, tracking.FINGERPRINT_TAG: fp}
            with tracked_run(run_name=f"train/{mcfg.name}", nested=True, tags=tags) as run:
                mlflow.log_params(
                    tracking.json_params(
                        {"architecture": mcfg.architecture, **{f"params.{k}": v for k, v in mcfg.params_dict().items()}}
                    )
                )
                tracking.log_dataset(model_frame(data), train.path, train.sweep, "training", train.digest)
                model, o, hist, fig = self.fit_one(ctx, i, mcfg, inputs, dict(models))
                mlflow.set_tag("rbs.reused", str(o.reused).lower())
                mlflow.log_metric("fit_seconds", o.fit_seconds)
                for prefix, h in hist.items():
                    tracking.log_step_metrics(h, prefix)
                if fig is not None:
                    mlflow.log_artifact(str(fig), "figures")
                info = tracking.log_surrogate(
                    model, o.model_dir, example, tags={"rbs.model_name": mcfg.name, tracking.FINGERPRINT_TAG: fp}
                )
                models[mcfg.name], histories[mcfg.name] = model, hist
                outcomes[mcfg.name] = replace(o, model_uri=info.model_uri, train_run_id=run.info.run_id)
        return {"models": models, "outcomes": outcomes, "histories": histories}

    def work(self, outputs: Mapping[str, Any]) -> int:
        return sum(not o.reused for o in outputs["outcomes"].values())

    def summary(self, outputs: Mapping[str, Any]) -> Any:
        return {
            n: {"fingerprint": o.fingerprint, "model_dir": o.model_dir, "fit_seconds": o.fit_seconds}
            for n, o in outputs["outcomes"].items()
        }
