"""A tiny end-to-end pipeline run against a temporary SQLite store, checked through MlflowClient:
runs, params, metrics, dataset inputs, artifacts, the registered model and its alias, predictions;
re-running is idempotent and retraining reproduces the figures; a bad config fails before any work."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

SWEEP = """
name = "tinyrun"
friction_models = ["none", "skf"]
[settings]
preset = "fast"
dt = 5e-5
t_end = 0.15
t_settle = 0.05
[design]
kind = "lhs"
seed = 3
n_samples = 10
[parameters."operating.speed_rpm"]
low = 1500.0
high = 3500.0
[parameters."operating.force_z"]
low = 0.0
high = 60.0
"""

CONFIG = """
name = "tinyrun"
experiment = "rbs-test"
seed = 5
[data]
sweep = "sweep.toml"
[evaluation]
n_cases = 8
seed = 4
[[models]]
name = "ens"
architecture = "ensemble"
[models.params]
n_members = 2
[models.params.estimator]
architecture = "mlp"
hidden = [8]
max_epochs = 15
progress = false
[[models]]
name = "gp"
architecture = "gp"
[selection]
registered_model = "tiny-surrogate"
[design_loop]
model = "ens"
limit = 1e-3
load = "operating.force_z"
speed_points = 4
load_points = 3
n_check = 1
[execution]
workers = 0
progress = false
"""


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two runs of the same config in one store, and a third with retrain=True."""
    from pipelines.run import run_pipeline

    root = tmp_path_factory.mktemp("pipeline")
    (root / "sweep.toml").write_text(SWEEP)
    (root / "tiny.toml").write_text(CONFIG)
    uri = f"sqlite:///{root / 'mlflow.db'}"
    first = run_pipeline(root / "tiny.toml", tracking_uri=uri, workdir=root)
    second = run_pipeline(root / "tiny.toml", tracking_uri=uri, workdir=root)
    third = run_pipeline(root / "tiny.toml", tracking_uri=uri, workdir=root, retrain=True)
    return root, uri, first, second, third


@pytest.fixture(scope="module")
def client(runs):
    import mlflow

    _, uri, *_ = runs
    mlflow.set_tracking_uri(uri)
    mlflow.set_registry_uri(uri)
    return mlflow.MlflowClient(uri)


def children(client, run_id):
    found = client.search_runs([client.get_run(run_id).info.experiment_id], f"tags.mlflow.parentRunId = '{run_id}'")
    return {r.info.run_name: r for r in found}


def test_parent_run_records_config_seeds_and_versions(runs, client):
    from pipelines.config import load_config

    root, _, first, *_ = runs
    run = client.get_run(first.run_id)
    assert run.info.status == "FINISHED"
    cfg = load_config(root / "tiny.toml")
    params = run.data.params
    for key, value in cfg.flat_params().items():
        if key != "output_dir":
            assert params[key] == value, key
    assert params["seeds.data"] == "3" and params["seeds.eval"] == "4"
    assert params["seeds.models.ens"] == "5" and params["seeds.models.gp"] == "5"
    tags = run.data.tags
    assert tags["rbs.stage"] == "pipeline" and tags["rbs.config_fingerprint"] == cfg.fingerprint
    assert tags["rbs.version"] and tags["rbs.solver_version"]
    assert tags["rbs.lib.torch"].startswith("2.") and "rbs.lib.mlflow" in tags
    if first.reproducibility["git_commit"] != "none":
        assert len(tags["mlflow.source.git.commit"]) == 40
    assert math.isclose(run.data.metrics["ens.eval.p95_rel_error"], first.models["ens"].metrics["eval.p95_rel_error"])
    arts = {a.path for a in client.list_artifacts(first.run_id)}
    assert {"report.md", "config"} <= arts


