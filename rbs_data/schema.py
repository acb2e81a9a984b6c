"""The Parquet schema of a dataset and its metadata.

Case table (``cases/friction_model=<model>/part-*.parquet``; ``friction_model`` is the hive
partition and lives in the path, not in the files), one row per case:

=====================  ===========================  =============================================
column                 type                         content
=====================  ===========================  =============================================
``case_id``            string, not null             :func:`rbs_data.cases.hash_case`
``status``             string, not null             one of :data:`STATUSES`
``error``              string                       error text of a failed case, else null
inputs                 float64 (int64), not null    ``operating.speed_rpm`` [r/min], ... and every
                                                    ``solver.flatten(system)`` path, in SI units
scalars                float64                      every ``solver.scalar_names()`` output; null
                                                    when the case failed
``spectrum_<channel>`` fixed_size_list<float32, M>  amplitude spectrum on the frequency axis; null
                                                    when the case failed
``wall_time_s``        float64, not null            seconds spent on the case in its worker
=====================  ===========================  =============================================

Each field carries ``unit`` and ``role`` in its field metadata. The schema metadata (keys
``rbs.*``, JSON values) holds the schema version, solver version, frequency axis [Hz], units of
every column, the input / varied / output column names, the spectra channels and the sweep
definition; see :func:`dataset_metadata` and :class:`rbs_data.metadata.DatasetMetadata`.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np
import pyarrow as pa

import solver
from solver.signals import amplitude_spectrum

from .cases import CaseContext
from .errors import SchemaVersionError
from .sweep import OPERATING_PREFIX, SweepDefinition

SCHEMA_VERSION = "1"
PARTITION = "friction_model"
STATUSES = ("ok", "diverged", "equilibrium_failed", "invalid_parameters", "error")
ID_COLUMNS = ("case_id", "status", "error")
WALL_TIME = "wall_time_s"
META_PREFIX = "rbs."
SIGNALS_TIME = "time"


def spectrum_column(channel: str) -> str:
    """Column name of a channel's spectrum."""
    return f"spectrum_{channel}"


def frequency_axis(settings: solver.SimulationSettings) -> np.ndarray:
    """The spectra's frequency axis (M,) [Hz] for ``settings`` (the solver's own rule)."""
    freqs, _ = amplitude_spectrum(np.zeros((1, settings.n_window)), settings.dt, settings.f_max)
    return freqs


def input_unit(path: str, context: CaseContext) -> str:
    if path.startswith(OPERATING_PREFIX):
        return solver.field_info(context.operating, path[len(OPERATING_PREFIX) :])["unit"]
    return solver.field_info(context.system, path)["unit"]


def _field(name: str, type_: pa.DataType, unit: str, role: str, nullable: bool = True) -> pa.Field:
    return pa.field(name, type_, nullable=nullable, metadata={"unit": unit, "role": role})


def case_schema(context: CaseContext, channels: tuple[str, ...], n_bins: int) -> pa.Schema:
    """Arrow schema of the case table (field metadata only; see :func:`with_metadata`)."""
    fields = [
        _field("case_id", pa.string(), "-", "id", nullable=False),
        _field("status", pa.string(), "-", "status", nullable=False),
        _field("error", pa.string(), "-", "status"),
    ]
    for path in context.base_inputs:
        type_ = pa.int64() if path in context.integer else pa.float64()
        fields.append(_field(path, type_, input_unit(path, context), "input", nullable=False))
    for name in solver.scalar_names():
        fields.append(_field(name, pa.float64(), solver.scalar_unit(name), "output"))
    units = dict(zip(solver.CHANNELS, solver.CHANNEL_UNITS))
    for ch in channels:
        fields.append(_field(spectrum_column(ch), pa.list_(pa.float32(), n_bins), units[ch], "spectrum"))
    fields.append(_field(WALL_TIME, pa.float64(), "s", "timing", nullable=False))
    return pa.schema(fields)


def dataset_metadata(sweep: SweepDefinition, schema: pa.Schema, frequencies: np.ndarray) -> dict[str, str]:
    """Schema metadata of every case part file (values JSON)."""
    roles = {f.name: f.metadata[b"role"].decode() for f in schema}
    units = {f.name: f.metadata[b"unit"].decode() for f in schema}
    units[PARTITION] = "-"
    varied = [p for p in sweep.paths] + [PARTITION]
    meta = {
        "schema_version": SCHEMA_VERSION,
        "solver_version": solver.SOLVER_VERSION,
        "frequencies_hz": [float(f) for f in frequencies],
        "units": units,
        "input_columns": [n for n, r in roles.items() if r == "input"] + [PARTITION],
        "varied_columns": varied,
        "output_columns": [n for n, r in roles.items() if r == "output"],
        "spectra": {ch: spectrum_column(ch) for ch in sweep.spectra_channels},
        "partitioning": [PARTITION],
        "settings": solver.flatten(sweep.settings),
        "sweep": sweep.to_dict(),
        "sweep_fingerprint": sweep.fingerprint,
    }
    from .metadata import DatasetMetadata  # the typed contract, validated here and again on read

    return DatasetMetadata.from_dict(meta, where=f"sweep {sweep.name!r}").to_schema_metadata()


def with_metadata(table: pa.Table, metadata: Mapping[str, str]) -> pa.Table:
    return table.replace_schema_metadata(dict(metadata))


def decode_metadata(raw: Mapping[bytes, bytes] | None) -> dict[str, Any]:
    """The ``rbs.*`` schema metadata as Python values (other keys, e.g. pandas', dropped)."""
    out: dict[str, Any] = {}
    for k, v in (raw or {}).items():
        key = k.decode() if isinstance(k, bytes) else k
        if key.startswith(META_PREFIX):
            out[key[len(META_PREFIX) :]] = json.loads(v)
    return out


def check_schema_version(meta: Mapping[str, Any], where: str) -> None:
    """Raise :class:`SchemaVersionError` unless ``meta`` was written with :data:`SCHEMA_VERSION`."""
    found = meta.get("schema_version")
    if found != SCHEMA_VERSION:
        raise SchemaVersionError(
            f"{where} has dataset schema version {found!r}; this rbs_data reads version {SCHEMA_VERSION!r}. "
            f"Regenerate the dataset with this version (rbs generate) or read it with the rbs that wrote it"
        )


def signals_schema(names: tuple[str, ...], dt: float) -> pa.Schema:
    """Arrow schema of the optional signals table: ``case_id`` and one list<float64> per signal."""
    fields = [pa.field("case_id", pa.string(), nullable=False)]
    fields += [pa.field(n, pa.list_(pa.float64()), nullable=False) for n in names]
    meta = {
        META_PREFIX + "schema_version": json.dumps(SCHEMA_VERSION),
        META_PREFIX + "solver_version": json.dumps(solver.SOLVER_VERSION),
        META_PREFIX + "dt_s": json.dumps(dt),
        META_PREFIX + "units": json.dumps(
            {
                "time": "s",
                **dict(zip(solver.CHANNELS, solver.CHANNEL_UNITS)),
                "dof": "m or rad (positions of the 11 degrees of freedom)",
            }
        ),
    }
    return pa.schema(fields, metadata=meta)
