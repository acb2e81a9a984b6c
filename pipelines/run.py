"""The end-to-end pipeline of ``rbs run``: sweep → dataset → surrogates → evaluation against fresh
physics runs → registry and champion → design loop → report, tracked in MLflow.

:func:`run_pipeline` sets the run up (config, tracking store, the parent MLflow run with the config,
seeds and reproducibility record) and then runs the registered stages (:mod:`pipelines.stages`:
``data``, ``train``, ``evaluate``, ``register``, ``design-loop``, ``report``) in order, each in its
child run(s) (``data``, ``train/<model>``, ``evaluate/<model>``, ``register``, ``design-loop``,
``report``). Every stage is resumable and re-running a config is idempotent: generation computes
only missing cases (``rbs_data`` resume semantics), a model whose fingerprint (training data
digest, architecture, hyperparameters, seeds, library versions) matches the saved one is reused
instead of refitted (``retrain=True`` refits, to the same weights), and a registered version with
the same fingerprint is reused instead of registering a duplicate. Output layout under the output
directory::

    data/train, data/eval          the rbs_data datasets (Parquet); with several training sweeps
                                   data/train-<sweep name> each instead of data/train
    models/<name>/                 saved surrogates (+ <name>.fingerprint.json)
    evaluation/<name>/             per-model evaluation report (report.md, metrics.json, PNGs)
    design_loop/                   operating-region map and solver check
    figures/                       dataset and training-curve plots
    report.md, run.json            the pipeline report and a JSON summary (run ids, digests, metrics)
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from .config import PipelineConfig, load_config
from .results import DatasetInfo, ModelOutcome, PipelineResult
from .stages import Reporter, RunInfo, StageContext, available_stages, get_stage, run_tags, tracked_run
from .stages.data import dataset_digest, generate_dataset, joined_dataset, planned_datasets
from .stages.evaluate import flat_metrics, headline_metrics
from .stages.register import best_model as _best
from .stages.train import model_fingerprint, plot_training_curves, train_model, training_histories

STAGES = available_stages()

__all__ = [
    "STAGES",
    "DatasetInfo",
    "ModelOutcome",
    "PipelineResult",
    "dataset_digest",
    "flat_metrics",
    "generate_dataset",
    "headline_metrics",
    "joined_dataset",
    "model_fingerprint",
    "planned_datasets",
    "plot_training_curves",
    "run_pipeline",
    "run_stages",
    "train_model",
    "training_histories",
    "_best",
]


def run_stages(ctx: StageContext, tracked: bool = True) -> dict[str, Any]:
    """Run every registered stage in order on a fresh state; returns the final state (every stage's
    outputs, and ``stage_seconds``). ``tracked``: each stage's MLflow wrapper inside the active run,
    else its pure core. A disabled stage provides None for each of its outputs."""
    state: dict[str, Any] = {"stage_seconds": {}}
    for name in available_stages():
        stage = get_stage(name)
        if not stage.enabled(ctx):
            state.update({k: None for k in stage.provides})
            continue
        t0 = time.perf_counter()
        inputs = {k: state[k] for k in stage.requires}
        outputs = stage.run_tracked(ctx, inputs) if tracked else stage.run(ctx, inputs)
        state.update(outputs)
        state["stage_seconds"] = {**state["stage_seconds"], name: time.perf_counter() - t0}
    return state


def run_pipeline(
    config: "PipelineConfig | str | Path | None" = None,
    *,
    tracking_uri: str | None = None,
    workdir: "str | Path | None" = None,
    retrain: bool = False,
) -> PipelineResult:
    """Run the whole pipeline for ``config`` (a :class:`PipelineConfig`, a TOML path or a shipped
    name; None: ``default``). The config is validated before anything else happens.

    ``workdir``: where the default SQLite store (``mlflow.db``, ``mlruns/``) and a relative output
    directory live (default: the working directory). ``tracking_uri``: an MLflow store or server
    (default ``MLFLOW_TRACKING_URI`` or the SQLite file). ``retrain``: refit models even when a
    saved model with the same fingerprint exists.
    """
    import mlflow

    from . import tracking

    t_start = time.perf_counter()
    cfg = load_config(config)
    workdir = Path(workdir or Path.cwd()).resolve()
    out = cfg.output_path(workdir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    reporter = Reporter(cfg.execution.progress)
    import surrogates  # noqa: F401 - fail on a broken install before the tracking store is touched

    exp_id = tracking.configure(tracking_uri, cfg.experiment, workdir)
    repro = tracking.reproducibility_info()
    ctx = StageContext(cfg, out, retrain, repro, reporter, RunInfo(mlflow.get_tracking_uri(), exp_id), t_start)
    with tracked_run(run_name=f"{cfg.name}", tags=run_tags(ctx, "pipeline")) as parent:
        mlflow.log_params(tracking.json_params({**cfg.flat_params(), "output_dir": str(out), **_seeds(cfg)}))
        mlflow.log_dict(cfg.to_dict(), "config/config.json")
        if Path(cfg.source).is_file():
            mlflow.log_artifact(cfg.source, "config")
        mlflow.log_dict(repro, "config/reproducibility.json")
        ctx = StageContext(
            cfg, out, retrain, repro, reporter, RunInfo(ctx.run.tracking_uri, exp_id, parent.info.run_id), t_start
        )
        result = run_stages(ctx)["result"]
    reporter.done(result)
    return result


def _seeds(cfg: PipelineConfig) -> dict[str, Any]:
    """The seeds of the run as parent-run params: data design(s), evaluation design, models."""
    train_sweeps = cfg.train_sweeps()
    data = (
        {"seeds.data": train_sweeps[0].design.seed}
        if len(train_sweeps) == 1
        else {f"seeds.data.{s.name}": s.design.seed for s in train_sweeps}
    )
    return {
        **data,
        "seeds.eval": cfg.eval_sweep().design.seed,
        **{f"seeds.models.{m.name}": dict(m.params).get("seed", "none") for m in cfg.models},
    }
