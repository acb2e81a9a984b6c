"""Validation of a parsed sweep file into a :class:`~rbs_data.sweep.SweepDefinition`.

:class:`SweepReader` runs once, in :meth:`SweepDefinition.from_dict`; every error names the field
(a dotted path into the file), the value and what is allowed. The generic checks (tables, numbers,
integers, names) are :class:`rbs_data.toml_reader.TableReader`'s, shared with the pipeline configs.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import solver

from .designs import DESIGNS, get_design
from .errors import SweepError
from .sweep import DEFAULT_CHANNELS, OPERATING_PREFIX, SCALES, DesignSpec, ParameterSpec, SweepDefinition
from .toml_reader import TableReader

TOP_KEYS = (
    "name",
    "description",
    "parameter_set",
    "settings",
    "design",
    "parameters",
    "fixed",
    "friction_models",
    "store_signals",
    "spectra_channels",
)
DESIGN_KEYS = ("kind", "seed", "n_samples", "per_friction_model")
PARAM_KEYS = ("low", "high", "n", "values", "scale")


def _flatten_tables(table: Mapping[str, Any], is_leaf, prefix: str = "") -> dict[str, Any]:
    """Undo TOML's dotted-key nesting: ``[parameters.operating.speed_rpm]`` means the path
    ``operating.speed_rpm`` just as the quoted ``[parameters."operating.speed_rpm"]`` does."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, Mapping) and not is_leaf(value):
            out.update(_flatten_tables(value, is_leaf, path + "."))
        else:
            out[path] = value
    return out


