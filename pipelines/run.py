"""The end-to-end pipeline of ``rbs run``: sweep → dataset → surrogates → evaluation against fresh
physics runs → registry and champion → design loop → report, tracked in MLflow.

One MLflow parent run per pipeline run, one child run per stage (``data``, ``train/<model>``,
``evaluate/<model>``, ``register``, ``design-loop``, ``report``). Every stage is resumable and
re-running a config is idempotent: generation computes only missing cases (``rbs_data`` resume
semantics), a model whose fingerprint (training data digest, architecture, hyperparameters, seeds,
library versions) matches the saved one is reused instead of refitted (``retrain=True`` refits, to
the same weights), and a registered version with the same fingerprint is reused instead of
registering a duplicate. Output layout under the output directory::

    data/train, data/eval          the rbs_data datasets (Parquet); with several training sweeps
                                   data/train-<sweep name> each instead of data/train
    models/<name>/                 saved surrogates (+ <name>.fingerprint.json)
    evaluation/<name>/             per-model evaluation report (report.md, metrics.json, PNGs)
    design_loop/                   operating-region map and solver check
    figures/                       dataset and training-curve plots
    report.md, run.json            the pipeline report and a JSON summary (run ids, digests, metrics)
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
from rbs_data.jsonfile import read_json_object, write_json_atomic
from rbs_data.paths import inside, remove_tree

from .config import SELECTION_METRICS, ModelConfig, PipelineConfig, load_config
from .run_report import write_pipeline_report

STAGES = ("data", "train", "evaluate", "register", "design-loop", "report")


# --------------------------------------------------------------------------- results

@dataclass(frozen=True)
class DatasetInfo:
    """One dataset of the run. ``digest``: sha256 of case ids, friction models, varied inputs and
    rms/ptp outputs (16 hex); ``ids_digest``: of the sorted case ids alone.

    With several training sweeps each is a dataset of role ``train/<sweep name>``, and the role
    ``train`` is their join: ``parts`` names their roles, ``path`` is the run's data folder, the
    counts are sums (``n_cases``: distinct successful cases), and the digests hash the parts'
    digests in order, so a model's fingerprint covers every part."""

    role: str
    path: str
    sweep: str
    n_cases: int          # successful cases read back
    n_planned: int
    n_computed: int       # computed by this run (0 when reused)
    n_failed: int         # failed cases in the dataset (not trained or evaluated on)
    digest: str
    ids_digest: str
    wall_time_s: float
    parts: tuple[str, ...] = ()


@dataclass
class ModelOutcome:
    """What happened to one configured model."""

    name: str
    architecture: str
    model_dir: str
    fingerprint: str
    reused: bool
    fit_seconds: float
    metrics: dict = field(default_factory=dict)           # eval.<figure> -> value
    selection_value: float = float("nan")
    report: str = ""
    model_uri: str = ""
    version: str = ""
    version_created: bool = False
    train_run_id: str = ""
    eval_run_id: str = ""


@dataclass
class PipelineResult:
    """Summary of a pipeline run (``run.json``)."""

    config: str
    config_fingerprint: str
    output_dir: str
    tracking_uri: str
    experiment_id: str
    run_id: str
    datasets: dict
    models: dict
    best: str
    champion: dict
    design_loop: dict | None
    report: str
    reproducibility: dict
    wall_time_s: float = 0.0
    stage_seconds: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        from surrogates.io import json_safe
        d = asdict(self)
        d["datasets"] = {k: asdict(v) for k, v in self.datasets.items()}
        d["models"] = {k: asdict(v) for k, v in self.models.items()}
        return json_safe(d)


# --------------------------------------------------------------------------- stages (no MLflow)

def generate_dataset(sweep, path: Path, role: str, config: PipelineConfig) -> DatasetInfo:
    """Compute the sweep's missing cases into ``path`` (resume) and summarise the dataset."""
    import rbs_data
    ex = config.execution
    t0 = time.perf_counter()
    summary = rbs_data.generate(sweep, path, workers=ex.workers, scheduler=ex.scheduler,
                                dask_workers=ex.dask_workers, progress=ex.progress)
    data = rbs_data.read_dataset(path, status="all", spectra=False)
    frame = data.frame
    ok = frame[frame["status"] == "ok"]
    if ok.empty:
        raise ValueError(f"the {role} dataset {path} has no successful cases ({len(frame)} failed); "
                         "see `rbs dataset info`")
    return DatasetInfo(role, str(path), sweep.name, int(len(ok)), sweep.n_cases(), summary.n_computed,
                       int(len(frame) - len(ok)), dataset_digest(ok, data.metadata),
                       _digest([frame["case_id"].sort_values().str.cat(sep=",")]), time.perf_counter() - t0)


