"""Pipeline configs: frozen, typed, validated once when read from TOML.

A config names the training sweep(s) (``rbs_data`` sweeps), the fresh evaluation set, the surrogate
models to train, how the champion is chosen and registered, the design loop and how to execute.
Every error names the field (a dotted path into the file), the value and what is allowed; unknown
keys are refused with the list of known ones. ``rbs run`` reads a config with :func:`load_config`
and does no work before it validated. See ``docs/pipelines.md`` for the format.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from rbs_data.paths import name_problem
from rbs_data.toml_reader import TableReader

CONFIGS_DIR = Path(__file__).resolve().parent / "configs"

# Evaluation figures the champion can be chosen by, and whether larger is better. Each is the mean,
# over ``evaluation.targets``, of the figure in surrogates.evaluation's summary on the fresh cases.
SELECTION_METRICS = {"p95_rel_error": False, "median_rel_error": False, "max_rel_error": False,
                     "r2_log10": True}
HEADLINE_TARGETS = ("rms_theta_x_ddot", "rms_theta_y_ddot", "ptp_theta_x_ddot", "ptp_theta_y_ddot")
FRESH_DESIGNS = ("lhs", "sobol")

TOP_KEYS = ("name", "description", "experiment", "output_dir", "seed", "data", "evaluation", "models",
            "selection", "design_loop", "execution")
DATA_KEYS = ("sweep", "sweeps", "n_samples", "seed")
EVAL_KEYS = ("n_cases", "seed", "design", "level", "targets")
MODEL_KEYS = ("name", "architecture", "params")
SELECTION_KEYS = ("metric", "registered_model", "alias")
DESIGN_KEYS = ("enabled", "model", "target", "limit", "load", "speed_points", "load_points", "level", "fixed",
               "n_check")
EXEC_KEYS = ("workers", "scheduler", "dask_workers", "progress")


class ConfigError(ValueError):
    """A pipeline config is invalid; the message names the field, the value and what is allowed."""


# --------------------------------------------------------------------------- value objects

@dataclass(frozen=True)
class DataConfig:
    """The training data: one ``rbs_data`` sweep (``sweep = "name-or-file"``), optionally with another
    design sample count / seed than the file's, or several (``sweeps = [...]``, no overrides), each
    generated into its own dataset and trained on together (``surrogates.load_dataset`` of all)."""

    sweeps: tuple[str, ...] = ("default",)     # shipped names or files, as given
    n_samples: int | None = None
    seed: int | None = None
    sweep_paths: tuple[str, ...] = field(default=(), compare=False)   # resolved files ("": a shipped name)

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
    ``surrogates.api.fresh_sweep`` draws them. ``level``: interval level whose coverage is reported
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


NESTED_MODEL_KEYS = ("estimator", "teacher", "student", "spread_student")   # hyperparameters that are models themselves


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
    output_dir: str = ""            # "" means rbs_outputs/<name> under the working directory
    seed: int = 0
    data: DataConfig = DataConfig()
    evaluation: EvaluationConfig = EvaluationConfig()
    selection: SelectionConfig = SelectionConfig()
    design_loop: DesignLoopConfig = DesignLoopConfig()
    execution: ExecutionConfig = ExecutionConfig()
    source: str = field(default="config", compare=False)

    # ---- derived
    def model(self, name: str) -> ModelConfig:
        for m in self.models:
            if m.name == name:
                return m
        raise KeyError(f"no model {name!r} in config {self.name!r}; models: {', '.join(m.name for m in self.models)}")

    def train_sweeps(self) -> tuple:
        """The training sweeps (:class:`rbs_data.SweepDefinition`), in config order, design overrides applied."""
        import rbs_data
        sweeps = tuple(rbs_data.load_sweep(src) for src in self.data.sources)
        if self.data.n_samples is not None or self.data.seed is not None:
            sweeps = (sweeps[0].with_design(seed=self.data.seed, n_samples=self.data.n_samples),)
        return sweeps

    def train_sweep(self):
        """The training sweep; with several, their union as the joined training data records it
        (:func:`training_metadata`): the first sweep widened to every range and friction model. Its
        design is the first sweep's: count cases with :meth:`train_sweeps`."""
        return joined_sweep(self.train_sweeps())

    def eval_sweep(self):
        """The fresh evaluation sweep: ``surrogates.api.fresh_sweep`` of the training data's metadata
        (with several sweeps: over the union of their ranges, refusing each one's design and seed)."""
        from surrogates.api import fresh_sweep
        e = self.evaluation
        return fresh_sweep(training_metadata(self.train_sweeps()), e.n_cases, e.seed, e.design)

    def output_path(self, base: "str | Path | None" = None) -> Path:
        """Output directory: ``output_dir`` (relative to ``base`` or the working directory)."""
        out = Path(self.output_dir or f"rbs_outputs/{self.name}")
        return out if out.is_absolute() or base is None else Path(base) / out

    # ---- (de)serialisation
    def to_dict(self) -> dict:
        """Plain TOML/JSON-able form; ``from_dict(to_dict())`` gives an equal config."""
        out: dict[str, Any] = {"name": self.name, "description": self.description, "experiment": self.experiment,
                               "output_dir": self.output_dir, "seed": self.seed}
        sources = self.data.sources
        data: dict[str, Any] = {"sweep": sources[0]} if len(sources) == 1 else {"sweeps": list(sources)}
        if self.data.n_samples is not None:
            data["n_samples"] = self.data.n_samples
        if self.data.seed is not None:
            data["seed"] = self.data.seed
        out["data"] = data
        e = self.evaluation
        out["evaluation"] = {"n_cases": e.n_cases, "level": e.level, "targets": list(e.targets),
                             **{k: v for k, v in (("seed", e.seed), ("design", e.design)) if v is not None}}
        out["models"] = [{"name": m.name, "architecture": m.architecture, "params": m.params_dict()}
                         for m in self.models]
        out["selection"] = {"metric": self.selection.metric, "registered_model": self.selection.registered_model,
                            "alias": self.selection.alias}
        dl = self.design_loop
        loop = {"enabled": dl.enabled, "target": dl.target, "limit": dl.limit, "load": dl.load,
                "speed_points": dl.speed_points, "load_points": dl.load_points, "level": dl.level,
                "fixed": dict(dl.fixed), "n_check": dl.n_check}
        if dl.model is not None:
            loop["model"] = dl.model
        out["design_loop"] = loop
        ex = self.execution
        out["execution"] = {k: v for k, v in (("workers", ex.workers), ("scheduler", ex.scheduler),
                                              ("dask_workers", ex.dask_workers), ("progress", ex.progress))
                            if v is not None}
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
        """sha256 (16 hex) of the canonical config without its execution section."""
        d = self.to_dict()
        d.pop("execution")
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
    def from_dict(cls, data: Mapping[str, Any], source: str = "config",
                  base_dir: "str | Path | None" = None) -> "PipelineConfig":
        """Validate a parsed config; raises :class:`ConfigError` naming field, value and rule.
        ``base_dir``: directory a relative ``data.sweep(s)`` file path is resolved against first."""
        return _Validator(source, base_dir).config(data)


