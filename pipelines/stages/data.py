"""Stage ``data``: generate the training and fresh evaluation datasets (resumable) and read them back.

Layout under the output directory: ``data/train`` (one training sweep) or ``data/train-<sweep name>``
per training sweep, ``data/eval``, and the dataset plots in ``figures/data`` (``figures/data/<sweep
name>`` with several training sweeps). With several training sweeps the training data is
``surrogates.concat`` of their datasets and the role ``train`` their join (:func:`joined_dataset`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..results import DatasetInfo, digest
from .base import Stage, StageContext, digest_columns, register_stage, run_tags, tracked_run


def planned_datasets(config, out: Path) -> dict[str, tuple[Any, Path]]:
    """The run's datasets by role, each with its sweep and directory under ``out/data``: ``train``
    (one training sweep) or ``train/<sweep name>`` per training sweep (several, in config order,
    in ``data/train-<sweep name>``), then ``eval`` (``config.eval_sweep()``).

    With ``[adaptive] enabled`` the training sweeps are not generated: the adaptive stage finds the
    training data itself inside their box (``data/adaptive``) and the train stage sees only that, so
    the data stage plans the evaluation set alone (the sweeps still define the box and the
    evaluation design)."""
    sweeps = config.train_sweeps()
    if config.adaptive.enabled:
        planned = {}
    elif len(sweeps) == 1:
        planned = {"train": (sweeps[0], out / "data" / "train")}
    else:
        planned = {f"train/{s.name}": (s, out / "data" / f"train-{s.name}") for s in sweeps}
    planned["eval"] = (config.eval_sweep(), out / "data" / "eval")
    return planned


def dataset_digest(frame, varied_columns) -> str:
    """Content digest of a dataset frame: ids, friction models, varied inputs, rms_/ptp_ outputs."""
    from ..tracking import frame_digest

    frame = frame.sort_values("case_id")
    return frame_digest(frame, digest_columns(frame, varied_columns))


def generate_dataset(sweep, path: Path, role: str, config) -> DatasetInfo:
    """Compute the sweep's missing cases into ``path`` (resume) and summarise the dataset."""
    import rbs_data

    ex = config.execution
    t0 = time.perf_counter()
    summary = rbs_data.generate(
        sweep, path, workers=ex.workers, scheduler=ex.scheduler, dask_workers=ex.dask_workers, progress=ex.progress
    )
    data = rbs_data.read_dataset(path, status="all", spectra=False)
    frame = data.frame
    ok = frame[frame["status"] == "ok"]
    if ok.empty:
        raise ValueError(
            f"the {role} dataset {path} has no successful cases ({len(frame)} failed); see `rbs dataset info`"
        )
    return DatasetInfo(
        role,
        str(path),
        sweep.name,
        int(len(ok)),
        sweep.n_cases(),
        summary.n_computed,
        int(len(frame) - len(ok)),
        dataset_digest(ok, data.metadata.varied_columns),
        digest([frame["case_id"].sort_values().str.cat(sep=",")]),
        time.perf_counter() - t0,
    )


def joined_dataset(parts: "list[DatasetInfo]", n_cases: int, path: Path) -> DatasetInfo:
    """The ``train`` dataset joining the training ``parts`` (see :class:`DatasetInfo`)."""
    return DatasetInfo(
        "train",
        str(path),
        " + ".join(p.sweep for p in parts),
        n_cases,
        sum(p.n_planned for p in parts),
        sum(p.n_computed for p in parts),
        sum(p.n_failed for p in parts),
        digest([p.digest for p in parts]),
        digest([p.ids_digest for p in parts]),
        sum(p.wall_time_s for p in parts),
        tuple(p.role for p in parts),
    )


def model_frame(data):
    """The digested columns of a ``SurrogateData`` (what MLflow records as a dataset input)."""
    return data.frame[digest_columns(data.frame, data.metadata.get("varied_columns", []))]


