"""Generation: failures recorded, resume after kill -9, limit, signals, identical rows on every backend."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

import solver
from rbs_data.cases import iter_cases
from rbs_data.errors import DatasetMismatchError
from rbs_data.generate import generate, plan
from rbs_data.reader import read_dataset, read_signals
from rbs_data.storage import DatasetWriter, manifest_sweep, part_files
from tests.test_data_common import TINY_SETTINGS, tiny_sweep

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def rows(path):
    """Frame without wall times, and spectra, sorted by case id."""
    data = read_dataset(path, status="all")
    return data.frame.drop(columns=["wall_time_s"]), data.spectra


def test_failed_cases_are_rows_and_do_not_stop_the_sweep(tmp_path, monkeypatch):
    real = solver.simulate_batch

    def flaky(cases, settings):
        out = real(cases, settings)
        for i, (_system, operating, friction) in enumerate(cases):
            if operating.speed_rpm == 2000.0:
                out[i] = solver.EquilibriumError("quasi-static solver did not converge (test)")
            if operating.speed_rpm == 3000.0 and friction == "skf":
                out[i] = ZeroDivisionError("boom")
        return out

    monkeypatch.setattr(solver, "simulate_batch", flaky)
    s = generate(tiny_sweep(), tmp_path / "ds", workers=0, progress=False, chunk_size=3)
    assert (s.n_computed, s.n_failed) == (6, 3)
    f = read_dataset(tmp_path / "ds", status="all").frame.set_index(["operating.speed_rpm", "friction_model"])
    assert f.loc[(2000.0, "none"), "status"] == "equilibrium_failed"
    assert "did not converge" in f.loc[(2000.0, "skf"), "error"]
    assert f.loc[(3000.0, "skf"), "status"] == "error" and f.loc[(3000.0, "skf"), "error"] == "ZeroDivisionError: boom"
    assert f.loc[(1000.0, "skf"), "status"] == "ok" and pd.isna(f.loc[(1000.0, "skf"), "error"])
    assert pd.isna(f.loc[(2000.0, "none"), "rms_theta_x_ddot"]) and f.loc[(1000.0, "none"), "rms_theta_x_ddot"] > 0
    data = read_dataset(tmp_path / "ds", status="all")
    failed = (data.frame["status"] != "ok").to_numpy()
    assert np.isnan(data.spectra["theta_x_ddot"][failed]).all()
    assert np.isfinite(data.spectra["theta_x_ddot"][~failed]).all()
    assert len(read_dataset(tmp_path / "ds")) == 3  # default: ok rows only
    # failed cases count as done: a rerun computes nothing
    assert generate(tiny_sweep(), tmp_path / "ds", workers=0, progress=False).n_computed == 0


def test_real_divergence_and_invalid_combinations_are_recorded(tmp_path):
    diverging = tiny_sweep(
        settings={**TINY_SETTINGS, "max_displacement": 1e-9}, parameters={"operating.speed_rpm": {"values": [1000.0]}}
    )
    generate(diverging, tmp_path / "a", workers=0, progress=False)
    f = read_dataset(tmp_path / "a", status="all").frame
    assert (f["status"] == "diverged").all() and f["error"].str.contains("simulation diverged").all()
    # each value is valid alone, but bore 46 mm does not fit a 60 mm pitch circle with 15 mm balls
    combo = tiny_sweep(
        friction_models=["none"],
        parameters={"bearing.pitch_diameter": {"values": [0.065, 0.06]}, "bearing.bore": {"values": [0.04, 0.046]}},
    )
    s = generate(combo, tmp_path / "b", workers=0, progress=False)
    f = read_dataset(tmp_path / "b", status="all").frame
    bad = f[f["status"] != "ok"]
    assert s.n_failed == 1 and len(bad) == 1 and bad["status"].item() == "invalid_parameters"
    assert bad["bearing.bore"].item() == 0.046 and "bearing.bore" in bad["error"].item()


KILLABLE = """
import sys, time
import rbs_data.worker as w
from rbs_data.generate import generate
from tests.test_data_common import tiny_sweep
orig = w.build_case
def slow(task, case):
    time.sleep(0.05)
    return orig(task, case)
w.build_case = slow
generate(tiny_sweep(parameters={"operating.speed_rpm": {"low": 1000.0, "high": 4000.0, "n": 12}}),
         sys.argv[1], workers=0, chunk_size=2, progress=False)
