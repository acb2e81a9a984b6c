"""Stage ``evaluate``: every model against the fresh physics runs; report in ``evaluation/<name>/``.

Each model's headline figures (``eval.<figure>``: the mean over ``evaluation.targets`` of each
selection figure, the interval coverage for models with uncertainty, the spectral peak rates and the
acceptance-target counts) and its selection value go into its outcome.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from .base import Stage, StageContext, register_stage, run_tags, tracked_run
from .data import model_frame


def headline_metrics(summary, targets) -> dict[str, float]:
    """``eval.<figure>``: the mean over ``targets`` of each selection figure (and the interval
    coverage for models with uncertainty), from a ``surrogates.evaluation.EvaluationSummary``."""
    from ..config import SELECTION_METRICS

    out = {}
    for figure in tuple(SELECTION_METRICS) + ("coverage",):
        value = summary.mean_figure(targets, figure)
        if value is not None:
            out[f"eval.{figure}"] = value
    for ch, block in summary.spectra.items():
        out[f"eval.{ch}.peak_same_bin_rate"] = float(block["all"]["peak_same_bin_rate"])
    out["eval.targets_passed"] = float(sum(t.passed for t in summary.targets))
    out["eval.targets_total"] = float(len(summary.targets))
    return out


def flat_metrics(obj: Any, prefix: str = "") -> dict[str, float]:
    """Every finite number of a nested summary as ``{dotted.key: value}`` (MLflow-safe keys)."""
    out: dict[str, float] = {}
    if isinstance(obj, Mapping):
        for k, v in obj.items():
            out.update(flat_metrics(v, f"{prefix}.{_key(k)}" if prefix else _key(k)))
    elif isinstance(obj, (bool, np.bool_)):
        out[prefix] = float(obj)
    elif isinstance(obj, (int, float, np.integer, np.floating)) and math.isfinite(float(obj)):
        out[prefix] = float(obj)
    return out


def _key(k: Any) -> str:
    return "".join(ch if ch.isalnum() or ch in "_-./ " else "_" for ch in str(k))


@register_stage
class EvaluateStage(Stage):
    """Evaluate each trained model on the fresh dataset and write its report."""

    name = "evaluate"
    order = 40
    requires = ("datasets", "models", "outcomes", "eval_data")
    provides = ("outcomes", "evaluations")

    def evaluate_one(self, ctx: StageContext, mcfg, inputs: Mapping[str, Any]):
        """(updated outcome, evaluation result) of one model."""
        from surrogates.evaluation import evaluate

        from ..evaluation_report import write_report

        cfg, eval_data = ctx.config, inputs["eval_data"]
        ctx.say(self.name, f"evaluate {mcfg.name} on {len(eval_data)} fresh cases")
        result = evaluate(inputs["models"][mcfg.name], eval_data, name=mcfg.name, level=cfg.evaluation.level)
        report = write_report(result, ctx.out / "evaluation" / mcfg.name)
        metrics = headline_metrics(result.summary, cfg.evaluation.targets)
        outcome = replace(
            inputs["outcomes"][mcfg.name],
            metrics=metrics,
            report=str(report),
            selection_value=metrics.get(f"eval.{cfg.selection.metric}", float("nan")),
        )
        return outcome, result

    def run(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        outcomes, results = dict(inputs["outcomes"]), {}
        for mcfg in ctx.config.models:
            outcomes[mcfg.name], results[mcfg.name] = self.evaluate_one(ctx, mcfg, inputs)
        return {"outcomes": outcomes, "evaluations": results}

    def run_tracked(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        import mlflow

        from .. import tracking

        ev, eval_data = inputs["datasets"]["eval"], inputs["eval_data"]
        outcomes, results = dict(inputs["outcomes"]), {}
        for mcfg in ctx.config.models:
            with tracked_run(
                run_name=f"evaluate/{mcfg.name}",
                nested=True,
                tags={**run_tags(ctx, "evaluate"), "rbs.model_name": mcfg.name},
            ) as run:
                tracking.log_dataset(model_frame(eval_data), ev.path, ev.sweep, "evaluation", ev.digest)
                o, result = self.evaluate_one(ctx, mcfg, inputs)
                s = result.summary
                mlflow.log_metrics(
                    {**o.metrics, **flat_metrics({"scalars": s.scalars, "spectra": s.spectra, "regimes": s.regimes})}
                )
                mlflow.log_metric("predict_seconds", float(s.predict_seconds))
                mlflow.log_artifacts(str(ctx.out / "evaluation" / mcfg.name), "evaluation")
            outcomes[mcfg.name], results[mcfg.name] = replace(o, eval_run_id=run.info.run_id), result
            mlflow.log_metrics({f"{mcfg.name}.{k}": v for k, v in o.metrics.items()})
        return {"outcomes": outcomes, "evaluations": results}

    def summary(self, outputs: Mapping[str, Any]) -> Any:
        return {
            n: {"metrics": o.metrics, "selection_value": o.selection_value, "report": o.report}
            for n, o in outputs["outcomes"].items()
        }
