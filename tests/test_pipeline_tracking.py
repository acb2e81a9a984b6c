"""Tracking helpers without a store: URIs, the UI command line, metadata, digests, metric flattening."""

from __future__ import annotations

import math
import sys

import numpy as np
import pandas as pd
import pytest

from pipelines import tracking
from pipelines.run import ModelOutcome, _best, flat_metrics, headline_metrics


def test_default_tracking_uri(monkeypatch, tmp_path):
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    assert tracking.default_tracking_uri(tmp_path) == f"sqlite:///{tmp_path.resolve()}/mlflow.db"
    monkeypatch.setenv("MLFLOW_TRACKING_URI", "http://mlflow.example:5000")
    assert tracking.default_tracking_uri(tmp_path) == "http://mlflow.example:5000"


def test_ui_command_binds_localhost():
    from pipelines.commands.run_cmds import ui_command

    cmd = ui_command("sqlite:////x/mlflow.db", 5001)
    assert cmd[:4] == [sys.executable, "-m", "mlflow", "ui"]
    assert cmd[cmd.index("--host") + 1] == "127.0.0.1" and cmd[cmd.index("--port") + 1] == "5001"
    assert cmd[cmd.index("--backend-store-uri") + 1] == "sqlite:////x/mlflow.db"
    with pytest.raises(ValueError, match="--port = 0"):
        ui_command("sqlite:////x/mlflow.db", 0)


def test_ui_refuses_a_missing_store(tmp_path, monkeypatch, capsys):
    from pipelines.cli import main

    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    assert main(["ui"]) == 2
    assert "no tracking store at" in capsys.readouterr().err
    assert main(["ui", "--tracking-uri", "http://mlflow.example:5000"]) == 0
    assert "its UI is at http://mlflow.example:5000" in capsys.readouterr().out


def test_reproducibility_info(tmp_path):
    info = tracking.reproducibility_info()
    import solver

    assert info["solver_version"] == solver.SOLVER_VERSION
    assert info["lib.numpy"] == np.__version__ and info["lib.pandas"] == pd.__version__
    assert info["git_commit"] == "none" or len(info["git_commit"]) == 40
    assert tracking.git_commit(tmp_path) == (None, None)  # not a checkout
    assert tracking.library_versions(["no-such-package-rbs"]) == {"no-such-package-rbs": "not installed"}


def test_frame_digest_sees_values_and_order():
    f = pd.DataFrame({"case_id": ["a", "b"], "x": [1.0, 2.0]})
    d = tracking.frame_digest(f, ["case_id", "x"])
    assert d == tracking.frame_digest(f.copy(), ["case_id", "x"]) and len(d) == 16
    assert d != tracking.frame_digest(f.assign(x=[1.0, 2.0 + 1e-12]), ["case_id", "x"])
    assert d != tracking.frame_digest(f.iloc[::-1], ["case_id", "x"])


def test_flat_metrics_and_headline():
    summary = {
        "scalars": {
            t: {
                "all": {
                    "median_rel_error": v,
                    "p95_rel_error": 2 * v,
                    "max_rel_error": 3 * v,
                    "r2_log10": 1 - v,
                    "n": 8,
                },
                "by_friction_model": {"skf": {"n": 4}},
            }
            for t, v in (("rms_a", 0.1), ("rms_b", 0.3))
        },
        "spectra": {},
        "targets": [{"pass": True}, {"pass": False}],
    }
    flat = flat_metrics({"scalars": summary["scalars"], "x": {"flag": True, "nan": float("nan"), "s": "text"}})
    assert flat["scalars.rms_a.all.p95_rel_error"] == pytest.approx(0.2)
    assert flat["scalars.rms_b.by_friction_model.skf.n"] == 4 and flat["x.flag"] == 1.0
    assert "x.nan" not in flat and "x.s" not in flat
    from surrogates.evaluation import EvaluationSummary, FreshInfo, ModelInfo, TargetCheck

    typed = EvaluationSummary(
        ModelInfo("m", "x", 8),
        FreshInfo(8, {"skf": 8}, {}),
        0.9,
        -60.0,
        0.0,
        summary["scalars"],
        summary["spectra"],
        {},
        (TargetCheck("a", 0.1, "<=", 0.2, True), TargetCheck("b", 0.3, "<=", 0.2, False)),
    )
    head = headline_metrics(typed, ["rms_a", "rms_b"])
    assert head["eval.median_rel_error"] == pytest.approx(0.2) and head["eval.p95_rel_error"] == pytest.approx(0.4)
    assert head["eval.r2_log10"] == pytest.approx(0.8) and "eval.coverage" not in head
    assert head["eval.targets_passed"] == 1 and head["eval.targets_total"] == 2


