"""Cases and their stable ids.

A case is one simulation: a design point (values of the varied parameters) and a friction model,
on top of the sweep's base parameter set, operating point and settings. Its id is

    sha256(canonical JSON of {inputs, friction, settings, solver_version})[:16]

where ``inputs`` holds every input parameter by column name (``operating.speed_rpm`` ... and every
path of ``solver.flatten(system)``), ``friction`` the model name, its default coefficients and
traction sharing, ``settings`` every :class:`~solver.SimulationSettings` field except
``store_signals`` (it changes no number), and ``solver_version`` is :data:`solver.SOLVER_VERSION`.
Canonical JSON: sorted keys, no whitespace, floats by ``repr`` (shortest round-trip form), integer
parameters as integers. The id therefore does not depend on the process, the platform's hash seed,
the design that produced the point or the order of the cases.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from functools import cache
from typing import Any

import solver

from .designs import point_blocks
from .sweep import OPERATING_PREFIX, SweepDefinition

ID_LENGTH = 16  # hex characters (64 bits)


def canonical_json(obj: Any) -> str:
    """Deterministic JSON: sorted keys, compact separators, floats as ``repr``; NaN/inf rejected."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


@cache
def friction_identity(model: str) -> str:
    """Canonical JSON of a friction model's name, default coefficients and sharing mode."""
    spec = solver.FrictionSpec(model=model)
    coeffs = dataclasses.asdict(spec.coefficients) if dataclasses.is_dataclass(spec.coefficients) else {}
    return canonical_json({"model": spec.model, "coefficients": coeffs, "sharing": spec.sharing})


def settings_identity(settings: solver.SimulationSettings) -> dict:
    """The settings fields that enter a case id (all but ``store_signals``)."""
    return {k: v for k, v in solver.flatten(settings).items() if k != "store_signals"}


def input_values(system: solver.RotorBearingSystem, operating: solver.OperatingPoint) -> dict[str, Any]:
    """Every input parameter by column name: ``operating.<field>`` then the system's dotted paths."""
    out = {OPERATING_PREFIX + k: v for k, v in solver.flatten(operating).items()}
    out.update(solver.flatten(system))
    return out


def hash_case(
    inputs: Mapping[str, Any],
    friction_model: str,
    settings: Mapping[str, Any],
    solver_version: str = solver.SOLVER_VERSION,
) -> str:
    """The case id of already-normalised inputs (see the module docstring)."""
    payload = '{"friction":%s,"inputs":%s,"settings":%s,"solver_version":%s}' % (  # noqa: UP031  (the id payload; its bytes must not change)
        friction_identity(friction_model),
        canonical_json(dict(inputs)),
        canonical_json(dict(settings)),
        json.dumps(solver_version),
    )
    return hashlib.sha256(payload.encode()).hexdigest()[:ID_LENGTH]


def case_id(
    system: solver.RotorBearingSystem,
    operating: solver.OperatingPoint,
    friction_model: str,
    settings: solver.SimulationSettings,
    solver_version: str = solver.SOLVER_VERSION,
) -> str:
    """The stable id of one simulation, from the solver's own parameter objects."""
    return hash_case(input_values(system, operating), friction_model, settings_identity(settings), solver_version)


@dataclass(frozen=True)
class Case:
    """One simulation to run: ``updates`` maps varied paths to values on top of the sweep's base."""

    case_id: str
    friction_model: str
    updates: Mapping[str, Any]


class CaseContext:
    """Everything shared by the cases of one sweep: base objects, base inputs, settings.

    Picklable; sent to workers with each chunk.
    """

    def __init__(self, sweep: SweepDefinition):
        self.system = sweep.base_system
        self.operating = sweep.base_operating
        self.settings = sweep.settings
        self.settings_id = settings_identity(self.settings)
        self.base_inputs = input_values(self.system, self.operating)
        self.integer = {k for k, v in self.base_inputs.items() if isinstance(v, int) and not isinstance(v, bool)}

    @property
    def input_columns(self) -> tuple[str, ...]:
        return tuple(self.base_inputs)

    def normalise(self, path: str, value: Any) -> Any:
        """A design value in its canonical Python type (int for integer parameters, else float)."""
        if path in self.integer:
            return int(value)
        return float(value)

    def inputs(self, updates: Mapping[str, Any]) -> dict[str, Any]:
        """Every input column of the case with ``updates`` applied."""
        out = dict(self.base_inputs)
        out.update(updates)
        return out

    def make_case(self, updates: Mapping[str, Any], friction_model: str, normalised: bool = False) -> Case:
        if not normalised:
            updates = {k: self.normalise(k, v) for k, v in updates.items()}
        return Case(hash_case(self.inputs(updates), friction_model, self.settings_id), friction_model, updates)

    def build(self, updates: Mapping[str, Any]) -> tuple[solver.RotorBearingSystem, solver.OperatingPoint]:
        """The solver objects of a case; raises ``solver.ParameterError`` for an invalid combination."""
        op_up = {k[len(OPERATING_PREFIX) :]: v for k, v in updates.items() if k.startswith(OPERATING_PREFIX)}
        sys_up = {k: v for k, v in updates.items() if not k.startswith(OPERATING_PREFIX)}
        system = solver.replace_path(self.system, sys_up) if sys_up else self.system
        operating = solver.replace_path(self.operating, op_up) if op_up else self.operating
        return system, operating

    def simulate(self, case: Case) -> solver.SimulationResult:
        """Run the solver on one case (in this process; a failure raises the solver's error)."""
        system, operating = self.build(case.updates)
        return solver.simulate(system, operating, friction=case.friction_model, settings=self.settings)


def point_cases(
    sweep: SweepDefinition, points: "Iterable[tuple[str, Mapping[str, Any]]]", context: CaseContext | None = None
) -> "list[Case]":
    """Cases at chosen points of the sweep's input space (e.g. the cells a design loop checks):
    ``points`` are (friction model, {input path: value}) pairs, each on top of the sweep's base
    parameter set, operating point and settings, with the id a generated case would have."""
    context = context or CaseContext(sweep)
    return [context.make_case(dict(values), model) for model, values in points]


def iter_cases(sweep: SweepDefinition, context: CaseContext | None = None, block_size: int = 4096) -> Iterator[Case]:
    """Every case of the sweep, streamed: design point by design point, friction models innermost
    (a ``per_friction_model`` design: block by block, each model's own points in turn; see
    :func:`rbs_data.designs.point_blocks`)."""
    context = context or CaseContext(sweep)
    paths = sweep.paths
    for models, block in point_blocks(sweep, block_size):
        for row in block:
            updates = {k: context.normalise(k, v) for k, v in zip(paths, row)}
            for model in models:
                yield context.make_case(updates, model, normalised=True)


def case_table(sweep: SweepDefinition) -> "list[Case]":
    """All cases in a list (small sweeps, tests)."""
    return list(iter_cases(sweep))


__all__ = [
    "Case",
    "CaseContext",
    "canonical_json",
    "case_id",
    "case_table",
    "hash_case",
    "input_values",
    "iter_cases",
    "point_cases",
    "settings_identity",
    "ID_LENGTH",
]
