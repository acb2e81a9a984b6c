"""Every bad input of issue 13 and of the existing validation, through the CLI.

Each case asserts the CLI's contract: exit code 2, exactly one line on stderr that starts with
``error:`` and names the field, option or file (``fragment``), no traceback, and nothing created or
removed outside the test's temporary directories (the working directory, the shared inputs and the
repository are compared before and after). Most run in-process through :func:`pipelines.cli.main`;
a handful run as real subprocesses. ``python -m tests.test_cli_fuzz`` prints the outcome counts
(clean / vague / traceback / accepted) over the same inputs, the instrument of issue 13's note.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def closed_port() -> int:
    """A localhost TCP port nobody listens on (bound, then released)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


PORT = closed_port()

SWEEP = """name = "fuzz"
friction_models = ["none"]
{extra}
[settings]
preset = "fast"
dt = 5e-5
t_end = 0.15
t_settle = 0.05
{settings}
{design}
[parameters."operating.force_x"]
{param}
"""
GRID = "low = 25.0\nhigh = 100.0\nn = 2"


def sweep_text(extra="", settings="", design="", param=GRID) -> str:
    return SWEEP.format(extra=extra, settings=settings, design=design, param=param)


def config_text(
    name="fuzzcfg",
    model_name="m",
    arch="hgb",
    registered="fuzz-model",
    metric="p95_rel_error",
    sweep="fuzz.toml",
    extra="",
) -> str:
    return f"""name = "{name}"
{extra}
[data]
sweep = "{sweep}"
[evaluation]
n_cases = 2
[[models]]
name = "{model_name}"
architecture = "{arch}"
[selection]
metric = "{metric}"
registered_model = "{registered}"
[design_loop]
enabled = false
"""


@dataclass(frozen=True)
class Case:
    id: str
    args: tuple
    fragment: str  # must appear in the one stderr line
    files: tuple = ()  # (relative path, text or bytes) written into the work dir first


# ------------------------------------------------------------------ the inputs
# "{D}": the tiny dataset, "{M}": a saved model, "{C:kind}": a corrupt copy (made per case in the work dir)

