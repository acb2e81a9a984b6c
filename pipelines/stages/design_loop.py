"""Stage ``design-loop``: the operating-region map of a surrogate with uncertainty, checked against the
solver (:mod:`pipelines.design_loop`), in ``design_loop/``. Runs when ``design_loop.enabled``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .base import Stage, StageContext, register_stage, run_tags, tracked_run


def loop_model(ctx: StageContext, models: Mapping[str, Any]) -> str:
    """The model the map uses: ``design_loop.model``, or the first one that gives uncertainty."""
    return ctx.config.design_loop.model or next(n for n, m in models.items() if m.supports_std)


@register_stage
class DesignLoopStage(Stage):
    """Map where the target stays below its limit over speed x load; re-compute a few cells."""

    name = "design-loop"
    order = 60
    requires = ("models",)
    provides = ("design_loop",)

    def enabled(self, ctx: StageContext) -> bool:
        return ctx.config.design_loop.enabled

    def run(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        from ..design_loop import run_design_loop

        dl, name = ctx.config.design_loop, loop_model(ctx, inputs["models"])
        ctx.say(self.name, f"design loop with {name}: {dl.target} < {dl.limit:g} over speed x {dl.load}")
        loop = run_design_loop(inputs["models"][name], dl, ctx.config.train_sweep(), ctx.out / "design_loop")
        return {"design_loop": loop}

    def run_tracked(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        import mlflow

        from .. import tracking
        from .evaluate import flat_metrics

        dl, name = ctx.config.design_loop, loop_model(ctx, inputs["models"])
        with tracked_run(
            run_name="design-loop", nested=True, tags={**run_tags(ctx, "design-loop"), "rbs.model_name": name}
        ):
            outputs = self.run(ctx, inputs)
            mlflow.log_params(
                tracking.json_params(
                    {"model": name, "target": dl.target, "limit": dl.limit, "load": dl.load, "level": dl.level}
                )
            )
            mlflow.log_metrics(flat_metrics(outputs["design_loop"]["metrics"]))
            mlflow.log_artifacts(str(ctx.out / "design_loop"), "design_loop")
        return outputs

    def summary(self, outputs: Mapping[str, Any]) -> Any:
        loop = outputs["design_loop"]
        if loop is None:
            return None
        checks = [{k: v for k, v in c.items() if k != "solver_seconds"} for c in loop["checks"]]  # wall time
        return {"fractions": loop["fractions"], "metrics": loop["metrics"], "grid": loop["grid"], "checks": checks}