def planned_datasets(config: PipelineConfig, out: Path) -> dict[str, tuple[Any, Path]]:
    """The run's datasets by role, each with its sweep and directory under ``out/data``: ``train``
    (one training sweep) or ``train/<sweep name>`` per training sweep (several, in config order,
    in ``data/train-<sweep name>``), then ``eval`` (``config.eval_sweep()``)."""
    sweeps = config.train_sweeps()
    if len(sweeps) == 1:
        planned = {"train": (sweeps[0], out / "data" / "train")}
    else:
        planned = {f"train/{s.name}": (s, out / "data" / f"train-{s.name}") for s in sweeps}
    planned["eval"] = (config.eval_sweep(), out / "data" / "eval")
    return planned


def joined_dataset(parts: "list[DatasetInfo]", n_cases: int, path: Path) -> DatasetInfo:
    """The ``train`` dataset joining the training ``parts`` (see :class:`DatasetInfo`)."""
    return DatasetInfo("train", str(path), " + ".join(p.sweep for p in parts), n_cases,
                       sum(p.n_planned for p in parts), sum(p.n_computed for p in parts),
                       sum(p.n_failed for p in parts), _digest([p.digest for p in parts]),
                       _digest([p.ids_digest for p in parts]), sum(p.wall_time_s for p in parts),
                       tuple(p.role for p in parts))


def dataset_digest(frame, metadata: Mapping[str, Any]) -> str:
    """Content digest of a dataset frame: ids, friction models, varied inputs, rms_/ptp_ outputs."""
    from .tracking import frame_digest
    frame = frame.sort_values("case_id")
    return frame_digest(frame, digest_columns(frame, metadata))


def digest_columns(frame, metadata: Mapping[str, Any]) -> list[str]:
    varied = [c for c in metadata.get("varied_columns", []) if c in frame.columns and c != "friction_model"]
    outputs = [c for c in frame.columns if isinstance(c, str) and c.startswith(("rms_", "ptp_"))]
    return ["case_id", "friction_model"] + varied + outputs


def model_fingerprint(model_cfg: ModelConfig, train: DatasetInfo) -> str:
    """sha256 (16 hex) of what determines a trained model: training data, architecture, params
    (seeds included) and the versions of the numerical libraries."""
    from .tracking import library_versions
    return _digest([train.digest, model_cfg.architecture, json.dumps(model_cfg.params_dict(), sort_keys=True),
                    json.dumps(library_versions(("torch", "scikit-learn", "numpy")), sort_keys=True)])


def train_model(model_cfg: ModelConfig, train_data, fingerprint: str, out: Path, retrain: bool = False,
                progress: bool = True):
    """Fit (or reuse) one model; returns (model, reused, fit_seconds). The model is saved in
    ``out/models/<name>`` and its fingerprint written beside it after the save completed."""
    from surrogates import load_model, save_model

    model_dir = inside(out / "models", model_cfg.name)
    tag = inside(out / "models", f"{model_cfg.name}.fingerprint.json")
    if not retrain and tag.is_file() and (model_dir / "config.json").is_file():
        saved = read_json_object(tag, "model fingerprint")
        if saved.get("fingerprint") == fingerprint:
            return load_model(model_dir), True, float(saved.get("fit_seconds", float("nan")))
    model = model_cfg.build()
    if not progress:
        _quiet(model)
    fit_kw = {}
    if model.resumable:                          # finished members survive an interruption
        fit_kw["checkpoint_dir"] = str(inside(out / "checkpoints", model_cfg.name))
    t0 = time.perf_counter()
    model.fit(train_data, **fit_kw)
    fit_seconds = time.perf_counter() - t0
    if tag.exists():
        tag.unlink()
    save_model(model, model_dir)
    write_json_atomic({"fingerprint": fingerprint, "fit_seconds": fit_seconds}, tag, allow_nan=True)
    if "checkpoint_dir" in fit_kw:               # the saved model now holds every member
        remove_tree(fit_kw["checkpoint_dir"], out / "checkpoints")
    return model, False, fit_seconds


def _quiet(model) -> None:
    if "progress" in model.get_params(deep=False):
        model.set_params(progress=False)
    est = model.get_params(deep=False).get("estimator")
    if est is not None and "progress" in est.get_params(deep=False):
        est.set_params(progress=False)


