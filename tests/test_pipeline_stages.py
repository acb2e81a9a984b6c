"""Conformance suite of the pipeline stages (issue 9.6), parametrised over the stage registry: a newly
registered stage is covered without anyone writing a test for it.

Each stage declares what it reads and writes (and is fed by the stages before it), its pure core
runs with MLflow unimportable, a second run of the whole core chain with the same inputs reproduces
its outputs and does no expensive work, and an unknown stage name lists the known ones."""

from __future__ import annotations

import json
import sys

import pytest

from pipelines.stages import STAGES, StageContext, available_stages, get_stage, register_stage
from pipelines.stages.base import INITIAL_STATE, Stage

SWEEP = """
name = "tinystage"
friction_models = ["none", "skf"]
[settings]
preset = "fast"
dt = 5e-5
t_end = 0.15
t_settle = 0.05
[design]
kind = "lhs"
seed = 3
n_samples = 5
[parameters."operating.speed_rpm"]
low = 1500.0
high = 3500.0
[parameters."operating.force_z"]
low = 0.0
high = 60.0
"""

CONFIG = """
name = "tinystage"
[data]
sweep = "sweep.toml"
[evaluation]
n_cases = 4
seed = 4
[[models]]
name = "gp"
architecture = "gp"
[design_loop]
limit = 1e-3
load = "operating.force_z"
speed_points = 3
load_points = 3
n_check = 1
[adaptive]
enabled = true
initial = 4
batch = 2
max_cases = 8
holdout = 4
candidates = 16
compare = true
[features]
compare = ["none", "quasi_static"]
[execution]
workers = 0
progress = false
"""

NAMES = available_stages()


@pytest.fixture(scope="module")
def core_runs(tmp_path_factory):
    """The core chain run twice on the same inputs, with ``import mlflow`` failing throughout."""
    from pipelines.config import load_config
    from pipelines.run import run_stages
    from pipelines.tracking import reproducibility_info

    root = tmp_path_factory.mktemp("stages")
    (root / "sweep.toml").write_text(SWEEP)
    (root / "tiny.toml").write_text(CONFIG)
    cfg = load_config(root / "tiny.toml")
    ctx = StageContext(cfg, root / "out", repro=reproducibility_info())
    with pytest.MonkeyPatch.context() as mp:
        for mod in [m for m in sys.modules if m == "mlflow" or m.startswith("mlflow.")]:
            mp.delitem(sys.modules, mod)
        mp.setitem(sys.modules, "mlflow", None)  # any import of mlflow now raises ImportError
        state, first = {"stage_seconds": {}}, {}
        for name in NAMES:  # stage by stage, keeping each one's outputs
            stage = get_stage(name)
            first[name] = stage.run(ctx, {k: state[k] for k in stage.requires})
            state.update(first[name])
        captured = {}  # each stage's own outputs (a later stage may update an entry)

        def capturing(core, name):
            def run(self, ctx, inputs, *args, **kwargs):
                captured[name] = core(self, ctx, inputs, *args, **kwargs)
                return captured[name]

            return run

        for name in NAMES:
            mp.setattr(STAGES[name], "run", capturing(STAGES[name].run, name))
        again = run_stages(ctx, tracked=False)  # the same inputs again, through the runner's loop
    second = {n: {k: captured[n][k] for k in get_stage(n).provides} for n in NAMES}
    states = (first, second)
    return ctx, states, again


def test_the_pipeline_has_its_six_stages_in_order():
    assert NAMES[:1] == ("data",) and NAMES[-1] == "report"
    assert {"data", "train", "evaluate", "register", "design-loop", "report"} <= set(NAMES)
    assert NAMES.index("train") < NAMES.index("evaluate") < NAMES.index("register") < NAMES.index("design-loop")


@pytest.mark.parametrize("name", NAMES)
def test_stage_declares_inputs_and_outputs_fed_by_earlier_stages(name):
    stage = get_stage(name)
    assert isinstance(stage, Stage) and stage.name == name and type(stage) is STAGES[name]
    assert stage.provides and all(isinstance(k, str) and k for k in stage.requires + stage.provides)
    earlier = set(INITIAL_STATE)
    for other in NAMES[: NAMES.index(name)]:
        earlier |= set(get_stage(other).provides)
    missing = [k for k in stage.requires if k not in earlier]
    assert not missing, f"stage {name!r} requires {missing}, which no earlier stage provides"
    assert len({STAGES[n].order for n in NAMES}) == len(NAMES)  # the order is unambiguous


