"""``rbs modes``: natural frequencies and damping ratios of the linearised system, and the Campbell diagram."""

from __future__ import annotations

import json
import math
from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from ..cli import app
from .options import FLOAT, NUMBER_KV
from .solver_cmds import SET_HELP, _system

console = Console(markup=False)

MAX_SPEEDS = 400  # points of a Campbell diagram at most


def parse_speeds(text: str) -> list[float]:
    """``LO:HI:N`` -> N speeds [r/min] from LO to HI; a ValueError naming --speeds otherwise."""
    import solver

    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise ValueError(
            f"--speeds {text!r}: expected LO:HI:N (speeds in r/min, N an integer), e.g. 0:6000:61"
        ) from None
    md = solver.field_info(solver.OperatingPoint(), "speed_rpm")
    if not (math.isfinite(lo) and math.isfinite(hi) and md["lo"] <= lo < hi <= md["hi"]):
        raise ValueError(f"--speeds {text!r}: need {md['lo']:g} <= LO < HI <= {md['hi']:g} r/min")
    if not 2 <= n <= MAX_SPEEDS:
        raise ValueError(f"--speeds {text!r}: N = {n} must be in [2, {MAX_SPEEDS}]")
    return [lo + (hi - lo) * i / (n - 1) for i in range(n)]


def _check_operating(**values: float) -> None:
    """Refuse a speed or load outside the operating point's ranges, naming the option."""
    import solver

    for flag, value in values.items():
        md = solver.field_info(solver.OperatingPoint(), "speed_rpm" if flag == "speed" else "force_x")
        if not (math.isfinite(value) and md["lo"] <= value <= md["hi"]):
            raise ValueError(f"--{flag} = {value:g} is out of range; allowed [{md['lo']:g}, {md['hi']:g}] {md['unit']}")


@app.command()
def modes(
    speed: float = typer.Option(3000.0, help="shaft speed [r/min]", **FLOAT),
    fx: float = typer.Option(50.0, help="external load F_x [N]", **FLOAT),
    fy: float = typer.Option(50.0, help="external load F_y [N]", **FLOAT),
    fz: float = typer.Option(50.0, help="external axial load F_z [N] (the preload comes on top)", **FLOAT),
    friction: str = typer.Option("none", help="friction model (its tractions enter the linearisation)"),
    sharing: str = typer.Option("load", help="traction sharing between balls: load | uniform"),
    parameter_set: str = typer.Option("liu2021", help="named parameter set"),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP, **NUMBER_KV),
    speeds: str | None = typer.Option(None, help="Campbell diagram over LO:HI:N speeds [r/min], e.g. 0:6000:61"),
    plot: Path = typer.Option(Path("campbell.png"), help="with --speeds: the Campbell diagram's PNG"),
    as_json: bool = typer.Option(False, "--json", help="print as JSON"),
):
    """Natural frequencies [Hz], damping ratios and dominant DOF of the system linearised about its
    quasi-static state; with --speeds the Campbell diagram (PNG and, with --json, its lines and crossings)."""
    import solver
    from solver.modes import campbell
    from solver.modes import modes as modal

    _check_operating(speed=speed, fx=fx, fy=fy, fz=fz)
    grid = parse_speeds(speeds) if speeds is not None else None
    if grid is not None and plot.suffix.lower() != ".png":
        raise ValueError(f"--plot {str(plot)!r}: expected a .png path")
    system = _system(parameter_set, set_)
    spec = solver.FrictionSpec(friction, sharing=sharing)
    op = solver.OperatingPoint(speed_rpm=speed, force_x=fx, force_y=fy, force_z=fz)
    head = {
        "parameter_set": parameter_set,
        "overrides": dict(set_),
        "friction": friction,
        "sharing": sharing,
        "operating_point": {"speed_rpm": speed, "force_x_N": fx, "force_y_N": fy, "force_z_N": fz},
        "solver_version": solver.SOLVER_VERSION,
    }
    if grid is None:
        m = modal(system, op, spec)
        if as_json:
            typer.echo(json.dumps({**head, **m.to_dict()}, indent=2))
            return
        table = Table(title=f"modes at {speed:g} r/min, F = ({fx:g}, {fy:g}, {fz:g}) N, friction {friction}")
        for col in ("#", "f_n [Hz]", "damping ratio", "dominant DOF", "group", "whirl"):
            table.add_column(col, justify="right" if col in ("#", "f_n [Hz]", "damping ratio") else "left")
        for i in range(len(m)):
            table.add_row(
                str(i + 1),
                f"{m.frequencies[i]:.2f}",
                f"{m.damping_ratios[i]:.4f}",
                m.labels[i],
                m.groups[i],
                m.whirl[i],
            )
        console.print(table)
        e = m.excitations
        console.print(f"1x {e['f_shaft']:.2f} Hz, BPFO {e['f_bpfo']:.2f} Hz, BPFI {e['f_bpfi']:.2f} Hz")
        return
    from ..campbell_plot import plot_campbell

    c = campbell(system, grid, op, spec)
    plot.parent.mkdir(parents=True, exist_ok=True)
    plot_campbell(c, plot, title=f"Campbell diagram, {parameter_set}, F = ({fx:g}, {fy:g}, {fz:g}) N")
    if as_json:
        typer.echo(json.dumps({**head, "plot": str(plot), **c.to_dict()}, indent=2))
        return
    console.print(f"wrote {plot}")
    table = Table(title="crossings with the excitation lines")
    for col in ("mode", "excitation", "speed [r/min]", "frequency [Hz]"):
        table.add_column(col)
    for x in c.crossings:
        table.add_row(x["mode"], x["excitation"], f"{x['speed_rpm']:.0f}", f"{x['frequency_hz']:.2f}")
    console.print(table)