SOLVER = [
    Case("sim-speed-neg", ("simulate", "--speed", "-5"), "operating.speed_rpm = -5.0 is out of range"),
    Case("sim-speed-inf", ("simulate", "--speed", "inf"), "Invalid value for '--speed': 'inf' is not a finite"),
    Case("sim-speed-nan", ("simulate", "--speed", "nan"), "Invalid value for '--speed': 'nan' is not a finite"),
    Case("sim-speed-text", ("simulate", "--speed", "fast"), "Invalid value for '--speed': 'fast' is not a number"),
    Case("sim-speed-huge", ("simulate", "--speed", "1e9"), "operating.speed_rpm = 1000000000.0 is out of range"),
    Case("sim-fx-huge", ("simulate", "--fx", "1e7"), "operating.force_x = 10000000.0 is out of range"),
    Case("sim-fz-inf", ("simulate", "--fz", "-inf"), "Invalid value for '--fz'"),
    Case("sim-friction", ("simulate", "--friction", "coulomb"), "unknown friction model 'coulomb'; known: none"),
    Case("sim-friction-list", ("simulate", "--friction", "none,bogus"), "unknown friction model 'bogus'"),
    Case("sim-sharing", ("simulate", "--sharing", "even"), "even"),
    Case("sim-preset", ("simulate", "--preset", "turbo"), "unknown settings preset 'turbo'"),
    Case("sim-dt-zero", ("simulate", "--dt", "0"), "settings.dt = 0.0 is out of range"),
    Case("sim-dt-big", ("simulate", "--dt", "1e-2"), "settings.dt = 0.01 is out of range"),
    Case("sim-dt-text", ("simulate", "--dt", "small"), "Invalid value for '--dt'"),
    Case("sim-tend-neg", ("simulate", "--t-end", "-1"), "settings.t_end = -1.0 is out of range"),
    Case(
        "sim-tsettle",
        ("simulate", "--t-end", "0.1", "--t-settle", "0.5", "--preset", "fast"),
        "settings.t_settle = 0.5 s must be below t_end",
    ),
    Case("sim-initial", ("simulate", "--initial", "rest"), "settings.initial = 'rest' is not allowed"),
    Case("sim-nyquist", ("simulate", "--dt", "1e-3", "--t-end", "0.5", "--t-settle", "0.1"), "Nyquist"),
    Case("sim-steps", ("simulate", "--dt", "1e-8", "--t-end", "1000"), "steps, more than the limit 2e+07"),
    Case("sim-pset", ("simulate", "--parameter-set", "nope"), "nope"),
    Case("sim-set-unknown", ("simulate", "--set", "bearing.bogus=3"), "unknown parameter 'bearing.bogus'"),
    Case("sim-set-noeq", ("simulate", "--set", "bearing.width"), "Invalid value for '--set': 'bearing.width' must"),
    Case("sim-set-text", ("simulate", "--set", "bearing.width=wide"), "Invalid value for '--set'"),
    Case("sim-set-nokey", ("simulate", "--set", "=3"), "Invalid value for '--set': '=3': KEY ''"),
    Case("sim-set-nan", ("simulate", "--set", "bearing.width=nan"), "Invalid value for '--set'"),
    Case("sim-set-group", ("simulate", "--set", "bearing=3"), "'bearing' is a group"),
    Case("sim-set-int", ("simulate", "--set", "bearing.n_balls=2.5"), "bearing.n_balls = 2.5 must be an integer"),
    Case("sim-set-range", ("simulate", "--set", "bearing.n_balls=100"), "bearing.n_balls = 100 is out of range"),
    Case(
        "sim-set-neg",
        ("simulate", "--set", "bearing.diametral_clearance=-1"),
        "bearing.diametral_clearance = -1 is out of range",
    ),
    Case("sim-set-twice", ("simulate", "--set", "rotor.mass=3", "--set", "rotor.mass=4"), "rotor.mass is given twice"),
    Case("sim-set-cross", ("simulate", "--set", "bearing.ball_diameter=0.1"), "bearing.inner_groove_radius"),
    Case("sim-option", ("simulate", "--bogus"), "No such option: --bogus"),
    Case("sim-extra-arg", ("simulate", "extra"), "unexpected extra argument"),
    Case(
        "sim-plot-file",
        ("simulate", "--preset", "fast", "--t-end", "0.1", "--t-settle", "0.05", "--plot", "afile"),
        "afile",
        files=(("afile", "x"),),
    ),
    Case("fric-speed-inf", ("friction", "--speed", "inf"), "Invalid value for '--speed': 'inf' is not a finite"),
    Case("fric-speed-nan", ("friction", "--speed", "nan"), "Invalid value for '--speed'"),
    Case("fric-speed-neg", ("friction", "--speed", "-1"), "operating.speed_rpm = -1.0 is out of range"),
    Case("fric-speed-huge", ("friction", "--speed", "1e9"), "operating.speed_rpm = 1000000000.0 is out of range"),
    Case("fric-radial-huge", ("friction", "--radial", "1e9"), "--radial = 1e+09 N is out of range"),
    Case("fric-axial-huge", ("friction", "--axial", "-1e7"), "--axial = -1e+07 N is out of range"),
    Case("fric-model", ("friction", "--model", "bogus"), "unknown friction model 'bogus'"),
    Case(
        "fric-set",
        ("friction", "--set", "lubricant.dynamic_viscosity=0"),
        "lubricant.dynamic_viscosity = 0 is out of range",
    ),
    Case("brg-zero", ("bearing",), "no unique equilibrium"),
    Case("brg-radial-huge", ("bearing", "--radial", "1e9"), "radial_load = 1e+09 N is out of range"),
    Case("brg-axial-huge", ("bearing", "--axial", "-1e7"), "axial_load = -1e+07 N is out of range"),
    Case("brg-moment-huge", ("bearing", "--moment", "1e9"), "moment = 1e+09 N m is out of range"),
    Case("brg-guard", ("bearing", "--radial", "1e6"), "beyond the limit 0.001 m (settings.max_displacement"),
    Case("brg-nan", ("bearing", "--radial", "nan"), "Invalid value for '--radial'"),
    Case(
        "brg-set",
        ("bearing", "--radial", "10", "--set", "material.poisson_ratio=0.5"),
        "material.poisson_ratio = 0.5 is out of range",
    ),
]

