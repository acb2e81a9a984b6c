"""Adaptive sampling (issue 12.1): acquisition registry, batch selection, the loop's resume and budgets."""

from __future__ import annotations

import numpy as np
import pytest

from surrogates.acquisition import InputScaler, get_acquisition, nearest_distance, select_batch

SWEEP = """
name = "tinyadaptive"
friction_models = ["none", "skf"]
[settings]
preset = "fast"
dt = 5e-5
t_end = 0.12
t_settle = 0.04
[design]
kind = "lhs"
seed = 3
n_samples = 4
[parameters."operating.speed_rpm"]
low = 1500.0
high = 3500.0
[parameters."operating.force_z"]
low = 0.0
high = 60.0
"""

CONFIG = """
name = "tinyadaptive"
[data]
sweep = "sweep.toml"
[evaluation]
n_cases = 4
seed = 4
[[models]]
name = "gp"
architecture = "gp"
[design_loop]
enabled = false
[adaptive]
enabled = true
initial = 4
batch = 2
max_cases = 8
holdout = 4
candidates = 32
[execution]
workers = 0
progress = false
"""


class Kill(BaseException):
    """Stands for kill -9: not an Exception, so nothing on the way records it as a failed case."""


@pytest.fixture()
def tiny(tmp_path):
    from pipelines.config import load_config

    (tmp_path / "sweep.toml").write_text(SWEEP)
    (tmp_path / "c.toml").write_text(CONFIG)
    return load_config(tmp_path / "c.toml"), tmp_path


def make_loop(cfg, root, **overrides):
    from dataclasses import replace

    from pipelines.adaptive_loop import AdaptiveLoop
    from pipelines.stages.adaptive import uncertain_model

    a = replace(cfg.adaptive, **overrides)
    return AdaptiveLoop(
        a,
        cfg.train_sweep(),
        uncertain_model(cfg),
        cfg.evaluation.targets,
        root,
        gen_kwargs={"workers": 0, "progress": False},
    )


@pytest.fixture()
def solver_calls(monkeypatch):
    """Counts the cases the solver simulates (the worker's batched call, in this process)."""
    import rbs_data.worker as worker

    calls = {"n": 0, "kill_after": None}
    real = worker.solver.simulate_batch

    def counting(items, settings):
        if calls["kill_after"] is not None and calls["n"] >= calls["kill_after"]:
            raise Kill()
        calls["n"] += len(items)
        return real(items, settings)

    monkeypatch.setattr(worker.solver, "simulate_batch", counting)
    return calls


def test_unknown_acquisition_lists_the_known_ones():
    with pytest.raises(KeyError, match=r"unknown acquisition .ucb.; known: random, spread, spread_all, spread_d"):
        get_acquisition("ucb")


def test_config_refuses_an_unknown_acquisition_and_a_model_without_uncertainty(tiny):
    from pipelines.config import ConfigError, PipelineConfig

    cfg, _ = tiny
    d = cfg.to_dict()
    d["adaptive"]["acquisition"] = "ucb"
    with pytest.raises(ConfigError, match=r"adaptive.acquisition = 'ucb' is not a known acquisition; known: random"):
        PipelineConfig.from_dict(d)
    d["adaptive"].update(acquisition="spread", max_cases=2)
    with pytest.raises(ConfigError, match=r"adaptive.max_cases = 2 must be an integer in \[4, 1000000\]"):
        PipelineConfig.from_dict(d)
    d["adaptive"]["max_cases"] = 8
    d["models"].append({"name": "hgb", "architecture": "hgb", "params": {}})
    d["adaptive"]["model"] = "hgb"
    with pytest.raises(ConfigError, match=r"adaptive.model = 'hgb' gives no uncertainty; .* one of: gp"):
        PipelineConfig.from_dict(d)


def test_batch_points_are_kept_apart_more_than_the_best_scores_alone():
    """A smooth score peaked in one corner: the top-k by score crowd there; max-min selection spreads
    the batch (every pairwise distance > 0, the closest pair farther apart than top-k or random picks)."""
    rng = np.random.default_rng(0)
    pts = rng.random((2000, 2))
    scores = np.exp(-((pts - 0.2) ** 2).sum(1) / 0.1)
    k = 16

    def min_pair(idx):
        p = pts[idx]
        d = np.sqrt(((p[:, None] - p[None]) ** 2).sum(-1))
        return d[np.triu_indices(len(idx), 1)].min()

    chosen = select_batch(scores, pts, k, pool_factor=8)
    assert len(set(chosen.tolist())) == k and chosen[0] == int(np.argmax(scores))
    pool = np.argsort(-scores)[: 8 * k]
    assert set(chosen.tolist()) <= set(pool.tolist())  # only high-acquisition candidates
    topk = np.argsort(-scores)[:k]
    randoms = [min_pair(rng.choice(len(pts), k, replace=False)) for _ in range(50)]
    assert min_pair(chosen) > 0
    assert min_pair(chosen) > min_pair(topk) and min_pair(chosen) > np.median(randoms)
    # existing training points push the batch away from them
    near = select_batch(scores, pts, k, existing=pts[chosen], pool_factor=8)
    assert nearest_distance(pts[near[1:]], pts[chosen]).min() > 0


