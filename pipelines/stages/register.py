"""Stage ``register``: choose the best model and keep the registry's champion honest.

Every trained model is registered under ``selection.registered_model`` (a version with the same
fingerprint is reused, not duplicated); the best one by the selection metric takes the alias
(``selection.alias``) only if it beats the current holder. Without tracking (the pure core) the
best model is chosen and nothing is registered.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from .base import Stage, StageContext, register_stage, run_tags, tracked_run


def best_model(outcomes: Mapping[str, Any], higher_is_better: bool) -> str:
    """Name of the best model by its selection value (NaN never wins; ties: config order)."""
    finite = {n: o.selection_value for n, o in outcomes.items() if math.isfinite(o.selection_value)}
    if not finite:
        raise ValueError("no model produced a finite selection metric on the evaluation set")
    key = (lambda n: -finite[n]) if higher_is_better else (lambda n: finite[n])
    return min(finite, key=key)


def champion_record(sel, promoted: Mapping[str, Any]) -> dict[str, Any]:
    """The champion as ``run.json`` and the report give it: the promotion result plus name and URI."""
    return {**promoted, "name": sel.registered_model, "uri": f"models:/{sel.registered_model}@{sel.alias}"}


@register_stage
class RegisterStage(Stage):
    """Pick the best model; register every model and move the champion alias (tracked only)."""

    name = "register"
    order = 50
    requires = ("outcomes", "datasets")
    provides = ("outcomes", "best", "champion")

    def run(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        sel = ctx.config.selection
        ctx.say(self.name, f"register under {sel.registered_model!r}")
        best = best_model(inputs["outcomes"], sel.higher_is_better)
        untracked = {
            "alias": sel.alias,
            "version": "",
            "previous": None,
            "changed": False,
            "reason": "not registered: the run is not tracked",
        }
        return {"outcomes": dict(inputs["outcomes"]), "best": best, "champion": champion_record(sel, untracked)}

    def run_tracked(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        import mlflow

        from .. import tracking

        cfg, sel, datasets = ctx.config, ctx.config.selection, inputs["datasets"]
        core = self.run(ctx, inputs)
        best, outcomes = core["best"], core["outcomes"]
        with tracked_run(run_name="register", nested=True, tags=run_tags(ctx, "register")):
            for name, o in outcomes.items():
                tags = {
                    "rbs.model_name": o.name,
                    "rbs.architecture": o.architecture,
                    "rbs.config": cfg.name,
                    "rbs.pipeline_run": ctx.run.run_id,
                    "rbs.data.train.digest": datasets["train"].digest,
                    "rbs.data.eval.digest": datasets["eval"].digest,
                    **{f"rbs.metric.{k[len('eval.') :]}": repr(v) for k, v in o.metrics.items()},
                }
                mv, created = tracking.register(o.model_uri, sel.registered_model, o.fingerprint, tags)
                outcomes[name] = replace(o, version=str(mv.version), version_created=created)
                mlflow.log_param(f"version.{o.name}", str(mv.version))
            b = outcomes[best]
            champ = champion_record(
                sel,
                tracking.promote_if_better(
                    sel.registered_model, b.version, sel.metric, b.selection_value, sel.higher_is_better, sel.alias
                ),
            )
            mlflow.log_dict(champ, "champion.json")
            mlflow.set_tags({"rbs.champion.version": champ["version"], "rbs.champion.changed": str(champ["changed"])})
        mlflow.set_tags({"rbs.best_model": best, "rbs.champion.version": champ["version"]})
        return {"outcomes": outcomes, "best": best, "champion": champ}

    def summary(self, outputs: Mapping[str, Any]) -> Any:
        return {
            "best": outputs["best"],
            "versions": {n: o.version for n, o in outputs["outcomes"].items()},
            "champion": outputs["champion"]["version"],
        }