GENERATE = [
    Case("gen-missing-file", ("generate", "nope.toml", "--out", "ds"), "nope.toml"),
    Case("gen-unknown-name", ("generate", "paper_sped", "--out", "ds"), "shipped: default"),
    Case("gen-bad-toml", ("generate", "s.toml", "--out", "ds"), "s.toml", files=(("s.toml", "name = \n[["),)),
    Case("gen-empty-file", ("generate", "s.toml", "--out", "ds"), "s.toml", files=(("s.toml", ""),)),
    Case(
        "gen-n-zero",
        ("generate", "s.toml", "--out", "ds"),
        'parameters."operating.force_x".n = 0 must be',
        files=(("s.toml", sweep_text(param="low = 25.0\nhigh = 100.0\nn = 0")),),
    ),
    Case(
        "gen-low-high",
        ("generate", "s.toml", "--out", "ds"),
        'parameters."operating.force_x"',
        files=(("s.toml", sweep_text(param="low = 100.0\nhigh = 25.0\nn = 2")),),
    ),
    Case(
        "gen-param-range",
        ("generate", "s.toml", "--out", "ds"),
        "operating.force_x",
        files=(("s.toml", sweep_text(param="low = 25.0\nhigh = 1e9\nn = 2")),),
    ),
    Case(
        "gen-param-path",
        ("generate", "s.toml", "--out", "ds"),
        "operating.bogus",
        files=(("s.toml", sweep_text().replace("operating.force_x", "operating.bogus")),),
    ),
    Case(
        "gen-friction",
        ("generate", "s.toml", "--out", "ds"),
        "coulomb",
        files=(("s.toml", sweep_text().replace('["none"]', '["coulomb"]')),),
    ),
    Case(
        "gen-design-kind",
        ("generate", "s.toml", "--out", "ds"),
        "design.kind",
        files=(("s.toml", sweep_text(design='[design]\nkind = "random"')),),
    ),
    Case(
        "gen-nsamples-missing",
        ("generate", "s.toml", "--out", "ds"),
        "design.n_samples is missing",
        files=(("s.toml", sweep_text(design='[design]\nkind = "lhs"', param="low = 25.0\nhigh = 100.0")),),
    ),
    Case(
        "gen-nsamples-zero",
        ("generate", "s.toml", "--out", "ds"),
        "design.n_samples",
        files=(
            ("s.toml", sweep_text(design='[design]\nkind = "lhs"\nn_samples = 0', param="low = 25.0\nhigh = 100.0")),
        ),
    ),
    Case(
        "gen-nsamples-huge",
        ("generate", "s.toml", "--out", "ds"),
        "1000000000 cases",
        files=(
            (
                "s.toml",
                sweep_text(design='[design]\nkind = "lhs"\nn_samples = 1000000000', param="low = 25.0\nhigh = 100.0"),
            ),
        ),
    ),
    Case(
        "gen-grid-huge",
        ("generate", "s.toml", "--out", "ds"),
        "more than the limit 1000000",
        files=(
            (
                "s.toml",
                sweep_text(param="low = 25.0\nhigh = 100.0\nn = 100000")
                + '[parameters."operating.force_y"]\nlow = 25.0\nhigh = 100.0\nn = 100000\n',
            ),
        ),
    ),
    Case(
        "gen-grid-huge-dry",
        ("generate", "s.toml", "--out", "ds", "--dry-run"),
        "more than the limit 1000000",
        files=(
            (
                "s.toml",
                sweep_text(param="low = 25.0\nhigh = 100.0\nn = 100000")
                + '[parameters."operating.force_y"]\nlow = 25.0\nhigh = 100.0\nn = 100000\n',
            ),
        ),
    ),
    Case(
        "gen-name-dotdot",
        ("generate", "s.toml", "--out", "ds"),
        "name = '..'",
        files=(("s.toml", sweep_text().replace('name = "fuzz"', 'name = ".."')),),
    ),
    Case(
        "gen-name-slash",
        ("generate", "s.toml", "--out", "ds"),
        "name = 'a/b'",
        files=(("s.toml", sweep_text().replace('name = "fuzz"', 'name = "a/b"')),),
    ),
    Case(
        "gen-settings-dt",
        ("generate", "s.toml", "--out", "ds"),
        "settings.dt",
        files=(("s.toml", sweep_text().replace("dt = 5e-5", "dt = 1.0")),),
    ),
    Case(
        "gen-settings-unknown",
        ("generate", "s.toml", "--out", "ds"),
        "settings.bogus",
        files=(("s.toml", sweep_text(settings="bogus = 1")),),
    ),
    Case(
        "gen-store-signals",
        ("generate", "s.toml", "--out", "ds"),
        "store_signals = 'yes' must be true or false",
        files=(("s.toml", sweep_text(extra='store_signals = "yes"')),),
    ),
    Case(
        "gen-top-unknown",
        ("generate", "s.toml", "--out", "ds"),
        "bogus",
        files=(("s.toml", sweep_text(extra="bogus = 1")),),
    ),
    Case(
        "gen-workers-neg",
        ("generate", "s.toml", "--out", "ds", "--workers", "-1"),
        "workers = -1 must be >= 0",
        files=(("s.toml", sweep_text()),),
    ),
    Case(
        "gen-workers-text",
        ("generate", "s.toml", "--out", "ds", "--workers", "two"),
        "'--workers'",
        files=(("s.toml", sweep_text()),),
    ),
    Case(
        "gen-workers-dask",
        ("generate", "s.toml", "--out", "ds", "--workers", "2", "--dask-local", "2"),
        "workers applies to local processes",
        files=(("s.toml", sweep_text()),),
    ),
    Case(
        "gen-dask-zero",
        ("generate", "s.toml", "--out", "ds", "--dask-local", "0"),
        "dask workers = 0 must be >= 1",
        files=(("s.toml", sweep_text()),),
    ),
    Case(
        "gen-limit-neg",
        ("generate", "s.toml", "--out", "ds", "--limit", "-1"),
        "limit = -1 must be",
        files=(("s.toml", sweep_text()),),
    ),
    Case(
        "gen-chunk-zero",
        ("generate", "s.toml", "--out", "ds", "--chunk-size", "0"),
        "chunk_size = 0 must be >= 1",
        files=(("s.toml", sweep_text()),),
    ),
    Case(
        "gen-scheduler",
        ("generate", "s.toml", "--out", "ds", "--scheduler", f"tcp://127.0.0.1:{PORT}", "--dask-timeout", "0.5"),
        f"Dask scheduler tcp://127.0.0.1:{PORT} did not answer within 0.5 s",
        files=(("s.toml", sweep_text()),),
    ),
    Case(
        "gen-dask-timeout",
        ("generate", "s.toml", "--out", "ds", "--dask-timeout", "0"),
        "--dask-timeout = 0 must be a positive",
        files=(("s.toml", sweep_text()),),
    ),
    Case(
        "gen-dask-timeout-inf",
        ("generate", "s.toml", "--out", "ds", "--dask-timeout", "inf"),
        "Invalid value for '--dask-timeout'",
        files=(("s.toml", sweep_text()),),
    ),
    Case(
        "gen-out-file",
        ("generate", "s.toml", "--out", "afile"),
        "afile exists and is not a directory",
        files=(("s.toml", sweep_text()), ("afile", "x")),
    ),
    Case(
        "gen-mismatch",
        ("generate", "s.toml", "--out", "{D}"),
        "belongs to sweep",
        files=(("s.toml", sweep_text().replace("n = 2", "n = 3")),),
    ),
    Case("gen-no-out", ("generate", "s.toml"), "Missing option '--out'", files=(("s.toml", sweep_text()),)),
]

