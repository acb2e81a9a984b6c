"""Sweep definitions: which parameters vary, over which ranges, with which design.

A sweep is read from TOML (primary) or YAML into a frozen, validated :class:`SweepDefinition`.
Validation happens once, in :meth:`SweepDefinition.from_dict`; every error names the field (as a
dotted path into the file), the value and what is allowed. See ``docs/data.md`` for the format.

Parameter paths are ``operating.<field>`` for the operating point (``operating.speed_rpm`` [r/min],
``operating.force_x`` [N], ...) and any path of ``solver.flatten(system)`` for the parameter set
(``bearing.diametral_clearance`` [m], ``lubricant.dynamic_viscosity`` [Pa s], ``bearing_damping``
[N s/m], ...). Ranges are checked against each parameter's own allowed range in the solver.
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

import solver

from .errors import SweepError
from .paths import name_problem
from .toml_reader import TableReader

OPERATING_PREFIX = "operating."
SCALES = ("linear", "log")
DEFAULT_CHANNELS = ("theta_x_ddot", "theta_y_ddot")
SWEEPS_DIR = Path(__file__).resolve().parent / "sweeps"

TOP_KEYS = ("name", "description", "parameter_set", "settings", "design", "parameters", "fixed",
            "friction_models", "store_signals", "spectra_channels")
DESIGN_KEYS = ("kind", "seed", "n_samples", "per_friction_model")
PARAM_KEYS = ("low", "high", "n", "values", "scale")


# --------------------------------------------------------------------------- value objects

@dataclass(frozen=True)
class ParameterSpec:
    """One varied parameter.

    Continuous designs (lhs, sobol) use ``low``/``high`` (and ``scale``); the grid uses either
    ``values`` or ``n`` points from ``low`` to ``high`` inclusive (linearly or geometrically spaced).
    Values are in the parameter's SI unit (``unit``, from the solver), speed in r/min.
    """

    path: str
    low: float | None = None
    high: float | None = None
    n: int | None = None
    values: tuple | None = None
    scale: str = "linear"
    unit: str = ""
    integer: bool = False

    def grid_values(self) -> tuple:
        """The grid's values of this parameter, in order."""
        import numpy as np
        if self.values is not None:
            return self.values
        if self.n == 1:
            return (self.low,)
        if self.scale == "log":
            pts = np.geomspace(self.low, self.high, self.n)
        else:
            pts = np.linspace(self.low, self.high, self.n)
        pts[0], pts[-1] = self.low, self.high   # exact end points
        return tuple(float(v) for v in pts)

    def scale_unit(self, u):
        """Map unit-cube coordinates ``u`` (array in [0, 1)) onto [low, high] [parameter unit]."""
        import numpy as np
        u = np.asarray(u, dtype=np.float64)
        if self.scale == "log":
            lo, hi = math.log(self.low), math.log(self.high)
            return np.exp(lo + u * (hi - lo))
        return self.low + u * (self.high - self.low)

    def to_dict(self) -> dict:
        if self.values is not None:
            return {"values": list(self.values)}
        out: dict[str, Any] = {"low": self.low, "high": self.high}
        if self.n is not None:
            out["n"] = self.n
        if self.scale != "linear":
            out["scale"] = self.scale
        return out


@dataclass(frozen=True)
class DesignSpec:
    """Which design generates the points: ``kind`` (a name in :data:`rbs_data.designs.DESIGNS`),
    ``seed`` (int >= 0, for the random designs) and ``n_samples`` (lhs/sobol).

    ``per_friction_model`` (lhs/sobol only): False crosses one set of ``n_samples`` points with
    every friction model; True gives friction model number i (in the sweep's order) its own
    ``n_samples`` points, drawn with the seed :func:`rbs_data.designs.friction_model_seed`
    ``(seed, i)``.
    """

    kind: str = "grid"
    seed: int = 0
    n_samples: int | None = None
    per_friction_model: bool = False

    def to_dict(self) -> dict:
        out: dict[str, Any] = {"kind": self.kind, "seed": self.seed}
        if self.n_samples is not None:
            out["n_samples"] = self.n_samples
        if self.per_friction_model:          # only when set: a crossed sweep keeps its fingerprint
            out["per_friction_model"] = True
        return out


