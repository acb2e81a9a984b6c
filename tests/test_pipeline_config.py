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
    return {
        "name": "t",
        "data": {"sweep": str(sweep_path)},
        "evaluation": {"n_cases": 4, "seed": 11},
        "models": [
            {
                "name": "ens",
                "architecture": "ensemble",
                "params": {"n_members": 2, "estimator": {"architecture": "mlp", "hidden": [4]}},
            },
            {"name": "hgb", "architecture": "hgb"},
        ],
        "design_loop": {"load": "operating.force_z", "limit": 1e-3},
    }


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
    for name in shipped:
        cfg = load_config(name)
        again = PipelineConfig.from_dict(cfg.to_dict(), source="round trip")
        assert again == cfg and again.fingerprint == cfg.fingerprint
        assert cfg.eval_sweep().name != cfg.train_sweep().name
    default = load_config(None)
    assert default.name == "default"
    assert default.train_sweep().n_cases() == 256 and default.eval_sweep().n_cases() == 1024
    assert default.adaptive.enabled and default.adaptive.max_cases == 2048 and default.model("scout")


def test_flat_params_hold_every_value(sweep_path):
    cfg = PipelineConfig.from_dict(base(sweep_path))
    flat = cfg.flat_params()
    assert flat["models.ens.params.n_members"] == "2"
    assert flat["models.ens.params.estimator.hidden"] == "[4]"
    assert flat["models.hgb.params.seed"] == "0"  # the top-level seed reaches every model
    assert flat["evaluation.n_cases"] == "4" and flat["design_loop.limit"] == "0.001"
    assert flat["data.sweep"] == str(sweep_path.resolve())
    assert all(isinstance(v, str) for v in flat.values())


def test_fingerprint_ignores_execution_only(sweep_path):
    cfg = PipelineConfig.from_dict(base(sweep_path))
    assert cfg.with_overrides(**{"execution.workers": 0}).fingerprint == cfg.fingerprint
    assert cfg.with_overrides(**{"evaluation.n_cases": 8}).fingerprint != cfg.fingerprint


def test_fingerprint_covers_the_sweep_content_not_its_path(tmp_path, sweep_path):
    """Issue 9.5: the config names a sweep file; its fingerprint must follow the file's content."""
    cfg = PipelineConfig.from_dict(base(sweep_path))
    moved = tmp_path / "elsewhere" / "renamed.toml"
    moved.parent.mkdir()
    moved.write_text(SWEEP)
    same = PipelineConfig.from_dict({**base(sweep_path), "data": {"sweep": str(moved)}})
    assert same.to_dict()["data"] != cfg.to_dict()["data"] and same.fingerprint == cfg.fingerprint
    before = cfg.fingerprint
    sweep_path.write_text(SWEEP.replace("high = 60.0", "high = 70.0"))
    assert cfg.fingerprint == before  # the config holds the definition it validated
    assert cfg.train_sweep().parameters[1].high == 60.0
    edited = PipelineConfig.from_dict(base(sweep_path))
    assert edited.to_dict() == cfg.to_dict() and edited != cfg
    assert edited.fingerprint != before and edited.train_sweep().parameters[1].high == 70.0
    overridden = PipelineConfig.from_dict({**base(sweep_path), "data": {"sweep": str(sweep_path), "seed": 9}})
    assert overridden.train_sweep().design.seed == 9 and overridden.fingerprint != edited.fingerprint


def test_relative_sweep_resolves_against_the_config_file(tmp_path, sweep_path):
    cfg_file = tmp_path / "sub" / "p.toml"
    cfg_file.parent.mkdir()
    cfg_file.write_text(
        'name = "p"\n[data]\nsweep = "../sweep.toml"\n[[models]]\narchitecture = "gp"\n'
        '[design_loop]\nload = "operating.force_z"\n'
    )
    cfg = load_config(cfg_file)
    assert cfg.train_sweep().name == "tinycfg"
    assert cfg.models[0].name == "gp"


