"""Pipeline commands: ``rbs run``, ``rbs configs``, ``rbs ui``, ``rbs reproduce-paper`` and ``rbs design-loop``."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import typer

from ..cli import app
from .options import FLOAT, LEVEL, NUMBER_KV, assignments, no_new_empty_dirs

# Sizes the design loop accepts: its map holds one prediction per cell and friction model.
MAX_GRID_CELLS = 1_000_000  # speed x load cells (a 1000 x 1000 map)
MAX_CHECK_RUNS = 1_000  # solver runs per friction model checking the map

TRACKING_HELP = "MLflow tracking URI [default: $MLFLOW_TRACKING_URI or sqlite:///./mlflow.db]"


def _backend_overrides(workers: int | None, scheduler: str | None, dask_local: int | None) -> dict:
    given = {
        k: v for k, v in (("workers", workers), ("scheduler", scheduler), ("dask_workers", dask_local)) if v is not None
    }
    if len(given) > 1:
        raise ValueError(f"give one of --workers, --scheduler, --dask-local (got {', '.join(given)})")
    if not given:
        return {}
    return {f"execution.{k}": given.get(k) for k in ("workers", "scheduler", "dask_workers")}


@app.command("run")
def run_cmd(
    config: str | None = typer.Argument(
        None, help="pipeline config (.toml) or a shipped config's name (see `rbs configs`) [default: default]"
    ),
    out: Path | None = typer.Option(
        None, "--out", "-o", help="output directory [default: the config's output_dir or rbs_outputs/<name>]"
    ),
    tracking_uri: str | None = typer.Option(None, "--tracking-uri", help=TRACKING_HELP),
    workers: int | None = typer.Option(
        None, "--workers", "-w", help="local solver processes [default: all cores; 0: in-process]"
    ),
    scheduler: str | None = typer.Option(None, "--scheduler", help="Dask scheduler address, e.g. tcp://host:8786"),
    dask_local: int | None = typer.Option(None, "--dask-local", help="start a Dask LocalCluster of N workers"),
    retrain: bool = typer.Option(
        False, "--retrain", help="refit models even when a saved one has the same fingerprint"
    ),
    dry_run: bool = typer.Option(False, "--dry-run", help="validate the config and show the plan; do no work"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress output"),
    as_json: bool = typer.Option(False, "--json", help="print the run summary as JSON"),
) -> None:
    """Sweep → dataset → surrogates → evaluation on fresh physics → registry → design loop → report, in MLflow."""
    from ..config import load_config

    cfg = load_config(config)
    overrides = _backend_overrides(workers, scheduler, dask_local)
    if out is not None:
        overrides["output_dir"] = str(out.resolve())
    if quiet or as_json:
        overrides["execution.progress"] = False
    if overrides:
        cfg = cfg.with_overrides(**overrides)
    if dry_run:
        typer.echo(json.dumps(_plan(cfg), indent=2) if as_json else _plan_text(_plan(cfg)))
        return
    from ..run import run_pipeline

    result = run_pipeline(cfg, tracking_uri=tracking_uri, retrain=retrain)
    if as_json:
        typer.echo(json.dumps(result.to_dict(), indent=2))
        return
    lines = [f"pipeline {result.config}: run {result.run_id} in {result.tracking_uri}"]
    for d in result.datasets.values():
        lines.append(
            f"  data {d.role:<5} {d.n_cases} cases ({d.n_computed} computed now, {d.n_failed} failed) digest {d.digest}"
        )
    metric = cfg.selection.metric
    for o in result.models.values():
        lines.append(
            f"  model {o.name:<10} {metric} {o.selection_value:.4g}  version {o.version}"
            f"{' (reused)' if o.reused else ''}{'  <- best' if o.name == result.best else ''}"
        )
    c = result.champion
    lines.append(f"  champion {c['uri']} = version {c['version']} ({c['reason']})")
    lines.append(f"  report {result.report} ({result.wall_time_s:.0f} s)")
    typer.echo("\n".join(lines))


def _plan(cfg) -> dict:
    import rbs_data

    from ..run import planned_datasets

    out = cfg.output_path(Path.cwd())
    plans = {}
    for role, (sweep, path) in planned_datasets(cfg, out).items():
        p = rbs_data.plan(sweep, path)
        plans[role] = {
            "sweep": sweep.name,
            "cases": p.n_cases,
            "existing": p.n_existing,
            "missing": p.n_missing,
            "design": sweep.design.to_dict(),
            "friction_models": list(sweep.friction_models),
        }
    return {
        "config": cfg.name,
        "source": cfg.source,
        "fingerprint": cfg.fingerprint,
        "output_dir": str(out),
        "data": plans,
        "models": [{"name": m.name, "architecture": m.architecture, "params": m.params_dict()} for m in cfg.models],
        "selection": {
            "metric": cfg.selection.metric,
            "registered_model": cfg.selection.registered_model,
            "alias": cfg.selection.alias,
        },
        "design_loop": cfg.design_loop.enabled,
    }


def _plan_text(p: dict) -> str:
    lines = [f"config {p['config']} ({p['source']}), fingerprint {p['fingerprint']} -> {p['output_dir']}"]
    for role, d in p["data"].items():
        lines.append(
            f"  {role:<5} sweep {d['sweep']}: {d['cases']} cases, {d['existing']} present, {d['missing']} to compute"
        )
    for m in p["models"]:
        lines.append(f"  model {m['name']} ({m['architecture']}) {json.dumps(m['params'])}")
    s = p["selection"]
    lines.append(
        f"  champion by {s['metric']} -> models:/{s['registered_model']}@{s['alias']}; design loop "
        f"{'on' if p['design_loop'] else 'off'}"
    )
    return "\n".join(lines)


@app.command("configs")
def configs_cmd() -> None:
    """List the pipeline configs shipped with rbs."""
    from ..config import load_config, shipped_configs

    for name, path in shipped_configs().items():
        cfg = load_config(path)
        n_train = sum(s.n_cases() for s in cfg.train_sweeps())
        typer.echo(
            f"{name:<10} {n_train:>6} + {cfg.eval_sweep().n_cases():>4} cases  "
            f"{', '.join(m.name for m in cfg.models):<28} {cfg.description}"
        )


def ui_command(tracking_uri: str, port: int) -> list[str]:
    """The ``mlflow ui`` command line for ``tracking_uri``, bound to 127.0.0.1."""
    if not 1 <= port <= 65535:
        raise ValueError(f"--port = {port} must be in [1, 65535]")
    return [
        sys.executable,
        "-m",
        "mlflow",
        "ui",
        "--backend-store-uri",
        tracking_uri,
        "--host",
        "127.0.0.1",
        "--port",
        str(port),
    ]


@app.command("ui")
def ui_cmd(
    port: int = typer.Option(5000, "--port", "-p", help="port on 127.0.0.1"),
    tracking_uri: str | None = typer.Option(None, "--tracking-uri", help=TRACKING_HELP),
) -> None:
    """Start the MLflow UI on http://127.0.0.1:PORT for the tracking store (Ctrl-C stops it)."""
    from ..tracking import default_tracking_uri

    uri = tracking_uri or default_tracking_uri()
    if uri.startswith(("http://", "https://")):
        typer.echo(f"the tracking store is an MLflow server; its UI is at {uri}")
        return
    if uri.startswith("sqlite:///") and not Path(uri[len("sqlite:///") :]).is_file():
        raise FileNotFoundError(
            f"no tracking store at {uri[len('sqlite:///') :]}; run `rbs run` here first or pass --tracking-uri"
        )
    cmd = ui_command(uri, port)
    typer.echo(f"MLflow UI for {uri} on http://127.0.0.1:{port} (Ctrl-C to stop)", err=True)
    sys.stdout.flush()
    sys.stderr.flush()
    # Replace this process with the server: a signal to this PID (Ctrl-C, SIGTERM) reaches MLflow,
    # which forwards it to its workers; no rbs process is left to outlive or orphan it.
    os.execv(cmd[0], cmd)