def test_input_scaler_maps_the_box_to_the_unit_cube_and_models_one_hot():
    import pandas as pd

    sc = InputScaler({"a": (0.0, 10.0), "b": (1.0, 100.0)}, ["none", "skf"], log=["b"])
    x = sc.transform(pd.DataFrame({"a": [0.0, 10.0], "b": [1.0, 100.0], "friction_model": ["none", "skf"]}))
    np.testing.assert_allclose(x, [[0, 0, 1, 0], [1, 1, 0, 1]])


def _all_ids(root):
    import rbs_data

    ids = []
    for d in sorted(root.glob("round-*")) + [root / "holdout"]:
        if (d / "manifest.json").exists() or any(d.glob("**/*.parquet")):
            ids += rbs_data.read_dataset(d, status="all", spectra=False).frame["case_id"].tolist()
    return ids


def test_a_round_resumes_after_an_interruption_without_computing_a_case_twice(tiny, solver_calls, monkeypatch):
    """Killed between rounds (after round 1's record) and then inside round 2's generation: the reruns
    finish with the cases of an uninterrupted run, each simulated once."""
    from pipelines import adaptive_loop

    cfg, tmp = tiny
    root = tmp / "adaptive"
    loop = make_loop(cfg, root)

    def kill_after_round_1(rec):
        if rec.round == 1:
            raise Kill()

    loop.on_round = kill_after_round_1
    with pytest.raises(Kill):
        loop.run()
    first = solver_calls["n"]
    assert first == 4 + 4 + 2  # holdout, initial, round 1
    assert (root / "round-002" / "points.json").is_file()  # round 2 was planned before the kill
    solver_calls["kill_after"] = first  # round 2's first solver call dies (its dataset opened, batch read)
    with pytest.raises(Kill):
        make_loop(cfg, root).run()
    fits = []
    real_fit = adaptive_loop.fit_model
    monkeypatch.setattr(adaptive_loop, "fit_model", lambda *a, **k: fits.append(1) or real_fit(*a, **k))
    solver_calls["kill_after"] = None
    out = make_loop(cfg, root).run()
    ids = _all_ids(root)
    assert solver_calls["n"] == len(ids) == len(set(ids)) == 4 + 8  # every case once
    assert [r.n_cases for r in out.records] == [4, 6, 8] and out.records[-1].stop.startswith("max_cases")
    assert len(fits) == 1  # rounds 0 and 1 were not retrained
    again = make_loop(cfg, root).run()  # a finished loop: no solver run, no fit
    assert solver_calls["n"] == 12 and len(fits) == 1 and again.trained == 0
    assert [r.to_dict() for r in again.records] == [r.to_dict() for r in out.records]


def test_the_loop_stops_on_its_case_and_wall_time_budgets(tiny, solver_calls):
    cfg, tmp = tiny
    out = make_loop(cfg, tmp / "a", max_cases=6, compare=True).run()
    assert [r.n_cases for r in out.records] == [4, 6] and "max_cases (6 >= 6)" in out.records[-1].stop
    # the space-filling curve continues the initial design's Sobol sequence: its first 4 cases are round 0's
    import rbs_data

    ids = lambda d: set(rbs_data.read_dataset(tmp / "a" / d, spectra=False).frame["case_id"])  # noqa: E731
    assert ids("round-000") < ids("spacefill") and len(ids("spacefill")) == 6
    assert [s["n_cases"] for s in out.spacefill] == [4, 6]
    out = make_loop(cfg, tmp / "b", max_wall_s=1e-9).run()
    assert len(out.records) == 1 and out.records[0].stop.startswith("max_wall_s")
    assert out.records[0].n_planned_next == 0 and not (tmp / "b" / "round-001").exists()


def test_the_loop_stops_when_the_held_out_error_stops_improving(tiny):
    from pipelines.adaptive_loop import RoundRecord

    cfg, tmp = tiny
    loop = make_loop(cfg, tmp / "c", patience=1, min_improvement=0.1, max_cases=100)
    hist = [RoundRecord(0, 4, {"p95_rel_error": 0.5})]
    assert loop._stop(hist, {"p95_rel_error": 0.4}, 6, 0.0) == ""  # 20 % better
    assert "no improvement" in loop._stop(hist, {"p95_rel_error": 0.46}, 6, 0.0)  # 8 % < 10 %


ENSEMBLE = """
[[models]]
name = "ens"
architecture = "ensemble"
[models.params]
n_members = 2
[models.params.estimator]
architecture = "mlp"
hidden = [8]
max_epochs = 20
patience = 20
"""