@dataclass(frozen=True)
class SweepDefinition:
    """A validated sweep: build it with :meth:`from_dict`, :func:`load_sweep` or :meth:`with_design`.

    ``parameters`` vary according to ``design``; ``fixed`` overrides parameter-set or operating-point
    values for every case; the design is crossed with ``friction_models`` (or, with
    ``design.per_friction_model``, drawn anew for each of them).
    ``settings_preset`` plus ``settings_overrides`` give the solver's :class:`~solver.SimulationSettings`.
    """

    name: str
    parameters: tuple[ParameterSpec, ...]
    design: DesignSpec = DesignSpec()
    friction_models: tuple[str, ...] = ("none", "palmgren", "skf", "analytical")
    parameter_set: str = "liu2021"
    settings_preset: str = "paper"
    settings_overrides: tuple[tuple[str, Any], ...] = ()
    fixed: tuple[tuple[str, Any], ...] = ()
    store_signals: bool = False
    spectra_channels: tuple[str, ...] = DEFAULT_CHANNELS
    description: str = ""
    _source: str = field(default="sweep", compare=False, repr=False)

    # ---- derived objects
    @property
    def paths(self) -> tuple[str, ...]:
        """Dotted paths of the varied parameters, in design-column order."""
        return tuple(p.path for p in self.parameters)

    @property
    def settings(self) -> solver.SimulationSettings:
        """The solver settings of every case (``store_signals`` included)."""
        return solver.settings_preset(self.settings_preset, **dict(self.settings_overrides),
                                      store_signals=self.store_signals)

    @property
    def base_system(self) -> solver.RotorBearingSystem:
        """The parameter set with the ``fixed`` system overrides applied."""
        sys_fixed = {k: v for k, v in self.fixed if not k.startswith(OPERATING_PREFIX)}
        return solver.replace_path(solver.parameter_set(self.parameter_set), sys_fixed)

    @property
    def base_operating(self) -> solver.OperatingPoint:
        """The default operating point with the ``fixed`` operating overrides applied."""
        op_fixed = {k[len(OPERATING_PREFIX):]: v for k, v in self.fixed if k.startswith(OPERATING_PREFIX)}
        return solver.replace_path(solver.OperatingPoint(), op_fixed)

    def n_points(self) -> int:
        """Number of design points per friction model (the crossed design's points, or each
        model's own with ``design.per_friction_model``)."""
        from .designs import get_design
        return get_design(self.design.kind).n_points(self)

    def n_cases(self) -> int:
        """Number of cases: :meth:`n_points` x friction models."""
        return self.n_points() * len(self.friction_models)

    def with_design(self, *, seed: int | None = None, n_samples: int | None = None,
                    name: str | None = None) -> "SweepDefinition":
        """The same sweep with another seed / sample count (e.g. a fresh evaluation set); re-validated."""
        d = self.to_dict()
        if seed is not None:
            d["design"]["seed"] = seed
        if n_samples is not None:
            d["design"]["n_samples"] = n_samples
        if name is not None:
            d["name"] = name
        return SweepDefinition.from_dict(d, source=self._source)

    # ---- (de)serialisation
    def to_dict(self) -> dict:
        """Plain JSON/TOML-able form; ``from_dict(to_dict())`` gives an equal definition."""
        settings = {"preset": self.settings_preset, **dict(self.settings_overrides)}
        return {
            "name": self.name,
            "description": self.description,
            "parameter_set": self.parameter_set,
            "settings": settings,
            "design": self.design.to_dict(),
            "parameters": {p.path: p.to_dict() for p in self.parameters},
            "fixed": dict(self.fixed),
            "friction_models": list(self.friction_models),
            "store_signals": self.store_signals,
            "spectra_channels": list(self.spectra_channels),
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))

    @property
    def fingerprint(self) -> str:
        """sha256 (16 hex) of the canonical definition; two sweeps with equal fingerprints make equal cases."""
        return hashlib.sha256(self.to_json().encode()).hexdigest()[:16]

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "sweep") -> "SweepDefinition":
        """Validate a parsed sweep file; raises :class:`SweepError` naming field, value and rule."""
        return _Validator(source).sweep(data)


# --------------------------------------------------------------------------- validation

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