@pytest.mark.parametrize("name", NAMES)
def test_core_runs_without_mlflow_and_returns_what_it_declares(core_runs, name):
    _, (first, _), _ = core_runs
    assert set(first[name]) == set(get_stage(name).provides)


@pytest.mark.parametrize("name", NAMES)
def test_rerun_with_the_same_inputs_is_idempotent(core_runs, name):
    _, (first, second), _ = core_runs
    stage = get_stage(name)
    assert stage.summary(second[name]) == stage.summary(first[name])
    assert stage.work(second[name]) == 0


def test_the_first_run_did_the_work_and_wrote_its_files(core_runs):
    ctx, (first, second), again = core_runs
    # the 4 fresh cases only: with [adaptive] on, the training sweep's 10 cases are not generated
    assert get_stage("data").work(first["data"]) == 4 and not (ctx.out / "data" / "train").exists()
    # the adaptive stage's model (gp) is taken over from its last round, not fitted a second time
    assert get_stage("train").work(first["train"]) == 0 and first["train"]["outcomes"]["gp"].reused
    tag = json.loads((ctx.out / "models" / "gp.fingerprint.json").read_text())
    assert (
        tag["source"].startswith("adaptive round 2")
        and tag["fingerprint"] == first["train"]["outcomes"]["gp"].fingerprint
    )
    assert second["train"]["outcomes"]["gp"].reused
    adaptive = first["adaptive"]["adaptive"]  # 4 initial + 2 + 2 cases, 4 held out, 8 space-filling
    assert len(first["adaptive"]["train_data"]) == 8 and adaptive["n_computed"] == 20
    assert adaptive["stop"].startswith("max_cases") and (ctx.out / "figures" / "adaptive.png").is_file()
    assert [p["n_cases"] for p in adaptive["curve"]["spacefill"]] == [4, 6, 8]
    assert "figures/adaptive.png" in (ctx.out / "report.md").read_text()
    assert first["register"]["champion"]["version"] == "" and first["register"]["best"] == "gp"
    assert (ctx.out / "report.md").is_file() and (ctx.out / "run.json").is_file()
    assert (ctx.out / "design_loop" / "region.png").is_file()
    assert again["result"].models["gp"].reused
    assert set(again["stage_seconds"]) == set(NAMES)
    sets = first["features"]["feature_sets"]["sets"]  # the feature-set comparison, on the fresh cases
    assert [r["set"] for r in sets] == ["none", "quasi_static"] and sets[1]["derived"] == ["quasi_static"]
    assert sets[1]["n_features"] == sets[0]["n_features"] + 14 and sets[1]["predict_rows_per_s"] > 0
    report = (ctx.out / "report.md").read_text()
    assert "## Feature sets" in report and "## Wall time by stage" in report and "| adaptive |" in report


def test_unknown_stage_lists_the_known_ones():
    with pytest.raises(KeyError, match="unknown pipeline stage .no-such-stage.; known: data, adaptive, train, eval"):
        get_stage("no-such-stage")


def test_a_new_stage_is_one_registration(monkeypatch, tmp_path):
    """A registered stage runs at its place, fed by the state; a disabled one provides None."""
    from pipelines.run import run_stages

    monkeypatch.setattr("pipelines.stages.base.STAGES", {})
    import pipelines.stages.base as base

    seen = []

    class First(Stage):
        name, order, provides = "first", 10, ("x",)

        def run(self, ctx, inputs):
            seen.append(self.name)
            return {"x": 2}

        run_tracked = run

    class Later(Stage):
        name, order, requires, provides = "later", 30, ("x", "y"), ("z",)

        def run(self, ctx, inputs):
            seen.append(self.name)
            return {"z": inputs["x"] * 10 + (inputs["y"] is None)}

        run_tracked = run

    class Off(Stage):
        name, order, requires, provides = "off", 20, ("x",), ("y",)

        def enabled(self, ctx):
            return False

    for cls in (Later, First, Off):
        register_stage(cls)
    assert base.available_stages() == ("first", "off", "later")
    with pytest.raises(ValueError, match="already registered"):
        register_stage(type("Later", (Stage,), {"name": "later"}))
    state = run_stages(StageContext(None, tmp_path), tracked=False)
    assert seen == ["first", "later"] and state["y"] is None and state["z"] == 21
    assert set(state["stage_seconds"]) == {"first", "later"}