def test_one_child_run_per_stage(runs, client):
    _, _, first, *_ = runs
    kids = children(client, first.run_id)
    assert set(kids) == {
        "data",
        "train/ens",
        "train/gp",
        "evaluate/ens",
        "evaluate/gp",
        "register",
        "design-loop",
        "report",
    }
    assert all(k.info.status == "FINISHED" for k in kids.values())
    assert {k.data.tags["rbs.stage"] for k in kids.values()} == {
        "data",
        "train",
        "evaluate",
        "register",
        "design-loop",
        "report",
    }


def test_dataset_inputs_carry_source_and_digest(runs, client):
    _, _, first, *_ = runs
    kids = children(client, first.run_id)
    inputs = kids["data"].inputs.dataset_inputs
    by_ctx = {[t.value for t in i.tags if t.key == "mlflow.data.context"][0]: i.dataset for i in inputs}
    assert by_ctx["training"].digest == first.datasets["train"].digest
    assert by_ctx["evaluation"].digest == first.datasets["eval"].digest
    assert Path(first.datasets["train"].path).name in by_ctx["training"].source
    train_inputs = kids["train/ens"].inputs.dataset_inputs
    assert [i.dataset.digest for i in train_inputs] == [first.datasets["train"].digest]
    assert first.datasets["train"].n_cases == 20 and first.datasets["eval"].n_cases == 8


def test_training_curves_are_step_metrics(runs, client):
    _, _, first, *_ = runs
    run_id = first.models["ens"].train_run_id
    for member in ("member0", "member1"):
        hist = client.get_metric_history(run_id, f"{member}.train_loss")
        assert len(hist) >= 2 and [m.step for m in hist] == sorted(m.step for m in hist)
        assert len(client.get_metric_history(run_id, f"{member}.val_loss_scalar")) == len(hist)
    arts = {a.path for a in client.list_artifacts(run_id, "figures")}
    assert "figures/training_ens.png" in arts


def test_evaluation_figures_are_metrics_and_reports_artifacts(runs, client):
    _, _, first, *_ = runs
    for o in first.models.values():
        run = client.get_run(o.eval_run_id)
        m = run.data.metrics
        assert math.isclose(m["eval.p95_rel_error"], o.selection_value)
        assert "scalars.rms_theta_x_ddot.all.median_rel_error" in m
        assert m["scalars.rms_theta_x_ddot.all.n"] == 8
        arts = {a.path for a in client.list_artifacts(o.eval_run_id, "evaluation")}
        assert {"evaluation/report.md", "evaluation/metrics.json", "evaluation/scatter.png"} <= arts
    assert "eval.coverage" in first.models["ens"].metrics and "eval.coverage" in first.models["gp"].metrics
    kids = children(client, first.run_id)
    assert {"report.md", "run.json"} <= {a.path for a in client.list_artifacts(kids["report"].info.run_id)}
    loop_arts = {a.path for a in client.list_artifacts(kids["design-loop"].info.run_id, "design_loop")}
    assert "design_loop/region.png" in loop_arts
    assert kids["design-loop"].data.metrics["n_checks"] == 2


def test_registered_model_signature_alias_and_predictions(runs, client):
    import mlflow

    from pipelines.tracking import resolve_model
    from surrogates import load_model

    root, uri, first, *_ = runs
    name = "tiny-surrogate"
    versions = client.search_model_versions(f"name = '{name}'")
    assert sorted(int(v.version) for v in versions) == [1, 2]
    champ = client.get_model_version_by_alias(name, "champion")
    best = first.models[first.best]
    assert str(champ.version) == best.version == first.champion["version"]
    assert champ.tags["rbs.model_name"] == first.best
    assert float(champ.tags["rbs.metric.p95_rel_error"]) == pytest.approx(best.selection_value)
    others = [o.selection_value for o in first.models.values()]
    assert best.selection_value == min(others)

    info = mlflow.models.get_model_info(f"models:/{name}@champion")
    model_dir = resolve_model(f"models:/{name}@champion", dst=root / "resolved", tracking_uri=uri)
    surrogate = load_model(model_dir)
    inputs = [c["name"] for c in info.signature.inputs.to_dict()]
    assert inputs == list(surrogate.feature_spec_.inputs) + ["friction_model"]
    assert [c["name"] for c in info.signature.outputs.to_dict()] == list(surrogate.target_names_)
    assert info.saved_input_example_info is not None

    import pandas as pd

    query = pd.DataFrame(
        {"operating.speed_rpm": [2000.0, 3000.0], "operating.force_z": [10.0, 40.0], "friction_model": ["none", "skf"]}
    )
    pyfunc = mlflow.pyfunc.load_model(f"models:/{name}@champion")
    got = pyfunc.predict(query)
    want = load_model(best.model_dir).predict(query)
    np.testing.assert_allclose(got.to_numpy(), want, rtol=1e-12)
    np.testing.assert_allclose(surrogate.predict(query), want, rtol=1e-12)