@pytest.mark.parametrize(
    "mutate, fragments",
    [
        (lambda d: d.update(bogus=1), ["bogus is not a known key", "known: name, description"]),
        (lambda d: d["evaluation"].update(level=1.5), ["evaluation.level = 1.5", "(0, 1)"]),
        (lambda d: d["evaluation"].update(n_cases=0), ["evaluation.n_cases = 0", ">= 1"]),
        (lambda d: d["evaluation"].update(design="grid"), ["evaluation.design = 'grid'", "lhs, sobol"]),
        (lambda d: d["evaluation"].update(seed=3, design="lhs"), ["evaluation.seed", "training set's own"]),
        (lambda d: d["evaluation"].update(targets=["rms_nothing"]), ["evaluation.targets", "rms_nothing"]),
        (lambda d: d["models"][1].update(architecture="xgb"), ["models[1].architecture = 'xgb'", "known:", "mlp"]),
        (lambda d: d["models"][1].update(name="ens"), ["models[1].name = 'ens'", "unique"]),
        (lambda d: d["models"][0]["params"]["estimator"].update(hidden=[0]), ["models[0].params", "hidden", "0"]),
        (
            lambda d: d["models"][1].setdefault("params", {}).update(learning_rate=-1.0),
            ["models[1].params", "learning_rate = -1.0"],
        ),
        (
            lambda d: d["models"][1].setdefault("params", {}).update(colour="red"),
            ["models[1].params", "colour", "valid"],
        ),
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
        (
            lambda d: d.update(features={"compare": ["none", "load+quasi_static"]}),
            ["features.compare[1] = 'load+quasi_static'", "unknown feature set 'load'", "'bearing_load_ratio'"],
        ),
        (lambda d: d.update(features={"compare": ["none", "none"]}), ["features.compare[1]", "twice"]),
        (lambda d: d.update(features={"compare": "none"}), ["features.compare = 'none'", "list"]),
        (
            lambda d: d.update(features={"compare": ["none"], "model": "nope"}),
            ["features.model = 'nope'", "takes derived features", "ens"],
        ),
    ],
)
def test_invalid_values_name_field_value_and_rule(sweep_path, mutate, fragments):
    data = base(sweep_path)
    mutate(data)
    msg = fails(data, *fragments)
    assert msg.startswith("cfg.toml: ")


def test_distilled_model_builds_its_nested_teacher_and_student(sweep_path):
    data = base(sweep_path)
    data["models"].append(
        {
            "name": "dist",
            "architecture": "distilled",
            "params": {
                "n_synthetic": 10,
                "teacher": {
                    "architecture": "ensemble",
                    "n_members": 2,
                    "estimator": {"architecture": "mlp", "hidden": [4]},
                },
                "student": {"architecture": "mlp", "hidden": [8]},
            },
        }
    )
    cfg = PipelineConfig.from_dict(data, source="cfg.toml")
    model = [m for m in cfg.models if m.name == "dist"][0].build()
    assert model.teacher.n_members == 2 and model.teacher.estimator.hidden == (4,)
    assert model.student.hidden == (8,)
    data["models"][-1]["params"]["teacher"]["estimator"] = {"architecture": "cnn"}
    fails(data, "models[2].params.teacher.estimator", "must be a table with an architecture")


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


@pytest.fixture()
def two_sweeps(tmp_path, sweep_path):
    focus = tmp_path / "focus.toml"
    focus.write_text(
        SWEEP.replace('name = "tinycfg"', 'name = "tinyfocus"')
        .replace("seed = 3", "seed = 8")
        .replace("high = 60.0", "high = 20.0")
        .replace("n_samples = 6", "n_samples = 6\nper_friction_model = true")
    )
    return sweep_path, focus


