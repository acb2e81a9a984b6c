"""Surrogate commands: ``rbs train``, ``rbs evaluate`` and ``rbs predict``."""

from __future__ import annotations

import json
import warnings
from contextlib import contextmanager
from pathlib import Path

import typer

from ..cli import app
from .options import FLOAT, JSON_KV, LEVEL, NUMBER_KV, assignments

OPTION_PATHS = {
    "speed": "operating.speed_rpm",
    "fx": "operating.force_x",
    "fy": "operating.force_y",
    "fz": "operating.force_z",
}


@contextmanager
def _warnings_as_lines():
    """Show extrapolation warnings as one ``warning: ...`` line each on stderr (others as usual)."""
    from surrogates.features import ExtrapolationWarning

    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ExtrapolationWarning)
            yield
    finally:
        for w in caught:  # replayed after the recording context is closed
            if issubclass(w.category, ExtrapolationWarning):
                typer.echo(f"warning: {w.message}", err=True)
            else:
                warnings.showwarning(w.message, w.category, w.filename, w.lineno)


@app.command("train")
def train_cmd(
    dataset: list[Path] = typer.Argument(
        ...,
        help="dataset directory written by `rbs generate` (several are "
        "joined: same inputs and settings, ranges united)",
    ),
    model: str = typer.Option("mlp", "--model", "-m", help="architecture: mlp, ensemble, gp or hgb"),
    out: Path = typer.Option(..., "--out", "-o", help="model directory (config.json + weights)"),
    seed: int | None = typer.Option(None, "--seed", help="seed of the model (and of an ensemble's members)"),
    params: list[str] = typer.Option(
        [], "--set", help="hyperparameter, e.g. --set max_epochs=500 --set hidden=[64,64] (repeatable)", **JSON_KV
    ),
    member: list[str] = typer.Option(
        [], "--member", help="ensemble member hyperparameter, e.g. --member hidden=[128,128] (repeatable)", **JSON_KV
    ),
    max_cases: int | None = typer.Option(None, "--max-cases", help="train on a seeded random subset of N cases"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
    as_json: bool = typer.Option(False, "--json", help="print the training summary as JSON"),
) -> None:
    """Fit a surrogate to a dataset and save it. An interrupted ensemble resumes from its finished members."""
    from surrogates.api import TrainJob, train_model
    from surrogates.models import make_model

    hyper = assignments(params, "--set")
    member_params = assignments(member, "--member")
    if member_params and model != "ensemble":
        raise ValueError("--member applies to --model ensemble only")
    if quiet and model == "mlp":
        hyper.setdefault("progress", False)
    if quiet and model == "ensemble":
        member_params.setdefault("progress", False)
    if model == "ensemble":
        hyper["estimator"] = make_model("mlp", **member_params)
    job = TrainJob(
        dataset=tuple(str(d) for d in dataset),
        out=str(out),
        architecture=model,
        params=hyper,
        seed=seed,
        max_cases=max_cases,
    )
    try:
        _, info = train_model(job)
    except KeyboardInterrupt:
        if model == "ensemble":
            typer.echo(
                f"interrupted: finished members are kept in {out}/checkpoints; run the same command again to resume",
                err=True,
            )
        raise
    if as_json:
        typer.echo(json.dumps(info, indent=2, default=str))
        return
    typer.echo(
        f"trained {model} on {info['n_cases']} cases in {info['fit_seconds']:.1f} s "
        f"({len(info['targets'])} scalar targets{', spectra' if info['spectra'] else ''}) -> {out}"
    )


@app.command("evaluate")
def evaluate_cmd(
    model_dir: Path = typer.Argument(..., help="saved model directory"),
    out: Path = typer.Option(..., "--out", "-o", help="report directory (report.md, PNGs, metrics.json)"),
    fresh: int | None = typer.Option(
        None, "--fresh", help="run the solver on about N new cases (N rounded up to a multiple of the friction models)"
    ),
    dataset: Path | None = typer.Option(None, "--dataset", help="evaluate on this fresh dataset instead"),
    seed: int | None = typer.Option(None, "--seed", help="seed of the fresh design [default: training seed + 1]"),
    design: str | None = typer.Option(None, "--design", help="lhs or sobol [default: not the training design]"),
    baseline: list[Path] = typer.Option([], "--baseline", help="saved baseline model to compare (repeatable)"),
    workers: int | None = typer.Option(None, "--workers", "-w", help="solver processes [default: all cores]"),
    level: float = typer.Option(0.9, "--level", help="interval level for the coverage, in (0, 1)", **LEVEL),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
    as_json: bool = typer.Option(False, "--json", help="print the targets as JSON"),
) -> None:
    """Compare a model with fresh physics runs; write the markdown report with plots and metrics.json."""
    from surrogates.api import evaluate_model

    from ..evaluation_report import write_report

    with _warnings_as_lines():
        result = evaluate_model(
            model_dir,
            fresh=fresh,
            dataset=dataset,
            out_dir=out,
            seed=seed,
            design=design,
            workers=workers,
            baselines=baseline,
            level=level,
            progress=not quiet,
        )
        path = write_report(result, out)
    targets = result.summary["targets"]
    if as_json:
        typer.echo(json.dumps({"report": str(path), "targets": targets}, indent=2))
        return
    for t in targets:
        thr = t["threshold"]
        typer.echo(f"{'pass' if t['pass'] else 'FAIL'}  {t['target']}: {t['value']:.4g} {t['rule']} {thr}")
    typer.echo(f"report -> {path}")


@app.command("predict")
def predict_cmd(
    model_dir: str | None = typer.Argument(None, help="saved model directory (or use --model)"),
    model_uri: str | None = typer.Option(
        None,
        "--model",
        help="a saved model directory or an MLflow model URI: models:/NAME@ALIAS, models:/NAME/VERSION, runs:/ID/PATH",
    ),
    tracking_uri: str | None = typer.Option(
        None,
        "--tracking-uri",
        help="MLflow store to resolve --model against (default: MLFLOW_TRACKING_URI or ./mlflow.db)",
    ),
    tracking_timeout: float | None = typer.Option(
        None,
        "--tracking-timeout",
        help="seconds to wait for a tracking server [default: $RBS_TRACKING_TIMEOUT or 10]",
        **FLOAT,
    ),
    speed: float | None = typer.Option(None, "--speed", help="shaft speed [r/min]", **FLOAT),
    fx: float | None = typer.Option(None, "--fx", help="external load F_x [N]", **FLOAT),
    fy: float | None = typer.Option(None, "--fy", help="external load F_y [N]", **FLOAT),
    fz: float | None = typer.Option(None, "--fz", help="external (axial) load F_z [N]", **FLOAT),
    friction: str | None = typer.Option(None, "--friction", help="friction model the surrogate was trained on"),
    params: list[str] = typer.Option(
        [], "--param", help="another input by path, e.g. --param bearing.diametral_clearance=6e-6", **NUMBER_KV
    ),
    spectrum: bool = typer.Option(False, "--spectrum", help="include the predicted spectra (with --json)"),
    interval: float | None = typer.Option(
        None, "--interval", help="add a central interval, e.g. 0.9 (ensemble, gp)", **LEVEL
    ),
    strict: bool = typer.Option(False, "--strict", help="refuse to extrapolate outside the training ranges"),
    as_json: bool = typer.Option(False, "--json", help="print as JSON"),
) -> None:
    """Answer for given conditions from a saved model (microseconds instead of a solver run)."""
    from surrogates.api import predict
    from surrogates.io import load_model

    if (model_dir is None) == (model_uri is None):
        raise ValueError("give the model either as MODEL_DIR or as --model URI (exactly one)")
    source = model_dir if model_dir is not None else model_uri
    from ..tracking import resolved_model

    with resolved_model(source, tracking_uri=tracking_uri, timeout=tracking_timeout) as local:
        mdl = load_model(local)  # fully in memory: the temporary download is removed on exit
    given = {"speed": speed, "fx": fx, "fy": fy, "fz": fz}
    cond = {OPTION_PATHS[opt]: v for opt, v in given.items() if v is not None}
    for k, v in assignments(params, "--param").items():
        cond[k] = float(v)
    if friction is not None:
        cond["friction_model"] = friction
    missing = [c for c in mdl.feature_spec_.inputs if c not in cond]
    if missing:
        flags = {p: f"--{o}" for o, p in OPTION_PATHS.items()}
        raise ValueError("the model needs " + ", ".join(flags.get(c, f"--param {c}=...") for c in missing))
    if "friction_model" not in cond and len(mdl.feature_spec_.friction_models) > 1:
        raise ValueError(f"--friction is needed; the model knows {list(mdl.feature_spec_.friction_models)}")
    if spectrum and not as_json:
        raise ValueError("--spectrum prints arrays: use it with --json")
    with _warnings_as_lines():
        rows = predict(
            mdl,
            {k: [v] for k, v in cond.items()},
            spectra=spectrum,
            interval=interval,
            extrapolation="error" if strict else "warn",
        )
    row = rows[0]
    if as_json:
        typer.echo(json.dumps(row, indent=2))
        return
    for t, v in row["outputs"].items():
        line = f"{t:<34} {v:.6g} {row['units'].get(t, '')}"
        if "interval" in row:
            lo, hi = row["interval"][t]
            line += f"   [{lo:.4g}, {hi:.4g}] ({interval:.0%})"
        typer.echo(line)
