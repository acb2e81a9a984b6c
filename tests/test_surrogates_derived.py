"""Derived physics features: the lever-rule load ratios by hand, their scaling, and the error paths."""

import numpy as np
import pytest

from solver.parameter_sets import liu2021
from solver.params import flatten
from surrogates import load_model, make_model, save_model
from surrogates.data import from_arrays
from surrogates.derived import DERIVED_FEATURES, BearingLoadRatio, get_derived
from surrogates.features import FeatureSpec

LOADS = ("operating.force_x", "operating.force_y", "operating.force_z")


def liu_fixed():
    """Every parameter of the liu2021 set as the (path, value) pairs a dataset would record as fixed."""
    return tuple((k, float(v)) for k, v in flatten(liu2021()).items() if isinstance(v, (int, float)))


def test_load_ratio_by_hand_for_the_paper_rotor():
    """Lever rule on the liu2021 rotor (physics spec section 4: l1 = 0.0875 m, l2 = 0.1275 m, load at
    l = 0.174 m from the left bearing, m = 3.5 kg, g = 9.81 m/s² along +x, 20 N preload).
    F = (50, 40, 10) N: the load sits a_F = 0.0865 m from the COG, so the right bearing carries
    (0.0865 + 0.0875) / 0.215 = 0.80930 of it and 0.0875 / 0.215 = 0.40698 of the 34.335 N weight:
    R_right = |(0.80930*50 + 0.40698*34.335, 0.80930*40)| = |(54.439, 32.372)| = 63.337 N;
    R_left = |(0.19070*50 + 0.59302*34.335, 0.19070*40)| = |(29.897, 7.628)| = 30.855 N; A = 30 N."""
    params = dict(liu_fixed())
    params = {k: np.array([v]) for k, v in params.items()}
    params.update(
        {
            "operating.force_x": np.array([50.0]),
            "operating.force_y": np.array([40.0]),
            "operating.force_z": np.array([10.0]),
        }
    )
    got = BearingLoadRatio.compute(params)
    np.testing.assert_allclose(got, [[30.855 / 30.0, 63.337 / 30.0]], rtol=2e-4)


def test_nonpositive_axial_load_is_an_error_not_a_clamp():
    params = {k: np.array([v]) for k, v in liu_fixed()}
    params.update(
        {
            "operating.force_x": np.array([50.0]),
            "operating.force_y": np.array([40.0]),
            "operating.force_z": np.array([-25.0]),
        }
    )
    with pytest.raises(ValueError, match="positive net axial load.*-5 N"):
        BearingLoadRatio.compute(params)


def test_unknown_derived_feature_lists_the_known_ones():
    with pytest.raises(ValueError, match="unknown derived feature 'nope'.*bearing_load_ratio"):
        get_derived("nope")
    assert "bearing_load_ratio" in DERIVED_FEATURES


def loads_data(n=64, fixed=True):
    rng = np.random.default_rng(0)
    frame = {
        "operating.force_x": rng.uniform(25, 100, n),
        "operating.force_y": rng.uniform(25, 100, n),
        "operating.force_z": rng.uniform(0, 100, n),
        "friction_model": ["none"] * n,
    }
    if fixed:
        for k, v in liu_fixed():
            if k not in frame:
                frame[k] = np.full(n, v)
    ratio = BearingLoadRatio.compute(
        {k: np.asarray(v) for k, v in frame.items() if k != "friction_model"}
        | {k: np.full(n, v) for k, v in liu_fixed() if k not in frame}
    )
    frame["rms_theta_x_ddot"] = np.exp(ratio[:, 1])
    import pandas as pd

    meta = {
        "inputs": list(LOADS),
        "parameter_ranges": {
            "operating.force_x": [25, 100],
            "operating.force_y": [25, 100],
            "operating.force_z": [0, 100],
        },
        "input_columns": list(LOADS) + ([k for k, _ in liu_fixed() if k not in LOADS] if fixed else []),
    }
    return from_arrays(pd.DataFrame(frame), None, None, meta)


def test_auto_uses_the_ratio_when_the_data_can_feed_it_and_scales_it_over_the_box():
    data = loads_data()
    spec = FeatureSpec.from_data(data, derived="auto")
    assert spec.derived == ("bearing_load_ratio",)
    assert spec.derived_names == ("load_ratio_left", "load_ratio_right")
    x = spec.transform(data.frame)
    assert x.shape == (len(data), spec.n_features) == (len(data), 3 + 1 + 2)
    assert np.all(np.abs(x[:, -2:]) <= 1.0 + 1e-6)  # the box range bounds every in-range case
    # the scale comes from the declared box, not from the sample: a subset gets the same spec
    assert FeatureSpec.from_data(data.subset(np.arange(5)), derived="auto") == spec
    assert FeatureSpec.from_dict(spec.to_dict()) == spec


def test_auto_without_the_rotor_parameters_uses_none_but_naming_it_fails():
    data = loads_data(fixed=False)
    assert FeatureSpec.from_data(data, derived="auto").derived == ()
    with pytest.raises(ValueError, match="bearing_load_ratio.*needs the parameter.*rotor.mass"):
        FeatureSpec.from_data(data, derived=("bearing_load_ratio",))


