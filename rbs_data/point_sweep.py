"""Explicit point sweeps: cases at chosen points of a sweep's box, generated and resumed like a sweep.

An adaptive sampler (``pipelines.stages.adaptive``) chooses its cases one batch at a time. Each batch
is a *point sweep*: the box sweep renamed (:func:`point_sweep`, so the dataset's manifest names the
batch) plus an explicit list of (friction model, {input path: value}) points, written to its own
dataset directory by :func:`generate_points` through :func:`rbs_data.generate` — the same chunked,
atomic, resumable writer, so ``kill -9`` loses at most the chunks in flight and a rerun computes
only the missing cases. The point list itself is kept beside the data (:func:`write_points`,
``points.json``, atomic) so a rerun finds exactly the batch that was planned.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .cases import CaseContext, point_cases
from .jsonfile import read_json_object, write_json_atomic
from .sweep import SweepDefinition

POINTS_FILE = "points.json"


def point_sweep(box: SweepDefinition, name: str, description: str = "") -> SweepDefinition:
    """``box`` under another name (and description): the sweep a dataset of explicit points records."""
    return dataclasses.replace(box, name=name, description=description or f"explicit points inside {box.name!r}")


def unit_points(box: SweepDefinition, unit: np.ndarray) -> list[dict[str, Any]]:
    """Points of the unit cube (n, d), columns in ``box.paths`` order, mapped onto the box's
    parameters (each in its unit, on its scale): one {path: value} per row."""
    unit = np.asarray(unit, dtype=float)
    if unit.ndim != 2 or unit.shape[1] != len(box.parameters):
        raise ValueError(f"unit points have shape {unit.shape}; need (n, {len(box.parameters)})")
    cols = [p.scale_unit(unit[:, j]) for j, p in enumerate(box.parameters)]
    return [
        {p.path: (int(round(float(c[i]))) if p.integer else float(c[i])) for p, c in zip(box.parameters, cols)}
        for i in range(len(unit))
    ]


def write_points(path: "str | Path", points: Sequence[tuple[str, Mapping[str, Any]]]) -> Path:
    """Write (friction model, {path: value}) points to ``path`` / :data:`POINTS_FILE` (atomic)."""
    target = Path(path) / POINTS_FILE
    target.parent.mkdir(parents=True, exist_ok=True)
    write_json_atomic({"points": [{"friction_model": m, "values": dict(v)} for m, v in points]}, target)
    return target


def read_points(path: "str | Path") -> "list[tuple[str, dict[str, Any]]] | None":
    """The points :func:`write_points` wrote under ``path``, or None when there are none yet."""
    target = Path(path) / POINTS_FILE
    if not target.is_file():
        return None
    data = read_json_object(target, "point list")
    return [(str(p["friction_model"]), dict(p["values"])) for p in data["points"]]


def generate_points(
    box: SweepDefinition, points: Iterable[tuple[str, Mapping[str, Any]]], out_dir: "str | Path", **kwargs
):
    """Compute the cases at ``points`` missing from the dataset at ``out_dir`` (resume) with the
    settings and base of ``box`` (name it with :func:`point_sweep`); ``kwargs`` as for
    :func:`rbs_data.generate`. Returns its :class:`~rbs_data.generate.GenerateSummary`."""
    from .generate import generate

    context = CaseContext(box)
    cases = point_cases(box, list(points), context)
    return generate(box, out_dir, cases=cases, **kwargs)


__all__ = ["POINTS_FILE", "generate_points", "point_sweep", "read_points", "unit_points", "write_points"]