def test_rerun_is_idempotent(runs, client):
    _, _, first, second, _ = runs
    assert second.run_id != first.run_id
    for role in ("train", "eval"):
        a, b = first.datasets[role], second.datasets[role]
        assert b.n_computed == 0 and a.n_computed == a.n_planned
        assert (a.digest, a.ids_digest, a.n_cases) == (b.digest, b.ids_digest, b.n_cases)
    for name in first.models:
        a, b = first.models[name], second.models[name]
        assert b.reused and not a.reused and a.fingerprint == b.fingerprint
        assert a.version == b.version and a.version_created and not b.version_created
        for k, v in a.metrics.items():
            assert b.metrics[k] == pytest.approx(v, rel=1e-12, abs=1e-15), k
    assert second.champion["version"] == first.champion["version"] and not second.champion["changed"]
    assert len(client.search_model_versions("name = 'tiny-surrogate'")) == 2
    holders = [
        v.version
        for v in client.search_model_versions("name = 'tiny-surrogate'")
        if "champion" in (client.get_model_version("tiny-surrogate", v.version).aliases or [])
    ]
    assert [str(v) for v in holders] == [first.champion["version"]]


def test_retraining_reproduces_the_figures(runs):
    _, _, first, _, third = runs
    for name in first.models:
        a, b = first.models[name], third.models[name]
        assert not b.reused and b.fingerprint == a.fingerprint and b.version == a.version
        for k, v in a.metrics.items():
            assert b.metrics[k] == pytest.approx(v, rel=1e-9, abs=1e-12), (name, k)


def test_champion_moves_only_for_a_better_metric(runs, client):
    from pipelines.tracking import promote_if_better

    _, _, first, *_ = runs
    name = "tiny-surrogate"
    champ = first.champion["version"]
    other = next(o.version for o in first.models.values() if o.version != champ)
    value = first.models[first.best].selection_value
    kept = promote_if_better(name, other, "p95_rel_error", value, higher_is_better=False)  # a tie
    assert not kept["changed"] and kept["version"] == champ
    moved = promote_if_better(name, other, "p95_rel_error", value / 2, higher_is_better=False)
    assert moved["changed"] and moved["version"] == other and moved["previous"] == champ
    assert str(client.get_model_version_by_alias(name, "champion").version) == other
    client.set_registered_model_alias(name, "champion", champ)  # restore for the other tests


def test_outputs_on_disk(runs):
    import json

    _, _, first, _, last = runs
    out = Path(first.output_dir)
    summary = json.loads((out / "run.json").read_text())  # written by the latest run
    assert summary["run_id"] == last.run_id and summary["best"] == first.best
    assert summary["datasets"]["train"]["digest"] == first.datasets["train"].digest
    report = (out / "report.md").read_text()
    assert "models:/tiny-surrogate@champion" in report and "## Design loop" in report
    assert (out / "design_loop" / "region.png").is_file() and (out / "evaluation" / "gp" / "report.md").is_file()
    assert not (out / "checkpoints" / "ens").exists()  # removed once the ensemble is saved


