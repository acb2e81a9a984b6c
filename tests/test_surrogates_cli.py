"""End to end through rbs_data: a tiny physics dataset -> rbs train -> rbs predict -> rbs evaluate."""

import json

import numpy as np
import pytest

import rbs_data
from pipelines.cli import main
from surrogates import load_dataset, load_model
from surrogates.api import fresh_sweep

from .test_surrogates_common import tiny_sweep_dict

MLP_FLAGS = ["--set", "hidden=[16,16]", "--set", "max_epochs=40", "--set", "batch_size=8"]


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    out = tmp_path_factory.mktemp("surr") / "data"
    sweep = rbs_data.SweepDefinition.from_dict(tiny_sweep_dict(), source="test")
    rbs_data.generate(sweep, out, workers=0, progress=False)
    return out


@pytest.fixture(scope="module")
def model_dir(dataset, tmp_path_factory):
    out = tmp_path_factory.mktemp("surr") / "mlp"
    assert main(["train", str(dataset), "--model", "mlp", "--out", str(out), "--seed", "2", "-q", *MLP_FLAGS]) == 0
    return out


def test_dataset_adapter_reads_inputs_ranges_and_models(dataset):
    d = load_dataset(dataset)
    assert d.inputs == ("operating.speed_rpm", "operating.force_z")
    assert d.parameter_ranges == {"operating.speed_rpm": (1500.0, 3500.0), "operating.force_z": (10.0, 60.0)}
    assert d.friction_models == ("none", "skf")
    assert d.spectra["theta_x_ddot"].shape == (12, 101)


def test_train_saves_a_loadable_model(model_dir, dataset):
    m = load_model(model_dir)
    assert m.architecture == "mlp" and m.seed == 2 and m.supports_spectra
    assert m.feature_spec_.inputs == ("operating.speed_rpm", "operating.force_z")
    assert dict(m.feature_spec_.fixed)["operating.force_x"] == 50.0


def test_predict_json_matches_the_python_model(model_dir, capsys):
    rc = main(["predict", str(model_dir), "--speed", "2500", "--fz", "30", "--friction", "skf", "--json"])
    assert rc == 0
    row = json.loads(capsys.readouterr().out)
    m = load_model(model_dir)
    want = m.predict({"operating.speed_rpm": 2500.0, "operating.force_z": 30.0, "friction_model": "skf"})[0]
    got = np.array([row["outputs"][t] for t in m.target_names_])
    np.testing.assert_allclose(got, want, rtol=1e-12)
    assert row["units"]["rms_theta_x_ddot"] == "rad/s^2"


def test_predict_errors_are_one_line(model_dir, capsys):
    assert main(["predict", str(model_dir), "--speed", "2500", "--fz", "30", "--friction", "palmgren"]) == 2
    assert "not in the training data" in capsys.readouterr().err
    assert main(["predict", str(model_dir), "--speed", "2500", "--friction", "skf"]) == 2
    assert "--fz" in capsys.readouterr().err
    assert main(["predict", str(model_dir), "--speed", "2500", "--fz", "30", "--fx", "70", "--friction", "skf"]) == 2
    assert "operating.force_x" in capsys.readouterr().err
    assert main(["predict", str(model_dir), "--speed", "9000", "--fz", "30", "--friction", "skf"]) == 0
    assert "warning: extrapolating: operating.speed_rpm = 9000" in capsys.readouterr().err
    assert main(["predict", str(model_dir), "--speed", "9000", "--fz", "30", "--friction", "skf", "--strict"]) == 2


def test_train_errors_are_one_line(dataset, tmp_path, capsys):
    assert main(["train", str(dataset), "--model", "transformer", "--out", str(tmp_path / "x")]) == 2
    assert "known: ['mlp', 'ensemble', 'gp', 'hgb', 'distilled']" in capsys.readouterr().err
    assert main(["train", str(tmp_path / "none"), "--out", str(tmp_path / "x")]) == 2
    assert "no dataset" in capsys.readouterr().err


def test_fresh_sweep_changes_design_and_seed_only(dataset):
    meta = load_model_meta(dataset)
    fresh = fresh_sweep(meta, 9, seed=11)
    # 9 cases over 2 friction models: 5 points, 8 for Sobol's balance (a power of two)
    assert fresh.design.kind == "sobol" and fresh.design.seed == 11 and fresh.design.n_samples == 8
    assert fresh_sweep(meta, 9, seed=11, design="lhs").design.n_samples == 5
    assert {p.path: (p.low, p.high) for p in fresh.parameters} == {
        "operating.speed_rpm": (1500.0, 3500.0),
        "operating.force_z": (10.0, 60.0),
    }
    with pytest.raises(ValueError, match="training set's own"):
        fresh_sweep(meta, 9, seed=3, design="lhs")


