"""Pipeline configs: frozen, typed, validated once when read from TOML.

A config names the training sweep(s) (``rbs_data`` sweeps), the fresh evaluation set, the surrogate
models to train, how the champion is chosen and registered, the design loop and how to execute.
Every error names the field (a dotted path into the file), the value and what is allowed; unknown
keys are refused with the list of known ones (the validator is :mod:`pipelines.config_reader`).
``rbs run`` reads a config with :func:`load_config` and does no work before it validated. The sweep
files a config names are read once, when it is validated: the config holds their definitions, and
its :attr:`~PipelineConfig.fingerprint` covers their content. See ``docs/pipelines.md`` for the format.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

CONFIGS_DIR = Path(__file__).resolve().parent / "configs"

# Evaluation figures the champion can be chosen by, and whether larger is better. Each is the mean,
# over ``evaluation.targets``, of the figure in surrogates.evaluation's summary on the fresh cases.
SELECTION_METRICS = {"p95_rel_error": False, "median_rel_error": False, "max_rel_error": False, "r2_log10": True}
HEADLINE_TARGETS = ("rms_theta_x_ddot", "rms_theta_y_ddot", "ptp_theta_x_ddot", "ptp_theta_y_ddot")
FRESH_DESIGNS = ("lhs", "sobol")

TOP_KEYS = (
    "name",
    "description",
    "experiment",
    "output_dir",
    "seed",
    "data",
    "evaluation",
    "models",
    "selection",
    "design_loop",
    "adaptive",
    "features",
    "execution",
)
DATA_KEYS = ("sweep", "sweeps", "n_samples", "seed")
EVAL_KEYS = ("n_cases", "seed", "design", "level", "targets")
MODEL_KEYS = ("name", "architecture", "params")
SELECTION_KEYS = ("metric", "registered_model", "alias")
DESIGN_KEYS = (
    "enabled",
    "model",
    "target",
    "limit",
    "load",
    "speed_points",
    "load_points",
    "level",
    "fixed",
    "n_check",
)
ADAPTIVE_KEYS = (
    "enabled",
    "model",
    "initial",
    "batch",
    "max_cases",
    "max_wall_s",
    "patience",
    "min_improvement",
    "acquisition",
    "seed",
    "holdout",
    "candidates",
    "compare",
    "calibration",
    "calibration_groups",
)
FEATURES_KEYS = ("compare", "model")
EXEC_KEYS = ("workers", "scheduler", "dask_workers", "progress")


class ConfigError(ValueError):
    """A pipeline config is invalid; the message names the field, the value and what is allowed."""


# --------------------------------------------------------------------------- value objects


@dataclass(frozen=True)
class DataConfig:
    """The training data: one ``rbs_data`` sweep (``sweep = "name-or-file"``), optionally with another
    design sample count / seed than the file's, or several (``sweeps = [...]``, no overrides), each
    generated into its own dataset and trained on together (``surrogates.load_dataset`` of all)."""

    sweeps: tuple[str, ...] = ("default",)  # shipped names or files, as given
    n_samples: int | None = None
    seed: int | None = None
    sweep_paths: tuple[str, ...] = field(default=(), compare=False)  # resolved files ("": a shipped name)
    definitions: tuple = ()  # the validated rbs_data.SweepDefinition of each, overrides applied (() : read again)

    @property
    def sources(self) -> tuple[str, ...]:
        """Each sweep as a resolved file path, or its shipped name."""
        paths = self.sweep_paths or ("",) * len(self.sweeps)
        return tuple(p or name for name, p in zip(self.sweeps, paths))


@dataclass(frozen=True)
class EvaluationConfig:
    """Fresh physics runs for evaluation: about ``n_cases`` new cases (rounded up to a multiple of
    the friction models) drawn inside the training ranges by ``design`` ("lhs" or "sobol"; None:
    the one the training set does not use) with ``seed`` (None: the training seed + 1), as
    ``rbs_data.fresh_sweep`` draws them. ``level``: interval level whose coverage is reported
    for models with uncertainty; ``targets``: the outputs the selection metric averages over."""

    n_cases: int = 64
    seed: int | None = None
    design: str | None = None
    level: float = 0.9
    targets: tuple[str, ...] = HEADLINE_TARGETS


@dataclass(frozen=True)
class ModelConfig:
    """One surrogate to train: a unique ``name``, a registered ``architecture`` and its hyperparameters
    (``params`` as sorted (key, value) pairs; lists become tuples). A nested table
    ``{architecture = "mlp", ...}`` is a model: an ensemble's ``estimator``, a distilled model's
    ``teacher`` and ``student``."""

    name: str
    architecture: str
    params: tuple[tuple[str, Any], ...] = ()

    def params_dict(self) -> dict[str, Any]:
        return {k: _thaw(v) for k, v in self.params}

    def build(self):
        """A new, unfitted surrogate (``surrogates.make_model``)."""
        return _build_model(self.architecture, self.params)


NESTED_MODEL_KEYS = ("estimator", "teacher", "student", "spread_student")  # hyperparameters that are models themselves


def _build_model(architecture: str, params: tuple):
    """``surrogates.make_model`` of frozen params; a nested model table becomes a model, recursively."""
    from surrogates import make_model

    kwargs = {}
    for k, v in params:
        if k in NESTED_MODEL_KEYS and isinstance(v, tuple) and v and isinstance(v[0], tuple):
            sub = tuple(p for p in v if p[0] != "architecture")
            v = _build_model(dict(v)["architecture"], sub)
        kwargs[k] = v
    return make_model(architecture, **kwargs)


@dataclass(frozen=True)
class SelectionConfig:
    """How the champion is chosen: the evaluation ``metric`` (see :data:`SELECTION_METRICS`), the
    registered-model name every trained model is registered under, and the alias of the best."""

    metric: str = "p95_rel_error"
    registered_model: str = "rbs-surrogate"
    alias: str = "champion"

    @property
    def higher_is_better(self) -> bool:
        return SELECTION_METRICS[self.metric]


@dataclass(frozen=True)
class DesignLoopConfig:
    """Operating-region map from a surrogate with uncertainty (see :mod:`pipelines.design_loop`).

    ``target`` (an rms_/ptp_ column) must stay below ``limit`` [its unit, rad/s² for theta channels]
    at the upper end of the central ``level`` interval; the map spans speed × ``load`` (a varied
    parameter path) on a ``speed_points`` × ``load_points`` grid; other varied inputs are held at
    ``fixed`` values (default: the middle of their range); ``n_check`` grid points per friction
    model are re-computed with the solver. ``model``: a model name of this config (default: the
    first one that gives uncertainty).
    """

    enabled: bool = True
    model: str | None = None
    target: str = "rms_theta_x_ddot"
    limit: float = 1e-2
    load: str = "operating.force_x"
    speed_points: int = 21
    load_points: int = 21
    level: float = 0.9
    fixed: tuple[tuple[str, float], ...] = ()
    n_check: int = 2


@dataclass(frozen=True)
class AdaptiveConfig:
    """Adaptive sampling (stage ``adaptive``, :mod:`pipelines.adaptive_loop`): the training data found
    by the surrogate itself inside the training sweep's box.

    ``initial`` cases [count] of a Sobol design start it (rounded up to whole points x friction
    models); each round trains ``model`` (a model of this config with uncertainty: ensemble or gp)
    and adds ``batch`` cases where ``acquisition`` (a name in :data:`surrogates.acquisition.ACQUISITIONS`)
    is largest, chosen among ``candidates`` Sobol points kept apart (greedy max-min distance). It
    stops at ``max_cases`` cases, after ``max_wall_s`` [s] of the stage, or when the mean p95
    relative error on ``holdout`` fresh cases [count] has not improved by ``min_improvement``
    (relative, e.g. 0.02 = 2 %) for ``patience`` rounds. ``seed`` seeds every design of the stage.
    ``compare``: also train on the same numbers of space-filling (nested Sobol) cases, for the
    report's error-against-cases plot (costs ``max_cases`` more solver runs). ``calibration``: fresh
    Latin-hypercube cases [count] (0: none) on which every model of the run that takes a calibration
    set (an ensemble's interval scale) is calibrated, instead of on a share of the training cases:
    the adaptive cases crowd where the model was unsure, so a share of them is not drawn like the
    fresh cases the intervals are for (issue 12 note). ``calibration_groups``: a grouping of
    :mod:`surrogates.calibration_groups` (None: one uniform design); then ``calibration`` cases are
    drawn in *each* group, uniformly inside it (the first points of one Sobol sequence that fall in
    it), so that a model calibrated per group (an ensemble's ``calibration_groups``) has enough cases
    in a small regime.
    """

    enabled: bool = False
    model: str | None = None
    initial: int = 64
    batch: int = 32
    max_cases: int = 256
    max_wall_s: float = 600.0
    patience: int = 2
    min_improvement: float = 0.02
    acquisition: str = "spread"
    seed: int = 0
    holdout: int = 32
    candidates: int = 1024
    compare: bool = False
    calibration: int = 0
    calibration_groups: str | None = None

    def to_dict(self) -> dict:
        out = {k: getattr(self, k) for k in ADAPTIVE_KEYS if k not in ("model", "calibration_groups")}
        if self.model is not None:
            out["model"] = self.model
        if self.calibration_groups is not None:
            out["calibration_groups"] = self.calibration_groups
        return out


@dataclass(frozen=True)
class FeaturesConfig:
    """Feature-set comparison (stage ``features``, issue 12.4): ``model`` (a model of this config whose
    inputs can take derived features; default the first ``mlp``) is refitted on the training data once
    per entry of ``compare`` and scored on the fresh evaluation cases. An entry is ``"none"`` (the
    operating conditions only) or names of :data:`surrogates.derived.DERIVED_FEATURES` joined by
    ``+`` (e.g. ``"bearing_load_ratio"``, ``"quasi_static"``, ``"bearing_load_ratio+quasi_static"``).
    Empty ``compare``: the stage does not run."""

    compare: tuple[str, ...] = ()
    model: str | None = None

    @property
    def enabled(self) -> bool:
        return bool(self.compare)

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"compare": list(self.compare)}
        if self.model is not None:
            out["model"] = self.model
        return out


def feature_set_names(entry: str) -> tuple[str, ...]:
    """The derived-feature names of a ``[features] compare`` entry (``"none"``: none)."""
    return () if entry == "none" else tuple(entry.split("+"))


@dataclass(frozen=True)
class ExecutionConfig:
    """Where generation runs (does not change any result): ``workers`` local processes (None: all
    cores; 0: in this process), or a Dask ``scheduler`` address, or a LocalCluster of
    ``dask_workers``; ``progress`` bars on or off."""

    workers: int | None = None
    scheduler: str | None = None
    dask_workers: int | None = None
    progress: bool = True


@dataclass(frozen=True)
class PipelineConfig:
    """A validated pipeline config; build it with :func:`load_config` or :meth:`from_dict`."""

    name: str
    models: tuple[ModelConfig, ...]
    description: str = ""
    experiment: str = "rbs"
    output_dir: str = ""  # "" means rbs_outputs/<name> under the working directory
    seed: int = 0
    data: DataConfig = DataConfig()
    evaluation: EvaluationConfig = EvaluationConfig()
    selection: SelectionConfig = SelectionConfig()
    design_loop: DesignLoopConfig = DesignLoopConfig()
    execution: ExecutionConfig = ExecutionConfig()
    adaptive: AdaptiveConfig = AdaptiveConfig()
    features: FeaturesConfig = FeaturesConfig()
    source: str = field(default="config", compare=False)

    # ---- derived
    def model(self, name: str) -> ModelConfig:
        for m in self.models:
            if m.name == name:
                return m
        raise KeyError(f"no model {name!r} in config {self.name!r}; models: {', '.join(m.name for m in self.models)}")

    def train_sweeps(self) -> tuple:
        """The training sweeps (:class:`rbs_data.SweepDefinition`), in config order, design overrides
        applied: the definitions read when the config was validated (a config built without them
        reads its sweep files now)."""
        if self.data.definitions:
            return tuple(self.data.definitions)
        import rbs_data

        sweeps = tuple(rbs_data.load_sweep(src) for src in self.data.sources)
        if self.data.n_samples is not None or self.data.seed is not None:
            sweeps = (sweeps[0].with_design(seed=self.data.seed, n_samples=self.data.n_samples),)
        return sweeps

    def train_sweep(self):
        """The training sweep; with several, :func:`rbs_data.union_sweep` of them (as the joined
        training data records it): the first sweep widened to every range and friction model. Its
        design is the first sweep's: count cases with :meth:`train_sweeps`."""
        import rbs_data

        return rbs_data.union_sweep(self.train_sweeps())

    def eval_sweep(self):
        """The fresh evaluation sweep (:func:`evaluation_sweep` of the training sweeps)."""
        e = self.evaluation
        return evaluation_sweep(self.train_sweeps(), e.n_cases, e.seed, e.design)

    def output_path(self, base: "str | Path | None" = None) -> Path:
        """Output directory: ``output_dir`` (relative to ``base`` or the working directory)."""
        out = Path(self.output_dir or f"rbs_outputs/{self.name}")
        return out if out.is_absolute() or base is None else Path(base) / out

    # ---- (de)serialisation
    def to_dict(self) -> dict:
        """Plain TOML/JSON-able form; ``from_dict(to_dict())`` gives an equal config."""
        out: dict[str, Any] = {
            "name": self.name,
            "description": self.description,
            "experiment": self.experiment,
            "output_dir": self.output_dir,
            "seed": self.seed,
        }
        sources = self.data.sources
        data: dict[str, Any] = {"sweep": sources[0]} if len(sources) == 1 else {"sweeps": list(sources)}
        if self.data.n_samples is not None:
            data["n_samples"] = self.data.n_samples
        if self.data.seed is not None:
            data["seed"] = self.data.seed
        out["data"] = data
        e = self.evaluation
        out["evaluation"] = {
            "n_cases": e.n_cases,
            "level": e.level,
            "targets": list(e.targets),
            **{k: v for k, v in (("seed", e.seed), ("design", e.design)) if v is not None},
        }
        out["models"] = [
            {"name": m.name, "architecture": m.architecture, "params": m.params_dict()} for m in self.models
        ]
        out["selection"] = {
            "metric": self.selection.metric,
            "registered_model": self.selection.registered_model,
            "alias": self.selection.alias,
        }
        dl = self.design_loop
        loop = {
            "enabled": dl.enabled,
            "target": dl.target,
            "limit": dl.limit,
            "load": dl.load,
            "speed_points": dl.speed_points,
            "load_points": dl.load_points,
            "level": dl.level,
            "fixed": dict(dl.fixed),
            "n_check": dl.n_check,
        }
        if dl.model is not None:
            loop["model"] = dl.model
        out["design_loop"] = loop
        if self.adaptive != AdaptiveConfig():  # absent: the fingerprint of a config without it is unchanged
            out["adaptive"] = self.adaptive.to_dict()
        if self.features != FeaturesConfig():  # absent: the fingerprint of a config without it is unchanged
            out["features"] = self.features.to_dict()
        ex = self.execution
        out["execution"] = {
            k: v
            for k, v in (
                ("workers", ex.workers),
                ("scheduler", ex.scheduler),
                ("dask_workers", ex.dask_workers),
                ("progress", ex.progress),
            )
            if v is not None
        }
        return out

    def flat_params(self) -> dict[str, str]:
        """Every config value as ``{dotted.key: str(value)}`` (MLflow params)."""
        flat: dict[str, str] = {}

        def walk(prefix: str, v: Any) -> None:
            if isinstance(v, Mapping) and v:
                for k, sub in v.items():
                    walk(f"{prefix}.{k}" if prefix else str(k), sub)
            else:
                flat[prefix] = json.dumps(v) if not isinstance(v, str) else v

        d = self.to_dict()
        models = d.pop("models")
        walk("", d)
        for m in models:
            walk(f"models.{m['name']}", {"architecture": m["architecture"], "params": m["params"]})
        return flat

    @property
    def fingerprint(self) -> str:
        """sha256 (16 hex) of the canonical config without its execution section, its training data
        given by content: the validated definition of every training sweep (design overrides
        applied) instead of the file names, so an edited sweep file changes it and a moved one does not."""
        d = self.to_dict()
        d.pop("execution")
        d["data"] = {"sweeps": [s.to_dict() for s in self.train_sweeps()]}
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=repr).encode()).hexdigest()[:16]

    def with_overrides(self, **changes: Any) -> "PipelineConfig":
        """A re-validated copy with top-level or ``section.key`` values replaced,
        e.g. ``with_overrides(**{"execution.workers": 0, "output_dir": "x"})``."""
        d = self.to_dict()
        for key, value in changes.items():
            section, _, sub = key.partition(".")
            if sub:
                d.setdefault(section, {})[sub] = value
            else:
                d[section] = value
        return PipelineConfig.from_dict(d, source=self.source, base_dir=None)

    @classmethod
    def from_dict(
        cls, data: Mapping[str, Any], source: str = "config", base_dir: "str | Path | None" = None
    ) -> "PipelineConfig":
        """Validate a parsed config; raises :class:`ConfigError` naming field, value and rule.
        ``base_dir``: directory a relative ``data.sweep(s)`` file path is resolved against first."""
        from .config_reader import ConfigReader

        return ConfigReader(source, base_dir).config(data)


