"""Validation of a parsed pipeline config into a :class:`~pipelines.config.PipelineConfig`.

:class:`ConfigReader` runs once, in :meth:`PipelineConfig.from_dict`; every error names the field
(a dotted path into the file), the value and what is allowed, and unknown keys are refused with the
list of known ones. The generic checks (tables, numbers, integers, names) are
:class:`rbs_data.toml_reader.TableReader`'s, shared with the sweep files.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import rbs_data
from rbs_data.sweep_ops import parameter_range
from rbs_data.toml_reader import TableReader

from .config import (
    ADAPTIVE_KEYS,
    DATA_KEYS,
    DESIGN_KEYS,
    EVAL_KEYS,
    EXEC_KEYS,
    FEATURES_KEYS,
    FRESH_DESIGNS,
    HEADLINE_TARGETS,
    MODEL_KEYS,
    NESTED_MODEL_KEYS,
    SELECTION_KEYS,
    SELECTION_METRICS,
    TOP_KEYS,
    AdaptiveConfig,
    ConfigError,
    DataConfig,
    DesignLoopConfig,
    EvaluationConfig,
    ExecutionConfig,
    FeaturesConfig,
    ModelConfig,
    PipelineConfig,
    SelectionConfig,
    evaluation_sweep,
    freeze,
)


class ConfigReader(TableReader):
    """Validator of one parsed pipeline config; ``base_dir``: where relative sweep files are looked up first."""

    error = ConfigError
    allowed_word = "known"

    def __init__(self, source: str, base_dir: "str | Path | None"):
        super().__init__(source)
        self.base_dir = Path(base_dir) if base_dir is not None else None

    # -- sections
    def one_sweep(self, name: str, where: str):
        """(resolved file or "", sweep) of a shipped sweep name or a sweep file (relative: to the
        config's directory first)."""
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
        tbl = self.table(tbl, "data", DATA_KEYS)
        if "sweeps" in tbl:
            if "sweep" in tbl:
                raise self.fail(
                    "data.sweeps",
                    "cannot be combined with data.sweep; give one sweep as "
                    'sweep = "name" or several as sweeps = ["a", "b"]',
                )
            names = tbl["sweeps"]
            if not isinstance(names, list) or not names:
                raise self.fail(
                    "data.sweeps", f"= {names!r} must be a non-empty list of shipped sweep names or sweep files"
                )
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
                raise self.fail(
                    bad,
                    f"cannot be set with several sweeps (data.sweeps lists {len(sweeps)}); "
                    "set n_samples and seed in each sweep file",
                )
            if sweeps[0].design.kind == "grid":
                raise self.fail(
                    bad,
                    f"cannot be set: sweep {sweeps[0].name!r} uses the grid design "
                    f"(n_samples and seed apply to lhs/sobol)",
                )
            try:
                sweeps = (sweeps[0].with_design(seed=seed, n_samples=n_samples),)
            except rbs_data.SweepError as exc:
                raise self.fail(bad, f"is not usable with sweep {sweeps[0].name!r}: {exc}") from None
        self.check_sweeps(sweeps, names, wheres)
        try:
            rbs_data.union_sweep(sweeps)
        except ValueError as exc:
            raise self.fail(
                "data.sweeps",
                f"cannot be joined into one training set: their union (the first "
                f"sweep widened to every range) is not a valid sweep: {exc}",
            ) from None
        return DataConfig(tuple(names), n_samples, seed, tuple(resolved), tuple(sweeps)), sweeps

    def check_sweeps(self, sweeps: tuple, names: list[str], wheres: list[str]) -> None:
        """Several training sweeps are joined into one training set: unique names (each names its
        dataset directory) and the same inputs and physics (only ranges, designs and friction models
        may differ)."""
        import solver

        first = sweeps[0]
        same = (
            ("varied parameters", lambda s: sorted(s.paths)),
            ("settings", lambda s: solver.flatten(s.settings)),
            ("spectra_channels", lambda s: sorted(s.spectra_channels)),
            ("parameter_set", lambda s: s.parameter_set),
            ("fixed", lambda s: dict(s.fixed)),
        )
        for i, s in enumerate(sweeps[1:], 1):
            where = f"{wheres[i]} = {names[i]!r}"
            if any(s.name == t.name for t in sweeps[:i]):
                raise self.fail(
                    where,
                    f"gives a second sweep named {s.name!r}; the training sweeps need "
                    "distinct names (each is generated into data/train-<name>)",
                )
            for what, key in same:
                mine, theirs = key(s), key(first)
                if mine != theirs:
                    if isinstance(mine, dict):  # name the differing entries only
                        keys = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
                        mine, theirs = ({k: d.get(k) for k in keys} for d in (mine, theirs))
                    raise self.fail(
                        where,
                        f"(sweep {s.name!r}) differs from {wheres[0]} (sweep {first.name!r}) "
                        f"in its {what}: {mine!r} against {theirs!r}; joined training "
                        "sweeps may differ only in ranges, designs and friction models",
                    )

    def eval_section(self, tbl: Mapping[str, Any], sweeps: tuple) -> EvaluationConfig:
        tbl = self.table(tbl, "evaluation", EVAL_KEYS)
        n = self.integer(tbl.get("n_cases", 64), "evaluation.n_cases", 1)
        seed = self.integer(tbl.get("seed"), "evaluation.seed", 0, 2**32 - 1, optional=True)
        design = tbl.get("design")
        if design is not None and design not in FRESH_DESIGNS:
            raise self.fail(
                "evaluation.design", f"= {design!r} is not allowed; expected one of {', '.join(FRESH_DESIGNS)}"
            )
        level = self.number(tbl.get("level", 0.9), "evaluation.level", 0, 1, open_lo=True, open_hi=True)
        targets = tbl.get("targets", list(HEADLINE_TARGETS))
        known = [f"{p}{ch}" for p in ("rms_", "ptp_") for ch in _channels()]
        if not isinstance(targets, list) or not targets:
            raise self.fail("evaluation.targets", f"= {targets!r} must be a non-empty list; known: {', '.join(known)}")
        for t in targets:
            if t not in known:
                raise self.fail("evaluation.targets", f"contains {t!r}, not a target; known: {', '.join(known)}")
        try:
            evaluation_sweep(sweeps, n, seed, design)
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
                raise self.fail(
                    f"{where}.architecture", f"= {arch!r} is not a known architecture; known: {', '.join(known)}"
                )
            name = self.name(tbl.get("name", arch), f"{where}.name")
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
            model = ModelConfig(name, arch, tuple(sorted((k, freeze(v)) for k, v in params.items())))
            self.check_model(model, where)
            out.append(model)
        return tuple(out)

    def check_nested(self, est: Any, where: str, known) -> None:
        """A nested model table (an ensemble's member, a distilled model's teacher or student)."""
        if est is None:
            return
        if not isinstance(est, Mapping) or est.get("architecture") not in known:
            raise self.fail(
                where, f"= {est!r} must be a table with an architecture (known: {', '.join(known)}) and its parameters"
            )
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
            raise self.fail(
                f"{where}.params", f"(model {model.name!r}, architecture {model.architecture!r}): {msg}"
            ) from None

    def check_targets(
        self, models: tuple[ModelConfig, ...], evaluation: EvaluationConfig, design: DesignLoopConfig
    ) -> None:
        """Models that restrict their targets must predict the evaluated ones (and the design target)."""
        for i, m in enumerate(models):
            own = dict(m.params).get("targets")
            if own is None:
                continue
            wanted = list(evaluation.targets) + ([design.target] if design.enabled else [])
            missing = [t for t in wanted if t not in own]
            if missing:
                raise self.fail(
                    f"models[{i}].params.targets",
                    f"= {list(own)!r} lacks {missing}, which evaluation.targets / design_loop.target need",
                )

    def selection_section(self, tbl: Mapping[str, Any]) -> SelectionConfig:
        tbl = self.table(tbl, "selection", SELECTION_KEYS)
        metric = tbl.get("metric", SelectionConfig.metric)
        if metric not in SELECTION_METRICS:
            raise self.fail(
                "selection.metric", f"= {metric!r} is not a known metric; known: {', '.join(SELECTION_METRICS)}"
            )
        name = self.name(tbl.get("registered_model", SelectionConfig.registered_model), "selection.registered_model")
        alias = self.string(tbl.get("alias", "champion"), "selection.alias")
        if not re.match(r"^[A-Za-z_][A-Za-z0-9_\-]*$", alias) or re.match(r"^[vV]\d+$", alias) or alias == "latest":
            raise self.fail(
                "selection.alias",
                f"= {alias!r} must be letters, digits, '_' and '-', start with a "
                "letter, and not be 'latest' or look like a version (v1)",
            )
        return SelectionConfig(metric, name, alias)

    def design_section(self, tbl: Mapping[str, Any], sweep, models: tuple[ModelConfig, ...]) -> DesignLoopConfig:
        tbl = self.table(tbl, "design_loop", DESIGN_KEYS)
        d = DesignLoopConfig()
        enabled = self.boolean(tbl.get("enabled", d.enabled), "design_loop.enabled")
        model = tbl.get("model")
        with_std = [m.name for m in models if m.build().supports_std]
        if model is not None:
            if model not in {m.name for m in models}:
                raise self.fail(
                    "design_loop.model",
                    f"= {model!r} is not a model of this config; models: {', '.join(m.name for m in models)}",
                )
            if enabled and model not in with_std:
                raise self.fail(
                    "design_loop.model",
                    f"= {model!r} gives no uncertainty; the map needs one of: "
                    f"{', '.join(with_std) or 'none (add an ensemble or gp model)'}",
                )
        elif enabled and not with_std:
            raise self.fail(
                "design_loop.enabled",
                "= true needs a model with uncertainty (architecture ensemble "
                "or gp); add one or set design_loop.enabled = false",
            )
        target = self.string(tbl.get("target", d.target), "design_loop.target")
        known_targets = [f"{p}{ch}" for p in ("rms_", "ptp_") for ch in _channels()]
        if target not in known_targets:
            raise self.fail("design_loop.target", f"= {target!r} is not a target; known: {', '.join(known_targets)}")
        limit = self.number(tbl.get("limit", d.limit), "design_loop.limit", 0, math.inf, open_lo=True, open_hi=True)
        ranges = {p.path: parameter_range(p) for p in sweep.parameters}
        speed = "operating.speed_rpm"
        load = self.string(tbl.get("load", d.load), "design_loop.load")
        if enabled:
            if speed not in ranges:
                raise self.fail(
                    "design_loop.enabled",
                    f"= true needs the training sweep {sweep.name!r} to vary "
                    f"{speed}; it varies: {', '.join(ranges) or 'nothing'}",
                )
            if load == speed or load not in ranges:
                others = [p for p in ranges if p != speed]
                raise self.fail(
                    "design_loop.load",
                    f"= {load!r} must be a parameter the training sweep varies "
                    f"besides speed; allowed: {', '.join(others) or 'none'}",
                )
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
                raise self.fail(
                    where, f"is not a varied input held fixed by the map; allowed: {', '.join(allowed) or 'none'}"
                )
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
        given = [
            k
            for k, v in (("workers", workers), ("scheduler", scheduler), ("dask_workers", dask_workers))
            if v is not None
        ]
        if len(given) > 1:
            raise self.fail(
                f"execution.{given[1]}",
                f"cannot be combined with execution.{given[0]}; give one of workers, scheduler, dask_workers",
            )
        progress = self.boolean(tbl.get("progress", True), "execution.progress")
        return ExecutionConfig(workers, scheduler, dask_workers, progress)

    def config(self, data: Mapping[str, Any]) -> PipelineConfig:
        data = self.table(data, "", TOP_KEYS)
        if "name" not in data:
            raise self.fail("name", "is missing")
        name = self.name(data["name"], "name")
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
        design = self.design_section(data.get("design_loop", {}), rbs_data.union_sweep(sweeps), models)
        execution = self.exec_section(data.get("execution", {}))
        adaptive = self.adaptive_section(data.get("adaptive", {}), rbs_data.union_sweep(sweeps), models)
        features = self.features_section(data.get("features", {}), models)
        self.check_targets(models, evaluation, design)
        return PipelineConfig(
            name=name,
            models=models,
            description=description,
            experiment=experiment,
            output_dir=output_dir,
            seed=seed,
            data=data_cfg,
            evaluation=evaluation,
            selection=selection,
            design_loop=design,
            execution=execution,
            adaptive=adaptive,
            features=features,
            source=self.source,
        )

    def features_section(self, tbl: Mapping[str, Any], models: tuple[ModelConfig, ...]) -> FeaturesConfig:
        from surrogates.derived import DERIVED_FEATURES

        tbl = self.table(tbl, "features", FEATURES_KEYS)
        compare = tbl.get("compare", [])
        if not isinstance(compare, list):
            raise self.fail("features.compare", f"= {compare!r} must be a list of feature sets")
        entries = []
        for i, entry in enumerate(compare):
            where = f"features.compare[{i}]"
            entry = self.string(entry, where)
            for name in () if entry == "none" else entry.split("+"):
                if name not in DERIVED_FEATURES:
                    raise self.fail(
                        where,
                        f"= {entry!r}: unknown feature set {name!r}; known: 'none', "
                        + ", ".join(repr(k) for k in DERIVED_FEATURES)
                        + " (join several with '+')",
                    )
            if entry in entries:
                raise self.fail(where, f"= {entry!r} is listed twice")
            entries.append(entry)
        takes = [m.name for m in models if _takes_derived(m)]
        model = tbl.get("model")
        if model is not None:
            model = self.string(model, "features.model")
            if model not in takes:
                raise self.fail(
                    "features.model",
                    f"= {model!r} is not a model of this config that takes derived features; those: "
                    + (", ".join(takes) or "(none)"),
                )
        elif entries and not takes:
            raise self.fail("features.compare", "needs a model that takes derived features (mlp, ensemble, hgb, gp)")
        return FeaturesConfig(tuple(entries), model)

    def adaptive_section(self, tbl: Mapping[str, Any], sweep, models: tuple[ModelConfig, ...]) -> AdaptiveConfig:
        from surrogates.acquisition import available_acquisitions

        tbl = self.table(tbl, "adaptive", ADAPTIVE_KEYS)
        d = AdaptiveConfig()
        enabled = self.boolean(tbl.get("enabled", d.enabled), "adaptive.enabled")
        uncertain = [m.name for m in models if m.architecture in ("ensemble", "gp")]
        model = tbl.get("model", d.model)
        if model is not None:
            model = self.string(model, "adaptive.model")
            if model not in [m.name for m in models]:
                raise self.fail(
                    "adaptive.model",
                    f"= {model!r} is not a model of this config; models: {', '.join(m.name for m in models)}",
                )
            if model not in uncertain:
                raise self.fail(
                    "adaptive.model",
                    f"= {model!r} gives no uncertainty; the acquisition needs one "
                    f"of: {', '.join(uncertain) or '(none: add an ensemble or gp)'}",
                )
        elif enabled and not uncertain:
            raise self.fail(
                "adaptive.enabled",
                "= true needs a model with uncertainty (architecture ensemble or gp);"
                " add one or set adaptive.enabled = false",
            )
        if enabled:
            grid = [p.path for p in sweep.parameters if p.values is not None]
            if grid:
                raise self.fail(
                    "adaptive.enabled",
                    f"= true needs a continuous box; the training sweep "
                    f"{sweep.name!r} varies {', '.join(grid)} on a grid",
                )
        n_models = len(sweep.friction_models)
        initial = self.integer(tbl.get("initial", d.initial), "adaptive.initial", max(2, n_models), 100_000)
        batch = self.integer(tbl.get("batch", d.batch), "adaptive.batch", 1, 100_000)
        max_cases = self.integer(tbl.get("max_cases", d.max_cases), "adaptive.max_cases", initial, 1_000_000)
        max_wall = self.number(
            tbl.get("max_wall_s", d.max_wall_s), "adaptive.max_wall_s", 0, math.inf, open_lo=True, open_hi=True
        )
        patience = self.integer(tbl.get("patience", d.patience), "adaptive.patience", 1, 1000)
        min_imp = self.number(
            tbl.get("min_improvement", d.min_improvement), "adaptive.min_improvement", 0, 1, open_hi=True
        )
        acq = self.string(tbl.get("acquisition", d.acquisition), "adaptive.acquisition")
        if acq not in available_acquisitions():
            raise self.fail(
                "adaptive.acquisition",
                f"= {acq!r} is not a known acquisition; known: {', '.join(available_acquisitions())}",
            )
        seed = self.integer(tbl.get("seed", d.seed), "adaptive.seed", 0, 2**31 - 1)
        holdout = self.integer(tbl.get("holdout", d.holdout), "adaptive.holdout", max(2, n_models), 100_000)
        candidates = self.integer(tbl.get("candidates", d.candidates), "adaptive.candidates", 2, 1_000_000)
        compare = self.boolean(tbl.get("compare", d.compare), "adaptive.compare")
        calibration = self.integer(tbl.get("calibration", d.calibration), "adaptive.calibration", 0, 100_000)
        if 0 < calibration < n_models:
            raise self.fail(
                "adaptive.calibration", f"= {calibration} must be 0 (none) or at least {n_models} (one point)"
            )
        groups = tbl.get("calibration_groups", d.calibration_groups)
        if groups is not None:
            from surrogates.calibration_groups import get_grouping

            groups = self.string(groups, "adaptive.calibration_groups")
            try:
                grouping = get_grouping(groups)
            except ValueError as exc:
                raise self.fail("adaptive.calibration_groups", f"= {groups!r}: {exc}") from None
            varied = {p.path for p in sweep.parameters}
            if not grouping.applies_to(varied):
                raise self.fail(
                    "adaptive.calibration_groups",
                    f"= {groups!r} needs one of {list(grouping.requires)} varied; the sweep varies {sorted(varied)}",
                )
            if not calibration:
                raise self.fail("adaptive.calibration_groups", f"= {groups!r} needs adaptive.calibration > 0")
        return AdaptiveConfig(
            enabled,
            model,
            initial,
            batch,
            max_cases,
            max_wall,
            patience,
            min_imp,
            acq,
            seed,
            holdout,
            candidates,
            compare,
            calibration,
            groups,
        )


def _channels() -> tuple[str, ...]:
    import solver

    return tuple(solver.CHANNELS)


def _flat(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """TOML dotted keys back to paths: ``fixed.operating.force_y`` == ``fixed."operating.force_y"``."""
    out: dict[str, Any] = {}
    for k, v in table.items():
        if isinstance(v, Mapping):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def _takes_derived(m: ModelConfig) -> bool:
    """Whether the model (or its ensemble member template) has a ``derived_features`` hyperparameter."""
    try:
        params = m.build().get_params(deep=True)
    except Exception:  # noqa: BLE001 - a model that cannot be built is reported by the models section
        return False
    return any(k == "derived_features" or k.endswith("__derived_features") for k in params)