class _Validator(TableReader):
    error = SweepError
    allowed_word = "allowed"

    def integer(self, value: Any, where: str, lo: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < lo:
            raise self.fail(where, f"= {value!r} must be an integer >= {lo}")
        return value

    def number(self, value: Any, where: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.fail(where, f"= {value!r} must be a finite number")
        return float(value)

    def names(self, value: Any, where: str, known: tuple[str, ...], allow_empty: bool) -> tuple[str, ...]:
        if not isinstance(value, (list, tuple)) or (not value and not allow_empty):
            raise self.fail(where, f"= {value!r} must be a {'' if allow_empty else 'non-empty '}list; "
                                   f"known: {', '.join(known)}")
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
                sub = path[len(OPERATING_PREFIX):]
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
                solver.replace_path(solver.OperatingPoint(), {path[len(OPERATING_PREFIX):]: value})
            else:
                solver.replace_path(base, {path: value})
        except solver.ParameterError as exc:
            raise self.fail(where, f"= {value!r} is not allowed: {exc}") from None

    def param_value(self, path: str, value: Any, where: str, default: Any,
                    base: solver.RotorBearingSystem) -> Any:
        if isinstance(default, int) and not isinstance(default, bool):
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            if isinstance(value, bool) or not isinstance(value, int):
                raise self.fail(where, f"= {value!r} must be an integer ({path} is an integer parameter)")
        else:
            value = self.number(value, where)
        self.check_value(path, value, where, base)
        return value

    def parameter(self, path: str, table: Any, kind: str, continuous: bool,
                  base: solver.RotorBearingSystem) -> ParameterSpec:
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
                raise self.fail(f"{where}.values", f"is only used by the grid design; design.kind = {kind!r} "
                                                   f"needs low and high")
            extra = [k for k in ("low", "high", "n", "scale") if k in table]
            if extra:
                raise self.fail(f"{where}.{extra[0]}", "cannot be combined with values")
            vals = table["values"]
            if not isinstance(vals, (list, tuple)) or not vals:
                raise self.fail(f"{where}.values", f"= {vals!r} must be a non-empty list")
            out = tuple(self.param_value(path, v, f"{where}.values[{i}]", default, base)
                        for i, v in enumerate(vals))
            if len(set(out)) != len(out):
                raise self.fail(f"{where}.values", f"= {list(vals)!r} repeats a value")
            return ParameterSpec(path, values=out, unit=unit, integer=integer)
        if integer:
            raise self.fail(where, f"is an integer parameter; give it as values = [...] on a grid design")
        for k in ("low", "high"):
            if k not in table:
                raise self.fail(f"{where}.{k}", "is missing" + ("" if continuous else " (or give values = [...])"))
        low = self.param_value(path, table["low"], f"{where}.low", default, base)
        high = self.param_value(path, table["high"], f"{where}.high", default, base)
        n = None
        if continuous:
            if "n" in table:
                raise self.fail(f"{where}.n", f"is only used by the grid design; design.kind = {kind!r} "
                                              f"takes design.n_samples")
        else:
            if "n" not in table:
                raise self.fail(f"{where}.n", "is missing: the grid needs n points from low to high "
                                              "(or values = [...])")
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
        from .designs import DESIGNS, get_design

        data = self.table(data, "", TOP_KEYS)
        if "name" not in data:
            raise self.fail("name", "is missing")
        name = self.string(data["name"], "name")
        problem = name_problem(name)
        if problem:
            raise self.fail("name", f"= {name!r} {problem}")
        description = data.get("description", "")
        if not isinstance(description, str):
            raise self.fail("description", f"= {description!r} must be a string")

        pset = data.get("parameter_set", "liu2021")
        if pset not in solver.PARAMETER_SETS:
            raise self.fail("parameter_set", f"= {pset!r} is not a known parameter set; "
                                             f"known: {', '.join(solver.PARAMETER_SETS)}")
        system = solver.parameter_set(pset)

        settings_tbl = dict(self.table(data.get("settings", {}), "settings",
                                       ("preset",) + tuple(solver.flatten(solver.SimulationSettings()))))
        preset = settings_tbl.pop("preset", "paper")
        if preset not in solver.SETTINGS_PRESETS:
            raise self.fail("settings.preset", f"= {preset!r} is not a known preset; "
                                               f"known: {', '.join(solver.SETTINGS_PRESETS)}")
        if "store_signals" in settings_tbl:
            raise self.fail("settings.store_signals", "is set by the top-level key store_signals")

        store_signals = data.get("store_signals", False)
        if not isinstance(store_signals, bool):
            raise self.fail("store_signals", f"= {store_signals!r} must be true or false")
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
            raise self.fail("design.n_samples", f"= {n_samples!r} is only used by lhs/sobol; the grid "
                                                f"takes n or values per parameter")
        per_model = design_tbl.get("per_friction_model", False)
        if not isinstance(per_model, bool):
            raise self.fail("design.per_friction_model", f"= {per_model!r} must be true or false")
        if per_model and not design_cls.continuous:
            continuous = ", ".join(k for k, c in DESIGNS.items() if c.continuous)
            raise self.fail("design.per_friction_model",
                            f"= true is only allowed for the continuous designs ({continuous}); "
                            f"design.kind = {kind!r} gives every friction model the same points")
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

        models = self.names(data.get("friction_models", list(solver.available_models())), "friction_models",
                            tuple(solver.available_models()), allow_empty=False)
        channels = self.names(data.get("spectra_channels", list(DEFAULT_CHANNELS)), "spectra_channels",
                              tuple(solver.CHANNELS), allow_empty=True)
        return SweepDefinition(name=name, parameters=tuple(params), design=design, friction_models=models,
                               parameter_set=pset, settings_preset=preset, settings_overrides=overrides,
                               fixed=fixed, store_signals=store_signals, spectra_channels=channels,
                               description=description, _source=self.source)


# --------------------------------------------------------------------------- loading

def shipped_sweeps() -> dict[str, Path]:
    """Sweeps shipped with the package, by name (file stem)."""
    return {p.stem: p for p in sorted(SWEEPS_DIR.glob("*.toml"))}


def parse_sweep_text(text: str, fmt: str, source: str = "sweep") -> SweepDefinition:
    """Validate sweep text in ``fmt`` "toml" or "yaml"."""
    try:
        if fmt == "toml":
            data = tomllib.loads(text)
        elif fmt == "yaml":
            import yaml
            data = yaml.safe_load(text)
        else:
            raise SweepError(f"{source}: unknown sweep format {fmt!r}; expected toml or yaml")
    except (tomllib.TOMLDecodeError, ValueError) as exc:
        if isinstance(exc, SweepError):
            raise
        raise SweepError(f"{source}: not valid {fmt.upper()}: {exc}") from None
    except Exception as exc:  # yaml.YAMLError and friends
        raise SweepError(f"{source}: not valid {fmt.upper()}: {exc}") from None
    if data is None:
        data = {}
    return SweepDefinition.from_dict(data, source=source)


def load_sweep(sweep: "str | Path | SweepDefinition") -> SweepDefinition:
    """A sweep from a TOML/YAML file path, or the name of a shipped sweep (see :func:`shipped_sweeps`)."""
    if isinstance(sweep, SweepDefinition):
        return sweep
    path = Path(sweep)
    if not path.is_file():
        shipped = shipped_sweeps()
        stem = path.name[:-5] if path.name.endswith(".toml") else path.name
        if str(path) == path.name and stem in shipped:
            path = shipped[stem]
        else:
            raise FileNotFoundError(f"no sweep file {str(sweep)!r} and no shipped sweep of that name; "
                                    f"shipped: {', '.join(shipped)}")
    suffix = path.suffix.lower()
    fmt = "yaml" if suffix in (".yaml", ".yml") else "toml"
    if suffix not in (".toml", ".yaml", ".yml"):
        raise SweepError(f"{path}: sweep files end in .toml, .yaml or .yml")
    return parse_sweep_text(path.read_text(encoding="utf-8"), fmt, source=str(path))


def sweep_from_json(text: str, source: str = "dataset") -> SweepDefinition:
    """A definition from the JSON text of its :meth:`SweepDefinition.to_dict` (as stored with a dataset).

    The order of ``parameters`` is the design's column order, so the text must keep it:
    :meth:`SweepDefinition.to_json` sorts keys (for the fingerprint) and gives the parameters in
    alphabetical order, which changes the points of a continuous design with several parameters.
    """
    return SweepDefinition.from_dict(json.loads(text), source=source)


__all__ = ["ParameterSpec", "DesignSpec", "SweepDefinition", "load_sweep", "parse_sweep_text",
           "shipped_sweeps", "sweep_from_json"]