@register_stage
class DataStage(Stage):
    """Generate (resume) every planned dataset, read it back, join the training parts, plot them."""

    name = "data"
    order = 10
    requires = ()
    provides = ("datasets", "train_data", "eval_data", "data_parts", "data_figures")

    def run(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        import rbs_data
        from surrogates import concat, load_dataset

        from ..dataset_plots import plot_dataset

        cfg, out = ctx.config, ctx.out
        planned = planned_datasets(cfg, out)
        n_train = sum(s.n_cases() for r, (s, _) in planned.items() if r != "eval")
        adaptive = " (training data: the adaptive stage)" if cfg.adaptive.enabled else ""
        ctx.say(
            self.name,
            f"data: {n_train} training + {planned['eval'][0].n_cases()} fresh cases{adaptive} -> {out / 'data'}",
        )
        generated = {role: generate_dataset(sweep, path, role, cfg) for role, (sweep, path) in planned.items()}
        loaded = {role: load_dataset(d.path) for role, d in generated.items()}
        train_roles = [r for r in generated if r != "eval"]
        datasets = {r: generated[r] for r in train_roles}
        if len(train_roles) > 1:
            train = concat([loaded[r] for r in train_roles])
            datasets["train"] = joined_dataset([generated[r] for r in train_roles], len(train), out / "data")
        else:
            train = loaded.get("train")  # None with [adaptive] on: that stage provides it
        datasets["eval"] = generated["eval"]
        overlap = 0 if train is None else len(set(train.frame["case_id"]) & set(loaded["eval"].frame["case_id"]))
        if overlap:
            raise ValueError(f"{overlap} evaluation cases are also training cases; choose another evaluation seed")
        figures = {}
        for role in train_roles:
            sub = role.partition("/")[2]
            figures[role] = plot_dataset(
                rbs_data.read_dataset(generated[role].path, spectra=False),
                out / "figures" / "data" / sub if sub else out / "figures" / "data",
            )
        return {
            "datasets": datasets,
            "train_data": train,
            "eval_data": loaded["eval"],
            "data_parts": {r: loaded[r] for r in generated},
            "data_figures": figures,
        }

    def run_tracked(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        import mlflow

        import rbs_data
        from surrogates.io import json_safe

        from .. import tracking

        def log_counts(role: str, d: DatasetInfo) -> None:
            mlflow.log_metrics(
                {
                    f"{role}.{k}": float(getattr(d, k))
                    for k in ("n_cases", "n_planned", "n_computed", "n_failed", "wall_time_s")
                }
            )
            mlflow.log_params(
                {
                    f"{role}.path": d.path,
                    f"{role}.sweep": d.sweep,
                    f"{role}.digest": d.digest,
                    f"{role}.ids_digest": d.ids_digest,
                }
            )

        with tracked_run(run_name="data", nested=True, tags=run_tags(ctx, "data")):
            outputs = self.run(ctx, inputs)
            datasets = outputs["datasets"]
            for role, data in outputs["data_parts"].items():
                d = datasets[role]
                tracking.log_dataset(
                    model_frame(data), d.path, d.sweep, "evaluation" if role == "eval" else "training", d.digest
                )
                log_counts(role, d)
                mlflow.log_dict(json_safe(rbs_data.dataset_info(d.path)), f"{role.replace('/', '-')}_dataset_info.json")
            if "train" in datasets and datasets["train"].parts:
                log_counts("train", datasets["train"])
                mlflow.log_param("train.parts", ",".join(datasets["train"].parts))
            for role, figs in outputs["data_figures"].items():
                sub = role.partition("/")[2]
                for f in figs:
                    mlflow.log_artifact(str(f), f"figures/{sub}" if sub else "figures")
        mlflow.log_metrics(
            {f"data.{r}.{k}": getattr(d, k) for r, d in datasets.items() for k in ("n_cases", "n_computed", "n_failed")}
        )
        mlflow.set_tags({f"rbs.data.{r}.digest": d.digest for r, d in datasets.items()})
        return outputs

    def work(self, outputs: Mapping[str, Any]) -> int:
        return sum(d.n_computed for r, d in outputs["datasets"].items() if not d.parts)

    def summary(self, outputs: Mapping[str, Any]) -> Any:
        return {
            r: {
                "digest": d.digest,
                "ids_digest": d.ids_digest,
                "n_cases": d.n_cases,
                "n_planned": d.n_planned,
                "parts": list(d.parts),
            }
            for r, d in outputs["datasets"].items()
        }
