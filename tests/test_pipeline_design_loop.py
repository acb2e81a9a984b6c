"""Design loop: grid statuses against a hand-computed surrogate, check selection, solver checks, errors."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from pipelines.config import DesignLoopConfig
from pipelines.design_loop import (
    check_request,
    choose_checks,
    operating_map,
    plot_region,
    run_design_loop,
    solver_checks,
)
from surrogates import FeatureSpec

SPEED, FZ = "operating.speed_rpm", "operating.force_z"
SD = 0.1  # ln-space standard deviation of the fake model
OFFSET = {"none": 0.0, "skf": 0.5}


class FakeModel:
    """ln y = ln(1e-3) + (n - 2000)/1000 - F_z/20 + offset(model), with sd 0.1 in ln y."""

    architecture = "fake"
    supports_std = True
    target_names_ = ("rms_theta_x_ddot", "ptp_theta_x_ddot")
    feature_spec_ = FeatureSpec((SPEED, FZ), (1000.0, 0.0), (3000.0, 40.0), ("none", "skf"))

    def predict_log_std(self, X, extrapolation="warn"):
        self.feature_spec_.check(X, extrapolation)
        mu = (
            math.log(1e-3)
            + (X[SPEED].to_numpy() - 2000) / 1000
            - X[FZ].to_numpy() / 20
            + X["friction_model"].map(OFFSET).to_numpy()
        )
        mean = np.stack([mu, mu + 1.0], axis=1)
        return mean, np.full_like(mean, SD)


def loop(**kw) -> DesignLoopConfig:
    base = dict(
        enabled=True,
        model=None,
        target="rms_theta_x_ddot",
        limit=1e-3,
        load=FZ,
        speed_points=3,
        load_points=3,
        level=0.9,
        fixed=(),
        n_check=2,
    )
    base.update(kw)
    return DesignLoopConfig(**base)


def test_statuses_match_hand_computation():
    region = operating_map(FakeModel(), loop())
    np.testing.assert_allclose(region.speeds, [1000, 2000, 3000])
    np.testing.assert_allclose(region.loads, [0, 20, 40])
    # d = (n - 2000)/1000 - F_z/20 + offset; safe if d + 1.645 SD < 0, unsafe if d - 1.645 SD > 0
    want = {"none": [[1, 0, -1], [1, 1, 0], [1, 1, 1]], "skf": [[1, -1, -1], [1, 1, -1], [1, 1, 1]]}
    for m, w in want.items():
        np.testing.assert_array_equal(region.status(m), w)
    f = region.fractions()
    assert f["none"] == pytest.approx({"safe": 6 / 9, "uncertain": 2 / 9, "unsafe": 1 / 9})
    assert f["skf"] == pytest.approx({"safe": 6 / 9, "uncertain": 0.0, "unsafe": 3 / 9})
    assert region.median["none"][1, 2] == pytest.approx(1e-3)  # d = 0 at (20 N, 3000 r/min)
    z = 1.6448536269514722
    assert region.upper["none"][1, 2] == pytest.approx(1e-3 * math.exp(z * SD))
    assert region.lower["skf"][0, 0] == pytest.approx(1e-3 * math.exp(-0.5 - z * SD))  # d = -1 + 0.5


def test_checks_straddle_the_boundary():
    region = operating_map(FakeModel(), loop())
    cells = choose_checks(region, 2)
    assert cells == choose_checks(region, 2)  # seeded
    for m in ("none", "skf"):
        mine = [region.status(m)[li, si] for mm, li, si in cells if mm == m]
        assert len(mine) == 2 and 1 in mine and any(s != 1 for s in mine)


def test_request_errors_name_the_problem():
    model = FakeModel()
    with pytest.raises(ValueError, match="target = 'rms_rotor_x_ddot' is not predicted"):
        check_request(model, loop(target="rms_rotor_x_ddot"))
    with pytest.raises(ValueError, match=r"load = 'operating.force_x' must be an input .*operating.force_z"):
        check_request(model, loop(load="operating.force_x"))
    no_std = FakeModel()
    no_std.supports_std = False
    with pytest.raises(ValueError, match="no uncertainty"):
        check_request(no_std, loop())
    with pytest.raises(ValueError, match="fixed 'operating.force_y' is not an input"):
        check_request(model, loop(fixed=(("operating.force_y", 50.0),)))
    assert check_request(model, loop()) == {}


def test_middle_of_range_for_unfixed_inputs():
    model = FakeModel()
    model.feature_spec_ = FeatureSpec(
        (SPEED, FZ, "operating.force_x"), (1000.0, 0.0, 20.0), (3000.0, 40.0, 80.0), ("none", "skf")
    )
    assert check_request(model, loop()) == {"operating.force_x": 50.0}
    with pytest.raises(ValueError, match=r"outside the training range \[20, 80\]"):
        check_request(model, loop(fixed=(("operating.force_x", 90.0),)))


def test_solver_checks_match_direct_runs():
    import rbs_data
    import solver

    sweep = rbs_data.SweepDefinition.from_dict(
        {
            "name": "dl",
            "friction_models": ["none", "skf"],
            "settings": {"preset": "fast", "dt": 5e-5, "t_end": 0.15, "t_settle": 0.05},
            "design": {"kind": "lhs", "seed": 1, "n_samples": 4},
            "parameters": {SPEED: {"low": 1000.0, "high": 3000.0}, FZ: {"low": 0.0, "high": 40.0}},
            "fixed": {"operating.force_x": 60.0},
        }
    )
    region = operating_map(FakeModel(), loop())
    rows = solver_checks(region, sweep, [("skf", 1, 2)])
    assert len(rows) == 1
    r = rows.iloc[0]
    direct = solver.simulate(
        solver.liu2021(),
        solver.OperatingPoint(speed_rpm=3000.0, force_x=60.0, force_z=20.0),
        friction="skf",
        settings=sweep.settings,
    )
    assert r["solver"] == pytest.approx(direct.scalars["rms_theta_x_ddot"], rel=1e-12)
    assert r[SPEED] == 3000.0 and r[FZ] == 20.0 and r["predicted_region"] == "unsafe"
    assert r["agrees"] == (r["solver"] > 1e-3)
    assert r["rel_error"] == pytest.approx(abs(r["predicted"] - r["solver"]) / r["solver"])


def test_run_design_loop_writes_map(tmp_path):
    summary = run_design_loop(FakeModel(), loop(n_check=0, speed_points=5, load_points=4), None, tmp_path)
    assert (tmp_path / "region.png").stat().st_size > 10_000
    assert summary["grid"] == [4, 5] and summary["checks"] == []
    assert summary["metrics"]["safe_fraction.none"] == pytest.approx(summary["fractions"]["none"]["safe"])
    assert pd.read_json(tmp_path / "region.json", typ="series")["limit"] == 1e-3


def test_plot_marks_checks(tmp_path):
    region = operating_map(FakeModel(), loop())
    checks = pd.DataFrame(
        [{"friction_model": "none", SPEED: 2000.0, FZ: 20.0, "solver_below_limit": True, "agrees": True}]
    )
    assert plot_region(region, tmp_path / "r.png", checks).is_file()
