"""Designs: reproducible from their seed, in range, with their defining structure."""

from __future__ import annotations

import numpy as np
import pytest

from rbs_data.designs import DESIGNS, Grid, design_points, get_design
from tests.test_data_common import tiny_sweep


def lhs_sweep(kind="lhs", n=20, seed=3):
    return tiny_sweep(
        design={"kind": kind, "seed": seed, "n_samples": n},
        parameters={
            "operating.speed_rpm": {"low": 1000.0, "high": 4000.0},
            "operating.force_x": {"low": 25.0, "high": 100.0},
            "rotor.mass": {"low": 1.0, "high": 100.0, "scale": "log"},
        },
    )


@pytest.mark.parametrize("kind", ["lhs", "sobol"])
def test_random_designs_are_reproducible_from_their_seed(kind):
    s = lhs_sweep(kind, n=16)
    a, b = design_points(s), design_points(s)
    np.testing.assert_array_equal(a.to_numpy(), b.to_numpy())
    c = design_points(s, seed=4)
    assert not np.allclose(a.to_numpy(), c.to_numpy())
    assert len(design_points(s, n=32)) == 32
    for p in s.parameters:
        assert a[p.path].between(p.low, p.high).all()


def test_lhs_puts_one_point_in_each_stratum():
    n = 20
    pts = design_points(lhs_sweep(n=n))
    for path, lo, hi in (("operating.speed_rpm", 1000.0, 4000.0), ("operating.force_x", 25.0, 100.0)):
        strata = np.floor((pts[path].to_numpy() - lo) / (hi - lo) * n).astype(int)
        assert sorted(strata) == list(range(n))
    # log scale: strata equal in log space
    logs = np.log(pts["rotor.mass"].to_numpy())
    strata = np.floor((logs - np.log(1.0)) / (np.log(100.0) - np.log(1.0)) * n).astype(int)
    assert sorted(strata) == list(range(n))


def test_sobol_is_balanced_for_a_power_of_two():
    pts = design_points(lhs_sweep("sobol", n=16))
    half = pts["operating.speed_rpm"] < 2500.0
    assert half.sum() == 8  # a (t, m, s)-net puts half the points in each half of every axis


def test_grid_is_the_full_factorial_in_order():
    s = tiny_sweep(
        parameters={
            "operating.speed_rpm": {"values": [1000.0, 2000.0]},
            "housing.damping": {"low": 10.0, "high": 1000.0, "n": 3, "scale": "log"},
        }
    )
    pts = design_points(s)
    assert Grid.n_points(s) == 6 and s.n_cases() == 12
    assert pts.values.tolist() == [
        [1000.0, 10.0],
        [1000.0, 100.0],
        [1000.0, 1000.0],
        [2000.0, 10.0],
        [2000.0, 100.0],
        [2000.0, 1000.0],
    ]
    lin = tiny_sweep(parameters={"operating.force_x": {"low": 25.0, "high": 100.0, "n": 4}})
    assert design_points(lin)["operating.force_x"].tolist() == [25.0, 50.0, 75.0, 100.0]


def test_grid_streams_in_blocks():
    s = tiny_sweep(
        parameters={
            "operating.speed_rpm": {"low": 1000.0, "high": 2000.0, "n": 11},
            "operating.force_x": {"low": 25.0, "high": 100.0, "n": 7},
        }
    )
    blocks = list(Grid.blocks(s, block_size=10))
    assert [len(b) for b in blocks] == [10] * 7 + [7]
    np.testing.assert_array_equal(np.concatenate(blocks).astype(float), design_points(s).to_numpy())


def test_registry_lists_known_designs():
    assert set(DESIGNS) == {"grid", "lhs", "sobol"}
    with pytest.raises(KeyError, match="unknown design 'halton'; known: grid, lhs, sobol"):
        get_design("halton")


def per_model_sweep(kind="lhs", n=20, seed=3, models=("none", "palmgren", "skf")):
    s = lhs_sweep(kind, n=n, seed=seed)
    d = s.to_dict()
    d["design"]["per_friction_model"] = True
    d["friction_models"] = list(models)
    return type(s).from_dict(d, source="test sweep")


@pytest.mark.parametrize("kind", ["lhs", "sobol"])
def test_per_friction_model_gives_each_model_its_own_points(kind):
    from rbs_data.cases import iter_cases
    from rbs_data.designs import friction_model_seed

    s = per_model_sweep(kind, n=16)
    assert s.n_points() == 16 and s.n_cases() == 48  # n_samples per model
    pts = design_points(s)
    assert list(pts.columns) == list(s.paths) + ["friction_model"]
    assert list(pts["friction_model"]) == [m for m in s.friction_models for _ in range(16)]
    np.testing.assert_array_equal(pts.to_numpy(), design_points(s).to_numpy())  # deterministic
    by_model = {m: g[list(s.paths)].to_numpy() for m, g in pts.groupby("friction_model")}
    for a in s.friction_models:
        for p in s.parameters:
            col = pts.loc[pts["friction_model"] == a, p.path]
            assert col.between(p.low, p.high).all()
        for b in s.friction_models:
            if a < b:
                assert not np.isin(by_model[a], by_model[b]).any(), (a, b)
    # model i's points are the plain design drawn with the derived seed, which is not seed + i
    plain = lhs_sweep(kind, n=16)
    for i, m in enumerate(s.friction_models):
        derived = friction_model_seed(3, i)
        assert derived not in (3, 3 + i)
        np.testing.assert_array_equal(by_model[m], design_points(plain, seed=derived).to_numpy())
        assert not np.isin(by_model[m], design_points(plain, seed=3 + i).to_numpy()).any()
    assert "friction_model" not in design_points(plain).columns
    # the cases are each model's own points, every point once
    cases = list(iter_cases(s))
    assert len(cases) == 48 and len({c.case_id for c in cases}) == 48
    for m in s.friction_models:
        got = sorted(tuple(c.updates[p] for p in s.paths) for c in cases if c.friction_model == m)
        assert got == sorted(map(tuple, by_model[m].tolist()))


def test_lhs_stratification_holds_per_friction_model():
    n = 20
    pts = design_points(per_model_sweep(n=n))
    for _, g in pts.groupby("friction_model"):
        for path, lo, hi in (("operating.speed_rpm", 1000.0, 4000.0), ("operating.force_x", 25.0, 100.0)):
            strata = np.floor((g[path].to_numpy() - lo) / (hi - lo) * n).astype(int)
            assert sorted(strata) == list(range(n))
        logs = np.log(g["rotor.mass"].to_numpy())
        strata = np.floor(logs / np.log(100.0) * n).astype(int)
        assert sorted(strata) == list(range(n))


def test_per_friction_model_seed_and_sample_overrides():
    s = per_model_sweep(n=8)
    other = design_points(s, seed=4)
    assert len(other) == 24 and not np.isin(other["operating.speed_rpm"], design_points(s)["operating.speed_rpm"]).any()
    assert len(design_points(s, n=5)) == 15


def test_design_points_take_a_definition_not_a_file():
    """Issue 9.5: designs do not load sweep files (the caller does, with rbs_data.load_sweep)."""
    with pytest.raises(TypeError, match="needs a SweepDefinition, got str; load a sweep file"):
        design_points("paper_speed")