def test_several_training_sweeps(two_sweeps):
    a, b = two_sweeps
    data = base(a)
    data["data"] = {"sweeps": [str(a), str(b)]}
    cfg = PipelineConfig.from_dict(data, source="cfg.toml")
    assert [s.name for s in cfg.train_sweeps()] == ["tinycfg", "tinyfocus"]
    assert cfg.train_sweeps()[1].design.per_friction_model
    assert cfg.to_dict()["data"] == {"sweeps": [str(a.resolve()), str(b.resolve())]}
    assert PipelineConfig.from_dict(cfg.to_dict()) == cfg
    assert cfg.flat_params()["data.sweeps"] == f'["{a.resolve()}", "{b.resolve()}"]'
    union = cfg.train_sweep()  # the joined training data's sweep
    assert {p.path: (p.low, p.high) for p in union.parameters} == {
        "operating.speed_rpm": (1500.0, 3500.0),
        "operating.force_z": (0.0, 60.0),
    }
    fresh = cfg.eval_sweep()
    assert fresh.design.to_dict() == {"kind": "sobol", "seed": 11, "n_samples": 2}
    assert [(p.low, p.high) for p in fresh.parameters] == [(p.low, p.high) for p in union.parameters]
    one = PipelineConfig.from_dict({**data, "data": {"sweeps": [str(a)]}})  # a list of one is `sweep`
    assert one.to_dict()["data"] == {"sweep": str(a.resolve())} and one.train_sweeps() == cfg.train_sweeps()[:1]
    assert PipelineConfig.from_dict({**data, "data": {"sweeps": [str(a)], "seed": 5}}).train_sweep().design.seed == 5
    assert cfg.fingerprint != one.fingerprint
    # either part's design and seed is refused for the fresh set
    fails(
        {**data, "evaluation": {"n_cases": 4, "seed": 8, "design": "lhs"}},
        "evaluation.seed",
        "'tinycfg' + 'tinyfocus'",
        "training set's own",
    )


@pytest.mark.parametrize(
    "sweeps_value, extra, fragments",
    [
        ("A", {"sweep": "default"}, ["data.sweeps cannot be combined with data.sweep"]),
        ([], {}, ["data.sweeps = [] must be a non-empty list"]),
        ("default", {}, ["data.sweeps = 'default' must be a non-empty list"]),
        (["A", 3], {}, ["data.sweeps[1] = 3 must be a non-empty string"]),
        (["A", "no_such_sweep"], {}, ["data.sweeps[1] = 'no_such_sweep'", "shipped:"]),
        (["A", "A"], {}, ["data.sweeps[1] = ", "second sweep named 'tinycfg'"]),
        (["A", "B"], {"seed": 4}, ["data.seed cannot be set with several sweeps"]),
        (["A", "B"], {"n_samples": 4}, ["data.n_samples cannot be set with several sweeps"]),
        (
            ["A", "default"],
            {},
            ["data.sweeps[1] = 'default' (sweep 'default') differs from data.sweeps[0]", "varied parameters"],
        ),
    ],
)
def test_invalid_sweeps_lists_name_the_key(two_sweeps, sweeps_value, extra, fragments):
    a, b = two_sweeps
    sub = {"A": str(a), "B": str(b)}
    value = (
        [sub.get(v, v) if isinstance(v, str) else v for v in sweeps_value]
        if isinstance(sweeps_value, list)
        else sub.get(sweeps_value, sweeps_value)
    )
    data = base(a)
    data["data"] = {"sweeps": value, **extra}
    msg = fails(data, *fragments)
    assert msg.startswith("cfg.toml: data.") and "\n" not in msg


def test_joined_sweeps_must_share_the_physics(two_sweeps):
    a, b = two_sweeps
    b.write_text(b.read_text().replace("t_end = 0.15", "t_end = 0.2"))
    data = base(a)
    data["data"] = {"sweeps": [str(a), str(b)]}
    msg = fails(data, "data.sweeps[1]", "in its settings: {'t_end': 0.2} against {'t_end': 0.15}")
    assert "\n" not in msg