def test_the_calibration_set_is_fresh_and_calibrates_the_loops_ensemble(tmp_path, solver_calls):
    """``[adaptive] calibration``: fresh cases, made once (resume computes none again), on which the
    loop's ensemble is calibrated while its members train on every round's case; the train stage's
    fingerprint of a model that takes a calibration set includes it, of one that does not, not."""
    import rbs_data
    from pipelines.config import load_config
    from pipelines.results import DatasetInfo
    from pipelines.stages.train import model_fingerprint

    (tmp_path / "sweep.toml").write_text(SWEEP)
    text = CONFIG.replace('name = "gp"\narchitecture = "gp"', 'name = "gp"\narchitecture = "gp"\n' + ENSEMBLE)
    text = text.replace("candidates = 32", 'candidates = 32\ncalibration = 20\nmodel = "ens"')
    (tmp_path / "c.toml").write_text(text)
    cfg = load_config(tmp_path / "c.toml")
    assert cfg.adaptive.calibration == 20
    out = make_loop(cfg, tmp_path / "a").run()
    cal = rbs_data.read_dataset(out.calibration, spectra=False).frame
    train_ids = set().union(*(set(rbs_data.read_dataset(d, spectra=False).frame["case_id"]) for d in out.round_dirs))
    assert len(cal) == 20 and not set(cal["case_id"]) & train_ids
    model = out.final_model
    assert model.calibration_cases_ == 20 and all(m.n_train_cases_ == 8 for m in model.members_)
    n = solver_calls["n"]
    make_loop(cfg, tmp_path / "a").run()
    assert solver_calls["n"] == n
    info = lambda d: DatasetInfo("x", "p", "s", 1, 1, 0, 0, d, d, 0.0)  # noqa: E731
    train, c1, c2 = info("t"), info("c1"), info("c2")
    ens, gp = cfg.model("ens"), cfg.model("gp")
    assert model_fingerprint(ens, train, c1) != model_fingerprint(ens, train, c2) != model_fingerprint(ens, train)
    assert model_fingerprint(gp, train, c1) == model_fingerprint(gp, train)


def test_config_refuses_a_calibration_set_smaller_than_one_point(tiny):
    from pipelines.config import ConfigError, load_config

    cfg, tmp = tiny
    (tmp / "c.toml").write_text(CONFIG.replace("candidates = 32", "candidates = 32\ncalibration = 1"))
    with pytest.raises(ConfigError, match="adaptive.calibration.*= 1 must be 0 \\(none\\) or at least 2"):
        load_config(tmp / "c.toml")


def test_a_grouped_calibration_design_has_its_cases_in_every_group(tiny):
    """``calibration_groups``: ``calibration`` cases in each group of the grouping, uniform inside it
    (Sobol points in order, those of the group kept), so a small regime gets enough of them; a config
    naming an unknown grouping, or a grouping without a calibration set, is refused."""
    from pipelines.config import ConfigError, load_config
    from surrogates import load_dataset
    from surrogates.calibration_groups import get_grouping

    cfg, tmp = tiny
    loop = make_loop(cfg, tmp / "a", calibration=20, calibration_groups="contact_loss")
    pts = loop.calibration_points(_holdout(loop, tmp))
    assert len(pts) == 2 * 20  # 10 points x 2 friction models per group
    fz = np.array([p["operating.force_z"] for _, p in pts[::2]])
    speed = np.array([p["operating.speed_rpm"] for _, p in pts[::2]])
    g = get_grouping("contact_loss").assign({"operating.force_z": fz, "operating.speed_rpm": speed}, len(fz))
    assert g.tolist() == [0] * 10 + [1] * 10
    again = make_loop(cfg, tmp / "b", calibration=20, calibration_groups="contact_loss")
    assert again.calibration_points(load_dataset(tmp / "a" / "holdout")) == pts  # deterministic
    for text, match in (
        ("calibration = 20\ncalibration_groups = 'nope'", "adaptive.calibration_groups.*unknown calibration grouping"),
        ("calibration_groups = 'contact_loss'", "needs adaptive.calibration > 0"),
    ):
        (tmp / "c.toml").write_text(CONFIG.replace("candidates = 32", "candidates = 32\n" + text))
        with pytest.raises(ConfigError, match=match):
            load_config(tmp / "c.toml")


def _holdout(loop, tmp):
    """The loop's held-out dataset, made as run() makes it (the grouping reads the fixed parameters there)."""
    import math

    from pipelines.adaptive_loop import _seed, crossed
    from rbs_data.designs import LatinHypercube
    from surrogates import load_dataset

    a = loop.a
    unit = LatinHypercube.unit_sample(loop.d, math.ceil(a.holdout / loop.n_models), _seed(a.seed, 1))
    loop._dataset("holdout", crossed(loop.box, unit), loop.root / "holdout")
    return load_dataset(loop.root / "holdout")
