"""Sweeps built from other sweeps: the union of several training sweeps and a fresh evaluation sweep.

``rbs_data`` owns every sweep it runs, so ``surrogates`` (a fresh evaluation set for a saved model)
and ``pipelines`` (the run's training union and evaluation set) ask these functions instead of
building sweep dictionaries themselves.

* :func:`union_sweep`: the first sweep widened to the union of every sweep's ranges and friction
  models (its design is the first's). :func:`widened` is the same rule on a sweep's dictionary, as
  ``surrogates.data.concat`` records it for joined training data.
* :func:`fresh_sweep`: the training sweep with another continuous design and seed, about
  ``n_cases`` cases inside its ranges, refusing a design and seed that made (part of) the training set.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from .designs import friction_model_seed
from .sweep import ParameterSpec, SweepDefinition

FRESH_DESIGNS = ("lhs", "sobol")  # a fresh set needs a continuous design


def parameter_range(spec: ParameterSpec) -> tuple[float, float]:
    """(low, high) of a varied parameter [its unit]: the grid's extreme values, or low and high."""
    if spec.values is not None:
        return float(min(spec.values)), float(max(spec.values))
    return float(spec.low), float(spec.high)


def widened(
    sweep: Mapping[str, Any], ranges: Mapping[str, Sequence[float]], friction_models: Sequence[str], n_more: int
) -> dict:
    """A sweep dictionary (:meth:`SweepDefinition.to_dict`) widened to ``ranges`` {path: (low, high)}:
    each parameter in ``ranges`` becomes ``low``/``high`` (its grid values and point count dropped,
    its scale kept), the friction models become ``friction_models``, and the name records the
    ``n_more`` sweeps joined to it. Not validated: :func:`union_sweep` validates."""
    out = dict(sweep)
    params = {}
    for path, spec in out.get("parameters", {}).items():
        if path in ranges:
            spec = {k: v for k, v in spec.items() if k not in ("values", "n")}
            spec.update(low=ranges[path][0], high=ranges[path][1])
        params[path] = spec
    out.update(
        parameters=params, friction_models=list(friction_models), name=f"{out.get('name', 'sweep')}-and-{n_more}-more"
    )
    return out


def union_sweep(sweeps: Iterable[SweepDefinition]) -> SweepDefinition:
    """One sweep as it is; several as the first widened to every range and friction model (friction
    models in order of appearance), validated. Raises :class:`~rbs_data.errors.SweepError` when the
    union is no valid sweep (e.g. a grid whose parameters lose their point counts)."""
    sweeps = tuple(sweeps)
    if not sweeps:
        raise ValueError("union_sweep needs at least one sweep")
    if len(sweeps) == 1:
        return sweeps[0]
    first = sweeps[0]
    ranges = {}
    for p in first.parameters:
        spans = [parameter_range(q) for s in sweeps for q in s.parameters if q.path == p.path]
        ranges[p.path] = [min(lo for lo, _ in spans), max(hi for _, hi in spans)]
    models = list(dict.fromkeys(m for s in sweeps for m in s.friction_models))
    return SweepDefinition.from_dict(
        widened(first.to_dict(), ranges, models, len(sweeps) - 1),
        source="union of " + " + ".join(s.name for s in sweeps),
    )


def fresh_sweep(
    train: SweepDefinition,
    n_cases: int,
    seed: int | None = None,
    design: str | None = None,
    *,
    used_designs: "Sequence[Mapping[str, Any]] | None" = None,
) -> SweepDefinition:
    """The training sweep ``train`` with another design and seed: about ``n_cases`` cases inside its ranges.

    ``n_cases`` is rounded up to a multiple of the number of friction models (the design is crossed
    with them), and for Sobol the number of points up to a power of two (its balance needs it).
    The design defaults to Sobol for an LHS/grid training set and LHS for a Sobol one; the seed
    defaults to the training seed + 1. A design and seed that made (part of) the training set is
    refused: ``used_designs`` (design dictionaries; default: ``train``'s own) with their seeds, and
    for a ``per_friction_model`` design also each friction model's derived seed
    (:func:`~rbs_data.designs.friction_model_seed`). The fresh design is crossed with the friction
    models even when the training design is drawn per model.
    """
    if isinstance(n_cases, bool) or not isinstance(n_cases, int) or n_cases < 1:
        raise ValueError(f"fresh = {n_cases!r}; must be an integer number of cases >= 1")
    kind = design or ("lhs" if train.design.kind == "sobol" else "sobol")
    if kind not in FRESH_DESIGNS:
        raise ValueError(f"design = {kind!r}; a fresh set needs a continuous design: 'lhs' or 'sobol'")
    seed = train.design.seed + 1 if seed is None else seed
    for d in list(used_designs or ()) or [train.design.to_dict()]:
        if d.get("kind") != kind:
            continue
        own = {d.get("seed")}
        if d.get("per_friction_model") and isinstance(d.get("seed"), int):
            own |= {friction_model_seed(d["seed"], i) for i in range(len(train.friction_models))}
        if seed in own:
            raise ValueError(
                f"design {kind!r} with seed {seed} is the training set's own; choose another seed or design"
            )
    d = train.to_dict()
    params = {}
    for path, spec in d["parameters"].items():
        if "values" in spec:
            vals = spec["values"]
            if any(isinstance(v, int) and not isinstance(v, bool) for v in vals):
                raise ValueError(
                    f"training sweep varies the integer parameter {path!r} on a grid; a fresh "
                    "continuous design cannot draw it"
                )
            spec = {"low": float(min(vals)), "high": float(max(vals))}
        params[path] = {k: v for k, v in spec.items() if k != "n"}
    n_points = math.ceil(n_cases / len(train.friction_models))
    if kind == "sobol":
        n_points = 1 << (n_points - 1).bit_length()
    d.update(
        parameters=params,
        design={"kind": kind, "seed": int(seed), "n_samples": int(n_points)},
        name=f"{train.name}-fresh-{kind}-{seed}",
    )
    return SweepDefinition.from_dict(d, source="fresh sweep")


def sweep_sources(sweeps: Iterable[SweepDefinition]) -> list[dict]:
    """``[{"sweep": name, "design": design dict}]`` of each sweep: the designs a union was drawn with
    (``used_designs`` of :func:`fresh_sweep`)."""
    return [{"sweep": s.name, "design": s.design.to_dict()} for s in sweeps]


__all__ = ["FRESH_DESIGNS", "fresh_sweep", "parameter_range", "sweep_sources", "union_sweep", "widened"]