def evaluation_sweep(sweeps, n_cases: int, seed: int | None = None, design: str | None = None):
    """The fresh evaluation sweep of training ``sweeps``: :func:`rbs_data.fresh_sweep` over their
    union (:func:`rbs_data.union_sweep`), refusing each one's design and seed. It equals
    ``surrogates.api.fresh_sweep`` of the joined training data's metadata."""
    import rbs_data

    sweeps = tuple(sweeps)
    return rbs_data.fresh_sweep(
        rbs_data.union_sweep(sweeps), n_cases, seed, design, used_designs=[s.design.to_dict() for s in sweeps]
    )


def freeze(v: Any) -> Any:
    """A parsed TOML value as hashable tuples: lists become tuples, tables sorted (key, value) pairs."""
    if isinstance(v, list):
        return tuple(freeze(x) for x in v)
    if isinstance(v, Mapping):
        return tuple(sorted((str(k), freeze(x)) for k, x in v.items()))
    return v


def _thaw(v: Any) -> Any:
    """Inverse of :func:`freeze` for TOML output: sorted pair tuples become tables, tuples lists."""
    if isinstance(v, tuple) and v and all(isinstance(x, tuple) and len(x) == 2 and isinstance(x[0], str) for x in v):
        return {k: _thaw(x) for k, x in v}
    if isinstance(v, tuple):
        return [_thaw(x) for x in v]
    return v


# --------------------------------------------------------------------------- loading


def shipped_configs() -> dict[str, Path]:
    """Configs shipped with the package, by name (file stem)."""
    return {p.stem: p for p in sorted(CONFIGS_DIR.glob("*.toml"))}


def load_config(config: "str | Path | PipelineConfig | None" = None) -> PipelineConfig:
    """A config from a TOML file, the name of a shipped config, or None for ``default``."""
    if isinstance(config, PipelineConfig):
        return config
    config = "default" if config is None else config
    path = Path(config).expanduser()
    if not path.is_file():
        shipped = shipped_configs()
        stem = path.name[:-5] if path.name.endswith(".toml") else path.name
        if str(config) == path.name and stem in shipped:
            path = shipped[stem]
        else:
            raise FileNotFoundError(
                f"no config file {str(config)!r} and no shipped config of that name; shipped: {', '.join(shipped)}"
            )
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    return PipelineConfig.from_dict(data, source=str(path), base_dir=path.parent)