DATASET = [
    Case("info-missing", ("dataset", "info", "nothing"), "is not an rbs dataset"),
    Case("info-empty-dir", ("dataset", "info", "emptydir"), "no _dataset.json", files=(("emptydir/.keep", ""),)),
    Case("info-file", ("dataset", "info", "afile"), "afile", files=(("afile", "x"),)),
    Case(
        "info-manifest-garbage",
        ("dataset", "info", "{C:manifest-garbage}"),
        "_dataset.json: the dataset manifest is not valid JSON",
    ),
    Case(
        "info-manifest-empty", ("dataset", "info", "{C:manifest-empty}"), "_dataset.json: the dataset manifest is empty"
    ),
    Case(
        "info-manifest-list",
        ("dataset", "info", "{C:manifest-list}"),
        "_dataset.json: the dataset manifest holds a JSON list",
    ),
    Case(
        "info-manifest-keys",
        ("dataset", "info", "{C:manifest-keys}"),
        "_dataset.json: the dataset manifest lacks sweep",
    ),
    Case("info-part-empty", ("dataset", "info", "{C:part-empty}"), ".parquet: the dataset part file is empty"),
    Case(
        "info-part-trunc",
        ("dataset", "info", "{C:part-truncated}"),
        ".parquet: the dataset part file is not a readable Parquet file",
    ),
    Case(
        "info-part-garbage",
        ("dataset", "info", "{C:part-garbage}"),
        ".parquet: the dataset part file is not a readable Parquet file",
    ),
    Case(
        "gen-part-garbage",
        ("generate", "s.toml", "--out", "{C:part-garbage}"),
        ".parquet: the dataset part file",
        files=(("s.toml", sweep_text()),),
    ),
    Case("plot-yscale", ("dataset", "plot", "{D}", "--out", "figs", "--yscale", "cubic"), "cubic"),
    Case("plot-x", ("dataset", "plot", "{D}", "--out", "figs", "--x", "bogus.column"), "bogus.column"),
    Case("plot-corrupt", ("dataset", "plot", "{C:part-garbage}", "--out", "figs"), ".parquet: the dataset part file"),
]

TRAIN = [
    Case("train-arch", ("train", "{D}", "--model", "transformer", "--out", "mdl"), "transformer"),
    Case("train-no-dataset", ("train", "nothing", "--out", "mdl"), "nothing"),
    Case(
        "train-set-noeq",
        ("train", "{D}", "--model", "hgb", "--out", "mdl", "--set", "max_iter"),
        "Invalid value for '--set': 'max_iter' must look like KEY=VALUE",
    ),
    Case("train-set-unknown", ("train", "{D}", "--model", "hgb", "--out", "mdl", "--set", "bogus=1"), "bogus"),
    Case("train-set-bad", ("train", "{D}", "--model", "hgb", "--out", "mdl", "--set", "max_iter=-5"), "max_iter"),
    Case(
        "train-member",
        ("train", "{D}", "--model", "hgb", "--out", "mdl", "--member", "hidden=[8]"),
        "--member applies to --model ensemble only",
    ),
    Case("train-max-cases", ("train", "{D}", "--model", "hgb", "--out", "mdl", "--max-cases", "0"), "max_cases"),
    Case(
        "train-corrupt",
        ("train", "{C:part-garbage}", "--model", "hgb", "--out", "mdl"),
        ".parquet: the dataset part file",
    ),
    Case(
        "train-part-empty",
        ("train", "{C:part-empty}", "--model", "hgb", "--out", "mdl"),
        ".parquet: the dataset part file is empty",
    ),
]