class SweepReader(TableReader):
    """Validator of one parsed sweep file (``source`` names it in every error)."""

    error = SweepError
    allowed_word = "allowed"

    def names(self, value: Any, where: str, known: tuple[str, ...], allow_empty: bool) -> tuple[str, ...]:
        if not isinstance(value, (list, tuple)) or (not value and not allow_empty):
            raise self.fail(
                where, f"= {value!r} must be a {'' if allow_empty else 'non-empty '}list; known: {', '.join(known)}"
            )
        for v in value:
            if v not in known:
                raise self.fail(where, f"contains {v!r}, not a known name; known: {', '.join(known)}")
        if len(set(value)) != len(value):
            raise self.fail(where, f"= {list(value)!r} lists a name twice")
        return tuple(value)

    # -- parameter paths
    def info(self, path: str, where: str, base: solver.RotorBearingSystem) -> tuple[Mapping, Any]:
        """(field metadata, default value) of a parameter path; KeyError -> SweepError."""
        try:
            if path.startswith(OPERATING_PREFIX):
                sub = path[len(OPERATING_PREFIX) :]
                op = solver.OperatingPoint()
                return solver.field_info(op, sub), solver.flatten(op)[sub]
            return solver.field_info(base, path), solver.flatten(base)[path]
        except KeyError:
            known = [OPERATING_PREFIX + k for k in solver.flatten(solver.OperatingPoint())]
            known += list(solver.flatten(base))
            raise self.fail(where, f"{path!r} is not a parameter; known: {', '.join(known)}") from None

    def check_value(self, path: str, value: float, where: str, base: solver.RotorBearingSystem) -> None:
        """Check one value against the parameter's own range (by constructing the object)."""
        try:
            if path.startswith(OPERATING_PREFIX):
                solver.replace_path(solver.OperatingPoint(), {path[len(OPERATING_PREFIX) :]: value})
            else:
                solver.replace_path(base, {path: value})
        except solver.ParameterError as exc:
            raise self.fail(where, f"= {value!r} is not allowed: {exc}") from None

    def param_value(self, path: str, value: Any, where: str, default: Any, base: solver.RotorBearingSystem) -> Any:
        if isinstance(default, int) and not isinstance(default, bool):
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            if isinstance(value, bool) or not isinstance(value, int):
                raise self.fail(where, f"= {value!r} must be an integer ({path} is an integer parameter)")
        else:
            value = self.number(value, where)
        self.check_value(path, value, where, base)
        return value

    def parameter(
        self, path: str, table: Any, kind: str, continuous: bool, base: solver.RotorBearingSystem
    ) -> ParameterSpec:
        where = f"parameters.{json.dumps(path)}"
        table = self.table(table, where, PARAM_KEYS)
        md, default = self.info(path, where, base)
        integer = isinstance(default, int) and not isinstance(default, bool)
        unit = md.get("unit", "")
        scale = table.get("scale", "linear")
        if scale not in SCALES:
            raise self.fail(f"{where}.scale", f"= {scale!r} is not allowed; expected one of {', '.join(SCALES)}")
        if "values" in table:
            if continuous:
                raise self.fail(
                    f"{where}.values", f"is only used by the grid design; design.kind = {kind!r} needs low and high"
                )
            extra = [k for k in ("low", "high", "n", "scale") if k in table]
            if extra:
                raise self.fail(f"{where}.{extra[0]}", "cannot be combined with values")
            vals = table["values"]
            if not isinstance(vals, (list, tuple)) or not vals:
                raise self.fail(f"{where}.values", f"= {vals!r} must be a non-empty list")
            out = tuple(self.param_value(path, v, f"{where}.values[{i}]", default, base) for i, v in enumerate(vals))
            if len(set(out)) != len(out):
                raise self.fail(f"{where}.values", f"= {list(vals)!r} repeats a value")
            return ParameterSpec(path, values=out, unit=unit, integer=integer)
        if integer:
            raise self.fail(where, "is an integer parameter; give it as values = [...] on a grid design")
        for k in ("low", "high"):
            if k not in table:
                raise self.fail(f"{where}.{k}", "is missing" + ("" if continuous else " (or give values = [...])"))
        low = self.param_value(path, table["low"], f"{where}.low", default, base)
        high = self.param_value(path, table["high"], f"{where}.high", default, base)
        n = None
        if continuous:
            if "n" in table:
                raise self.fail(
                    f"{where}.n", f"is only used by the grid design; design.kind = {kind!r} takes design.n_samples"
                )
        else:
            if "n" not in table:
                raise self.fail(
                    f"{where}.n", "is missing: the grid needs n points from low to high (or values = [...])"
                )
            n = self.integer(table["n"], f"{where}.n", 1)
        if n == 1:
            if high != low:
                raise self.fail(f"{where}.high", f"= {high!r} must equal low = {low!r} when n = 1")
        elif not low < high:
            raise self.fail(f"{where}.high", f"= {high!r} must exceed low = {low!r}")
        if scale == "log" and low <= 0:
            raise self.fail(f"{where}.low", f"= {low!r} must be > 0 for scale = 'log'")
        return ParameterSpec(path, low=low, high=high, n=n, scale=scale, unit=unit)

    # -- whole file
    def sweep(self, data: Mapping[str, Any]) -> SweepDefinition:
        data = self.table(data, "", TOP_KEYS)
        if "name" not in data:
            raise self.fail("name", "is missing")
        name = self.name(data["name"], "name")
        description = data.get("description", "")
        if not isinstance(description, str):
            raise self.fail("description", f"= {description!r} must be a string")

        pset = data.get("parameter_set", "liu2021")
        if pset not in solver.PARAMETER_SETS:
            raise self.fail(
                "parameter_set", f"= {pset!r} is not a known parameter set; known: {', '.join(solver.PARAMETER_SETS)}"
            )
        system = solver.parameter_set(pset)

        settings_tbl = dict(
            self.table(
                data.get("settings", {}), "settings", ("preset",) + tuple(solver.flatten(solver.SimulationSettings()))
            )
        )
        preset = settings_tbl.pop("preset", "paper")
        if preset not in solver.SETTINGS_PRESETS:
            raise self.fail(
                "settings.preset", f"= {preset!r} is not a known preset; known: {', '.join(solver.SETTINGS_PRESETS)}"
            )
        if "store_signals" in settings_tbl:
            raise self.fail("settings.store_signals", "is set by the top-level key store_signals")

        store_signals = self.boolean(data.get("store_signals", False), "store_signals")
        try:
            solver.settings_preset(preset, **settings_tbl)
        except solver.ParameterError as exc:
            raise self.fail("settings", f"is not allowed: {exc}") from None
        overrides = tuple(sorted(settings_tbl.items()))

        design_tbl = self.table(data.get("design", {}), "design", DESIGN_KEYS)
        kind = design_tbl.get("kind", "grid")
        if kind not in DESIGNS:
            raise self.fail("design.kind", f"= {kind!r} is not a known design; known: {', '.join(DESIGNS)}")
        design_cls = get_design(kind)
        seed = self.integer(design_tbl.get("seed", 0), "design.seed", 0)
        n_samples = design_tbl.get("n_samples")
        if design_cls.continuous:
            if n_samples is None:
                raise self.fail("design.n_samples", f"is missing: design.kind = {kind!r} needs a sample count")
            n_samples = self.integer(n_samples, "design.n_samples", 1)
        elif n_samples is not None:
            raise self.fail(
                "design.n_samples",
                f"= {n_samples!r} is only used by lhs/sobol; the grid takes n or values per parameter",
            )
        per_model = self.boolean(design_tbl.get("per_friction_model", False), "design.per_friction_model")
        if per_model and not design_cls.continuous:
            continuous = ", ".join(k for k, c in DESIGNS.items() if c.continuous)
            raise self.fail(
                "design.per_friction_model",
                f"= true is only allowed for the continuous designs ({continuous}); "
                f"design.kind = {kind!r} gives every friction model the same points",
            )
        design = DesignSpec(kind, seed, n_samples, per_model)

        fixed_tbl = data.get("fixed", {})
        if not isinstance(fixed_tbl, Mapping):
            raise self.fail("fixed", f"= {fixed_tbl!r} must be a table of parameter = value")
        fixed = []
        for path, value in _flatten_tables(fixed_tbl, lambda v: False).items():
            where = f"fixed.{json.dumps(path)}"
            _, default = self.info(path, where, system)
            fixed.append((path, self.param_value(path, value, where, default, system)))
        fixed = tuple(sorted(fixed))
        try:
            base = solver.replace_path(system, {k: v for k, v in fixed if not k.startswith(OPERATING_PREFIX)})
        except solver.ParameterError as exc:
            raise self.fail("fixed", f"gives an invalid parameter set: {exc}") from None

        params_tbl = data.get("parameters", {})
        if not isinstance(params_tbl, Mapping):
            raise self.fail("parameters", f"= {params_tbl!r} must be a table of parameter tables")
        params_tbl = _flatten_tables(params_tbl, lambda v: any(k in PARAM_KEYS for k in v) or not v)
        if design_cls.continuous and not params_tbl:
            raise self.fail("parameters", f"is empty; design.kind = {kind!r} needs at least one parameter")
        params = []
        for path, tbl in params_tbl.items():
            if path in dict(fixed):
                raise self.fail(f"parameters.{json.dumps(path)}", "is also in fixed; give it in one place")
            params.append(self.parameter(path, tbl, kind, design_cls.continuous, base))

        models = self.names(
            data.get("friction_models", list(solver.available_models())),
            "friction_models",
            tuple(solver.available_models()),
            allow_empty=False,
        )
        channels = self.names(
            data.get("spectra_channels", list(DEFAULT_CHANNELS)),
            "spectra_channels",
            tuple(solver.CHANNELS),
            allow_empty=True,
        )
        return SweepDefinition(
            name=name,
            parameters=tuple(params),
            design=design,
            friction_models=models,
            parameter_set=pset,
            settings_preset=preset,
            settings_overrides=overrides,
            fixed=fixed,
            store_signals=store_signals,
            spectra_channels=channels,
            description=description,
            _source=self.source,
        )