def test_bad_config_fails_before_any_work(tmp_path, capsys):
    from pipelines.cli import main
    from pipelines.config import ConfigError
    from pipelines.run import run_pipeline

    (tmp_path / "sweep.toml").write_text(SWEEP)
    bad = tmp_path / "bad.toml"
    bad.write_text(CONFIG.replace("n_members = 2", "n_members = 1"))
    with pytest.raises(ConfigError, match=r"models\[0\]\.params .*n_members = 1"):
        run_pipeline(bad, tracking_uri=f"sqlite:///{tmp_path / 'mlflow.db'}", workdir=tmp_path)
    assert main(["run", str(bad), "--tracking-uri", f"sqlite:///{tmp_path / 'mlflow.db'}"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "n_members = 1" in err and "[2, 1000]" in err
    assert not (tmp_path / "mlflow.db").exists() and not (tmp_path / "rbs_outputs").exists()


def test_dry_run_and_configs_list(tmp_path, capsys, monkeypatch):
    from pipelines.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "sweep.toml").write_text(SWEEP)
    (tmp_path / "tiny.toml").write_text(CONFIG)
    assert main(["run", "tiny.toml", "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "train sweep tinyrun: 20 cases, 0 present, 20 to compute" in out
    assert "model ens (ensemble)" in out
    assert not (tmp_path / "mlflow.db").exists() and not (tmp_path / "rbs_outputs").exists()
    assert main(["configs"]) == 0
    listed = capsys.readouterr().out
    assert "default" in listed and "large" in listed and " 256 + " in listed
    assert main(["run", "tiny.toml", "--workers", "1", "--scheduler", "tcp://h:1", "--dry-run"]) == 2
    assert "give one of --workers, --scheduler, --dask-local" in capsys.readouterr().err


def test_resolve_model_uris_and_paths(runs, tmp_path):
    from pipelines.tracking import resolve_model

    root, uri, first, *_ = runs
    saved = Path(first.models["gp"].model_dir)
    assert resolve_model(saved) == saved  # a saved surrogate: as is
    v = first.models["gp"].version
    by_version = resolve_model(f"models:/tiny-surrogate/{v}", dst=tmp_path / "v", tracking_uri=uri)
    assert (by_version / "config.json").read_text() == (saved / "config.json").read_text()
    mlflow_dir = by_version.parent.parent  # <download>/artifacts/<dir>
    assert (mlflow_dir / "MLmodel").is_file() and resolve_model(mlflow_dir) == by_version
    by_run = resolve_model(f"runs:/{first.models['gp'].train_run_id}/model", dst=tmp_path / "r", tracking_uri=uri)
    assert (by_run / "config.json").read_text() == (saved / "config.json").read_text()
    with pytest.raises(FileNotFoundError, match="neither a saved surrogate"):
        resolve_model(f"runs:/{first.models['ens'].train_run_id}/figures", dst=tmp_path / "f", tracking_uri=uri)
    with pytest.raises(ValueError, match="cannot resolve model 'models:/nope@champion'"):
        resolve_model("models:/nope@champion", dst=tmp_path / "n", tracking_uri=uri)
    with pytest.raises(FileNotFoundError, match="no model at"):
        resolve_model(tmp_path / "missing")


def test_design_loop_command_on_the_champion(runs, tmp_path, capsys):
    from pipelines.cli import main

    _, uri, *_ = runs
    code = main(
        [
            "design-loop",
            "models:/tiny-surrogate@champion",
            "--limit",
            "1e-3",
            "--load",
            "operating.force_z",
            "--speed-points",
            "4",
            "--load-points",
            "3",
            "--check",
            "1",
            "--out",
            str(tmp_path),
            "--tracking-uri",
            uri,
        ]
    )
    out = capsys.readouterr().out
    assert code == 0, out
    assert "none " in out and "skf " in out and "solver check:" in out
    assert (tmp_path / "region.png").is_file() and len(pd_read(tmp_path / "checks.csv")) == 2
    assert (
        main(
            [
                "design-loop",
                "models:/tiny-surrogate@champion",
                "--limit",
                "1e-3",
                "--load",
                "operating.force_x",
                "--tracking-uri",
                uri,
                "--out",
                str(tmp_path),
            ]
        )
        == 2
    )
    assert "load = 'operating.force_x' must be an input" in capsys.readouterr().err


def pd_read(path):
    import pandas as pd

    return pd.read_csv(path)


def test_interrupted_run_resumes_without_loss_or_duplicates(runs, client, monkeypatch):
    import pipelines.run as run_mod
    import pipelines.stages.train as train_stage

    root, uri, *_ = runs
    cfg = root / "interrupt.toml"
    cfg.write_text(
        CONFIG.replace('name = "tinyrun"', 'name = "tinyint"').replace(
            'registered_model = "tiny-surrogate"', 'registered_model = "tiny-int"'
        )
    )
    real = train_stage.train_model

    def interrupt_gp(model_cfg, *args, **kwargs):
        if model_cfg.name == "gp":
            raise KeyboardInterrupt
        return real(model_cfg, *args, **kwargs)

    monkeypatch.setattr(train_stage, "train_model", interrupt_gp)
    with pytest.raises(KeyboardInterrupt):
        run_mod.run_pipeline(cfg, tracking_uri=uri, workdir=root)
    killed = client.search_runs(
        [client.get_experiment_by_name("rbs-test").experiment_id], "tags.`rbs.config` = 'tinyint'"
    )
    by_name = {r.info.run_name: r.info.status for r in killed}
    assert by_name["tinyint"] == "KILLED" and by_name["train/gp"] == "KILLED"
    assert by_name["data"] == by_name["train/ens"] == "FINISHED"
    assert client.search_registered_models("name = 'tiny-int'") == []

    monkeypatch.setattr(train_stage, "train_model", real)
    again = run_mod.run_pipeline(cfg, tracking_uri=uri, workdir=root)
    assert all(d.n_computed == 0 and d.n_cases == d.n_planned for d in again.datasets.values())
    assert again.models["ens"].reused and not again.models["gp"].reused
    assert sorted(int(v.version) for v in client.search_model_versions("name = 'tiny-int'")) == [1, 2]


def test_rbs_predict_from_the_champion_uri(runs, capsys):
    """Issue 5: `rbs predict --model models:/NAME@champion` answers from the registry."""
    import json

    from pipelines.cli import main
    from surrogates import load_model

    root, uri, first, *_ = runs
    best = first.models[first.best]
    code = main(
        [
            "predict",
            "--model",
            "models:/tiny-surrogate@champion",
            "--tracking-uri",
            uri,
            "--speed",
            "2500",
            "--fz",
            "20",
            "--friction",
            "skf",
            "--json",
        ]
    )
    out, err = capsys.readouterr()
    assert code == 0, err
    row = json.loads(out)
    import pandas as pd

    want = load_model(best.model_dir).predict(
        pd.DataFrame({"operating.speed_rpm": [2500.0], "operating.force_z": [20.0], "friction_model": ["skf"]})
    )
    name = load_model(best.model_dir).target_names_[0]
    assert row["outputs"][name] == pytest.approx(float(want[0, 0]), rel=1e-12)
    assert (
        main(
            [
                "predict",
                "--model",
                "models:/tiny-surrogate@nosuch",
                "--tracking-uri",
                uri,
                "--speed",
                "2500",
                "--fz",
                "20",
                "--friction",
                "skf",
            ]
        )
        != 0
    )


SWEEP_B = (
    SWEEP.replace('name = "tinyrun"', 'name = "tinyfocus"')
    .replace("seed = 3", "seed = 6")
    .replace("n_samples = 10", "n_samples = 3\nper_friction_model = true")
    .replace("high = 60.0", "high = 20.0")
)

TWO_SWEEPS = """
name = "tinytwo"
experiment = "rbs-test"
[data]
sweeps = ["sweep.toml", "focus.toml"]
[evaluation]
n_cases = 4
seed = 4
[[models]]
name = "hgb"
architecture = "hgb"
[models.params]
max_iter = 10
[selection]
registered_model = "tiny-two"
[design_loop]
enabled = false
[execution]
workers = 0
progress = false
"""


@pytest.mark.slow  # 11 s; the single-sweep path of the same stages runs in the default suite
def test_two_training_sweeps_are_generated_apart_and_trained_on_together(tmp_path, capsys, monkeypatch):
    import mlflow

    from pipelines.cli import main
    from pipelines.config import load_config
    from pipelines.run import joined_dataset, model_fingerprint, run_pipeline
    from surrogates import load_dataset
    from surrogates.api import fresh_sweep

    root, uri = tmp_path, f"sqlite:///{tmp_path / 'mlflow.db'}"
    (root / "sweep.toml").write_text(SWEEP)
    (root / "focus.toml").write_text(SWEEP_B)
    (root / "two.toml").write_text(TWO_SWEEPS)
    monkeypatch.chdir(root)
    assert main(["run", "two.toml", "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "train/tinyrun sweep tinyrun: 20 cases" in out and "train/tinyfocus sweep tinyfocus: 6 cases" in out

    first = run_pipeline(root / "two.toml", tracking_uri=uri, workdir=root)
    d = first.datasets
    assert list(d) == ["train/tinyrun", "train/tinyfocus", "train", "eval"]
    data_dir = Path(first.output_dir) / "data"
    assert Path(d["train/tinyrun"].path) == data_dir / "train-tinyrun"
    assert Path(d["train/tinyfocus"].path) == data_dir / "train-tinyfocus"
    train = d["train"]
    assert train.parts == ("train/tinyrun", "train/tinyfocus") and train.n_planned == 26
    assert train.n_cases == d["train/tinyrun"].n_cases + d["train/tinyfocus"].n_cases
    # the fresh set is fresh_sweep of the joined training data: over the union box, crossed
    cfg = load_config(root / "two.toml")
    joined = load_dataset([d["train/tinyrun"].path, d["train/tinyfocus"].path])
    assert fresh_sweep(joined.metadata, 4, 4) == cfg.eval_sweep()
    assert {p.path: (p.low, p.high) for p in cfg.eval_sweep().parameters} == {
        "operating.speed_rpm": (1500.0, 3500.0),
        "operating.force_z": (0.0, 60.0),
    }
    # the model's fingerprint covers every part
    other = joined_dataset(
        [d["train/tinyrun"], dataclasses.replace(d["train/tinyfocus"], digest="0" * 16)], train.n_cases, data_dir
    )
    assert model_fingerprint(cfg.models[0], other) != first.models["hgb"].fingerprint
    report = Path(first.report).read_text()
    assert "| train (joins train/tinyrun, train/tinyfocus) | tinyrun + tinyfocus | " in report
    assert "training design 3 (tinyrun), 6 (tinyfocus)" in report
    # MLflow: each part is a training input of the data stage, the join the input of training
    client = mlflow.MlflowClient(uri)
    kids = children(client, first.run_id)
    inputs = [
        (i.dataset.digest, [t.value for t in i.tags if t.key == "mlflow.data.context"][0])
        for i in kids["data"].inputs.dataset_inputs
    ]
    assert sorted(inputs) == sorted(
        [
            (d["train/tinyrun"].digest, "training"),
            (d["train/tinyfocus"].digest, "training"),
            (d["eval"].digest, "evaluation"),
        ]
    )
    assert [i.dataset.digest for i in kids["train/hgb"].inputs.dataset_inputs] == [train.digest]
    params = client.get_run(first.run_id).data.params
    assert params["seeds.data.tinyrun"] == "3" and params["seeds.data.tinyfocus"] == "6"
    assert kids["data"].data.params["train.parts"] == "train/tinyrun,train/tinyfocus"
    assert (Path(first.output_dir) / "figures" / "data" / "tinyfocus").is_dir()
    # a re-run computes nothing and reuses the model
    again = run_pipeline(root / "two.toml", tracking_uri=uri, workdir=root)
    assert all(x.n_computed == 0 for x in again.datasets.values())
    assert again.models["hgb"].reused and again.datasets["train"].digest == train.digest
