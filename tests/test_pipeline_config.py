"""Pipeline configs: the shipped ones load, round-trip, and every invalid value fails naming its field."""

from __future__ import annotations

import pytest

from pipelines.config import ConfigError, PipelineConfig, load_config, shipped_configs

SWEEP = """
name = "tinycfg"
friction_models = ["none", "skf"]
[settings]
preset = "fast"
dt = 5e-5
t_end = 0.15
t_settle = 0.05
[design]
kind = "lhs"
seed = 3
n_samples = 6
[parameters."operating.speed_rpm"]
low = 1500.0
high = 3500.0
[parameters."operating.force_z"]
low = 0.0
high = 60.0
"""


def base(sweep_path) -> dict:
    return {"name": "t", "data": {"sweep": str(sweep_path)},
            "evaluation": {"n_cases": 4, "seed": 11},
            "models": [{"name": "ens", "architecture": "ensemble",
                        "params": {"n_members": 2, "estimator": {"architecture": "mlp", "hidden": [4]}}},
                       {"name": "hgb", "architecture": "hgb"}],
            "design_loop": {"load": "operating.force_z", "limit": 1e-3}}


@pytest.fixture()
def sweep_path(tmp_path):
    p = tmp_path / "sweep.toml"
    p.write_text(SWEEP)
    return p


def fails(data: dict, *fragments: str) -> str:
    with pytest.raises(ConfigError) as info:
        PipelineConfig.from_dict(data, source="cfg.toml")
    msg = str(info.value)
    for f in fragments:
        assert f in msg, msg
    return msg


def test_shipped_configs_load_and_round_trip():
    shipped = shipped_configs()
    assert {"default", "large"} <= set(shipped)
    for name, path in shipped.items():
        cfg = load_config(name)
        again = PipelineConfig.from_dict(cfg.to_dict(), source="round trip")
        assert again == cfg and again.fingerprint == cfg.fingerprint
        assert cfg.eval_sweep().name != cfg.train_sweep().name
    default = load_config(None)
    assert default.name == "default"
    assert default.train_sweep().n_cases() == 256 and default.eval_sweep().n_cases() == 64


def test_flat_params_hold_every_value(sweep_path):
    cfg = PipelineConfig.from_dict(base(sweep_path))
    flat = cfg.flat_params()
    assert flat["models.ens.params.n_members"] == "2"
    assert flat["models.ens.params.estimator.hidden"] == "[4]"
    assert flat["models.hgb.params.seed"] == "0"          # the top-level seed reaches every model
    assert flat["evaluation.n_cases"] == "4" and flat["design_loop.limit"] == "0.001"
    assert flat["data.sweep"] == str(sweep_path.resolve())
    assert all(isinstance(v, str) for v in flat.values())


def test_fingerprint_ignores_execution_only(sweep_path):
    cfg = PipelineConfig.from_dict(base(sweep_path))
    assert cfg.with_overrides(**{"execution.workers": 0}).fingerprint == cfg.fingerprint
    assert cfg.with_overrides(**{"evaluation.n_cases": 8}).fingerprint != cfg.fingerprint


def test_relative_sweep_resolves_against_the_config_file(tmp_path, sweep_path):
    cfg_file = tmp_path / "sub" / "p.toml"
    cfg_file.parent.mkdir()
    cfg_file.write_text('name = "p"\n[data]\nsweep = "../sweep.toml"\n[[models]]\narchitecture = "gp"\n'
                        '[design_loop]\nload = "operating.force_z"\n')
    cfg = load_config(cfg_file)
    assert cfg.train_sweep().name == "tinycfg"
    assert cfg.models[0].name == "gp"