def test_fresh_sweep_of_a_per_friction_model_training_sweep():
    d = tiny_sweep_dict(
        design={"kind": "lhs", "seed": 3, "n_samples": 4, "per_friction_model": True},
        parameters={
            "operating.speed_rpm": {"low": 1500.0, "high": 3500.0},
            "operating.force_z": {"low": 10.0, "high": 60.0},
        },
    )
    train = rbs_data.SweepDefinition.from_dict(d, source="test")
    meta = {"sweep": train.to_dict()}
    fresh = fresh_sweep(meta, 8, seed=4, design="lhs")
    assert fresh.design.to_dict() == {"kind": "lhs", "seed": 4, "n_samples": 4}  # crossed
    assert fresh.friction_models == train.friction_models
    assert {c.case_id for c in rbs_data.iter_cases(fresh)}.isdisjoint(c.case_id for c in rbs_data.iter_cases(train))
    with pytest.raises(ValueError, match="training set's own"):
        fresh_sweep(meta, 8, seed=3, design="lhs")
    for i in range(len(train.friction_models)):  # a model's derived seed would repeat its points
        with pytest.raises(ValueError, match="training set's own"):
            fresh_sweep(meta, 8, seed=rbs_data.friction_model_seed(3, i), design="lhs")
    assert fresh_sweep(meta, 8, seed=rbs_data.friction_model_seed(3, 0), design="sobol").design.kind == "sobol"
    joined = {
        **meta,
        "sources": [
            {"sweep": "a", "design": train.design.to_dict()},
            {"sweep": "b", "design": {"kind": "lhs", "seed": 9, "n_samples": 2}},
        ],
    }
    with pytest.raises(ValueError, match="training set's own"):
        fresh_sweep(joined, 8, seed=rbs_data.friction_model_seed(3, 1), design="lhs")
    with pytest.raises(ValueError, match="training set's own"):
        fresh_sweep(joined, 8, seed=9, design="lhs")
    assert fresh_sweep(joined, 8).design.to_dict() == {"kind": "sobol", "seed": 4, "n_samples": 4}


def load_model_meta(dataset):
    return dict(load_dataset(dataset).metadata)


def test_evaluate_writes_the_report(model_dir, dataset, tmp_path, capsys):
    base = tmp_path / "hgb"
    assert main(["train", str(dataset), "--model", "hgb", "--out", str(base), "--set", "max_iter=20"]) == 0
    capsys.readouterr()
    out = tmp_path / "report"
    rc = main(
        [
            "evaluate",
            str(model_dir),
            "--fresh",
            "6",
            "--seed",
            "7",
            "--out",
            str(out),
            "--workers",
            "0",
            "-q",
            "--baseline",
            str(base),
            "--json",
        ]
    )
    assert rc == 0
    printed = json.loads(capsys.readouterr().out)
    assert {t["target"] for t in printed["targets"]} >= {
        "rms_theta_x_ddot median relative error",
        "theta_x_ddot dominant peak in the right bin",
    }
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["fresh"]["n_cases"] == 8 and metrics["fresh"]["design"]["kind"] == "sobol"
    assert (out / "report.md").is_file() and (out / "scatter.png").is_file()
    # the fresh data lies beside the report and a second run reuses it (resumable generation)
    fresh = load_dataset(out / "fresh_data")
    assert len(fresh) == 8
    assert set(fresh.frame["case_id"]).isdisjoint(load_dataset(dataset).frame["case_id"])
    parts = sorted((out / "fresh_data").rglob("*.parquet"))
    assert (
        main(["evaluate", str(model_dir), "--fresh", "6", "--seed", "7", "--out", str(out), "--workers", "0", "-q"])
        == 0
    )
    assert sorted((out / "fresh_data").rglob("*.parquet")) == parts


def test_training_on_joined_datasets(dataset, tmp_path):
    other = tmp_path / "other"
    sweep = rbs_data.SweepDefinition.from_dict(
        tiny_sweep_dict(
            name="surr-tiny-2",
            friction_models=["palmgren"],
            design={"kind": "lhs", "seed": 9, "n_samples": 3},
            parameters={
                "operating.speed_rpm": {"low": 1000.0, "high": 2000.0},
                "operating.force_z": {"low": 10.0, "high": 60.0},
            },
        ),
        source="test",
    )
    rbs_data.generate(sweep, other, workers=0, progress=False)
    joined = load_dataset([dataset, other])
    assert len(joined) == 12 + 3
    assert joined.parameter_ranges["operating.speed_rpm"] == (1000.0, 3500.0)
    assert joined.friction_models == ("none", "skf", "palmgren")
    out = tmp_path / "m"
    assert main(["train", str(dataset), str(other), "--model", "mlp", "--out", str(out), "-q", *MLP_FLAGS]) == 0
    m = load_model(out)
    assert m.feature_spec_.friction_models == ("none", "skf", "palmgren")
    fresh = fresh_sweep(m.training_metadata_, 12)
    assert {p.path: (p.low, p.high) for p in fresh.parameters}["operating.speed_rpm"] == (1000.0, 3500.0)
    assert fresh.friction_models == ("none", "skf", "palmgren")
    with pytest.raises(ValueError, match="training set's own"):
        fresh_sweep(m.training_metadata_, 12, seed=9, design="lhs")