# --------------------------------------------------------------------------- validation

def _freeze(v: Any) -> Any:
    if isinstance(v, list):
        return tuple(_freeze(x) for x in v)
    if isinstance(v, Mapping):
        return tuple(sorted((str(k), _freeze(x)) for k, x in v.items()))
    return v


def _thaw(v: Any) -> Any:
    """Inverse of :func:`_freeze` for TOML output: sorted pair tuples become tables, tuples lists."""
    if isinstance(v, tuple) and v and all(isinstance(x, tuple) and len(x) == 2 and isinstance(x[0], str) for x in v):
        return {k: _thaw(x) for k, x in v}
    if isinstance(v, tuple):
        return [_thaw(x) for x in v]
    return v


class _Validator(TableReader):
    error = ConfigError
    allowed_word = "known"

    def __init__(self, source: str, base_dir: "str | Path | None"):
        super().__init__(source)
        self.base_dir = Path(base_dir) if base_dir is not None else None

    def string(self, value: Any, where: str, pattern: bool = False) -> str:
        value = super().string(value, where)
        problem = name_problem(value) if pattern else None
        if problem:
            raise self.fail(where, f"= {value!r} {problem}")
        return value

    def integer(self, value: Any, where: str, lo: int, hi: int | None = None, optional: bool = False) -> int | None:
        if value is None and optional:
            return None
        if isinstance(value, bool) or not isinstance(value, int) or value < lo or (hi is not None and value > hi):
            rng = f"in [{lo}, {hi}]" if hi is not None else f">= {lo}"
            raise self.fail(where, f"= {value!r} must be an integer {rng}")
        return value

    def number(self, value: Any, where: str, lo: float, hi: float, open_lo: bool = False,
               open_hi: bool = False) -> float:
        ok = not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
        if ok:
            ok = (value > lo if open_lo else value >= lo) and (value < hi if open_hi else value <= hi)
        if not ok:
            rng = f"{'(' if open_lo else '['}{lo:g}, {hi:g}{')' if open_hi else ']'}"
            raise self.fail(where, f"= {value!r} must be a number in {rng}")
        return float(value)

    def boolean(self, value: Any, where: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(where, f"= {value!r} must be true or false")
        return value

    # -- sections
    def one_sweep(self, name: str, where: str):
        """(resolved file or "", sweep) of a shipped sweep name or a sweep file (relative: to the
        config's directory first)."""
        import rbs_data
        path = Path(name).expanduser()
        candidates = []
        if not path.is_absolute() and self.base_dir is not None:
            candidates.append(self.base_dir / path)
        candidates.append(path)
        resolved = next((str(p.resolve()) for p in candidates if p.is_file()), "")
        try:
            return resolved, rbs_data.load_sweep(resolved or name)
        except (FileNotFoundError, rbs_data.SweepError) as exc:
            raise self.fail(where, f"= {name!r}: {exc}") from None

    def data_section(self, tbl: Mapping[str, Any]) -> tuple[DataConfig, tuple]:
        import rbs_data
        tbl = self.table(tbl, "data", DATA_KEYS)
        if "sweeps" in tbl:
            if "sweep" in tbl:
                raise self.fail("data.sweeps", "cannot be combined with data.sweep; give one sweep as "
                                               "sweep = \"name\" or several as sweeps = [\"a\", \"b\"]")
            names = tbl["sweeps"]
            if not isinstance(names, list) or not names:
                raise self.fail("data.sweeps", f"= {names!r} must be a non-empty list of shipped sweep names "
                                               "or sweep files")
            wheres = [f"data.sweeps[{i}]" for i in range(len(names))]
        else:
            names, wheres = [tbl.get("sweep", "default")], ["data.sweep"]
        names = [self.string(n, w) for n, w in zip(names, wheres)]
        resolved, sweeps = zip(*(self.one_sweep(n, w) for n, w in zip(names, wheres)))
        n_samples = self.integer(tbl.get("n_samples"), "data.n_samples", 1, optional=True)
        seed = self.integer(tbl.get("seed"), "data.seed", 0, optional=True)
        if n_samples is not None or seed is not None:
            bad = "data.n_samples" if n_samples is not None else "data.seed"
            if len(sweeps) > 1:
                raise self.fail(bad, f"cannot be set with several sweeps (data.sweeps lists {len(sweeps)}); "
                                     "set n_samples and seed in each sweep file")
            if sweeps[0].design.kind == "grid":
                raise self.fail(bad, f"cannot be set: sweep {sweeps[0].name!r} uses the grid design "
                                     f"(n_samples and seed apply to lhs/sobol)")
            try:
                sweeps = (sweeps[0].with_design(seed=seed, n_samples=n_samples),)
            except rbs_data.SweepError as exc:
                raise self.fail(bad, f"is not usable with sweep {sweeps[0].name!r}: {exc}") from None
        self.check_sweeps(sweeps, names, wheres)
        try:
            joined_sweep(sweeps)
        except ValueError as exc:
            raise self.fail("data.sweeps", f"cannot be joined into one training set: their union (the first "
                                           f"sweep widened to every range) is not a valid sweep: {exc}") from None
        return DataConfig(tuple(names), n_samples, seed, tuple(resolved)), sweeps

    def check_sweeps(self, sweeps: tuple, names: list[str], wheres: list[str]) -> None:
        """Several training sweeps are joined into one training set: unique names (each names its
        dataset directory) and the same inputs and physics (only ranges, designs and friction models
        may differ)."""
        import solver
        first = sweeps[0]
        same = (("varied parameters", lambda s: sorted(s.paths)), ("settings", lambda s: solver.flatten(s.settings)),
                ("spectra_channels", lambda s: sorted(s.spectra_channels)),
                ("parameter_set", lambda s: s.parameter_set), ("fixed", lambda s: dict(s.fixed)))
        for i, s in enumerate(sweeps[1:], 1):
            where = f"{wheres[i]} = {names[i]!r}"
            if any(s.name == t.name for t in sweeps[:i]):
                raise self.fail(where, f"gives a second sweep named {s.name!r}; the training sweeps need "
                                       "distinct names (each is generated into data/train-<name>)")
            for what, key in same:
                mine, theirs = key(s), key(first)
                if mine != theirs:
                    if isinstance(mine, dict):     # name the differing entries only
                        keys = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
                        mine, theirs = ({k: d.get(k) for k in keys} for d in (mine, theirs))
                    raise self.fail(where, f"(sweep {s.name!r}) differs from {wheres[0]} (sweep {first.name!r}) "
                                           f"in its {what}: {mine!r} against {theirs!r}; joined training "
                                           "sweeps may differ only in ranges, designs and friction models")

    def eval_section(self, tbl: Mapping[str, Any], sweeps: tuple) -> EvaluationConfig:
        from surrogates.api import fresh_sweep
        tbl = self.table(tbl, "evaluation", EVAL_KEYS)
        n = self.integer(tbl.get("n_cases", 64), "evaluation.n_cases", 1)
        seed = self.integer(tbl.get("seed"), "evaluation.seed", 0, 2**32 - 1, optional=True)
        design = tbl.get("design")
        if design is not None and design not in FRESH_DESIGNS:
            raise self.fail("evaluation.design", f"= {design!r} is not allowed; expected one of "
                                                 f"{', '.join(FRESH_DESIGNS)}")
        level = self.number(tbl.get("level", 0.9), "evaluation.level", 0, 1, open_lo=True, open_hi=True)
        targets = tbl.get("targets", list(HEADLINE_TARGETS))
        known = [f"{p}{ch}" for p in ("rms_", "ptp_") for ch in _channels()]
        if not isinstance(targets, list) or not targets:
            raise self.fail("evaluation.targets", f"= {targets!r} must be a non-empty list; known: {', '.join(known)}")
        for t in targets:
            if t not in known:
                raise self.fail("evaluation.targets", f"contains {t!r}, not a target; known: {', '.join(known)}")
        try:
            fresh_sweep(training_metadata(sweeps), n, seed, design)
        except ValueError as exc:
            where = "evaluation.seed" if "seed" in str(exc) else "evaluation.design"
            what = " + ".join(repr(s.name) for s in sweeps)
            raise self.fail(where, f"is not usable with the training sweep {what}: {exc}") from None
        return EvaluationConfig(n, seed, design, level, tuple(targets))

    def models_section(self, value: Any, seed: int) -> tuple[ModelConfig, ...]:
        from surrogates import available_architectures, get_architecture
        if not isinstance(value, list) or not value:
            raise self.fail("models", f"= {value!r} must be a non-empty array of tables ([[models]])")
        known = available_architectures()
        out, names = [], set()
        for i, tbl in enumerate(value):
            where = f"models[{i}]"
            tbl = self.table(tbl, where, MODEL_KEYS)
            if "architecture" not in tbl:
                raise self.fail(f"{where}.architecture", f"is missing; known: {', '.join(known)}")
            arch = tbl["architecture"]
            if arch not in known:
                raise self.fail(f"{where}.architecture", f"= {arch!r} is not a known architecture; "
                                                         f"known: {', '.join(known)}")
            name = self.string(tbl.get("name", arch), f"{where}.name", pattern=True)
            if name in names:
                raise self.fail(f"{where}.name", f"= {name!r} is used by another model; names must be unique")
            names.add(name)
            params = tbl.get("params", {})
            if not isinstance(params, Mapping):
                raise self.fail(f"{where}.params", f"= {params!r} must be a table of hyperparameters")
            params = dict(params)
            if "seed" in get_architecture(arch)._get_param_names():
                params.setdefault("seed", seed)
            for key in NESTED_MODEL_KEYS:
                self.check_nested(params.get(key), f"{where}.params.{key}", known)
            model = ModelConfig(name, arch, tuple(sorted((k, _freeze(v)) for k, v in params.items())))
            self.check_model(model, where)
            out.append(model)
        return tuple(out)

    def check_nested(self, est: Any, where: str, known) -> None:
        """A nested model table (an ensemble's member, a distilled model's teacher or student)."""
        if est is None:
            return
        if not isinstance(est, Mapping) or est.get("architecture") not in known:
            raise self.fail(where, f"= {est!r} must be a table with an architecture "
                                   f"(known: {', '.join(known)}) and its parameters")
        for key in NESTED_MODEL_KEYS:
            self.check_nested(est.get(key), f"{where}.{key}", known)

    def check_model(self, model: ModelConfig, where: str) -> None:
        """Build the model and check its hyperparameters now, so a bad value fails before any work."""
        try:
            est = model.build()
            check = getattr(est, "validate_params", None) or getattr(est, "_validate_params", None)
            if check is not None:
                check()
        except (ValueError, TypeError, KeyError) as exc:
            msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
            raise self.fail(f"{where}.params", f"(model {model.name!r}, architecture {model.architecture!r}): "
                                               f"{msg}") from None

    def check_targets(self, models: tuple[ModelConfig, ...], evaluation: EvaluationConfig,
                      design: DesignLoopConfig) -> None:
        """Models that restrict their targets must predict the evaluated ones (and the design target)."""
        for i, m in enumerate(models):
            own = dict(m.params).get("targets")
            if own is None:
                continue
            wanted = list(evaluation.targets) + ([design.target] if design.enabled else [])
            missing = [t for t in wanted if t not in own]
            if missing:
                raise self.fail(f"models[{i}].params.targets", f"= {list(own)!r} lacks {missing}, which "
                                                               "evaluation.targets / design_loop.target need")

    def selection_section(self, tbl: Mapping[str, Any]) -> SelectionConfig:
        tbl = self.table(tbl, "selection", SELECTION_KEYS)
        metric = tbl.get("metric", SelectionConfig.metric)
        if metric not in SELECTION_METRICS:
            raise self.fail("selection.metric", f"= {metric!r} is not a known metric; known: "
                                                f"{', '.join(SELECTION_METRICS)}")
        name = self.string(tbl.get("registered_model", SelectionConfig.registered_model), "selection.registered_model", pattern=True)
        alias = self.string(tbl.get("alias", "champion"), "selection.alias")
        if not re.match(r"^[A-Za-z_][A-Za-z0-9_\-]*$", alias) or re.match(r"^[vV]\d+$", alias) or alias == "latest":
            raise self.fail("selection.alias", f"= {alias!r} must be letters, digits, '_' and '-', start with a "
                                               "letter, and not be 'latest' or look like a version (v1)")
        return SelectionConfig(metric, name, alias)

    def design_section(self, tbl: Mapping[str, Any], sweep, models: tuple[ModelConfig, ...]) -> DesignLoopConfig:
        tbl = self.table(tbl, "design_loop", DESIGN_KEYS)
        d = DesignLoopConfig()
        enabled = self.boolean(tbl.get("enabled", d.enabled), "design_loop.enabled")
        model = tbl.get("model")
        with_std = [m.name for m in models if m.build().supports_std]
        if model is not None:
            if model not in {m.name for m in models}:
                raise self.fail("design_loop.model", f"= {model!r} is not a model of this config; models: "
                                                     f"{', '.join(m.name for m in models)}")
            if enabled and model not in with_std:
                raise self.fail("design_loop.model", f"= {model!r} gives no uncertainty; the map needs one of: "
                                                     f"{', '.join(with_std) or 'none (add an ensemble or gp model)'}")
        elif enabled and not with_std:
            raise self.fail("design_loop.enabled", "= true needs a model with uncertainty (architecture ensemble "
                                                   "or gp); add one or set design_loop.enabled = false")
        target = self.string(tbl.get("target", d.target), "design_loop.target")
        known_targets = [f"{p}{ch}" for p in ("rms_", "ptp_") for ch in _channels()]
        if target not in known_targets:
            raise self.fail("design_loop.target", f"= {target!r} is not a target; known: {', '.join(known_targets)}")
        limit = self.number(tbl.get("limit", d.limit), "design_loop.limit", 0, math.inf, open_lo=True, open_hi=True)
        ranges = {p.path: _range(p) for p in sweep.parameters}
        speed = "operating.speed_rpm"
        load = self.string(tbl.get("load", d.load), "design_loop.load")
        if enabled:
            if speed not in ranges:
                raise self.fail("design_loop.enabled", f"= true needs the training sweep {sweep.name!r} to vary "
                                                       f"{speed}; it varies: {', '.join(ranges) or 'nothing'}")
            if load == speed or load not in ranges:
                others = [p for p in ranges if p != speed]
                raise self.fail("design_loop.load", f"= {load!r} must be a parameter the training sweep varies "
                                                    f"besides speed; allowed: {', '.join(others) or 'none'}")
        sp = self.integer(tbl.get("speed_points", d.speed_points), "design_loop.speed_points", 2, 400)
        lp = self.integer(tbl.get("load_points", d.load_points), "design_loop.load_points", 2, 400)
        level = self.number(tbl.get("level", d.level), "design_loop.level", 0, 1, open_lo=True, open_hi=True)
        fixed_tbl = tbl.get("fixed", {})
        if not isinstance(fixed_tbl, Mapping):
            raise self.fail("design_loop.fixed", f"= {fixed_tbl!r} must be a table of parameter = value")
        fixed = []
        for path, value in _flat(fixed_tbl).items():
            where = f"design_loop.fixed.{json.dumps(path)}"
            if path in (speed, load) or path not in ranges:
                allowed = [p for p in ranges if p not in (speed, load)]
                raise self.fail(where, f"is not a varied input held fixed by the map; allowed: "
                                       f"{', '.join(allowed) or 'none'}")
            lo, hi = ranges[path]
            fixed.append((path, self.number(value, where, lo, hi)))
        n_check = self.integer(tbl.get("n_check", d.n_check), "design_loop.n_check", 0, 100)
        return DesignLoopConfig(enabled, model, target, limit, load, sp, lp, level, tuple(sorted(fixed)), n_check)

    def exec_section(self, tbl: Mapping[str, Any]) -> ExecutionConfig:
        tbl = self.table(tbl, "execution", EXEC_KEYS)
        workers = self.integer(tbl.get("workers"), "execution.workers", 0, optional=True)
        scheduler = tbl.get("scheduler")
        if scheduler is not None:
            scheduler = self.string(scheduler, "execution.scheduler")
        dask_workers = self.integer(tbl.get("dask_workers"), "execution.dask_workers", 1, optional=True)
        given = [k for k, v in (("workers", workers), ("scheduler", scheduler), ("dask_workers", dask_workers))
                 if v is not None]
        if len(given) > 1:
            raise self.fail(f"execution.{given[1]}", f"cannot be combined with execution.{given[0]}; give one "
                                                     "of workers, scheduler, dask_workers")
        progress = self.boolean(tbl.get("progress", True), "execution.progress")
        return ExecutionConfig(workers, scheduler, dask_workers, progress)

    def config(self, data: Mapping[str, Any]) -> PipelineConfig:
        data = self.table(data, "", TOP_KEYS)
        if "name" not in data:
            raise self.fail("name", "is missing")
        name = self.string(data["name"], "name", pattern=True)
        description = data.get("description", "")
        if not isinstance(description, str):
            raise self.fail("description", f"= {description!r} must be a string")
        experiment = self.string(data.get("experiment", "rbs"), "experiment")
        output_dir = data.get("output_dir", "")
        if not isinstance(output_dir, str):
            raise self.fail("output_dir", f"= {output_dir!r} must be a string (a directory path)")
        seed = self.integer(data.get("seed", 0), "seed", 0, 2**32 - 1)
        data_cfg, sweeps = self.data_section(data.get("data", {}))
        evaluation = self.eval_section(data.get("evaluation", {}), sweeps)
        models = self.models_section(data.get("models"), seed)
        selection = self.selection_section(data.get("selection", {}))
        design = self.design_section(data.get("design_loop", {}), joined_sweep(sweeps), models)
        execution = self.exec_section(data.get("execution", {}))
        self.check_targets(models, evaluation, design)
        return PipelineConfig(name=name, models=models, description=description, experiment=experiment,
                              output_dir=output_dir, seed=seed, data=data_cfg, evaluation=evaluation,
                              selection=selection, design_loop=design, execution=execution, source=self.source)


def joined_sweep(sweeps):
    """The one training sweep, or for several their union as :func:`training_metadata` records it
    (validated): the first sweep widened to every range and friction model, with the first's design."""
    import rbs_data
    sweeps = tuple(sweeps)
    if len(sweeps) == 1:
        return sweeps[0]
    return rbs_data.SweepDefinition.from_dict(training_metadata(sweeps)["sweep"], source="training sweeps")


def training_metadata(sweeps) -> dict:
    """What the training data's metadata (``surrogates.load_dataset`` of the sweeps' datasets) says
    about its sweep, from the sweep definitions alone: ``{"sweep": ...}`` for one sweep; for several,
    ``surrogates.data.concat``'s join: ``sweep`` widened to the union of the ranges and friction
    models, and ``sources`` with each sweep's name and design. ``fresh_sweep`` draws from it."""
    sweeps = tuple(sweeps)
    if len(sweeps) == 1:
        return {"sweep": sweeps[0].to_dict()}
    import pandas as pd

    import solver
    from surrogates.data import FRICTION_COLUMN, concat, from_arrays, normalise_metadata
    parts = []
    for s in sweeps:      # an empty dataset per sweep: concat joins their metadata as it joins the data
        meta = normalise_metadata({"sweep": s.to_dict(), "settings": solver.flatten(s.settings)})
        parts.append(from_arrays(pd.DataFrame(columns=[*meta["inputs"], FRICTION_COLUMN]), {}, None, meta))
    meta = concat(parts).metadata
    return {"sweep": meta["sweep"], "sources": meta["sources"]}


def _channels() -> tuple[str, ...]:
    import solver
    return tuple(solver.CHANNELS)


def _range(spec) -> tuple[float, float]:
    if spec.values is not None:
        return float(min(spec.values)), float(max(spec.values))
    return float(spec.low), float(spec.high)


def _flat(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """TOML dotted keys back to paths: ``fixed.operating.force_y`` == ``fixed."operating.force_y"``."""
    out: dict[str, Any] = {}
    for k, v in table.items():
        if isinstance(v, Mapping):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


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
            raise FileNotFoundError(f"no config file {str(config)!r} and no shipped config of that name; "
                                    f"shipped: {', '.join(shipped)}")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    return PipelineConfig.from_dict(data, source=str(path), base_dir=path.parent)