def test_model_with_derived_features_round_trips_and_rejects_bad_names(tmp_path):
    data = loads_data()
    m = make_model("mlp", hidden=(8,), max_epochs=5, progress=False, spectra=False).fit(data)
    assert m.feature_spec_.derived == ("bearing_load_ratio",)
    save_model(m, tmp_path / "m")
    np.testing.assert_array_equal(load_model(tmp_path / "m").predict(data.frame), m.predict(data.frame))
    with pytest.raises(ValueError, match=r"MLPSurrogate.derived_features = \['ratio'\]"):
        make_model("mlp", derived_features=["ratio"]).fit(data)
    assert make_model("gp").derived_features is None  # baselines see the operating conditions only


def test_lever_rule_balances_forces_and_moments():
    """solver.load_sharing (the one lever rule, used by the feature): the support reactions cancel the
    load and the weight, and their moments about the COG cancel the load's (simply supported rotor)."""
    from solver.load_sharing import radial_bearing_loads, support_reactions

    rng = np.random.default_rng(1)
    fx, fy, wx, wy = (rng.uniform(-100, 100, 50) for _ in range(4))
    a_l, a_r, a_f = -rng.uniform(0.05, 0.1, 50), rng.uniform(0.05, 0.15, 50), rng.uniform(-0.1, 0.2, 50)
    (lx, ly), (rx, ry) = support_reactions(fx, fy, wx, wy, a_l, a_r, a_f)
    np.testing.assert_allclose(lx + rx + fx + wx, 0, atol=1e-9)
    np.testing.assert_allclose(ly + ry + fy + wy, 0, atol=1e-9)
    np.testing.assert_allclose(a_l * lx + a_r * rx + a_f * fx, 0, atol=1e-9)
    np.testing.assert_allclose(a_l * ly + a_r * ry + a_f * fy, 0, atol=1e-9)
    left, right = radial_bearing_loads(fx, fy, wx, wy, a_l, a_r, a_f)
    np.testing.assert_allclose((left, right), (np.hypot(lx, ly), np.hypot(rx, ry)))


# -- the quasi-static feature set (issue 12.4) ------------------------------------------------------


def with_speed(data, speed=3000.0):
    """``data`` with the shaft speed recorded as a fixed parameter (as every rbs_data dataset has it)."""
    frame = data.frame.assign(**{"operating.speed_rpm": speed})
    meta = dict(data.metadata) | {"input_columns": list(data.metadata["input_columns"]) + ["operating.speed_rpm"]}
    return from_arrays(frame, None, None, meta)


def test_every_registered_feature_set_feeds_a_spec_and_a_model(monkeypatch):
    """Conformance over the registry: each derived feature set, named explicitly, gives finite scaled
    columns in [-1, 1] for in-box rows, its declared names, and a spec that round-trips."""
    import surrogates.quasi_static as qs

    monkeypatch.setattr(qs, "TABLE_NODES", 27)  # 3 nodes per load axis: a tiny emulator
    qs._table.cache_clear()
    data = with_speed(loads_data(n=16))
    for name, cls in DERIVED_FEATURES.items():
        spec = FeatureSpec.from_data(data, derived=(name,))
        assert spec.derived_names == cls.names
        x = spec.transform(data.frame)
        assert np.isfinite(x).all() and np.all(np.abs(x[:, -len(cls.names) :]) <= 1 + 1e-9)
        assert FeatureSpec.from_dict(spec.to_dict()) == spec
    qs._table.cache_clear()


def test_quasi_static_is_offered_not_automatic():
    data = with_speed(loads_data(n=8))
    assert "quasi_static" in DERIVED_FEATURES and not get_derived("quasi_static").auto
    assert "quasi_static" not in FeatureSpec.from_data(data, derived="auto").derived


def test_quasi_static_emulator_is_exact_on_its_nodes_and_clamps_outside(monkeypatch):
    """At a grid node the emulated features are the exact ones; outside the box they are those of the
    nearest face (clamped), never an extrapolation."""
    import surrogates.quasi_static as qs
    from surrogates.derived import Box

    monkeypatch.setattr(qs, "TABLE_NODES", 27)
    qs._table.cache_clear()
    fixed = liu_fixed() + (("operating.speed_rpm", 3000.0),)
    box = Box(LOADS, (25.0, 25.0, 0.0), (100.0, 100.0, 100.0), fixed)
    node = {"operating.force_x": np.array([62.5, 150.0]), "operating.force_y": np.array([25.0, 25.0]),
            "operating.force_z": np.array([100.0, 100.0])}  # fmt: skip
    emu = qs.QuasiStatic.compute_in_box(dict(fixed) | node, box)
    exact = qs.QuasiStatic.compute(dict(fixed) | {k: v[:1] for k, v in node.items()})
    np.testing.assert_allclose(emu[0], exact[0], rtol=1e-9)
    corner = qs.QuasiStatic.compute(dict(fixed) | {k: np.array([v]) for k, v in zip(LOADS, (100.0, 25.0, 100.0))})
    np.testing.assert_allclose(emu[1], corner[0], rtol=1e-9)
    qs._table.cache_clear()