def training_histories(model) -> dict[str, list]:
    """{prefix: per-epoch history} of a torch model ("" for one network, "member<i>." per ensemble member)."""
    if getattr(model, "history_", None):
        return {"": list(model.history_)}
    members = getattr(model, "members_", None) or []
    return {f"member{i}.": list(m.history_) for i, m in enumerate(members) if getattr(m, "history_", None)}


def headline_metrics(summary: Mapping[str, Any], targets) -> dict[str, float]:
    """``eval.<figure>``: the mean over ``targets`` of each selection figure (and the interval
    coverage for models with uncertainty), from a ``surrogates.evaluation`` summary."""
    out = {}
    for figure in tuple(SELECTION_METRICS) + ("coverage",):
        vals = [summary["scalars"][t]["all"].get(figure) for t in targets if t in summary["scalars"]]
        vals = [float(v) for v in vals if v is not None]
        if vals and len(vals) == len(targets):
            out[f"eval.{figure}"] = float(np.mean(vals))
    for ch, block in summary.get("spectra", {}).items():
        out[f"eval.{ch}.peak_same_bin_rate"] = float(block["all"]["peak_same_bin_rate"])
    out["eval.targets_passed"] = float(sum(t["pass"] for t in summary.get("targets", [])))
    out["eval.targets_total"] = float(len(summary.get("targets", [])))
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


# --------------------------------------------------------------------------- the pipeline

