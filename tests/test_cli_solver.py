"""The solver's CLI: JSON outputs, plots, one-line errors with a non-zero exit."""

import json

import pytest

from pipelines.cli import main


def run(capsys, *args):
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_simulate_json_has_every_output(capsys):
    from solver import scalar_names

    code, out, _ = run(
        capsys,
        "simulate",
        "--friction",
        "palmgren,skf",
        "--dt",
        "5e-5",
        "--t-end",
        "0.12",
        "--t-settle",
        "0.02",
        "--json",
    )
    assert code == 0
    data = json.loads(out)
    assert set(data["results"]) == {"palmgren", "skf"}
    assert set(data["results"]["skf"]["scalars"]) == set(scalar_names())
    assert data["units"]["rms_theta_x_ddot"] == "rad/s^2"


def test_simulate_writes_plots(capsys, tmp_path):
    code, out, _ = run(
        capsys,
        "simulate",
        "--friction",
        "all",
        "--dt",
        "5e-5",
        "--t-end",
        "0.12",
        "--t-settle",
        "0.02",
        "--plot",
        str(tmp_path),
    )
    assert code == 0
    for name in ("time_signals.png", "spectra.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_friction_json_matches_library(capsys, system):
    from solver import available_models, bearing_friction_torque

    code, out, _ = run(capsys, "friction", "--speed", "2000", "--radial", "80", "--axial", "10", "--json")
    assert code == 0
    data = json.loads(out)["models"]
    assert list(data) == list(available_models())
    assert data["skf"]["total_N_m"] == pytest.approx(bearing_friction_torque("skf", system, 2000, 80, 10).total)


def test_bearing_json(capsys):
    code, out, _ = run(capsys, "bearing", "--radial", "100", "--json")
    assert code == 0
    assert json.loads(out)["max_ball_load_N"] > 4.37 * 100 / 8


@pytest.mark.parametrize(
    "args, fragment",
    [
        (("simulate", "--speed", "-5"), "operating.speed_rpm = -5.0 is out of range"),
        (("simulate", "--friction", "coulomb"), "unknown friction model 'coulomb'; known: none, palmgren"),
        (("simulate", "--set", "bearing.bogus=3"), "unknown parameter 'bearing.bogus'"),
        (("simulate", "--set", "bearing.width"), "Invalid value for '--set': 'bearing.width' must look like KEY=VALUE"),
        (
            ("simulate", "--set", "bearing.width=wide"),
            "Invalid value for '--set': 'bearing.width=wide': 'wide' is not a",
        ),
        (("friction", "--speed", "inf"), "Invalid value for '--speed': 'inf' is not a finite number"),
        (("friction", "--speed", "fast"), "Invalid value for '--speed'"),
        (("friction", "--radial", "1e9"), "--radial = 1e+09 N is out of range; allowed [-1e+06, 1e+06] N"),
        (("bearing", "--radial", "1e9"), "radial_load = 1e+09 N is out of range; allowed [-1e+06, 1e+06] N"),
        (("bearing", "--axial", "-1e7"), "axial_load = -1e+07 N is out of range"),
        (("bearing", "--radial", "1e6"), "beyond the limit 0.001 m (settings.max_displacement"),
        (("simulate", "--dt", "1e-8", "--t-end", "1000"), "steps, more than the limit 2e+07"),
        (("simulate", "--preset", "turbo"), "unknown settings preset 'turbo'"),
        (("bearing",), "no unique equilibrium"),
        (("simulate", "--dt", "1e-3", "--t-end", "0.5", "--t-settle", "0.1", "--friction", "none"), "Nyquist"),
    ],
)
def test_bad_input_is_one_line_and_nonzero(capsys, args, fragment):
    code, out, err = run(capsys, *args)
    assert code == 2
    assert fragment in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_help_keeps_bracketed_units_and_defaults(capsys):
    """rich markup is off: '[r/min]' and '[default: ...]' reach the help text (issue 13.2)."""
    code, out, _ = run(capsys, "friction", "--help")
    assert code == 0
    assert "shaft speed [r/min]" in out and "[default: 3000.0]" in out


def test_bearing_text_output_keeps_units(capsys):
    code, out, _ = run(capsys, "bearing", "--radial", "100")
    assert code == 0
    assert "displacement [um]:" in out and "angle [deg]" in out


def test_rbs_alone_prints_help_and_exits_0(capsys):
    code, out, err = run(capsys)
    assert code == 0 and "Usage: rbs" in out and err == ""
