"""Names that become paths cannot leave their directory, and nothing removes what it did not create
(issue 13, point 1: a model named '..' once removed the pipeline's whole output directory)."""

from __future__ import annotations

import json

import pytest

from rbs_data.paths import MAX_NAME_LENGTH, UnsafePathError, check_name, inside, remove_tree

BAD_NAMES = [
    ".",
    "..",
    "",
    "a/b",
    "../x",
    ".hidden",
    "-flag",
    "a\\b",
    "a b",
    "x" * (MAX_NAME_LENGTH + 1),
    "ü",
    "a\x00b",
]


@pytest.mark.parametrize("name", BAD_NAMES)
def test_unsafe_names_are_refused_naming_the_field(name):
    with pytest.raises(ValueError, match="models.name"):
        check_name(name, "models.name")


@pytest.mark.parametrize("name", ["default", "large-uniform", "v1.2", "_x", "A" * MAX_NAME_LENGTH])
def test_safe_names_pass(name):
    assert check_name(name, "name") == name


def test_inside_refuses_escapes(tmp_path):
    assert inside(tmp_path, "a", "b") == (tmp_path / "a" / "b").resolve()
    with pytest.raises(UnsafePathError):
        inside(tmp_path / "models", "..")
    (tmp_path / "link").symlink_to("/")
    with pytest.raises(UnsafePathError):
        inside(tmp_path, "link", "etc")


def test_remove_tree_removes_only_direct_children(tmp_path):
    canary = tmp_path / "canary.txt"
    canary.write_text("alive")
    own = tmp_path / "checkpoints" / "ens"
    own.mkdir(parents=True)
    for bad in (tmp_path / "checkpoints" / "..", tmp_path, tmp_path / "checkpoints" / "ens" / ".."):
        with pytest.raises(UnsafePathError):
            remove_tree(bad, tmp_path / "checkpoints")
    remove_tree(own, tmp_path / "checkpoints")
    assert not own.exists() and canary.read_text() == "alive"
    remove_tree(own, tmp_path / "checkpoints")  # already gone: nothing to do


def test_pipeline_config_refuses_dot_dot_names(tmp_path):
    from pipelines.config import ConfigError, PipelineConfig

    sweep = tmp_path / "s.toml"
    sweep.write_text(
        'name = "s"\nfriction_models = ["none"]\n[design]\nkind = "lhs"\nn_samples = 2\n'
        '[parameters."operating.speed_rpm"]\nlow = 1000.0\nhigh = 2000.0\n'
    )
    good = {
        "name": "t",
        "data": {"sweep": str(sweep)},
        "evaluation": {"n_cases": 2},
        "models": [{"name": "m", "architecture": "hgb"}],
        "design_loop": {"enabled": False},
    }
    PipelineConfig.from_dict(good, source="cfg.toml")
    for patch, field in (
        ({"name": ".."}, "name"),
        ({"models": [{"name": "..", "architecture": "hgb"}]}, "models[0].name"),
        ({"selection": {"registered_model": ".."}}, "selection.registered_model"),
    ):
        with pytest.raises(ConfigError, match=field.replace("[", r"\[").replace("]", r"\]")):
            PipelineConfig.from_dict({**good, **patch}, source="cfg.toml")


def test_sweep_refuses_dot_dot_name():
    from rbs_data.errors import SweepError
    from rbs_data.sweep import SweepDefinition

    with pytest.raises(SweepError, match="name = '..'"):
        SweepDefinition.from_dict(
            {
                "name": "..",
                "friction_models": ["none"],
                "design": {"kind": "lhs", "n_samples": 2},
                "parameters": {"operating.speed_rpm": {"low": 1000.0, "high": 2000.0}},
            }
        )


def test_saved_model_weights_cannot_point_outside(tmp_path):
    import numpy as np

    from surrogates import load_model, make_model
    from surrogates.io import save_model
    from surrogates.synthetic import synthetic_dataset

    model = make_model("hgb", max_iter=5).fit(synthetic_dataset(40, seed=1))
    d = save_model(model, tmp_path / "m")
    cfg = json.loads((d / "config.json").read_text())
    secret = tmp_path / "secret.npz"
    np.savez(secret, x=np.zeros(1))
    for weights in ("../secret.npz", str(secret), "/etc/passwd"):
        (d / "config.json").write_text(json.dumps({**cfg, "weights": weights}))
        with pytest.raises(ValueError, match="weights"):
            load_model(d)
    (d / "config.json").write_text(json.dumps(cfg))
    (d / "weights.npz").unlink()
    (d / "weights.npz").symlink_to(secret)
    with pytest.raises(ValueError, match="model directory"):
        load_model(d)


def test_design_points_refuses_a_huge_design_before_allocating():
    """A 1e9-sample design died with MemoryError from Python (issue 13.4): refused with size and limit."""
    from rbs_data.designs import MAX_POINTS, design_points
    from rbs_data.sweep import SweepDefinition

    sweep = SweepDefinition.from_dict(
        {
            "name": "huge",
            "friction_models": ["none"],
            "design": {"kind": "lhs", "n_samples": 10},
            "parameters": {"operating.speed_rpm": {"low": 1000.0, "high": 2000.0}},
        }
    )
    with pytest.raises(ValueError, match=f"1000000000 design points, more than the limit {MAX_POINTS}"):
        design_points(sweep, n=10**9)
