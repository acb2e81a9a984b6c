"""Stage ``features``: which physics inputs help, measured on held-out cases (issue 12.4).

With ``[features] compare = [...]`` the stage refits one model of the config (``features.model``,
default the first ``mlp``) on the training data once per feature set — ``"none"``, the hand-found
``bearing_load_ratio``, the solver-found ``quasi_static`` (:mod:`surrogates.quasi_static`), or a
``+`` join — and scores each on the fresh evaluation cases (the evaluation stage's figures:
median / p95 relative error over ``evaluation.targets``, the spectral peak rate), plus the fit time
and the batched prediction throughput (rows/s over :data:`THROUGHPUT_ROWS` in-box rows). The fitted
variants are saved under ``features/models/`` with their fingerprints (a rerun reuses them), the
table in ``features/comparison.json``, in MLflow (child run ``features``: ``<set>.<figure>``) and
in the report's section "Feature sets".
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from rbs_data.jsonfile import write_json_atomic

from .base import Stage, StageContext, register_stage, run_tags, tracked_run

THROUGHPUT_ROWS = 100_000  # rows of the prediction-throughput measurement [-]


def comparison_model(cfg):
    """The model config the comparison refits: ``features.model`` or the first mlp (else the first
    model that takes derived features)."""
    from ..config_reader import _takes_derived

    if cfg.features.model:
        return cfg.model(cfg.features.model)
    return next((m for m in cfg.models if m.architecture == "mlp"), None) or next(
        m for m in cfg.models if _takes_derived(m)
    )


def with_feature_set(mcfg, entry: str):
    """``mcfg`` with its derived features replaced by the set ``entry`` (on an ensemble's member
    template where the model is an ensemble), named ``<model>-<entry>``."""
    from ..config import ModelConfig, feature_set_names, freeze

    names = list(feature_set_names(entry)) or None
    params = mcfg.params_dict()
    if "derived_features" in params or mcfg.architecture != "ensemble":
        params["derived_features"] = names
    else:
        est = dict(params.get("estimator") or {"architecture": "mlp"})
        est["derived_features"] = names
        params["estimator"] = est
    label = entry.replace("+", "_")
    return ModelConfig(f"{mcfg.name}-{label}", mcfg.architecture, freeze(params))


def throughput(model, data, rows: int = THROUGHPUT_ROWS, seed: int = 0) -> float:
    """Batched predictions per second [rows/s] on ``rows`` uniform in-box rows of ``data``'s inputs."""
    spec = model.feature_spec_
    rng = np.random.default_rng(seed)
    frame = {c: rng.uniform(lo, hi, rows) for c, lo, hi in zip(spec.inputs, spec.lows, spec.highs)}
    frame["friction_model"] = rng.choice(np.array(spec.friction_models), rows)
    import pandas as pd

    x = pd.DataFrame(frame)
    model.predict(x.head(256), extrapolation="ignore")  # warm-up (an emulated feature builds its table here)
    t0 = time.perf_counter()
    model.predict(x, extrapolation="ignore")
    return rows / (time.perf_counter() - t0)


@register_stage
class FeaturesStage(Stage):
    """Compare derived-feature sets on the fresh cases (see the module docstring)."""

    name = "features"
    order = 45
    requires = ("datasets", "train_data", "eval_data", "calibration_data")
    provides = ("feature_sets",)

    def enabled(self, ctx: StageContext) -> bool:
        return ctx.config.features.enabled

    def run(self, ctx: StageContext, inputs: Mapping[str, Any], on_set=None) -> dict[str, Any]:
        from surrogates.evaluation import evaluate

        from .evaluate import headline_metrics
        from .train import model_fingerprint, train_model

        cfg = ctx.config
        if not cfg.features.enabled:
            return {"feature_sets": None}
        base = comparison_model(cfg)
        root = ctx.out / "features"
        root.mkdir(parents=True, exist_ok=True)
        rows = []
        for entry in cfg.features.compare:
            mcfg = with_feature_set(base, entry)
            ctx.say(self.name, f"features: {mcfg.name} ({entry})")
            fp = model_fingerprint(mcfg, inputs["datasets"]["train"], inputs["datasets"].get("calibration"))
            progress = cfg.execution.progress
            model, reused, fit_s = train_model(
                mcfg, inputs["train_data"], fp, root, ctx.retrain, progress, calibration_data=inputs["calibration_data"]
            )
            result = evaluate(model, inputs["eval_data"], name=mcfg.name, level=cfg.evaluation.level)
            row = {
                "set": entry,
                "model": mcfg.name,
                "derived": list(model.feature_spec_.derived),
                "n_features": int(model.feature_spec_.n_features),
                "fit_seconds": float(fit_s),
                "reused": bool(reused),
                "predict_rows_per_s": float(throughput(model, inputs["train_data"])),
                "metrics": headline_metrics(result.summary, cfg.evaluation.targets),
            }
            rows.append(row)
            if on_set is not None:
                on_set(row)
        info = {"model": base.name, "sets": rows, "path": str(root / "comparison.json")}
        write_json_atomic(info, root / "comparison.json", indent=1, allow_nan=True)
        return {"feature_sets": info}

    def run_tracked(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        if not ctx.config.features.enabled:
            return self.run(ctx, inputs)
        import mlflow

        def log_set(row) -> None:
            key = row["set"].replace("+", "_")
            mlflow.log_metrics(
                {
                    **{f"{key}.{k}": v for k, v in row["metrics"].items()},
                    f"{key}.fit_seconds": row["fit_seconds"],
                    f"{key}.predict_rows_per_s": row["predict_rows_per_s"],
                    f"{key}.n_features": float(row["n_features"]),
                }
            )

        with tracked_run(run_name="features", nested=True, tags=run_tags(ctx, "features")):
            mlflow.log_params({"features.compare": ",".join(ctx.config.features.compare)})
            outputs = self.run(ctx, inputs, on_set=log_set)
            mlflow.log_artifact(outputs["feature_sets"]["path"])
        return outputs

    def work(self, outputs: Mapping[str, Any]) -> int:
        info = outputs.get("feature_sets")
        return 0 if not info else sum(not r["reused"] for r in info["sets"])

    def summary(self, outputs: Mapping[str, Any]) -> Any:
        info = outputs.get("feature_sets")
        if not info:
            return None
        return {r["set"]: {k: r["metrics"].get(k) for k in ("eval.median_rel_error", "eval.p95_rel_error")}
                for r in info["sets"]}  # fmt: skip


__all__ = ["FeaturesStage", "comparison_model", "throughput", "with_feature_set"]