@app.command("reproduce-paper")
def reproduce_paper_cmd(
    out: Path = typer.Option(Path("rbs_outputs/paper"), "--out", "-o", help="output directory"),
    preset: str = typer.Option(
        "fast", "--preset", help="solver settings: fast (minutes) or paper (dt 1e-5 s, 2 s; the paper's)"
    ),
    workers: int | None = typer.Option(None, "--workers", "-w", help="local solver processes [default: all cores]"),
    scheduler: str | None = typer.Option(None, "--scheduler", help="Dask scheduler address"),
    dask_local: int | None = typer.Option(None, "--dask-local", help="start a Dask LocalCluster of N workers"),
    track: bool = typer.Option(True, "--track/--no-track", help="log the run to MLflow (experiment rbs-paper)"),
    tracking_uri: str | None = typer.Option(None, "--tracking-uri", help=TRACKING_HELP),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bars"),
    parameter_set: str = typer.Option(
        "liu2021",
        "--parameter-set",
        help="named parameter set, e.g. liu2021 (the paper's), liu2021_realistic or liu2021_realistic_ehl",
    ),
) -> None:
    """The paper's section 3 with the four friction models: Figures 2–5 analogues and summary.md."""
    import solver

    from ..paper import reproduce_paper

    solver.parameter_set(parameter_set)  # an unknown name fails here, listing the known sets
    _backend_overrides(workers, scheduler, dask_local)
    s = reproduce_paper(
        out,
        preset,
        workers=workers,
        scheduler=scheduler,
        dask_workers=dask_local,
        progress=not quiet,
        tracking_uri=tracking_uri,
        track=track,
        parameter_set=parameter_set,
    )
    for c in s["claims"]:
        typer.echo(f"{c['verdict']:<16} {c['figure']:<10} {c['paper']}")
    typer.echo(f"{s['n_agree']} of {s['n_claims']} claims agree fully -> {out / 'summary.md'}")