def test_best_model_choice():
    def o(name, v):
        return ModelOutcome(name, "x", "", "", False, 0.0, selection_value=v)

    outs = {"a": o("a", 0.3), "b": o("b", 0.1), "c": o("c", math.nan), "d": o("d", 0.1)}
    assert _best(outs, higher_is_better=False) == "b"  # ties: config order; NaN never wins
    assert _best(outs, higher_is_better=True) == "a"
    with pytest.raises(ValueError, match="no model produced a finite"):
        _best({"c": o("c", math.nan)}, False)


def closed_port() -> int:
    """A localhost TCP port nobody listens on (bound, then released)."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_tracking_server_fails_fast_naming_what_was_awaited(capsys):
    """Issue 13.6: a closed port is reported in one line with the stated timeout (no MLflow retries)."""
    from pipelines.cli import main

    uri = f"http://127.0.0.1:{closed_port()}"
    with pytest.raises(ConnectionError, match=r"MLflow tracking server .* did not answer within 0.5 s"):
        tracking.check_server(uri, timeout=0.5)
    assert (
        main(
            [
                "predict",
                "--model",
                "models:/m@champion",
                "--tracking-uri",
                uri,
                "--tracking-timeout",
                "0.5",
                "--speed",
                "1000",
            ]
        )
        == 2
    )
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: MLflow tracking server {uri} did not answer within 0.5 s") and "\n" not in err


def test_tracking_timeout_from_env(monkeypatch):
    monkeypatch.setenv(tracking.TRACKING_TIMEOUT_ENV, "2.5")
    assert tracking.tracking_timeout() == 2.5
    monkeypatch.setenv(tracking.TRACKING_TIMEOUT_ENV, "soon")
    with pytest.raises(ValueError, match=r"\$RBS_TRACKING_TIMEOUT = 'soon' is not a number of seconds"):
        tracking.tracking_timeout()
    with pytest.raises(ValueError, match="must be a positive number"):
        tracking.tracking_timeout(0.0)
    monkeypatch.delenv(tracking.TRACKING_TIMEOUT_ENV)
    assert tracking.tracking_timeout() == tracking.TRACKING_TIMEOUT_S


def test_logged_model_needs_no_pickle_and_predict_leaves_no_temporary(tmp_path, monkeypatch, capsys):
    """Issue 13.7/13.5: the pyfunc model is logged from code (no pickle among its artifacts),
    mlflow.pyfunc.load_model predicts like the saved surrogate, and `rbs predict --model runs:/...`
    removes its download."""
    import tempfile

    import mlflow

    from pipelines.cli import main
    from surrogates import load_model, make_model, save_model
    from surrogates.synthetic import synthetic_dataset

    monkeypatch.chdir(tmp_path)
    model = make_model("hgb", max_iter=10).fit(synthetic_dataset(40, seed=1))
    save_model(model, tmp_path / "saved")
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    tracking.configure(uri, experiment="no-pickle", workdir=tmp_path)
    query = pd.DataFrame(
        {"operating.speed_rpm": [2000.0, 3000.0], "operating.force_z": [10.0, 40.0], "friction_model": ["none", "skf"]}
    )
    with mlflow.start_run() as run:
        info = tracking.log_surrogate(model, tmp_path / "saved", query)
    files = [p for p in (tmp_path / "mlruns").rglob("*") if p.is_file()]
    assert any(p.name == "pyfunc_model.py" for p in files)
    assert not [p for p in files if p.suffix in (".pkl", ".pickle") or "cloudpickle" in p.name]
    got = mlflow.pyfunc.load_model(info.model_uri).predict(query)
    np.testing.assert_allclose(got.to_numpy(), load_model(tmp_path / "saved").predict(query), rtol=1e-12)

    scratch = tmp_path / "scratch"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    capsys.readouterr()
    assert (
        main(
            [
                "predict",
                "--model",
                f"runs:/{run.info.run_id}/model",
                "--tracking-uri",
                uri,
                "--speed",
                "2000",
                "--fz",
                "10",
                "--friction",
                "none",
                "--json",
            ]
        )
        == 0
    )
    assert list(scratch.iterdir()) == []


def test_ui_replaces_itself_with_the_server(tmp_path, monkeypatch):
    """Issue 13.5: `rbs ui` execs MLflow (no rbs parent left to outlive or orphan the server)."""
    from pipelines.cli import main

    (tmp_path / "mlflow.db").write_bytes(b"")
    calls = []

    def fake_execv(path, argv):
        calls.append((path, argv))
        raise SystemExit(0)

    monkeypatch.setattr("os.execv", fake_execv)
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    with pytest.raises(SystemExit):
        main(["ui", "--port", "5123"])
    ((path, argv),) = calls
    assert path == sys.executable and argv[1:4] == ["-m", "mlflow", "ui"] and argv[-1] == "5123"
