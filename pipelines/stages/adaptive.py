"""Stage ``adaptive``: the training data found by the surrogate itself (issue 12.1).

With ``[adaptive] enabled = true`` the stage runs :class:`pipelines.adaptive_loop.AdaptiveLoop` in
``data/adaptive`` over the training sweep's box: a small Sobol design, then rounds that train the
configured uncertain model, score Sobol candidates with the acquisition and add a batch kept apart,
until the case or wall-time budget or the held-out error stops it. It then *replaces* the training
data the train stage sees with the union of its rounds (``datasets["train"]`` a join of the round
datasets, role ``train/adaptive-round-<r>``), and writes the error-against-cases curve
(``figures/adaptive.png``, ``data/adaptive/curve.json``). With ``calibration`` > 0 it also provides
the fresh calibration dataset (role ``calibration``, ``data/adaptive/calibration``) that the train
stage calibrates the models taking one on. Disabled, it passes the data stage's training data through
unchanged.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from rbs_data.jsonfile import write_json_atomic

from ..results import DatasetInfo, digest
from .base import Stage, StageContext, register_stage, run_tags, tracked_run
from .data import dataset_digest, joined_dataset


def uncertain_model(cfg):
    """The model config the loop trains: ``adaptive.model`` or the first ensemble / gp of the config."""
    name = cfg.adaptive.model or next(m.name for m in cfg.models if m.architecture in ("ensemble", "gp"))
    return cfg.model(name)


def dataset_info(role: str, path: Path, n_planned: int, n_computed: int, seconds: float) -> DatasetInfo:
    import rbs_data

    data = rbs_data.read_dataset(path, status="all", spectra=False)
    frame = data.frame
    ok = frame[frame["status"] == "ok"]
    return DatasetInfo(
        role,
        str(path),
        data.metadata.sweep.name,
        int(len(ok)),
        n_planned,
        n_computed,
        int(len(frame) - len(ok)),
        dataset_digest(ok, data.metadata.varied_columns),
        digest([frame["case_id"].sort_values().str.cat(sep=",")]),
        seconds,
    )


def curve(outcome) -> dict[str, Any]:
    """The error-against-cases curves: adaptive rounds and (``compare``) space-filling prefixes."""
    return {
        "adaptive": [
            {"round": r.round, "n_cases": r.n_cases, "metrics": r.metrics, "stop": r.stop, "acquisition": r.acquisition}
            for r in outcome.records
        ],
        "spacefill": [{"n_cases": s["n_cases"], "metrics": s["metrics"]} for s in outcome.spacefill],
    }


def plot_curve(c: Mapping[str, Any], path: Path, title: str = "") -> Path:
    """Held-out p95 (solid) and median (dashed) relative error against training cases, log scale."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    for key, color, label in (("adaptive", "C0", "adaptive"), ("spacefill", "C1", "space-filling (Sobol)")):
        pts = c.get(key) or []
        if not pts:
            continue
        n = [p["n_cases"] for p in pts]
        ax.plot(n, [100 * p["metrics"]["p95_rel_error"] for p in pts], "o-", color=color, label=f"{label} p95")
        ax.plot(
            n, [100 * p["metrics"]["median_rel_error"] for p in pts], "s--", color=color, ms=4, label=f"{label} median"
        )
    ax.set_yscale("log")
    ax.set_xlabel("training cases (solver runs)")
    ax.set_ylabel("held-out relative error [%] (mean over targets)")
    ax.set_title(title or "held-out error against cases")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


