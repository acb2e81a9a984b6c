"""Stage ``report``: the run's markdown report (``report.md``, :mod:`pipelines.run_report`) and its
JSON summary (``run.json``, a :class:`~pipelines.results.PipelineResult`)."""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

from rbs_data.jsonfile import write_json_atomic

from ..results import PipelineResult
from .base import Stage, StageContext, register_stage, run_tags, tracked_run


@register_stage
class ReportStage(Stage):
    """Write ``report.md`` and ``run.json`` from what the other stages produced."""

    name = "report"
    order = 90
    requires = (
        "datasets", "outcomes", "best", "champion", "design_loop", "stage_seconds", "adaptive", "feature_sets",
    )  # fmt: skip
    provides = ("result",)

    def run(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        from ..run_report import write_pipeline_report

        t0 = time.perf_counter()
        cfg, out = ctx.config, ctx.out
        ctx.say(self.name, f"report -> {out / 'report.md'}")
        result = PipelineResult(
            cfg.name,
            cfg.fingerprint,
            str(out),
            ctx.run.tracking_uri,
            ctx.run.experiment_id,
            ctx.run.run_id,
            dict(inputs["datasets"]),
            dict(inputs["outcomes"]),
            inputs["best"],
            dict(inputs["champion"]),
            inputs["design_loop"],
            str(out / "report.md"),
            dict(ctx.repro),
        )
        result.stage_seconds = dict(inputs["stage_seconds"])
        result.wall_time_s = time.perf_counter() - ctx.t_start
        write_pipeline_report(result, cfg, out / "report.md", inputs.get("adaptive"), inputs.get("feature_sets"))
        result.stage_seconds = {**inputs["stage_seconds"], "report": time.perf_counter() - t0}
        result.wall_time_s = time.perf_counter() - ctx.t_start
        write_json_atomic(result.to_dict(), out / "run.json", indent=1, allow_nan=True)
        return {"result": result}

    def run_tracked(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        import mlflow

        out = ctx.out
        with tracked_run(run_name="report", nested=True, tags=run_tags(ctx, "report")):
            outputs = self.run(ctx, inputs)
            mlflow.log_artifact(str(out / "report.md"))
            mlflow.log_artifact(str(out / "run.json"))
            mlflow.log_artifacts(str(out / "figures"), "figures")
        result = outputs["result"]
        mlflow.log_artifact(str(out / "report.md"))
        mlflow.log_metrics({f"seconds.{k}": v for k, v in result.stage_seconds.items()})
        mlflow.log_metric("seconds.total", result.wall_time_s)
        return outputs

    def summary(self, outputs: Mapping[str, Any]) -> Any:
        import re

        result = outputs["result"]
        text = open(result.report, encoding="utf-8").read()
        return {
            "best": result.best,
            "champion": result.champion["uri"],
            "figures": re.findall(r"!\[[^]]*\]\(([^)]+)\)", text),
            "datasets": {r: d.digest for r, d in result.datasets.items()},
            "models": {n: o.metrics for n, o in result.models.items()},
        }
