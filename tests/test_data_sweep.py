"""Sweep files: parsing (TOML, YAML), validation messages naming the field, shipped sweeps."""

from __future__ import annotations

import pytest

from rbs_data.designs import design_points
from rbs_data.errors import SweepError
from rbs_data.sweep import SweepDefinition, load_sweep, parse_sweep_text, shipped_sweeps
from tests.test_data_common import tiny_dict, tiny_sweep

TOML = """
name = "demo"
friction_models = ["palmgren", "analytical"]
[settings]
preset = "fast"
dt = 5e-5
[design]
kind = "lhs"
seed = 7
n_samples = 10
[parameters."operating.speed_rpm"]
low = 1000.0
high = 4000.0
[parameters."lubricant.dynamic_viscosity"]
low = 0.1
high = 1.0
scale = "log"
[fixed]
"operating.force_z" = 0.0
"bearing.diametral_clearance" = 1e-5
"""

YAML = """
name: demo
friction_models: [palmgren, analytical]
settings: {preset: fast, dt: 5.0e-5}
design: {kind: lhs, seed: 7, n_samples: 10}
parameters:
  operating.speed_rpm: {low: 1000.0, high: 4000.0}
  lubricant.dynamic_viscosity: {low: 0.1, high: 1.0, scale: log}
fixed:
  operating.force_z: 0.0
  bearing.diametral_clearance: 1.0e-5
"""


def test_toml_and_yaml_give_the_same_definition(tmp_path):
    (tmp_path / "a.toml").write_text(TOML)
    (tmp_path / "b.yaml").write_text(YAML)
    a, b = load_sweep(tmp_path / "a.toml"), load_sweep(tmp_path / "b.yaml")
    assert a == b
    assert a.paths == ("operating.speed_rpm", "lubricant.dynamic_viscosity")
    assert a.settings.dt == 5e-5 and a.settings.t_settle == pytest.approx(0.1)  # preset + override
    assert a.base_system.bearing.diametral_clearance == 1e-5
    assert a.base_operating.force_z == 0.0 and a.base_operating.force_x == 50.0
    assert a.n_cases() == 20
    assert a.parameters[1].unit == "Pa s"


def test_nested_toml_tables_mean_dotted_paths():
    nested = TOML.replace('[parameters."operating.speed_rpm"]', "[parameters.operating.speed_rpm]")
    assert parse_sweep_text(nested, "toml") == parse_sweep_text(TOML, "toml")


def test_round_trip_through_dict_and_with_design():
    s = parse_sweep_text(TOML, "toml")
    assert SweepDefinition.from_dict(s.to_dict()) == s
    t = s.with_design(seed=8, n_samples=12)
    assert (t.design.seed, t.design.n_samples) == (8, 12)
    assert t.fingerprint != s.fingerprint and s.with_design(seed=7).fingerprint == s.fingerprint


def test_per_friction_model_round_trips_and_changes_the_fingerprint():
    s = parse_sweep_text(TOML, "toml")
    assert "per_friction_model" not in s.to_dict()["design"]  # crossed sweeps keep their fingerprint
    d = s.to_dict()
    d["design"]["per_friction_model"] = True
    t = SweepDefinition.from_dict(d)
    assert t.design.per_friction_model and not s.design.per_friction_model
    assert t.to_dict()["design"] == {"kind": "lhs", "seed": 7, "n_samples": 10, "per_friction_model": True}
    assert SweepDefinition.from_dict(t.to_dict()) == t
    assert t.fingerprint != s.fingerprint and (t.n_points(), t.n_cases()) == (s.n_points(), s.n_cases())
    u = t.with_design(seed=8)
    assert u.design.per_friction_model and u.design.seed == 8
    toml = TOML.replace("n_samples = 10", "n_samples = 10\nper_friction_model = true")
    assert parse_sweep_text(toml, "toml") == t


