"""``rbs simulate``, ``rbs friction`` and ``rbs bearing``: the solver from the command line."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from ..cli import app
from .options import FLOAT, NUMBER_KV, assignments

# markup off: "[um]", "[deg]" and the like are units, not rich styles
console = Console(markup=False)

SET_HELP = "override a parameter of the set, PATH=VALUE (e.g. bearing.diametral_clearance=1e-5); repeatable"


def _system(parameter_set: str, overrides: list):
    """The named parameter set with the ``--set PATH=VALUE`` overrides applied (and validated)."""
    import solver

    system = solver.parameter_set(parameter_set)
    updates = assignments(overrides, "--set")
    return solver.replace_path(system, updates) if updates else system


def _check_loads(**loads: float) -> None:
    """Refuse a load outside the operating point's range of external forces (the solver's bounds)."""
    import solver

    md = solver.field_info(solver.OperatingPoint(), "force_x")
    for flag, value in loads.items():
        if not md["lo"] <= value <= md["hi"]:
            raise ValueError(
                f"--{flag} = {value:g} N is out of range; allowed [{md['lo']:g}, {md['hi']:g}] N "
                "(the bounds of operating.force_*)"
            )


def _models(friction: str) -> list[str]:
    import solver

    if friction == "all":
        return list(solver.available_models())
    names = [m.strip() for m in friction.split(",")]
    for m in names:
        solver.get_model(m)
    return names


@app.command()
def simulate(
    speed: float = typer.Option(3000.0, help="shaft speed [r/min]", **FLOAT),
    fx: float = typer.Option(50.0, help="external load F_x [N]", **FLOAT),
    fy: float = typer.Option(50.0, help="external load F_y [N]", **FLOAT),
    fz: float = typer.Option(50.0, help="external axial load F_z [N] (the preload comes on top)", **FLOAT),
    friction: str = typer.Option("none", help="friction model, a comma list, or 'all'"),
    sharing: str = typer.Option("load", help="traction sharing between balls: load | uniform"),
    preset: str = typer.Option("paper", help="settings preset: paper (dt 1e-5 s, 2 s) | fast"),
    dt: float | None = typer.Option(None, help="time step [s] (overrides the preset)", **FLOAT),
    t_end: float | None = typer.Option(None, help="simulated time [s]", **FLOAT),
    t_settle: float | None = typer.Option(None, help="discarded initial time [s]", **FLOAT),
    initial: str | None = typer.Option(None, help="equilibrium | paper"),
    parameter_set: str = typer.Option("liu2021", help="named parameter set"),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP, **NUMBER_KV),
    as_json: bool = typer.Option(False, "--json", help="print every output as JSON"),
    spectra: bool = typer.Option(False, help="with --json, include the spectra"),
    plot: Path | None = typer.Option(None, help="write time-signal and spectrum PNGs into this folder"),
):
    """Simulate one operating point and print RMS, PTP, peaks and friction statistics."""
    import solver

    system = _system(parameter_set, set_)
    op = solver.OperatingPoint(speed_rpm=speed, force_x=fx, force_y=fy, force_z=fz)
    overrides = {k: v for k, v in dict(dt=dt, t_end=t_end, t_settle=t_settle, initial=initial).items() if v is not None}
    settings = solver.settings_preset(preset, **overrides)
    if plot is not None:
        settings = replace(settings, store_signals=True)
    results = {}
    for model in _models(friction):
        spec = solver.FrictionSpec(model, sharing=sharing)
        results[model] = solver.simulate(system, op, spec, settings)
    if plot is not None:
        from ..solver_plots import plot_spectra, plot_time_signals

        plot.mkdir(parents=True, exist_ok=True)
        files = [plot_time_signals(results, plot / "time_signals.png"), plot_spectra(results, plot / "spectra.png")]
        if not as_json:
            for f in files:
                console.print(f"wrote {f}")
    if as_json:
        out = {
            "operating_point": {"speed_rpm": speed, "force_x_N": fx, "force_y_N": fy, "force_z_N": fz},
            "settings": {k: v for k, v in solver.flatten(settings).items()},
            "units": {k: solver.scalar_unit(k) for k in solver.scalar_names()},
            "solver_version": solver.SOLVER_VERSION,
            "results": {m: r.to_dict(spectra=spectra) for m, r in results.items()},
        }
        typer.echo(json.dumps(out, indent=2))
        return
    table = Table(title=f"{speed:g} r/min, F = ({fx:g}, {fy:g}, {fz:g}) N, preset {preset}")
    table.add_column("output")
    table.add_column("unit")
    for m in results:
        table.add_column(m, justify="right")
    rows = [
        "rms_theta_x_ddot",
        "rms_theta_y_ddot",
        "ptp_theta_x_ddot",
        "ptp_theta_y_ddot",
        "peak_freq_theta_x_ddot",
        "peak_amp_theta_x_ddot",
        "rms_rotor_x_ddot",
        "rms_rotor_y_ddot",
        "f_bpfo",
        "friction_torque_mean_left",
        "friction_torque_mean_right",
        "drive_torque_mean",
        "friction_power_mean",
        "max_ball_load_left",
        "unloaded_fraction_left",
    ]
    for name in rows:
        table.add_row(name, solver.scalar_unit(name), *[f"{r.scalars[name]:.5g}" for r in results.values()])
    table.add_row("wall time", "s", *[f"{r.wall_time:.3f}" for r in results.values()])
    console.print(table)


@app.command("friction")
def friction_cmd(
    speed: float = typer.Option(3000.0, help="shaft speed [r/min]", **FLOAT),
    radial: float = typer.Option(50.0, help="radial bearing load F_r [N]", **FLOAT),
    axial: float = typer.Option(35.0, help="axial bearing load F_a [N]", **FLOAT),
    model: str = typer.Option("all", help="friction model, a comma list, or 'all'"),
    parameter_set: str = typer.Option("liu2021", help="named parameter set"),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP, **NUMBER_KV),
    as_json: bool = typer.Option(False, "--json", help="print as JSON"),
):
    """Friction torque of one bearing for each model at given loads, speed and lubricant."""
    import solver

    system = _system(parameter_set, set_)
    solver.OperatingPoint(speed_rpm=speed)  # the speed's range is the operating point's
    _check_loads(radial=radial, axial=axial)
    out = {}
    for m in _models(model):
        t = solver.bearing_friction_torque(m, system, speed, radial, axial)
        out[m] = {"total_N_m": t.total, "components_N_m": t.components}
    if as_json:
        typer.echo(
            json.dumps({"speed_rpm": speed, "radial_load_N": radial, "axial_load_N": axial, "models": out}, indent=2)
        )
        return
    table = Table(title=f"friction torque per bearing: {speed:g} r/min, F_r {radial:g} N, F_a {axial:g} N")
    table.add_column("model")
    table.add_column("total [N m]", justify="right")
    table.add_column("components [N m]")
    for m, v in out.items():
        comps = ", ".join(f"{k} {c:.4g}" for k, c in v["components_N_m"].items())
        table.add_row(m, f"{v['total_N_m']:.5g}", comps)
    console.print(table)


@app.command()
def bearing(
    radial: float = typer.Option(0.0, help="radial load on the inner ring along +x [N]", **FLOAT),
    axial: float = typer.Option(0.0, help="axial load along +z [N]", **FLOAT),
    moment: float = typer.Option(0.0, help="tilting moment about +y [N m]", **FLOAT),
    parameter_set: str = typer.Option("liu2021", help="named parameter set"),
    set_: list[str] = typer.Option([], "--set", help=SET_HELP, **NUMBER_KV),
    as_json: bool = typer.Option(False, "--json", help="print as JSON"),
):
    """Quasi-static equilibrium of one bearing: ring displacement, tilt, ball loads, contact angles."""
    import solver

    system = _system(parameter_set, set_)
    eq = solver.solve_bearing(system, radial_load=radial, axial_load=axial, moment=moment)
    d = eq.to_dict()
    if as_json:
        typer.echo(json.dumps(d, indent=2))
        return
    console.print("displacement [um]: " + ", ".join(f"{1e6 * v:.4f}" for v in d["displacement_m"]))
    console.print("tilt [mrad]: " + ", ".join(f"{1e3 * v:.5f}" for v in d["tilt_rad"]))
    table = Table(title=f"ball loads (max {d['max_ball_load_N']:.4g} N, {d['loaded_balls']} loaded)")
    for col in ("ball", "angle [deg]", "load [N]", "contact angle [deg]"):
        table.add_column(col, justify="right")
    for j, (a, q, c) in enumerate(zip(d["ball_angles_deg"], d["ball_loads_N"], d["contact_angles_deg"])):
        table.add_row(str(j + 1), f"{a:.1f}", f"{q:.4g}", f"{c:.3f}")
    console.print(table)
