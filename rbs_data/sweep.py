"""Sweep definitions: which parameters vary, over which ranges, with which design.

A sweep is read from TOML (primary) or YAML into a frozen, validated :class:`SweepDefinition`.
Validation happens once, in :meth:`SweepDefinition.from_dict` (:mod:`rbs_data.sweep_reader`); every
error names the field (as a dotted path into the file), the value and what is allowed. See
``docs/data.md`` for the format. Sweeps built from other sweeps (a fresh evaluation set, a union of
training sweeps) are :mod:`rbs_data.sweep_ops`'.

Parameter paths are ``operating.<field>`` for the operating point (``operating.speed_rpm`` [r/min],
``operating.force_x`` [N], ...) and any path of ``solver.flatten(system)`` for the parameter set
(``bearing.diametral_clearance`` [m], ``lubricant.dynamic_viscosity`` [Pa s], ``bearing_damping``
[N s/m], ...). Ranges are checked against each parameter's own allowed range in the solver.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import solver

from .designs import get_design
from .errors import SweepError

OPERATING_PREFIX = "operating."
SCALES = ("linear", "log")
DEFAULT_CHANNELS = ("theta_x_ddot", "theta_y_ddot")
SWEEPS_DIR = Path(__file__).resolve().parent / "sweeps"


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
        pts[0], pts[-1] = self.low, self.high  # exact end points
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
        if self.per_friction_model:  # only when set: a crossed sweep keeps its fingerprint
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
    friction_models: tuple[str, ...] = field(default_factory=solver.available_models)  # every registered model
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
        return solver.settings_preset(
            self.settings_preset, **dict(self.settings_overrides), store_signals=self.store_signals
        )

    @property
    def base_system(self) -> solver.RotorBearingSystem:
        """The parameter set with the ``fixed`` system overrides applied."""
        sys_fixed = {k: v for k, v in self.fixed if not k.startswith(OPERATING_PREFIX)}
        return solver.replace_path(solver.parameter_set(self.parameter_set), sys_fixed)

    @property
    def base_operating(self) -> solver.OperatingPoint:
        """The default operating point with the ``fixed`` operating overrides applied."""
        op_fixed = {k[len(OPERATING_PREFIX) :]: v for k, v in self.fixed if k.startswith(OPERATING_PREFIX)}
        return solver.replace_path(solver.OperatingPoint(), op_fixed)

    def n_points(self) -> int:
        """Number of design points per friction model (the crossed design's points, or each
        model's own with ``design.per_friction_model``)."""
        return get_design(self.design.kind).n_points(self)

    def n_cases(self) -> int:
        """Number of cases: :meth:`n_points` x friction models."""
        return self.n_points() * len(self.friction_models)

    def with_design(
        self, *, seed: int | None = None, n_samples: int | None = None, name: str | None = None
    ) -> "SweepDefinition":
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
        from .sweep_reader import SweepReader

        return SweepReader(source).sweep(data)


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
            raise FileNotFoundError(
                f"no sweep file {str(sweep)!r} and no shipped sweep of that name; shipped: {', '.join(shipped)}"
            )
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


__all__ = [
    "ParameterSpec",
    "DesignSpec",
    "SweepDefinition",
    "load_sweep",
    "parse_sweep_text",
    "shipped_sweeps",
    "sweep_from_json",
]