"""


def test_resume_after_kill_9_gives_the_full_set_once(tmp_path):
    sweep = tiny_sweep(parameters={"operating.speed_rpm": {"low": 1000.0, "high": 4000.0, "n": 12}})
    path = tmp_path / "ds"
    proc = subprocess.Popen([sys.executable, "-c", KILLABLE, str(path)], cwd=ROOT)
    deadline = time.monotonic() + 60
    while len(part_files(path)) < 2 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.005)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    partial = read_dataset(path).frame
    assert 0 < len(partial) < 24, "the run was not interrupted midway"
    summary = generate(sweep, path, workers=0, progress=False)
    assert summary.n_existing == len(partial) and summary.n_computed == 24 - len(partial)
    full = read_dataset(path).frame
    assert sorted(full["case_id"]) == sorted(c.case_id for c in iter_cases(sweep))
    assert full["case_id"].is_unique and (full["status"] == "ok").all()
    assert not list(path.rglob(".*.tmp"))
    # rows computed before the kill equal the same rows of an uninterrupted run
    ref = tmp_path / "ref"
    generate(sweep, ref, workers=0, progress=False)
    a, sa = rows(path)
    b, sb = rows(ref)
    pd.testing.assert_frame_equal(a, b)
    np.testing.assert_array_equal(sa["theta_x_ddot"], sb["theta_x_ddot"])


def test_limit_and_plan(tmp_path):
    sweep = tiny_sweep()
    path = tmp_path / "ds"
    assert plan(sweep, path).n_missing == 6
    s = generate(sweep, path, workers=0, progress=False, limit=4)
    assert (s.n_computed, s.n_remaining) == (4, 2)
    assert plan(sweep, path).n_existing == 4
    s = generate(sweep, path, workers=0, progress=False)
    assert (s.n_existing, s.n_computed, s.n_remaining) == (4, 2, 0)
    assert len(read_dataset(path)) == 6


def test_per_friction_model_sweep_resumes_and_rebuilds_from_its_metadata(tmp_path):
    from rbs_data.designs import design_points
    from rbs_data.sweep import SweepDefinition

    sweep = tiny_sweep(
        design={"kind": "lhs", "seed": 5, "n_samples": 3, "per_friction_model": True},
        parameters={
            "operating.speed_rpm": {"low": 1000.0, "high": 4000.0},
            "operating.force_x": {"low": 25.0, "high": 100.0},
        },
    )
    path = tmp_path / "ds"
    assert plan(sweep, path).n_missing == 6
    s = generate(sweep, path, workers=0, progress=False, limit=4, chunk_size=2)
    assert (s.n_computed, s.n_remaining) == (4, 2)
    s = generate(sweep, path, workers=0, progress=False)
    assert (s.n_existing, s.n_computed, s.n_remaining) == (4, 2, 0)
    assert generate(sweep, path, workers=0, progress=False).n_computed == 0
    data = read_dataset(path)
    f = data.frame
    assert f["case_id"].is_unique and sorted(f["case_id"]) == sorted(c.case_id for c in iter_cases(sweep))
    pts = design_points(sweep)
    for model in sweep.friction_models:  # each model ran on its own points
        mine = pts[pts["friction_model"] == model]
        assert sorted(f.loc[f["friction_model"] == model, "operating.speed_rpm"]) == sorted(mine["operating.speed_rpm"])
    assert set(f.loc[f["friction_model"] == "none", "operating.speed_rpm"]).isdisjoint(
        f.loc[f["friction_model"] == "skf", "operating.speed_rpm"]
    )
    again = SweepDefinition.from_dict(data.metadata.to_dict()["sweep"])  # parameters not in alphabetical order
    assert again == sweep and again.design.per_friction_model
    assert manifest_sweep(path) == sweep


def test_signals_table_keyed_by_case_id(tmp_path):
    sweep = tiny_sweep(
        store_signals=True, friction_models=["none"], parameters={"operating.speed_rpm": {"values": [1000.0, 3000.0]}}
    )
    generate(sweep, tmp_path / "ds", workers=0, progress=False)
    data = read_dataset(tmp_path / "ds")
    sig = read_signals(tmp_path / "ds")
    assert set(sig) == set(data.frame["case_id"])
    cid = data.frame["case_id"].iloc[0]
    s = sig[cid]
    assert len(s["time"]) == 2000 and s["time"][0] == pytest.approx(0.05)
    x = s["theta_x_ddot"]
    from solver.signals import hann_rms  # the RMS outputs are Hann-weighted (SOLVER_VERSION 1.2.0)

    assert hann_rms(x) == pytest.approx(data.frame["rms_theta_x_ddot"].iloc[0], rel=1e-12)
    assert set(read_signals(tmp_path / "ds", [cid])) == {cid}


def test_a_second_writer_is_refused(tmp_path):
    sweep = tiny_sweep()
    with DatasetWriter(tmp_path / "ds", sweep):
        with pytest.raises(DatasetMismatchError, match="another process is writing"):
            generate(sweep, tmp_path / "ds", workers=0, progress=False)


def test_local_processes_and_dask_give_identical_rows(tmp_path):
    sweep = tiny_sweep(friction_models=["palmgren", "analytical"])
    generate(sweep, tmp_path / "inline", workers=0, progress=False)
    generate(sweep, tmp_path / "local", workers=2, progress=False, chunk_size=2)
    generate(sweep, tmp_path / "dask", dask_workers=2, progress=False, chunk_size=1)
    a, sa = rows(tmp_path / "inline")
    for other in ("local", "dask"):
        b, sb = rows(tmp_path / other)
        pd.testing.assert_frame_equal(a, b)
        for ch in sa:
            np.testing.assert_array_equal(sa[ch], sb[ch])
    assert len(a) == 6 and (a["status"] == "ok").all()


def test_bad_backend_arguments_fail_before_any_work(tmp_path):
    with pytest.raises(ValueError, match="either a Dask scheduler address or a number of local Dask workers"):
        generate(tiny_sweep(), tmp_path / "ds", scheduler="tcp://127.0.0.1:1", dask_workers=2)
    with pytest.raises(ValueError, match="workers = -1 must be >= 0"):
        generate(tiny_sweep(), tmp_path / "ds", workers=-1)
    assert not (tmp_path / "ds").exists()


def test_tasks_are_pulled_lazily():
    from rbs_data.backends import InlineBackend

    pulled = []

    def tasks():
        for i in range(100):
            pulled.append(i)
            yield i

    results = InlineBackend().map_unordered(lambda t: t * 2, tasks(), max_in_flight=4)
    first = next(results)
    assert len(pulled) <= 5  # at most max_in_flight (+ the replacement) pulled, not the sweep
    assert sorted([first] + list(results)) == [2 * i for i in range(100)]


def test_progress_bar_reports_cases_and_failures(tmp_path, capsys):
    generate(tiny_sweep(), tmp_path / "ds", workers=0, progress=True)
    err = capsys.readouterr().err
    assert "6/6" in err and "0 failed" in err and "/s" in err