@pytest.mark.parametrize("mutate, fragments", [
    (lambda d: d.update(bogus=1), ["bogus is not a known key", "known: name, description"]),
    (lambda d: d["evaluation"].update(level=1.5), ["evaluation.level = 1.5", "(0, 1)"]),
    (lambda d: d["evaluation"].update(n_cases=0), ["evaluation.n_cases = 0", ">= 1"]),
    (lambda d: d["evaluation"].update(design="grid"), ["evaluation.design = 'grid'", "lhs, sobol"]),
    (lambda d: d["evaluation"].update(seed=3, design="lhs"), ["evaluation.seed", "training set's own"]),
    (lambda d: d["evaluation"].update(targets=["rms_nothing"]), ["evaluation.targets", "rms_nothing"]),
    (lambda d: d["models"][1].update(architecture="xgb"), ["models[1].architecture = 'xgb'", "known:", "mlp"]),
    (lambda d: d["models"][1].update(name="ens"), ["models[1].name = 'ens'", "unique"]),
    (lambda d: d["models"][0]["params"]["estimator"].update(hidden=[0]),
     ["models[0].params", "hidden", "0"]),
    (lambda d: d["models"][1].setdefault("params", {}).update(learning_rate=-1.0),
     ["models[1].params", "learning_rate = -1.0"]),
    (lambda d: d["models"][1].setdefault("params", {}).update(colour="red"), ["models[1].params", "colour", "valid"]),
    (lambda d: d.update(models=[]), ["models", "non-empty"]),
    (lambda d: d["data"].update(sweep="no_such_sweep"), ["data.sweep = 'no_such_sweep'", "shipped:"]),
    (lambda d: d["data"].update(n_samples=0), ["data.n_samples = 0", ">= 1"]),
    (lambda d: d["design_loop"].update(load="operating.force_x"), ["design_loop.load", "operating.force_z"]),
    (lambda d: d["design_loop"].update(limit=0.0), ["design_loop.limit = 0.0"]),
    (lambda d: d["design_loop"].update(target="rms_foo"), ["design_loop.target = 'rms_foo'"]),
    (lambda d: d["design_loop"].update(model="hgb"), ["design_loop.model = 'hgb'", "no uncertainty", "ens"]),
    (lambda d: d["design_loop"].update(fixed={"operating.force_y": 10.0}), ["design_loop.fixed", "not a varied"]),
    (lambda d: d.update(models=[{"architecture": "hgb"}]), ["design_loop.enabled", "uncertainty"]),
    (lambda d: d.update(execution={"workers": 2, "scheduler": "tcp://x:1"}), ["execution.scheduler", "workers"]),
    (lambda d: d.update(execution={"workers": -1}), ["execution.workers = -1"]),
    (lambda d: d.update(selection={"metric": "accuracy"}), ["selection.metric = 'accuracy'", "p95_rel_error"]),
    (lambda d: d.update(selection={"alias": "v3"}), ["selection.alias = 'v3'"]),
    (lambda d: d.update(name="has space"), ["name = 'has space'"]),
])
def test_invalid_values_name_field_value_and_rule(sweep_path, mutate, fragments):
    data = base(sweep_path)
    mutate(data)
    msg = fails(data, *fragments)
    assert msg.startswith("cfg.toml: ")


def test_model_targets_must_cover_evaluation_targets(sweep_path):
    data = base(sweep_path)
    data["models"][1]["params"] = {"targets": ["rms_theta_x_ddot"]}
    fails(data, "models[1].params.targets", "ptp_theta_x_ddot")


def test_design_loop_may_be_off_without_uncertainty(sweep_path):
    data = base(sweep_path)
    data["models"] = [{"architecture": "hgb"}]
    data["design_loop"] = {"enabled": False}
    assert PipelineConfig.from_dict(data).design_loop.enabled is False


def test_overrides_are_validated(sweep_path):
    cfg = PipelineConfig.from_dict(base(sweep_path))
    with pytest.raises(ConfigError, match=r"evaluation.level = 2"):
        cfg.with_overrides(**{"evaluation.level": 2})


def test_missing_file_lists_shipped_configs(tmp_path):
    with pytest.raises(FileNotFoundError, match="shipped: .*default"):
        load_config(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = [")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(bad)