def test_train_stage_hands_a_fitted_ensemble_to_the_distilled_model(tmp_path, sweep_path, monkeypatch):
    """Issue 12.2: the distilled model takes the run's ensemble as its teacher instead of training an
    identical second one; the handed-over teacher is fitted exactly once."""
    from pipelines.stages.train import train_model
    from surrogates.models.ensemble import EnsembleSurrogate
    from surrogates.synthetic import synthetic_dataset

    teacher = {
        "architecture": "ensemble",
        "n_members": 2,
        "seed": 0,
        "estimator": {"architecture": "mlp", "hidden": [4], "max_epochs": 5, "progress": False},
    }
    data = base(sweep_path)
    data["models"] = [
        {
            "name": "ens",
            **{k: v for k, v in teacher.items() if k == "architecture"},
            "params": {k: v for k, v in teacher.items() if k != "architecture"},
        },
        {
            "name": "dist",
            "architecture": "distilled",
            "params": {
                "n_synthetic": 10,
                "teacher": teacher,
                "student": {"architecture": "mlp", "hidden": [4], "max_epochs": 5},
            },
        },
    ]
    data["design_loop"] = {"enabled": False}
    cfg = PipelineConfig.from_dict(data, source="cfg.toml")
    fits = []
    original = EnsembleSurrogate.fit
    monkeypatch.setattr(EnsembleSurrogate, "fit", lambda self, *a, **k: fits.append(self) or original(self, *a, **k))
    train = synthetic_dataset(40, seed=1)
    ens, _, _ = train_model(cfg.models[0], train, "fp-ens", tmp_path, progress=False)
    dist, _, _ = train_model(cfg.models[1], train, "fp-dist", tmp_path, progress=False, earlier={"ens": ens})
    assert fits == [ens]  # one ensemble training in all
    assert dist.get_params()["teacher"] is ens


def test_features_section_round_trips_and_names_its_sets(sweep_path):
    from pipelines.config import feature_set_names

    data = base(sweep_path)
    data["features"] = {"compare": ["none", "bearing_load_ratio+quasi_static"]}
    cfg = PipelineConfig.from_dict(data)
    assert cfg.features.enabled and cfg.features.compare[1] == "bearing_load_ratio+quasi_static"
    assert PipelineConfig.from_dict(cfg.to_dict()) == cfg
    assert feature_set_names("none") == () and feature_set_names(cfg.features.compare[1]) == (
        "bearing_load_ratio",
        "quasi_static",
    )
    assert not PipelineConfig.from_dict(base(sweep_path)).features.enabled  # absent: off, fingerprint unchanged
    assert "features" not in PipelineConfig.from_dict(base(sweep_path)).to_dict()


def test_train_stage_calibrates_on_the_runs_calibration_set_only_models_that_take_one(sweep_path, tmp_path):
    """``train_model(..., calibration_data=cal)``: an ensemble is calibrated on ``cal`` (its members train
    on every training case); a model without intervals is fitted as before."""
    from pipelines.config import PipelineConfig
    from pipelines.stages.train import train_model
    from surrogates.synthetic import synthetic_dataset

    data = base(sweep_path)
    estimator = {"architecture": "mlp", "hidden": [4], "max_epochs": 5, "progress": False}
    data["models"] = [
        {"name": "ens", "architecture": "ensemble", "params": {"n_members": 2, "estimator": estimator}},
        {"name": "hgb", "architecture": "hgb", "params": {"max_iter": 5}},
    ]
    data["design_loop"] = {"enabled": False}
    cfg = PipelineConfig.from_dict(data, source="cfg.toml")
    train, cal = synthetic_dataset(40, seed=1), synthetic_dataset(24, seed=2)
    ens, _, _ = train_model(cfg.models[0], train, "fp-ens", tmp_path, progress=False, calibration_data=cal)
    assert ens.calibration_cases_ == 24 and all(m.n_train_cases_ == 40 for m in ens.members_)
    hgb, _, _ = train_model(cfg.models[1], train, "fp-hgb", tmp_path, progress=False, calibration_data=cal)
    assert hgb.n_train_cases_ == 40
