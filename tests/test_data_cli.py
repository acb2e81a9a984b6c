"""The data commands: rbs generate, rbs dataset info / plot / sweeps."""

from __future__ import annotations

import json

import pytest

from pipelines.cli import main
from rbs_data.reader import read_dataset

SWEEP = """
name = "cli"
friction_models = ["none", "analytical"]
[settings]
preset = "fast"
dt = 5e-5
t_end = 0.15
t_settle = 0.05
[parameters."operating.force_x"]
low = 25.0
high = 100.0
n = 3
"""


@pytest.fixture()
def sweep_file(tmp_path):
    p = tmp_path / "cli.toml"
    p.write_text(SWEEP)
    return p


def test_generate_info_plot(sweep_file, tmp_path, capsys):
    out = tmp_path / "ds"
    assert main(["generate", str(sweep_file), "--out", str(out), "--dry-run"]) == 0
    assert "6 cases, 0 already" in capsys.readouterr().out
    assert main(["generate", str(sweep_file), "--out", str(out), "--workers", "0", "--limit", "2", "-q"]) == 0
    assert "2 cases computed" in capsys.readouterr().out
    assert main(["generate", str(sweep_file), "--out", str(out), "--workers", "0", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert (summary["n_existing"], summary["n_computed"], summary["n_remaining"]) == (2, 4, 0)
    assert len(read_dataset(out)) == 6

    assert main(["dataset", "info", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["counts"] == {"analytical": {"ok": 3}, "none": {"ok": 3}}
    assert info["input_ranges"]["operating.force_x"] == [25.0, 100.0]
    assert main(["dataset", "info", str(out)]) == 0
    text = capsys.readouterr().out
    assert "rows 6 of 6 planned" in text and "operating.force_x" in text

    assert main(["dataset", "plot", str(out), "--out", str(tmp_path / "fig")]) == 0
    png = tmp_path / "fig" / "response_vs_operating_force_x.png"
    assert capsys.readouterr().out.strip() == str(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_user_errors_are_one_line(sweep_file, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(SWEEP.replace("n = 3", "n = 0"))
    assert main(["generate", str(bad), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and 'parameters."operating.force_x".n = 0 must be an integer >= 1' in err
    assert "\n" not in err
    assert main(["generate", "paper_sped", "--out", str(tmp_path / "x")]) == 2
    assert "shipped: default" in capsys.readouterr().err
    assert main(["generate", str(sweep_file), "--out", str(tmp_path / "x"), "--workers", "2", "--dask-local", "2"]) == 2
    assert "workers applies to local processes" in capsys.readouterr().err
    assert main(["dataset", "info", str(tmp_path / "nothing")]) == 2
    assert "is not an rbs dataset" in capsys.readouterr().err


def test_sweeps_lists_shipped(capsys):
    assert main(["dataset", "sweeps"]) == 0
    out = capsys.readouterr().out
    assert "paper_speed" in out and "124 cases" in out and "10000 cases" in out
