"""Conformance suite of the design/sampler plug-ins, parametrised over every design registered in
``rbs_data.designs.DESIGNS`` (issue 9.4): a newly registered design is tested here without anyone
writing a test for it. Design-specific structure (strata, balance, factorial order) is in
``test_data_designs.py``. Uses rbs_data read-only, through the ``Design`` interface."""

import numpy as np
import pytest

from rbs_data.cases import iter_cases
from rbs_data.designs import DESIGNS
from rbs_data.sweep import SweepDefinition
from tests.test_data_common import tiny_dict

N = 16
SEED = 11
PARAMETERS = {
    "operating.speed_rpm": (1000.0, 4000.0, "linear"),
    "operating.force_x": (25.0, 100.0, "linear"),
    "housing.damping": (10.0, 1000.0, "log"),
}


def sweep_for(name: str, seed: int = SEED, n: int = N) -> SweepDefinition:
    """A 3-parameter sweep for design ``name``: low/high with n_samples for a continuous design,
    n points per axis for the others."""
    cls = DESIGNS[name]
    if cls.continuous:
        design = {"kind": name, "seed": seed, "n_samples": n}
        params = {p: {"low": lo, "high": hi, "scale": sc} for p, (lo, hi, sc) in PARAMETERS.items()}
    else:
        design = {"kind": name}
        params = {
            p: {"low": lo, "high": hi, "n": k, "scale": sc}
            for (p, (lo, hi, sc)), k in zip(PARAMETERS.items(), (4, 2, 2))
        }
    return SweepDefinition.from_dict(tiny_dict(design=design, parameters=params), source=f"{name} conformance")


def points(name: str, block_size: int = 4096, **kw) -> np.ndarray:
    cls = DESIGNS[name]
    sweep = sweep_for(name, **kw)
    blocks = list(cls.blocks(sweep, block_size))
    assert all(0 < len(b) <= block_size and b.shape[1] == len(sweep.paths) for b in blocks)
    return np.concatenate(blocks).astype(float)


@pytest.mark.parametrize("name", sorted(DESIGNS))
def test_n_points_and_block_independence(name):
    """``n_points`` points in all, the same whatever the block size."""
    cls, sweep = DESIGNS[name], sweep_for(name)
    pts = points(name)
    assert len(pts) == cls.n_points(sweep) == (N if cls.continuous else 4 * 2 * 2)
    np.testing.assert_array_equal(points(name, block_size=5), pts)


@pytest.mark.parametrize("name", sorted(DESIGNS))
def test_points_lie_inside_the_bounds(name):
    pts = points(name)
    for j, (lo, hi, _) in enumerate(PARAMETERS.values()):
        assert np.all((pts[:, j] >= lo) & (pts[:, j] <= hi)), (name, j)
        if not DESIGNS[name].continuous:
            assert pts[:, j].min() == lo and pts[:, j].max() == hi  # a grid spans its end points


@pytest.mark.parametrize("name", sorted(DESIGNS))
def test_deterministic_under_a_seed(name):
    np.testing.assert_array_equal(points(name), points(name))
    if DESIGNS[name].continuous:
        assert not np.allclose(points(name), points(name, seed=SEED + 1))
        assert len(points(name, n=2 * N)) == 2 * N
        # distinct points: a sampler that repeats itself covers nothing
        assert len(np.unique(points(name), axis=0)) == N


@pytest.mark.parametrize("name", sorted(DESIGNS))
def test_case_ids_are_reproducible_and_distinct(name):
    sweep = sweep_for(name)
    ids = [c.case_id for c in iter_cases(sweep)]
    assert ids == [c.case_id for c in iter_cases(sweep_for(name))]
    assert len(set(ids)) == len(ids) == DESIGNS[name].n_points(sweep) * len(sweep.friction_models)