PREDICT = [
    Case("pred-none", ("predict", "--speed", "1"), "give the model either as MODEL_DIR or as --model"),
    Case("pred-both", ("predict", "{M}", "--model", "{M}", "--speed", "1"), "exactly one"),
    Case("pred-missing", ("predict", "nothing", "--speed", "1"), "no model at 'nothing'"),
    Case(
        "pred-config-empty", ("predict", "{C:config-empty}", "--speed", "1"), "config.json: the model config is empty"
    ),
    Case(
        "pred-config-garbage",
        ("predict", "{C:config-garbage}", "--speed", "1"),
        "config.json: the model config is not valid JSON",
    ),
    Case(
        "pred-config-list",
        ("predict", "{C:config-list}", "--speed", "1"),
        "config.json: the model config holds a JSON list, expected an object",
    ),
    Case("pred-config-format", ("predict", "{C:config-format}", "--speed", "1"), "is not an rbs surrogate config"),
    Case("pred-config-version", ("predict", "{C:config-version}", "--speed", "1"), "has format_version 99"),
    Case("pred-config-arch", ("predict", "{C:config-arch}", "--speed", "1"), "transformer"),
    Case(
        "pred-config-noarch",
        ("predict", "{C:config-noarch}", "--speed", "1"),
        "config.json: the model config lacks 'architecture'",
    ),
    Case(
        "pred-config-params", ("predict", "{C:config-params}", "--speed", "1"), "config.json: params must be an object"
    ),
    Case(
        "pred-weights-escape",
        ("predict", "{C:weights-escape}", "--speed", "1"),
        "weights = '../../../etc/passwd' is not allowed",
    ),
    Case("pred-weights-missing", ("predict", "{C:weights-missing}", "--speed", "1"), "lacks its weights file"),
    Case(
        "pred-weights-empty", ("predict", "{C:weights-empty}", "--speed", "1"), "weights.npz: the weights file is empty"
    ),
    Case(
        "pred-weights-garbage",
        ("predict", "{C:weights-garbage}", "--speed", "1"),
        "weights.npz: not a readable numpy weights file",
    ),
    Case(
        "pred-weights-pt-garbage",
        ("predict", "{C:weights-pt-garbage}", "--speed", "1"),
        "weights.pt: not a readable torch weights file",
    ),
    Case(
        "pred-weights-pickle",
        ("predict", "{C:weights-pickle}", "--speed", "1"),
        "weights.pt: not a readable torch weights file",
    ),
    Case("pred-speed-inf", ("predict", "{M}", "--speed", "inf"), "Invalid value for '--speed': 'inf' is not a finite"),
    Case("pred-speed-text", ("predict", "{M}", "--speed", "x"), "Invalid value for '--speed'"),
    Case("pred-param-noeq", ("predict", "{M}", "--param", "operating.force_z"), "Invalid value for '--param'"),
    Case("pred-param-text", ("predict", "{M}", "--param", "operating.force_z=heavy"), "Invalid value for '--param'"),
    Case("pred-missing-input", ("predict", "{M}", "--speed", "2000", "--friction", "none"), "the model needs --fz"),
    Case("pred-friction", ("predict", "{M}", "--speed", "2000", "--fz", "10", "--friction", "palmgren"), "palmgren"),
    Case("pred-friction-needed", ("predict", "{M}", "--speed", "2000", "--fz", "10"), "--friction is needed"),
    Case(
        "pred-spectrum",
        ("predict", "{M}", "--speed", "2000", "--fz", "10", "--friction", "none", "--spectrum"),
        "--spectrum prints arrays: use it with --json",
    ),
    Case(
        "pred-interval-zero",
        ("predict", "{M}", "--speed", "2000", "--fz", "10", "--friction", "none", "--interval", "0"),
        "Invalid value for '--interval': '0' must lie strictly between",
    ),
    Case(
        "pred-interval-big",
        ("predict", "{M}", "--speed", "2000", "--fz", "10", "--friction", "none", "--interval", "1.5"),
        "Invalid value for '--interval'",
    ),
    Case(
        "pred-strict",
        ("predict", "{M}", "--speed", "9000", "--fz", "10", "--friction", "none", "--strict"),
        "operating.speed_rpm",
    ),
    Case(
        "pred-server",
        (
            "predict",
            "--model",
            "models:/m@champion",
            "--tracking-uri",
            f"http://127.0.0.1:{PORT}",
            "--tracking-timeout",
            "0.5",
            "--speed",
            "1",
        ),
        f"MLflow tracking server http://127.0.0.1:{PORT} did not answer within 0.5 s",
    ),
    Case(
        "pred-tracking-timeout",
        ("predict", "--model", "models:/m@champion", "--tracking-timeout", "nan", "--speed", "1"),
        "Invalid value for '--tracking-timeout'",
    ),
    Case("pred-mlmodel-garbage", ("predict", "{C:mlmodel-garbage}", "--speed", "1"), "MLmodel"),
]

EVALUATE = [
    Case("eval-level-zero", ("evaluate", "{M}", "--out", "rep", "--level", "0"), "Invalid value for '--level': '0'"),
    Case("eval-level-one", ("evaluate", "{M}", "--out", "rep", "--level", "1"), "Invalid value for '--level'"),
    Case("eval-level-nan", ("evaluate", "{M}", "--out", "rep", "--level", "nan"), "Invalid value for '--level'"),
    Case("eval-missing", ("evaluate", "nothing", "--out", "rep", "--fresh", "2"), "no saved model at 'nothing'"),
    Case("eval-corrupt", ("evaluate", "{C:config-garbage}", "--out", "rep", "--fresh", "2"), "config.json"),
]


def run_config_case(case: str, fragment: str, /, **config) -> "Case":
    """``rbs run c.toml --dry-run`` on a config made by :func:`config_text` with ``config`` changed,
    beside a valid sweep file; the error must name ``fragment``."""
    return Case(
        case,
        ("run", "c.toml", "--dry-run"),
        fragment,
        files=(("c.toml", config_text(**config)), ("fuzz.toml", sweep_text())),
    )