def run_pipeline(config: "PipelineConfig | str | Path | None" = None, *, tracking_uri: str | None = None,
                 workdir: "str | Path | None" = None, retrain: bool = False) -> PipelineResult:
    """Run the whole pipeline for ``config`` (a :class:`PipelineConfig`, a TOML path or a shipped
    name; None: ``default``). The config is validated before anything else happens.

    ``workdir``: where the default SQLite store (``mlflow.db``, ``mlruns/``) and a relative output
    directory live (default: the working directory). ``tracking_uri``: an MLflow store or server
    (default ``MLFLOW_TRACKING_URI`` or the SQLite file). ``retrain``: refit models even when a
    saved model with the same fingerprint exists.
    """
    import mlflow

    from . import tracking

    cfg = load_config(config)
    workdir = Path(workdir or Path.cwd()).resolve()
    out = cfg.output_path(workdir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    say = _Reporter(cfg.execution.progress)
    t_start = time.perf_counter()
    stage_s: dict[str, float] = {}
    import surrogates  # noqa: F401 - fail on a broken install before the tracking store is touched

    exp_id = tracking.configure(tracking_uri, cfg.experiment, workdir)
    uri = mlflow.get_tracking_uri()
    repro = tracking.reproducibility_info()
    planned = planned_datasets(cfg, out)
    train_sweeps, train_sweep, eval_sweep = cfg.train_sweeps(), cfg.train_sweep(), planned["eval"][0]
    data_seeds = ({"seeds.data": train_sweep.design.seed} if len(train_sweeps) == 1 else
                  {f"seeds.data.{s.name}": s.design.seed for s in train_sweeps})
    seeds = {**data_seeds, "seeds.eval": eval_sweep.design.seed,
             **{f"seeds.models.{m.name}": dict(m.params).get("seed", "none") for m in cfg.models}}

    with _tracked_run(run_name=f"{cfg.name}", tags=_run_tags(cfg, repro, "pipeline")) as parent:
        mlflow.log_params(tracking.json_params({**cfg.flat_params(), "output_dir": str(out), **seeds}))
        mlflow.log_dict(cfg.to_dict(), "config/config.json")
        if Path(cfg.source).is_file():
            mlflow.log_artifact(cfg.source, "config")
        mlflow.log_dict(repro, "config/reproducibility.json")
        n_train = sum(s.n_cases() for s in train_sweeps)
        say.stage(1, f"data: {n_train} training + {eval_sweep.n_cases()} fresh cases -> {out / 'data'}")

        # -- data
        t0 = time.perf_counter()
        with _tracked_run(run_name="data", nested=True, tags=_run_tags(cfg, repro, "data")):
            generated = {role: generate_dataset(sweep, path, role, cfg) for role, (sweep, path) in planned.items()}
            datasets, train_data, eval_data = _log_data_stage(generated, out)
        stage_s["data"] = time.perf_counter() - t0
        overlap = len(set(train_data.frame["case_id"]) & set(eval_data.frame["case_id"]))
        if overlap:
            raise ValueError(f"{overlap} evaluation cases are also training cases; choose another evaluation seed")
        mlflow.log_metrics({f"data.{r}.{k}": getattr(d, k) for r, d in datasets.items()
                            for k in ("n_cases", "n_computed", "n_failed")})
        mlflow.set_tags({f"rbs.data.{r}.digest": d.digest for r, d in datasets.items()})

        # -- train
        t0 = time.perf_counter()
        outcomes: dict[str, ModelOutcome] = {}
        models: dict[str, Any] = {}
        example = train_data.input_frame().head(5)
        for i, mcfg in enumerate(cfg.models, 1):
            fp = model_fingerprint(mcfg, datasets["train"])
            say.stage(2, f"train {mcfg.name} ({mcfg.architecture}) [{i}/{len(cfg.models)}]")
            with _tracked_run(run_name=f"train/{mcfg.name}", nested=True,
                              tags={**_run_tags(cfg, repro, "train"), "rbs.model_name": mcfg.name,
                                    tracking.FINGERPRINT_TAG: fp}) as run:
                mlflow.log_params(tracking.json_params({"architecture": mcfg.architecture,
                                                        **{f"params.{k}": v for k, v in mcfg.params_dict().items()}}))
                tracking.log_dataset(train_data.frame[digest_columns(train_data.frame, train_data.metadata)],
                                     datasets["train"].path, datasets["train"].sweep, "training",
                                     datasets["train"].digest)
                model, reused, fit_s = train_model(mcfg, train_data, fp, out, retrain, cfg.execution.progress)
                mlflow.set_tag("rbs.reused", str(reused).lower())
                mlflow.log_metric("fit_seconds", fit_s)
                histories = training_histories(model)
                for prefix, hist in histories.items():
                    tracking.log_step_metrics(hist, prefix)
                if histories:
                    fig = plot_training_curves(histories, out / "figures" / f"training_{mcfg.name}.png", mcfg.name)
                    mlflow.log_artifact(str(fig), "figures")
                info = tracking.log_surrogate(model, out / "models" / mcfg.name, example,
                                              tags={"rbs.model_name": mcfg.name, tracking.FINGERPRINT_TAG: fp})
                outcomes[mcfg.name] = ModelOutcome(mcfg.name, mcfg.architecture, str(out / "models" / mcfg.name), fp,
                                                   reused, fit_s, model_uri=info.model_uri, train_run_id=run.info.run_id)
                models[mcfg.name] = model
        stage_s["train"] = time.perf_counter() - t0

        # -- evaluate
        t0 = time.perf_counter()
        from surrogates.evaluation import evaluate
        from .evaluation_report import write_report
        for mcfg in cfg.models:
            say.stage(3, f"evaluate {mcfg.name} on {len(eval_data)} fresh cases")
            o = outcomes[mcfg.name]
            with _tracked_run(run_name=f"evaluate/{mcfg.name}", nested=True,
                              tags={**_run_tags(cfg, repro, "evaluate"), "rbs.model_name": mcfg.name}) as run:
                tracking.log_dataset(eval_data.frame[digest_columns(eval_data.frame, eval_data.metadata)],
                                     datasets["eval"].path, eval_sweep.name, "evaluation", datasets["eval"].digest)
                result = evaluate(models[mcfg.name], eval_data, name=mcfg.name, level=cfg.evaluation.level)
                report = write_report(result, out / "evaluation" / mcfg.name)
                o.metrics = headline_metrics(result.summary, cfg.evaluation.targets)
                o.selection_value = o.metrics.get(f"eval.{cfg.selection.metric}", float("nan"))
                o.report, o.eval_run_id = str(report), run.info.run_id
                mlflow.log_metrics({**o.metrics, **flat_metrics({"scalars": result.summary["scalars"],
                                                                  "spectra": result.summary["spectra"],
                                                                  "regimes": result.summary.get("regimes", {})})})
                mlflow.log_metric("predict_seconds", float(result.summary["predict_seconds"]))
                mlflow.log_artifacts(str(report.parent), "evaluation")
            mlflow.log_metrics({f"{mcfg.name}.{k}": v for k, v in o.metrics.items()})
        stage_s["evaluate"] = time.perf_counter() - t0

        # -- register
        t0 = time.perf_counter()
        say.stage(4, f"register under {cfg.selection.registered_model!r}")
        best = _best(outcomes, cfg.selection.higher_is_better)
        with _tracked_run(run_name="register", nested=True, tags=_run_tags(cfg, repro, "register")):
            for o in outcomes.values():
                tags = {"rbs.model_name": o.name, "rbs.architecture": o.architecture, "rbs.config": cfg.name,
                        "rbs.pipeline_run": parent.info.run_id, "rbs.data.train.digest": datasets["train"].digest,
                        "rbs.data.eval.digest": datasets["eval"].digest,
                        **{f"rbs.metric.{k[len('eval.'):]}": repr(v) for k, v in o.metrics.items()}}
                mv, created = tracking.register(o.model_uri, cfg.selection.registered_model, o.fingerprint, tags)
                o.version, o.version_created = str(mv.version), created
                mlflow.log_param(f"version.{o.name}", o.version)
            champ = tracking.promote_if_better(cfg.selection.registered_model, outcomes[best].version,
                                               cfg.selection.metric, outcomes[best].selection_value,
                                               cfg.selection.higher_is_better, cfg.selection.alias)
            champ["name"] = cfg.selection.registered_model
            champ["uri"] = f"models:/{cfg.selection.registered_model}@{cfg.selection.alias}"
            mlflow.log_dict(champ, "champion.json")
            mlflow.set_tags({"rbs.champion.version": champ["version"], "rbs.champion.changed": str(champ["changed"])})
        mlflow.set_tags({"rbs.best_model": best, "rbs.champion.version": champ["version"]})
        stage_s["register"] = time.perf_counter() - t0

        # -- design loop
        loop = None
        if cfg.design_loop.enabled:
            from .design_loop import run_design_loop
            t0 = time.perf_counter()
            dl = cfg.design_loop
            name = dl.model or next(n for n, m in models.items() if m.supports_std)
            say.stage(5, f"design loop with {name}: {dl.target} < {dl.limit:g} over speed x {dl.load}")
            with _tracked_run(run_name="design-loop", nested=True,
                              tags={**_run_tags(cfg, repro, "design-loop"), "rbs.model_name": name}):
                loop = run_design_loop(models[name], dl, train_sweep, out / "design_loop")
                mlflow.log_params(tracking.json_params({"model": name, "target": dl.target, "limit": dl.limit,
                                                        "load": dl.load, "level": dl.level}))
                mlflow.log_metrics(flat_metrics(loop["metrics"]))
                mlflow.log_artifacts(str(out / "design_loop"), "design_loop")
            stage_s["design-loop"] = time.perf_counter() - t0

        # -- report
        t0 = time.perf_counter()
        say.stage(6, f"report -> {out / 'report.md'}")
        result = PipelineResult(cfg.name, cfg.fingerprint, str(out), uri, exp_id, parent.info.run_id, datasets,
                                outcomes, best, champ, loop, str(out / "report.md"), repro)
        with _tracked_run(run_name="report", nested=True, tags=_run_tags(cfg, repro, "report")):
            write_pipeline_report(result, cfg, out / "report.md")
            result.stage_seconds = {**stage_s, "report": time.perf_counter() - t0}
            result.wall_time_s = time.perf_counter() - t_start
            write_json_atomic(result.to_dict(), out / "run.json", indent=1, allow_nan=True)
            mlflow.log_artifact(str(out / "report.md"))
            mlflow.log_artifact(str(out / "run.json"))
            mlflow.log_artifacts(str(out / "figures"), "figures")
        mlflow.log_artifact(str(out / "report.md"))
        mlflow.log_metrics({f"seconds.{k}": v for k, v in result.stage_seconds.items()})
        mlflow.log_metric("seconds.total", result.wall_time_s)
    say.done(result)
    return result


@contextmanager
def _tracked_run(**kwargs):
    """``mlflow.start_run`` that marks the run KILLED (not FAILED) on Ctrl-C."""
    import mlflow
    with mlflow.start_run(**kwargs) as run:
        try:
            yield run
        except KeyboardInterrupt:
            mlflow.end_run("KILLED")
            raise


def _best(outcomes: Mapping[str, ModelOutcome], higher_is_better: bool) -> str:
    """Name of the best model by its selection value (NaN never wins; ties: config order)."""
    finite = {n: o.selection_value for n, o in outcomes.items() if math.isfinite(o.selection_value)}
    if not finite:
        raise ValueError("no model produced a finite selection metric on the evaluation set")
    key = (lambda n: -finite[n]) if higher_is_better else (lambda n: finite[n])
    return min(finite, key=key)


def _run_tags(cfg: PipelineConfig, repro: Mapping[str, str], stage: str) -> dict[str, str]:
    tags = {"rbs.stage": stage, "rbs.config": cfg.name, "rbs.config_fingerprint": cfg.fingerprint,
            "rbs.version": repro["rbs_version"], "rbs.solver_version": repro["solver_version"],
            "rbs.git_dirty": repro["git_dirty"]}
    if repro["git_commit"] != "none":
        tags["mlflow.source.git.commit"] = repro["git_commit"]
    if stage == "pipeline":
        tags.update({f"rbs.{k}": v for k, v in repro.items() if k.startswith("lib.") or k in ("python", "platform")})
    return tags


def _log_data_stage(generated: Mapping[str, DatasetInfo], out: Path):
    """Log every generated dataset (MLflow inputs, counts, info, plots) and, with several training
    sweeps, their join; returns (datasets by role, train, eval SurrogateData). The training data is
    what ``surrogates.load_dataset`` of every training dataset gives (``surrogates.concat`` of them)."""
    import mlflow
    import rbs_data
    from surrogates import concat, load_dataset
    from surrogates.io import json_safe

    from . import tracking
    from .dataset_plots import plot_dataset

    def log_counts(role: str, d: DatasetInfo) -> None:
        mlflow.log_metrics({f"{role}.{k}": float(getattr(d, k)) for k in
                            ("n_cases", "n_planned", "n_computed", "n_failed", "wall_time_s")})
        mlflow.log_params({f"{role}.path": d.path, f"{role}.sweep": d.sweep, f"{role}.digest": d.digest,
                           f"{role}.ids_digest": d.ids_digest})

    loaded = {}
    for role, d in generated.items():
        data = load_dataset(d.path)
        frame = data.frame[digest_columns(data.frame, data.metadata)]
        tracking.log_dataset(frame, d.path, d.sweep, "evaluation" if role == "eval" else "training", d.digest)
        log_counts(role, d)
        mlflow.log_dict(json_safe(rbs_data.dataset_info(d.path)), f"{role.replace('/', '-')}_dataset_info.json")
        loaded[role] = data
    train_roles = [r for r in generated if r != "eval"]
    datasets = dict(generated)
    if len(train_roles) > 1:
        train = concat([loaded[r] for r in train_roles])
        datasets.pop("eval")
        datasets["train"] = joined_dataset([generated[r] for r in train_roles], len(train), out / "data")
        datasets["eval"] = generated["eval"]
        log_counts("train", datasets["train"])
        mlflow.log_param("train.parts", ",".join(train_roles))
    else:
        train = loaded["train"]
    for role in train_roles:
        sub = role.partition("/")[2]
        figs = plot_dataset(rbs_data.read_dataset(generated[role].path, spectra=False),
                            out / "figures" / "data" / sub if sub else out / "figures" / "data")
        for f in figs:
            mlflow.log_artifact(str(f), f"figures/{sub}" if sub else "figures")
    return datasets, train, loaded["eval"]


# --------------------------------------------------------------------------- plots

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
        ax.semilogy(epochs, [h["train_loss"] for h in hist], color=color, lw=0.9,
                    label=f"{prefix.rstrip('.') or 'network'} train")
        for key, ls in (("val_loss_scalar", "--"), ("val_loss_spectral", ":")):
            if key in hist[0]:
                ax.semilogy(epochs, [h[key] for h in hist], color=color, lw=0.9, ls=ls,
                            label=f"{prefix.rstrip('.') or 'network'} {key.replace('_', ' ')}")
    ax.set_xlabel("epoch")
    ax.set_ylabel("loss (standardised MSE)")
    ax.set_title(f"training curves: {title}")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# --------------------------------------------------------------------------- helpers

class _Reporter:
    """Stage headlines on stderr (rich), silent when progress is off."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        if enabled:
            from rich.console import Console
            self.console = Console(stderr=True)

    def stage(self, i: int, msg: str) -> None:
        if self.enabled:
            self.console.print(f"[bold cyan][{i}/{len(STAGES)}][/] {msg}")

    def done(self, result: PipelineResult) -> None:
        if self.enabled:
            self.console.print(f"[bold green]done[/] in {result.wall_time_s:.0f} s: best {result.best}, "
                               f"champion {result.champion['uri']} = version {result.champion['version']}; "
                               f"report {result.report}")


def _digest(parts) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(str(p).encode())
        h.update(b"\x1e")
    return h.hexdigest()[:16]
