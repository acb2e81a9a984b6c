"""Calibration groups (issue 12.3): the registry's conformance, the contact-loss grouping's physics,
and group-conditional split-conformal calibration of the ensemble.

Conformal rank: Vovk, Gammerman, Shafer, Algorithmic Learning in a Random World (2005), sec. 4.5
(Mondrian conformal predictors): the ceil((n + 1) level)-th smallest calibration error of each group
is that group's interval edge."""

from __future__ import annotations

import numpy as np
import pytest

from surrogates import calibration_groups as cg
from surrogates.models import EnsembleSurrogate
from surrogates.models.base import normal_quantile
from surrogates.models.ensemble import _stratified_holdout
from surrogates.synthetic import synthetic_dataset
from surrogates.targets import log_targets

from .test_surrogates_common import tiny_mlp

GROUPINGS = sorted(cg.CALIBRATION_GROUPINGS)
BOX = {  # the shipped "default" sweep's box (rbs_data sweep "default")
    "operating.speed_rpm": (1000.0, 4000.0),
    "operating.force_x": (25.0, 100.0),
    "operating.force_y": (25.0, 100.0),
    "operating.force_z": (0.0, 100.0),
}


def _rows(n: int, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    return {k: rng.uniform(lo, hi, n) for k, (lo, hi) in BOX.items()}


@pytest.fixture(scope="module")
def data():
    return synthetic_dataset(240, seed=4)


def test_conformal_factor_by_hand():
    z = np.arange(1, 11, dtype=np.float64)[:, None] / 10.0  # |z| = 0.1 ... 1.0
    assert cg.conformal_factor(z, 0.8, 2.0) == pytest.approx([0.9 / 2.0])  # k = ceil(11 * 0.8) = 9
    assert cg.conformal_factor(-z, 0.8, 1.0) == pytest.approx([0.9])  # the sign does not matter
    assert np.isnan(cg.conformal_factor(z[:3], 0.9, 1.0)).all()  # k = 4 > n = 3
    assert np.isnan(cg.conformal_factor(np.zeros((0, 2)), 0.9, 1.0)).all()


@pytest.mark.parametrize("name", GROUPINGS)
def test_grouping_conformance(name):
    """Every registered grouping: found by its name, labelled groups, row-wise int indices in range that
    do not depend on the other rows of the batch."""
    grouping = cg.get_grouping(name)
    assert grouping.name == name and len(grouping.groups) >= 2 and grouping.requires
    rows = _rows(12)
    g = grouping.assign(rows, 12)
    assert g.shape == (12,) and g.dtype == np.int64
    assert ((g >= 0) & (g < len(grouping.groups))).all()
    one_by_one = [int(grouping.assign({k: v[i : i + 1] for k, v in rows.items()}, 1)[0]) for i in range(3)]
    assert one_by_one == g[:3].tolist()


def test_unknown_grouping_lists_the_known_ones():
    with pytest.raises(ValueError, match="unknown calibration grouping 'nope'; known: .*contact_loss"):
        cg.get_grouping("nope")
    with pytest.raises(ValueError, match="calibration_groups: unknown calibration grouping"):
        EnsembleSurrogate(tiny_mlp(), n_members=2, calibration_groups="nope").fit(synthetic_dataset(40, seed=1))


def test_contact_loss_sets_in_below_an_axial_load_threshold():
    """Physics: with the radial loads fixed, raising the axial load F_z loads more balls (the axial
    preload plus F_z pushes every ball into contact, physics spec sec. 9): the static load zone spans
    the circle above some F_z and not below, one switch along F_z; at the box's corners the heavy radial,
    zero axial corner loses contact and the light radial, heavy axial one does not."""
    fz = np.linspace(0.0, 100.0, 41)
    g = cg.get_grouping("contact_loss").assign(
        {"operating.force_x": 100.0, "operating.force_y": 100.0, "operating.force_z": fz}, len(fz)
    )
    assert g[0] == 1 and g[-1] == 0
    assert np.count_nonzero(np.diff(g)) == 1


class _BySpeed(cg.CalibrationGrouping):
    """A test grouping: the slow half of the synthetic box against the fast half."""

    name = "test_by_speed"
    groups = ("slow", "fast")
    requires = ("operating.speed_rpm",)

    @classmethod
    def assign(cls, params, n):
        return np.broadcast_to((np.asarray(params["operating.speed_rpm"]) > 2500.0).astype(np.int64), (n,)).copy()


@pytest.fixture
def by_speed(monkeypatch):
    monkeypatch.setitem(cg.CALIBRATION_GROUPINGS, _BySpeed.name, _BySpeed)
    return _BySpeed.name


def test_each_group_hits_its_level_on_its_own_calibration_cases(data, by_speed):
    level = 0.8
    ens = EnsembleSurrogate(tiny_mlp(), n_members=3, calibration_fraction=0.3, level=level, calibration_groups=by_speed)
    ens.fit(data)
    sub = data.subset(_stratified_holdout(data, 0.3, 0))
    X = sub.input_frame()
    mean, std = ens.predict_log_std(X)
    raw = np.stack([m.predict_log(X) for m in ens.members_]).std(axis=0, ddof=1)
    fast = sub.frame["operating.speed_rpm"].to_numpy() > 2500.0
    np.testing.assert_allclose(std, raw * ens.group_factors_[fast.astype(int)])
    assert ens.group_cases_.tolist() == [int((~fast).sum()), int(fast.sum())]
    z = np.abs(log_targets(sub.frame, ens.target_names_) - mean) / std
    edge = normal_quantile(0.5 + level / 2)
    for group in (~fast, fast):
        n = int(group.sum())
        k = int(np.ceil((n + 1) * level))
        covered = (z[group] <= edge * (1 + 1e-12)).sum(axis=0)
        assert np.all(covered == k)
    assert not np.allclose(ens.group_factors_[0], ens.group_factors_[1])


def test_a_group_too_small_for_its_level_takes_the_pooled_scale(data, by_speed, monkeypatch):
    monkeypatch.setattr(_BySpeed, "assign", classmethod(lambda cls, p, n: (np.arange(n) < 2).astype(np.int64)))
    ens = EnsembleSurrogate(tiny_mlp(), n_members=2, calibration_fraction=0.3, calibration_groups=by_speed).fit(data)
    assert ens.group_cases_[1] == 2
    np.testing.assert_array_equal(ens.group_factors_[1], ens.calibration_factors_)
    assert not np.array_equal(ens.group_factors_[0], ens.calibration_factors_)


def test_grouping_needs_its_inputs_and_the_calibration():
    data = synthetic_dataset(120, seed=1)  # varies speed and F_z only
    frame = data.frame.drop(columns=["operating.force_z"])
    from surrogates.data import from_arrays

    meta = dict(data.metadata, inputs=["operating.speed_rpm"])
    speed_only = from_arrays(frame, data.spectra, data.frequencies, meta)
    with pytest.raises(ValueError, match="calibration_groups = 'contact_loss' needs one of the inputs"):
        EnsembleSurrogate(tiny_mlp(), n_members=2, calibration_groups="contact_loss").fit(speed_only)
    with pytest.raises(ValueError, match="needs calibrate=True"):
        EnsembleSurrogate(tiny_mlp(), n_members=2, calibrate=False, calibration_groups="contact_loss").fit(data)


def test_grouped_ensemble_round_trips(data, tmp_path):
    from surrogates.io import load_model

    ens = EnsembleSurrogate(tiny_mlp(), n_members=2, calibration_fraction=0.3, calibration_groups="contact_loss")
    ens.fit(data)
    ens.save(tmp_path / "m")
    back = load_model(tmp_path / "m")
    np.testing.assert_array_equal(back.group_factors_, ens.group_factors_)
    X = data.input_frame().iloc[:20]
    for a, b in zip(back.predict_log_std(X), ens.predict_log_std(X)):
        np.testing.assert_array_equal(a, b)


def test_a_calibration_set_replaces_the_split(data):
    """``fit(data, calibration_data=fresh)``: every member trains on all of ``data``; the scale is the
    conformal rank on ``fresh``."""
    fresh = synthetic_dataset(60, seed=9)
    level = 0.9
    ens = EnsembleSurrogate(tiny_mlp(), n_members=2, level=level).fit(data, calibration_data=fresh)
    assert ens.calibration_cases_ == 60 and all(m.n_train_cases_ == len(data) for m in ens.members_)
    mean, std = ens.predict_log_std(fresh.input_frame())
    z = np.abs(log_targets(fresh.frame, ens.target_names_) - mean) / std
    covered = (z <= normal_quantile(0.5 + level / 2) * (1 + 1e-12)).sum(axis=0)
    assert np.all(covered == int(np.ceil(61 * level)))
    with pytest.raises(ValueError, match="calibration_data given, but calibrate=False"):
        EnsembleSurrogate(tiny_mlp(), n_members=2, calibrate=False).fit(data, calibration_data=fresh)