@pytest.mark.parametrize(
    "changes, expected",
    [
        ({"nmae": "x"}, "nmae is not a known key"),
        ({"parameters": {"operating.sped_rpm": {"values": [1.0]}}}, "'operating.sped_rpm' is not a parameter"),
        (
            {"parameters": {"operating.speed_rpm": {"low": -10.0, "high": 100.0, "n": 3}}},
            'parameters."operating.speed_rpm".low = -10.0 is not allowed: operating.speed_rpm = -10.0 is out of range',
        ),
        (
            {"parameters": {"operating.speed_rpm": {"low": 2000.0, "high": 1000.0, "n": 3}}},
            'parameters."operating.speed_rpm".high = 1000.0 must exceed low = 2000.0',
        ),
        (
            {"parameters": {"operating.speed_rpm": {"low": 1000.0, "high": 2000.0}}},
            'parameters."operating.speed_rpm".n is missing',
        ),
        (
            {"parameters": {"bearing.diametral_clearance": {"values": [5e-6, 2e-3]}}},
            'parameters."bearing.diametral_clearance".values[1] = 0.002 is not allowed',
        ),
        (
            {"parameters": {"bearing.n_balls": {"low": 6, "high": 9, "n": 4}}},
            'parameters."bearing.n_balls" is an integer parameter',
        ),
        (
            {"parameters": {"lubricant.density": {"low": 0.0, "high": 900.0, "n": 2, "scale": "log"}}},
            "lubricant.density = 0.0 is out of range",
        ),
        (
            {"parameters": {"housing.damping": {"low": 0.0, "high": 900.0, "n": 2, "scale": "log"}}},
            "parameters.\"housing.damping\".low = 0.0 must be > 0 for scale = 'log'",
        ),
        ({"design": {"kind": "halton"}}, "design.kind = 'halton' is not a known design; known: grid, lhs, sobol"),
        ({"design": {"kind": "lhs", "seed": 1}}, "design.n_samples is missing"),
        ({"design": {"kind": "sobol", "n_samples": 8, "seed": -1}}, "design.seed = -1 must be an integer >= 0"),
        ({"design": {"kind": "grid", "n_samples": 8}}, "design.n_samples = 8 is only used by lhs/sobol"),
        (
            {"design": {"kind": "grid", "per_friction_model": True}},
            "design.per_friction_model = true is only allowed for the continuous designs (lhs, sobol); "
            "design.kind = 'grid'",
        ),
        (
            {"design": {"kind": "lhs", "n_samples": 4, "per_friction_model": "yes"}},
            "design.per_friction_model = 'yes' must be true or false",
        ),
        (
            {"design": {"kind": "lhs", "n_samples": 8}},
            'parameters."operating.speed_rpm".values is only used by the grid',
        ),
        (
            {"friction_models": ["skf", "coulomb"]},
            "friction_models contains 'coulomb', not a known name; known: none, palmgren, skf, analytical",
        ),
        ({"friction_models": []}, "friction_models = [] must be a non-empty list"),
        ({"spectra_channels": ["theta_z_ddot"]}, "spectra_channels contains 'theta_z_ddot'"),
        ({"settings": {"preset": "fast", "dt": 1.0}}, "settings is not allowed: settings.dt = 1.0 is out of range"),
        ({"settings": {"preset": "slow"}}, "settings.preset = 'slow' is not a known preset; known: paper, fast"),
        ({"settings": {"store_signals": True}}, "settings.store_signals is set by the top-level key"),
        ({"fixed": {"operating.speed_rpm": 100.0}}, 'parameters."operating.speed_rpm" is also in fixed'),
        ({"fixed": {"rotor.mass": "heavy"}}, "fixed.\"rotor.mass\" = 'heavy' must be a finite number"),
        ({"store_signals": "yes"}, "store_signals = 'yes' must be true or false"),
        ({"name": "two words"}, "name = 'two words' may only hold letters"),
        ({"parameter_set": "skf6205"}, "parameter_set = 'skf6205' is not a known parameter set; known: liu2021"),
    ],
)
def test_invalid_sweeps_name_the_field(changes, expected):
    with pytest.raises(SweepError) as err:
        tiny_sweep(**changes)
    assert expected in str(err.value)
    assert str(err.value).startswith("test sweep: ")


def test_integer_parameters_take_values():
    s = tiny_sweep(parameters={"bearing.n_balls": {"values": [7, 8.0]}})
    assert s.parameters[0].values == (7, 8) and all(isinstance(v, int) for v in s.parameters[0].values)
    assert list(design_points(s)["bearing.n_balls"]) == [7, 8]