RUN = [
    Case(
        "paper-unknown-set",
        ("reproduce-paper", "--parameter-set", "nope", "--no-track"),
        "unknown parameter set 'nope'; known: liu2021",
    ),
    Case("run-missing", ("run", "nope.toml", "--dry-run"), "nope.toml"),
    Case("run-unknown-name", ("run", "defualt", "--dry-run"), "shipped: "),
    Case("run-bad-toml", ("run", "c.toml", "--dry-run"), "c.toml: not valid TOML", files=(("c.toml", "name = [\n"),)),
    run_config_case("run-name-dotdot", "name = '..'", name=".."),
    run_config_case("run-model-dotdot", "models[0].name = '..'", model_name=".."),
    run_config_case("run-registered-dotdot", "selection.registered_model = '..'", registered=".."),
    run_config_case("run-arch", "transformer", arch="transformer"),
    run_config_case("run-metric", "selection.metric", metric="accuracy"),
    Case(
        "run-sweep-missing",
        ("run", "c.toml", "--dry-run"),
        "nosuch.toml",
        files=(("c.toml", config_text(sweep="nosuch.toml")),),
    ),
    Case(
        "run-sweep-bad",
        ("run", "c.toml", "--dry-run"),
        'parameters."operating.force_x".n = 0',
        files=(("c.toml", config_text()), ("fuzz.toml", sweep_text(param="low = 25.0\nhigh = 100.0\nn = 0"))),
    ),
    run_config_case("run-unknown-key", "bogus", extra="bogus = 1"),
    Case(
        "run-backends",
        ("run", "c.toml", "--dry-run", "--workers", "1", "--dask-local", "2"),
        "give one of --workers, --scheduler, --dask-local",
        files=(("c.toml", config_text()), ("fuzz.toml", sweep_text())),
    ),
]

DESIGN_LOOP = [
    Case(
        "dl-level", ("design-loop", "{M}", "--limit", "1", "--level", "0", "--out", "dl"), "Invalid value for '--level'"
    ),
    Case("dl-limit-inf", ("design-loop", "{M}", "--limit", "inf", "--out", "dl"), "Invalid value for '--limit'"),
    Case(
        "dl-points",
        ("design-loop", "{M}", "--limit", "1", "--speed-points", "1", "--out", "dl"),
        "--speed-points = 1 must be >= 2",
    ),
    Case(
        "dl-grid-huge",
        ("design-loop", "{M}", "--limit", "1", "--speed-points", "100000", "--load-points", "100000", "--out", "dl"),
        "10000000000 grid cells exceeds the limit 1000000",
    ),
    Case(
        "dl-check-huge",
        ("design-loop", "{M}", "--limit", "1", "--check", "100000000", "--out", "dl"),
        "--check = 100000000 solver runs per friction model exceeds the limit",
    ),
    Case(
        "dl-fixed-noeq",
        ("design-loop", "{M}", "--limit", "1", "--fixed", "operating.force_x", "--out", "dl"),
        "Invalid value for '--fixed'",
    ),
    Case(
        "dl-fixed-text",
        ("design-loop", "{M}", "--limit", "1", "--fixed", "operating.force_x=big", "--out", "dl"),
        "Invalid value for '--fixed'",
    ),
    Case("dl-model-missing", ("design-loop", "nothing", "--limit", "1", "--out", "dl"), "no model at 'nothing'"),
    Case(
        "dl-no-sweep",
        ("design-loop", "{M}", "--limit", "1", "--out", "dl"),
        "the model's training metadata has no sweep",
    ),
]

UI = [
    Case(
        "ui-port-zero",
        ("ui", "--port", "0", "--tracking-uri", "sqlite:///mlflow.db"),
        "--port = 0 must be in",
        files=(("mlflow.db", ""),),
    ),
    Case(
        "ui-port-big",
        ("ui", "--port", "70000", "--tracking-uri", "sqlite:///mlflow.db"),
        "--port = 70000",
        files=(("mlflow.db", ""),),
    ),
    Case("ui-no-store", ("ui",), "no tracking store at"),
    Case("ui-port-text", ("ui", "--port", "http"), "Invalid value for '--port'"),
]

USAGE = [
    Case("cmd-unknown", ("simulat",), "No such command 'simulat'"),
    Case("dataset-unknown", ("dataset", "inf"), "No such command 'inf'"),
]

CASES = SOLVER + GENERATE + DATASET + TRAIN + PREDICT + EVALUATE + RUN + DESIGN_LOOP + UI + USAGE


# ------------------------------------------------------------------ fixtures: inputs shared by the cases

FIXTURE_SWEEP = sweep_text()


def _make_inputs(root: Path) -> dict[str, Path]:
    """A 2-case dataset and a saved hgb model (on the synthetic set) under ``root``."""
    from rbs_data import generate
    from surrogates import make_model, save_model
    from surrogates.synthetic import synthetic_dataset

    root.mkdir(parents=True, exist_ok=True)
    (root / "fuzz.toml").write_text(FIXTURE_SWEEP)
    generate(root / "fuzz.toml", root / "ds", workers=0, progress=False)
    model = make_model("hgb", max_iter=5).fit(synthetic_dataset(40, seed=1))
    save_model(model, root / "model")
    mlp = make_model("mlp", hidden=(4,), max_epochs=2, progress=False).fit(synthetic_dataset(40, seed=1))
    save_model(mlp, root / "model-pt")
    return {"D": root / "ds", "M": root / "model", "MPT": root / "model-pt"}