@register_stage
class AdaptiveStage(Stage):
    """Adaptive sampling between data and train (see the module docstring)."""

    name = "adaptive"
    order = 20
    requires = ("datasets", "train_data", "eval_data")
    provides = ("datasets", "train_data", "adaptive", "calibration_data")

    def run(self, ctx: StageContext, inputs: Mapping[str, Any], on_round=None) -> dict[str, Any]:
        cfg = ctx.config
        if not cfg.adaptive.enabled:
            return {
                "datasets": inputs["datasets"],
                "train_data": inputs["train_data"],
                "adaptive": None,
                "calibration_data": None,
            }
        from surrogates import concat, load_dataset

        from ..adaptive_loop import AdaptiveLoop

        a, ex = cfg.adaptive, cfg.execution
        root = ctx.out / "data" / "adaptive"
        mcfg = uncertain_model(cfg)
        ctx.say(
            self.name,
            f"adaptive: {a.initial} initial cases, batches of {a.batch} by {a.acquisition!r} "
            f"up to {a.max_cases} cases, model {mcfg.name} -> {root}",
        )
        t0 = time.perf_counter()
        loop = AdaptiveLoop(
            a,
            cfg.train_sweep(),
            mcfg,
            cfg.evaluation.targets,
            root,
            gen_kwargs={
                "workers": ex.workers,
                "scheduler": ex.scheduler,
                "dask_workers": ex.dask_workers,
                "progress": ex.progress,
            },
            on_round=on_round,
            say=lambda m: ctx.say(self.name, m),
        )
        outcome = loop.run(t0)
        import rbs_data

        parts = [
            dataset_info(f"train/adaptive-{d.name}", d, len(rbs_data.read_points(d)), 0, 0.0)
            for d in outcome.round_dirs
        ]
        train = concat([load_dataset(d) for d in outcome.round_dirs])
        calibration = None if outcome.calibration is None else load_dataset(outcome.calibration)
        eval_ids = set(inputs["eval_data"].frame["case_id"])
        for what, part in (("adaptive training", train), ("calibration", calibration)):
            overlap = 0 if part is None else len(set(part.frame["case_id"]) & eval_ids)
            if overlap:
                raise ValueError(f"{overlap} evaluation cases are also {what} cases; change adaptive.seed")
        datasets = {r: d for r, d in inputs["datasets"].items() if not r.startswith("train")}
        if outcome.calibration is not None:
            n_cal = len(rbs_data.read_points(outcome.calibration))
            datasets["calibration"] = dataset_info("calibration", outcome.calibration, n_cal, 0, 0.0)
        datasets.update({p.role: p for p in parts})
        joined = joined_dataset(parts, len(train), root)
        datasets["train"] = DatasetInfo(
            joined.role,
            joined.path,
            joined.sweep,
            joined.n_cases,
            joined.n_planned,
            outcome.n_computed,
            joined.n_failed,
            joined.digest,
            joined.ids_digest,
            time.perf_counter() - t0,
            joined.parts,
        )
        if outcome.final_model is not None and not ctx.retrain:
            from .train import adopt_model, model_fingerprint

            adopt_model(
                mcfg,
                outcome.final_model,
                model_fingerprint(mcfg, datasets["train"], datasets.get("calibration")),
                ctx.out,
                outcome.final_fit_s,
                f"adaptive round {outcome.records[-1].round} (warm-started round after round)",
            )
        c = curve(outcome)
        write_json_atomic(c, root / "curve.json", indent=1, allow_nan=True)
        fig = plot_curve(
            c, ctx.out / "figures" / "adaptive.png", f"adaptive ({a.acquisition}) vs space-filling, model {mcfg.name}"
        )
        info = {
            "curve": c,
            "figure": str(fig),
            "n_computed": outcome.n_computed,
            "trained": outcome.trained,
            "stop": outcome.records[-1].stop,
            "n_cases": len(train),
            "model": mcfg.name,
            "acquisition": a.acquisition,
            "holdout": str(outcome.holdout),
            "calibration": None if outcome.calibration is None else str(outcome.calibration),
            "seconds": dict(outcome.seconds),
        }
        return {"datasets": datasets, "train_data": train, "adaptive": info, "calibration_data": calibration}

    def run_tracked(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        if not ctx.config.adaptive.enabled:
            return self.run(ctx, inputs)
        import mlflow

        from surrogates.io import json_safe

        def log_round(rec) -> None:
            mlflow.log_metrics(
                {
                    "cases": float(rec.n_cases),
                    "fit_seconds": rec.fit_s,
                    "elapsed_s": rec.elapsed_s,
                    "batch_planned": float(rec.n_planned_next),
                    **{f"holdout.{k}": v for k, v in rec.metrics.items()},
                    **{k: v for k, v in rec.acquisition.items()},
                },
                step=rec.round,
            )

        with tracked_run(run_name="adaptive", nested=True, tags=run_tags(ctx, "adaptive")):
            mlflow.log_params({f"adaptive.{k}": v for k, v in ctx.config.adaptive.to_dict().items()})
            outputs = self.run(ctx, inputs, on_round=log_round)
            info = outputs["adaptive"]
            for s in info["curve"]["spacefill"]:
                mlflow.log_metrics({f"spacefill.holdout.{k}": v for k, v in s["metrics"].items()}, step=s["n_cases"])
            mlflow.log_metrics({f"seconds.{k.replace(' ', '_')}": v for k, v in info["seconds"].items()})
            mlflow.log_metrics(
                {
                    "n_computed": float(info["n_computed"]),
                    "n_cases": float(info["n_cases"]),
                    "models_trained": float(info["trained"]),
                }
            )
            mlflow.set_tag("rbs.adaptive.stop", info["stop"] or "none")
            mlflow.log_dict(json_safe(info["curve"]), "adaptive_curve.json")
            mlflow.log_artifact(info["figure"], "figures")
        return outputs

    def work(self, outputs: Mapping[str, Any]) -> int:
        info = outputs.get("adaptive")
        return 0 if not info else int(info["n_computed"]) + int(info["trained"])

    def summary(self, outputs: Mapping[str, Any]) -> Any:
        info = outputs.get("adaptive")
        train = outputs["datasets"]["train"]
        return {
            "train": {"digest": train.digest, "ids_digest": train.ids_digest, "n_cases": train.n_cases},
            "curve": None if not info else info["curve"],
        }
