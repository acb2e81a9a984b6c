"""The typed metadata of a dataset: what every case part file records about its dataset.

:class:`DatasetMetadata` is built once by the generator (``schema.dataset_metadata``), written as
the ``rbs.*`` schema metadata of each case part (JSON values), and validated when it is read back
(:meth:`DatasetMetadata.from_dict`): a missing key, a value of the wrong type, a frequency axis that
is not increasing, a varied column that is no input or a sweep whose fingerprint differs from the
recorded one fails naming the dataset and the key. ``rbs_data.Dataset.metadata`` is one of these;
``to_dict()`` gives the plain form (what ``surrogates`` derive a model's training metadata from).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .schema import META_PREFIX, PARTITION, check_schema_version, decode_metadata
from .sweep import SweepDefinition


class MetadataError(ValueError):
    """A dataset's recorded metadata is missing a key or holds a value of the wrong form."""


_LISTS = ("input_columns", "varied_columns", "output_columns", "partitioning")
_TABLES = ("units", "spectra", "settings")


@dataclass(frozen=True)
class DatasetMetadata:
    """What a dataset records about itself (units in ``units`` by column name).

    ``frequencies_hz``: the spectra's axis (M,) [Hz]; ``input_columns``: every input column (the
    partition column ``friction_model`` last); ``varied_columns``: the sweep's varied paths and
    ``friction_model``; ``output_columns``: the scalar outputs; ``spectra``: {channel: column};
    ``settings``: ``solver.flatten`` of the simulation settings; ``sweep``: the validated definition
    (its parameter order is the design's column order) and ``sweep_fingerprint`` its fingerprint.
    """

    schema_version: str
    solver_version: str
    frequencies_hz: tuple[float, ...]
    units: Mapping[str, str] = field(hash=False)
    input_columns: tuple[str, ...]
    varied_columns: tuple[str, ...]
    output_columns: tuple[str, ...]
    spectra: Mapping[str, str] = field(hash=False)
    partitioning: tuple[str, ...]
    settings: Mapping[str, Any] = field(hash=False)
    sweep: SweepDefinition
    sweep_fingerprint: str

    @property
    def channels(self) -> tuple[str, ...]:
        """The stored spectrum channels."""
        return tuple(self.spectra)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able form (lists and dicts); :meth:`from_dict` of it gives an equal object."""
        out: dict[str, Any] = {
            "schema_version": self.schema_version,
            "solver_version": self.solver_version,
            "frequencies_hz": list(self.frequencies_hz),
            "units": dict(self.units),
            "input_columns": list(self.input_columns),
            "varied_columns": list(self.varied_columns),
            "output_columns": list(self.output_columns),
            "spectra": dict(self.spectra),
            "partitioning": list(self.partitioning),
            "settings": dict(self.settings),
            "sweep": self.sweep.to_dict(),
            "sweep_fingerprint": self.sweep_fingerprint,
        }
        return out

    def to_schema_metadata(self) -> dict[str, str]:
        """The ``rbs.*`` schema metadata of a case part file (JSON values; the sweep keeps its key
        order, since the order of its parameters is the design's column order)."""
        return {META_PREFIX + k: json.dumps(v, sort_keys=k != "sweep") for k, v in self.to_dict().items()}

    @classmethod
    def from_schema_metadata(cls, raw: Mapping[bytes, bytes] | None, where: str = "dataset") -> "DatasetMetadata":
        """Decode and validate a part file's schema metadata (see :meth:`from_dict`)."""
        return cls.from_dict(decode_metadata(raw), where)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str = "dataset") -> "DatasetMetadata":
        """Validate the plain form; ``where`` names the dataset (or file) in every error. A schema
        version other than this rbs_data's raises :class:`~rbs_data.errors.SchemaVersionError`."""
        if isinstance(data, DatasetMetadata):
            return data
        if not isinstance(data, Mapping):
            raise MetadataError(f"{where}: metadata = {data!r} must be a table")
        check_schema_version(data, where)
        missing = [f for f in cls.__dataclass_fields__ if f not in data]
        if missing:
            raise MetadataError(f"{where}: metadata lacks {', '.join(missing)} (has: {', '.join(sorted(data))})")

        def fail(key: str, rule: str) -> MetadataError:
            return MetadataError(f"{where}: metadata {key} = {data[key]!r:.200} {rule}")

        for key in ("solver_version", "sweep_fingerprint"):
            if not isinstance(data[key], str) or not data[key]:
                raise fail(key, "must be a non-empty string")
        for key in _LISTS:
            if not isinstance(data[key], (list, tuple)) or not all(isinstance(c, str) for c in data[key]):
                raise fail(key, "must be a list of column names")
        for key in _TABLES:
            if not isinstance(data[key], Mapping):
                raise fail(key, "must be a table")
        freqs = data["frequencies_hz"]
        if (
            not isinstance(freqs, (list, tuple))
            or not all(isinstance(f, (int, float)) for f in freqs)
            or any(b <= a for a, b in zip(freqs, freqs[1:]))
        ):
            raise fail("frequencies_hz", "must be an increasing list of frequencies [Hz]")
        inputs = set(data["input_columns"])
        stray = [c for c in data["varied_columns"] if c not in inputs]
        if stray:
            raise fail("varied_columns", f"names {stray}, which are not input columns")
        if PARTITION not in data["partitioning"]:
            raise fail("partitioning", f"must hold the partition column {PARTITION!r}")
        try:
            sweep = SweepDefinition.from_dict(data["sweep"], source=f"{where} metadata")
        except ValueError as exc:
            raise MetadataError(f"{where}: metadata sweep is not a valid sweep: {exc}") from None
        if sweep.fingerprint != data["sweep_fingerprint"]:
            raise fail(
                "sweep_fingerprint", f"does not match its sweep {sweep.name!r} (fingerprint {sweep.fingerprint})"
            )
        missing_units = [c for c in [*data["input_columns"], *data["output_columns"]] if c not in data["units"]]
        if missing_units:
            raise fail("units", f"has no unit for {missing_units[:5]}")
        return cls(
            schema_version=data["schema_version"],
            solver_version=data["solver_version"],
            frequencies_hz=tuple(float(f) for f in freqs),
            units=dict(data["units"]),
            input_columns=tuple(data["input_columns"]),
            varied_columns=tuple(data["varied_columns"]),
            output_columns=tuple(data["output_columns"]),
            spectra=dict(data["spectra"]),
            partitioning=tuple(data["partitioning"]),
            settings=dict(data["settings"]),
            sweep=sweep,
            sweep_fingerprint=data["sweep_fingerprint"],
        )


__all__ = ["DatasetMetadata", "MetadataError"]