class _Payload:
    """Pickled into a weights file: running it would create a file (it must never run)."""

    def __reduce__(self):
        return (open, ("PWNED", "w"))


def corrupt_copy(kind: str, inputs: dict[str, Path], work: Path) -> Path:
    """A damaged copy of the dataset or model in ``work``, by ``kind``."""
    import json
    import pickle

    if kind.startswith(("manifest", "part")):
        dst = work / f"ds-{kind}"
        shutil.copytree(inputs["D"], dst)
        manifest = dst / "_dataset.json"
        part = sorted((dst / "cases").glob("*/part-*.parquet"))[0]
        if kind == "manifest-garbage":
            manifest.write_text("{not json")
        elif kind == "manifest-empty":
            manifest.write_bytes(b"")
        elif kind == "manifest-list":
            manifest.write_text("[1, 2]")
        elif kind == "manifest-keys":
            data = json.loads(manifest.read_text())
            del data["sweep"]
            manifest.write_text(json.dumps(data))
        elif kind == "part-empty":
            part.write_bytes(b"")
        elif kind == "part-truncated":
            part.write_bytes(part.read_bytes()[: part.stat().st_size // 2])
        elif kind == "part-garbage":
            part.write_bytes(b"PAR1" + os.urandom(256) + b"PAR1")
        return dst
    src = inputs["MPT"] if kind in ("weights-pt-garbage", "weights-pickle") else inputs["M"]
    dst = work / f"model-{kind}"
    shutil.copytree(src, dst)
    cfg = dst / "config.json"
    data = json.loads(cfg.read_text())
    weights = dst / data["weights"]
    if kind == "config-empty":
        cfg.write_bytes(b"")
    elif kind == "config-garbage":
        cfg.write_text('{"format": ')
    elif kind == "config-list":
        cfg.write_text("[]")
    elif kind == "config-format":
        cfg.write_text(json.dumps({**data, "format": "other"}))
    elif kind == "config-version":
        cfg.write_text(json.dumps({**data, "format_version": 99}))
    elif kind == "config-arch":
        cfg.write_text(json.dumps({**data, "architecture": "transformer"}))
    elif kind == "config-noarch":
        cfg.write_text(json.dumps({k: v for k, v in data.items() if k != "architecture"}))
    elif kind == "config-params":
        cfg.write_text(json.dumps({**data, "params": [1]}))
    elif kind == "weights-escape":
        cfg.write_text(json.dumps({**data, "weights": "../../../etc/passwd"}))
    elif kind == "weights-missing":
        weights.unlink()
    elif kind == "weights-empty":
        weights.write_bytes(b"")
    elif kind in ("weights-garbage", "weights-pt-garbage"):
        weights.write_bytes(weights.read_bytes()[:40] + os.urandom(64))
    elif kind == "weights-pickle":
        weights.write_bytes(pickle.dumps({"w": _Payload()}))
    elif kind == "mlmodel-garbage":
        cfg.unlink()
        (dst / "MLmodel").write_text("flavors: [unclosed\n")
    return dst


def _resolve(args: tuple, inputs: dict[str, Path], work: Path) -> list[str]:
    out = []
    for a in args:
        if a.startswith("{C:"):
            out.append(str(corrupt_copy(a[3:-1], inputs, work)))
        elif a in ("{D}", "{M}"):
            out.append(str(inputs[a[1:-1]]))
        else:
            out.append(a)
    return out


def snapshot(*roots: Path) -> dict[str, tuple[int, int]]:
    """{path: (size, mtime_ns)} of every file and directory under ``roots`` (the repository's .git skipped)."""
    out = {}
    for root in roots:
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames[:] = [d for d in dirnames if d not in (".git", "__pycache__", ".pytest_cache", ".ruff_cache")]
            for name in dirnames + filenames:
                p = Path(dirpath, name)
                try:
                    st = p.lstat()
                except FileNotFoundError:
                    continue
                out[str(p)] = (st.st_size if p.is_file() else 0, st.st_mtime_ns if p.is_file() else 0)
    return out


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    return _make_inputs(tmp_path_factory.mktemp("fuzz-inputs"))


def run_case(case: Case, inputs: dict[str, Path], work: Path, capsys) -> tuple[int, str, str]:
    """Run one case in ``work`` (as the working directory); returns (code, stdout, stderr)."""
    from pipelines.cli import main

    for rel, content in case.files:
        p = work / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(content if isinstance(content, bytes) else content.encode())
    args = _resolve(case.args, inputs, work)
    before = snapshot(work, inputs["D"].parent)
    old = os.getcwd()
    os.chdir(work)
    try:
        capsys.readouterr()
        code = main(args)
        out, err = capsys.readouterr()
    finally:
        os.chdir(old)
    after = snapshot(work, inputs["D"].parent)
    changed = sorted(set(before) ^ set(after) | {k for k in before if k in after and before[k] != after[k]})
    if changed:
        err += f"\n[files created, removed or changed: {changed[:5]}]"
    return code, out, err


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_gets_one_clean_line(case, inputs, tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    monkeypatch.delenv("RBS_DASK_TIMEOUT", raising=False)
    monkeypatch.delenv("RBS_TRACKING_TIMEOUT", raising=False)
    work = tmp_path / "work"
    work.mkdir()
    code, _, err = run_case(case, inputs, work, capsys)
    lines = err.strip().splitlines()
    assert "Traceback" not in err, err
    assert len(lines) == 1, err
    assert code == 2, (code, err)
    assert lines[0].startswith("error: ") and case.fragment in lines[0], lines[0]
    assert not (work / "PWNED").exists()


def classify(code: int, err: str, fragment: str) -> str:
    """clean / vague / traceback / accepted, as issue 13 counted them."""
    if "Traceback" in err:
        return "traceback"
    if code == 0:
        return "accepted"
    lines = err.strip().splitlines()
    if code == 2 and len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0]:
        return "clean"
    return "vague"


# ------------------------------------------------------------------ real subprocesses


def _rbs(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.pop("MLFLOW_TRACKING_URI", None)
    return subprocess.run(
        [sys.executable, "-m", "pipelines.cli", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )


def test_subprocess_rbs_alone_prints_help(tmp_path):
    p = _rbs(cwd=tmp_path)
    assert p.returncode == 0 and p.stdout.startswith("Usage: rbs") and p.stderr == ""


@pytest.mark.parametrize(
    "args, fragment",
    [
        (("friction", "--speed", "abc"), "error: Invalid value for '--speed'"),
        (("bearing", "--radial", "1e9"), "error: radial_load = 1e+09 N is out of range"),
        (("dataset", "info", "nothing"), "error: nothing is not an rbs dataset"),
    ],
)
def test_subprocess_bad_input(tmp_path, args, fragment):
    p = _rbs(*args, cwd=tmp_path)
    assert p.returncode == 2 and p.stderr.startswith(fragment) and len(p.stderr.strip().splitlines()) == 1
    assert "Traceback" not in p.stderr and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "field, text",
    [
        ("name", config_text(name="..")),
        ("models[0].name", config_text(model_name="..")),
        ("selection.registered_model", config_text(registered="..")),
    ],
)
def test_dot_dot_names_leave_the_canary(tmp_path, field, text):
    """A config (or model) named '..' is refused before anything is written or removed: the canary
    file beside the working directory and the working directory itself survive a real `rbs run`."""
    canary = tmp_path / "canary.txt"
    canary.write_text("alive")
    work = tmp_path / "work"
    work.mkdir()
    (work / "c.toml").write_text(text)
    (work / "fuzz.toml").write_text(sweep_text())
    (work / "rbs_outputs").mkdir()
    (work / "rbs_outputs" / "keep.txt").write_text("keep")
    p = _rbs("run", "c.toml", "--out", str(work / "rbs_outputs"), cwd=work)
    assert p.returncode == 2 and f"{field} = '..'" in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert canary.read_text() == "alive" and (work / "rbs_outputs" / "keep.txt").read_text() == "keep"
    assert sorted(x.name for x in work.iterdir()) == ["c.toml", "fuzz.toml", "rbs_outputs"]


def test_zero_byte_fingerprint_is_named(tmp_path):
    """The pipeline reads ``<model>.fingerprint.json`` with read_json_object: an empty one is named."""
    from rbs_data.jsonfile import CorruptFileError, read_json_object

    tag = tmp_path / "m.fingerprint.json"
    tag.write_bytes(b"")
    with pytest.raises(CorruptFileError, match=r"m\.fingerprint\.json: the model fingerprint is empty \(0 bytes\)"):
        read_json_object(tag, "model fingerprint")


def main() -> None:  # pragma: no cover - the counting instrument
    import collections
    import tempfile

    class _Capsys:
        """Enough of pytest's capsys for run_case: redirects sys.stdout/err to buffers."""

        def __init__(self):
            import io

            self.out, self.err = io.StringIO(), io.StringIO()
            sys.stdout, sys.stderr = self.out, self.err

        def readouterr(self):
            out, err = self.out.getvalue(), self.err.getvalue()
            self.out.seek(0), self.out.truncate(), self.err.seek(0), self.err.truncate()
            return out, err

    real = sys.stdout, sys.stderr
    with tempfile.TemporaryDirectory() as d:
        inputs = _make_inputs(Path(d) / "inputs")
        counts, bad = collections.Counter(), []
        skip = set(os.environ.get("RBS_FUZZ_SKIP", "").split(","))  # e.g. inputs an older tree runs out of memory on
        for case in CASES:
            if case.id in skip:
                counts["skipped"] += 1
                continue
            work = Path(d) / "w" / case.id
            work.mkdir(parents=True)
            cap = _Capsys()
            try:
                code, _, err = run_case(case, inputs, work, cap)
            finally:
                sys.stdout, sys.stderr = real
            kind = classify(code, err, case.fragment)
            counts[kind] += 1
            if kind != "clean":
                bad.append((case.id, kind, code, err.strip()[:300]))
    print(
        f"{len(CASES)} inputs: "
        + ", ".join(f"{k} {counts[k]}" for k in ("clean", "vague", "traceback", "accepted", "skipped"))
    )
    for row in bad:
        print(*row, sep=" | ")


if __name__ == "__main__":  # pragma: no cover
    main()
