"""Dataset commands: ``rbs generate`` and ``rbs dataset info|plot|sweeps``."""

from __future__ import annotations

import json
import os
from pathlib import Path

import typer

from ..cli import app
from .options import FLOAT

dataset_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None, help="Inspect and plot generated datasets.")
app.add_typer(dataset_app, name="dataset")


@app.command("generate")
def generate_cmd(
    sweep: str = typer.Argument(
        ..., help="sweep file (.toml/.yaml) or the name of a shipped sweep (see `rbs dataset sweeps`)"
    ),
    out: Path = typer.Option(..., "--out", "-o", help="dataset directory (created; re-running resumes)"),
    workers: int | None = typer.Option(
        None, "--workers", "-w", help="local worker processes [default: all cores; 0: in-process]"
    ),
    scheduler: str | None = typer.Option(None, "--scheduler", help="Dask scheduler address, e.g. tcp://host:8786"),
    dask_local: int | None = typer.Option(None, "--dask-local", help="start a Dask LocalCluster of N workers"),
    dask_timeout: float | None = typer.Option(
        None,
        "--dask-timeout",
        help="seconds to wait for the --scheduler to answer [default: $RBS_DASK_TIMEOUT or 10]",
        **FLOAT,
    ),
    limit: int | None = typer.Option(None, "--limit", help="compute at most N of the missing cases"),
    chunk_size: int | None = typer.Option(None, "--chunk-size", help="cases per chunk / part file [default: auto]"),
    dry_run: bool = typer.Option(False, "--dry-run", help="validate the sweep and count cases; compute nothing"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
    as_json: bool = typer.Option(False, "--json", help="print the summary as JSON"),
) -> None:
    """Run a sweep into a partitioned Parquet dataset; computes only the cases not yet in OUT."""
    from rbs_data.backends import DASK_TIMEOUT_ENV
    from rbs_data.backends import dask_timeout as checked_dask_timeout
    from rbs_data.generate import generate, plan
    from rbs_data.sweep import load_sweep

    if dask_timeout is not None:
        if not dask_timeout > 0:
            raise ValueError(f"--dask-timeout = {dask_timeout:g} must be a positive number of seconds")
        os.environ[DASK_TIMEOUT_ENV] = repr(dask_timeout)  # read where the scheduler is contacted
    checked_dask_timeout()  # a bad $RBS_DASK_TIMEOUT is refused before any work
    definition = load_sweep(sweep)
    if dry_run:
        p = plan(definition, out)
        info = {
            "sweep": definition.name,
            "cases": p.n_cases,
            "existing": p.n_existing,
            "missing": p.n_missing,
            "design": definition.design.to_dict(),
            "friction_models": list(definition.friction_models),
            "parameters": {q.path: q.to_dict() for q in definition.parameters},
        }
        typer.echo(
            json.dumps(info, indent=2)
            if as_json
            else f"sweep {definition.name}: {p.n_cases} cases, {p.n_existing} already in {out}, "
            f"{p.n_missing} to compute"
        )
        return
    try:
        summary = generate(
            definition,
            out,
            workers=workers,
            scheduler=scheduler,
            dask_workers=dask_local,
            progress=not quiet and not as_json,
            limit=limit,
            chunk_size=chunk_size,
        )
    except KeyboardInterrupt:
        if Path(out).exists():
            said = f"interrupted: the cases committed to {out} are kept; run the same command again to resume"
        else:  # stopped before the first chunk was committed: the new directory was removed again
            said = f"interrupted before any case was committed; nothing was written to {out}"
        typer.echo(said, err=True)
        raise
    if as_json:
        typer.echo(json.dumps(summary.to_dict(), indent=2))
        return
    typer.echo(
        f"{summary.sweep}: {summary.n_computed} cases computed ({summary.n_failed} failed), "
        f"{summary.n_existing} already present, {summary.n_remaining} still missing; "
        f"{summary.wall_time_s:.1f} s, {summary.cases_per_second:.2f} cases/s on "
        f"{summary.backend} x{summary.n_workers} -> {summary.path}"
    )


@dataset_app.command("info")
def info_cmd(
    path: Path = typer.Argument(..., help="dataset directory"),
    as_json: bool = typer.Option(False, "--json", help="print as JSON"),
) -> None:
    """Summarise a dataset: counts per friction model and status, failures, ranges, metadata."""
    from rbs_data.reader import dataset_info

    info = dataset_info(path)
    if as_json:
        typer.echo(json.dumps(info, indent=2))
        return
    lines = [
        f"dataset {info['path']}: sweep {info['sweep']} ({info['sweep_fingerprint']}), "
        f"schema {info['schema_version']}, solver {info['solver_version']}",
        f"rows {info['rows']} of {info['planned_cases']} planned ({info['ok']} ok, {info['failed']} failed)"
        f"{'' if info['complete'] else ', INCOMPLETE: run rbs generate again to resume'}",
        f"files {info['case_files']} case parts, {info['signal_files']} signal parts, "
        f"{info['bytes_on_disk'] / 1e6:.2f} MB on disk",
    ]
    for model, counts in info["counts"].items():
        lines.append(f"  {model:<12} " + ", ".join(f"{s} {n}" for s, n in counts.items()))
    units = info.get("units", {})
    for col, (lo, hi) in info["input_ranges"].items():
        lines.append(f"  input  {col:<32} {lo:.6g} .. {hi:.6g} {units.get(col, '')}")
    for col, (lo, hi) in info["output_ranges"].items():
        lines.append(f"  output {col:<32} {lo:.4g} .. {hi:.4g} {units.get(col, '')}")
    if "spectra" in info:
        s = info["spectra"]
        lines.append(
            f"  spectra {', '.join(s['channels']) or 'none'}: {s['bins']} bins, {s['f_min_hz']:g}..{s['f_max_hz']:g} Hz"
        )
    for f in info["failures"]:
        lines.append(f"  failed {f['case_id']} [{f['friction_model']}] {f['status']}: {f['error']}")
    typer.echo("\n".join(lines))


@dataset_app.command("plot")
def plot_cmd(
    path: Path = typer.Argument(..., help="dataset directory"),
    out: Path = typer.Option(..., "--out", "-o", help="directory for the PNG figures"),
    x: list[str] | None = typer.Option(None, "--x", help="x-axis input column(s) [default: every varied input]"),
    yscale: str = typer.Option("auto", "--yscale", help="auto, linear or log"),
) -> None:
    """Paper Fig. 4/5 style panels: RMS and PTP of theta_x'' and theta_y'' per friction model."""
    from rbs_data.reader import read_dataset

    from ..dataset_plots import plot_dataset

    data = read_dataset(path, spectra=False)
    for p in plot_dataset(data, out, x=x or None, yscale=yscale):
        typer.echo(str(p))


@dataset_app.command("sweeps")
def sweeps_cmd() -> None:
    """List the sweeps shipped with rbs_data."""
    from rbs_data.sweep import load_sweep, shipped_sweeps

    for name, path in shipped_sweeps().items():
        s = load_sweep(path)
        typer.echo(f"{name:<12} {s.n_cases():>6} cases  {s.description}")