def test_invalid_syntax_and_missing_files(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("name = [unclosed")
    with pytest.raises(SweepError, match="not valid TOML"):
        load_sweep(bad)
    with pytest.raises(
        FileNotFoundError,
        match="shipped: default, large-contact-loss, large-uniform, large, large100k, paper_load, paper_speed",
    ):
        load_sweep("paper_sped")


def test_shipped_sweeps_load_and_match_the_paper():
    assert set(shipped_sweeps()) >= {"paper_speed", "paper_load", "default", "large"}
    for name in shipped_sweeps():
        s = load_sweep(name)
        assert SweepDefinition.from_dict(s.to_dict()) == s
    speed = load_sweep("paper_speed")
    pts = design_points(speed)
    assert list(pts["operating.speed_rpm"]) == [1000.0 + 100.0 * k for k in range(31)]
    op = speed.base_operating
    assert (op.force_x, op.force_y, op.force_z) == (50.0, 50.0, 50.0)
    assert speed.settings.dt == 1e-5 and speed.friction_models == ("none", "palmgren", "skf", "analytical")
    load = load_sweep("paper_load.toml")
    assert list(design_points(load)["operating.force_x"]) == [25.0 + 5.0 * k for k in range(16)]
    assert load.base_operating.speed_rpm == 2000.0
    assert load_sweep("large").n_cases() == 10_000
    default, uniform, focus = (load_sweep(n) for n in ("default", "large-uniform", "large-contact-loss"))
    for s, seed, fz_high in ((uniform, 2024, 100.0), (focus, 2026, 20.0)):
        assert s.design.to_dict() == {"kind": "lhs", "seed": seed, "n_samples": 250, "per_friction_model": True}
        assert s.n_cases() == 1000 and s.friction_models == default.friction_models
        assert (s.settings, s.spectra_channels, s.fixed) == (default.settings, default.spectra_channels, default.fixed)
        box = {p.path: (p.low, p.high) for p in s.parameters}
        assert box == {**{p.path: (p.low, p.high) for p in default.parameters}, "operating.force_z": (0.0, fz_high)}
    assert 100 <= load_sweep("default").n_cases() <= 1000


def test_dict_without_parameters_is_one_point_per_model():
    d = tiny_dict()
    del d["parameters"]
    s = SweepDefinition.from_dict(d)
    assert s.n_cases() == 2


def test_union_sweep_widens_ranges_and_unites_friction_models():
    """Issue 9.5: rbs_data builds the union of training sweeps (and the fresh set over it)."""
    from rbs_data.sweep_ops import fresh_sweep, union_sweep

    lhs = {"kind": "lhs", "seed": 3, "n_samples": 4}
    a = tiny_sweep(
        name="a",
        design=lhs,
        friction_models=["none", "skf"],
        parameters={"operating.speed_rpm": {"low": 1000.0, "high": 2000.0}},
    )
    b = tiny_sweep(
        name="b",
        design={**lhs, "seed": 7},
        friction_models=["palmgren", "skf"],
        parameters={"operating.speed_rpm": {"low": 1500.0, "high": 3000.0, "scale": "log"}},
    )
    u = union_sweep([a, b])
    assert union_sweep([a]) is a
    assert u.name == "a-and-1-more" and u.design == a.design
    assert u.friction_models == ("none", "skf", "palmgren")
    assert (u.parameters[0].low, u.parameters[0].high, u.parameters[0].scale) == (1000.0, 3000.0, "linear")
    with pytest.raises(SweepError, match="parameters"):  # a grid loses its point counts
        union_sweep([tiny_sweep(name="g1"), tiny_sweep(name="g2")])
    used = [a.design.to_dict(), b.design.to_dict()]
    with pytest.raises(ValueError, match="design 'lhs' with seed 7 is the training set's own"):
        fresh_sweep(u, 6, seed=7, design="lhs", used_designs=used)
    fresh = fresh_sweep(u, 6, seed=7, design="sobol", used_designs=used)
    assert fresh.design.n_samples == 2 and fresh.friction_models == u.friction_models  # 6 / 3 models
    assert fresh_sweep(u, 6, used_designs=used).design.to_dict() == {"kind": "sobol", "seed": 4, "n_samples": 2}