@app.command("design-loop")
def design_loop_cmd(
    model: str = typer.Argument(..., help="model: saved directory, MLflow model directory or models:/NAME@ALIAS"),
    limit: float = typer.Option(..., "--limit", help="upper limit of the target [its unit; rad/s² for θ̈]", **FLOAT),
    target: str = typer.Option("rms_theta_x_ddot", "--target", help="rms_/ptp_ output to keep below the limit"),
    load: str = typer.Option("operating.force_z", "--load", help="load input for the second axis"),
    fixed: list[str] = typer.Option(
        [],
        "--fixed",
        help="other input held fixed, e.g. --fixed operating.force_x=50 [default: middle of its range]",
        **NUMBER_KV,
    ),
    speed_points: int = typer.Option(31, "--speed-points", help="grid points in speed"),
    load_points: int = typer.Option(31, "--load-points", help="grid points in load"),
    level: float = typer.Option(0.9, "--level", help="central interval level, in (0, 1)", **LEVEL),
    check: int = typer.Option(2, "--check", help="solver runs per friction model to check the map (0: none)"),
    out: Path = typer.Option(Path("rbs_outputs/design_loop"), "--out", "-o", help="output directory"),
    tracking_uri: str | None = typer.Option(None, "--tracking-uri", help=TRACKING_HELP),
) -> None:
    """Operating region (speed × load) where the predicted target stays below LIMIT, per friction model."""
    import rbs_data
    from surrogates import load_model

    from ..config import DesignLoopConfig
    from ..design_loop import run_design_loop
    from ..tracking import resolved_model

    fixed_values = {k: float(v) for k, v in assignments(fixed, "--fixed").items()}
    for name, v, lo in (("--speed-points", speed_points, 2), ("--load-points", load_points, 2), ("--check", check, 0)):
        if v < lo:
            raise ValueError(f"{name} = {v} must be >= {lo}")
    if speed_points * load_points > MAX_GRID_CELLS:
        raise ValueError(
            f"--speed-points x --load-points = {speed_points} x {load_points} = "
            f"{speed_points * load_points} grid cells exceeds the limit {MAX_GRID_CELLS}"
        )
    if check > MAX_CHECK_RUNS:
        raise ValueError(f"--check = {check} solver runs per friction model exceeds the limit {MAX_CHECK_RUNS}")
    with resolved_model(model, tracking_uri=tracking_uri) as local:
        mdl = load_model(local)
    sweep_dict = mdl.training_metadata_.get("sweep")
    if not isinstance(sweep_dict, dict):
        raise ValueError("the model's training metadata has no sweep; the solver check needs it")
    sweep = rbs_data.SweepDefinition.from_dict(sweep_dict, source="the model's training sweep")
    dl = DesignLoopConfig(
        True, None, target, limit, load, speed_points, load_points, level, tuple(sorted(fixed_values.items())), check
    )
    with no_new_empty_dirs(out):
        s = run_design_loop(mdl, dl, sweep, out)
    for m, f in s["fractions"].items():
        typer.echo(f"{m:<12} safe {f['safe']:6.1%}  uncertain {f['uncertain']:6.1%}  unsafe {f['unsafe']:6.1%}")
    if s["checks"]:
        typer.echo(
            f"solver check: {s['metrics']['check_agreement']:.0%} of {len(s['checks'])} cells agree, "
            f"{s['metrics']['check_in_interval']:.0%} inside the interval"
        )
    typer.echo(f"map -> {s['figure']}")
