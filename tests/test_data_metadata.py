"""The typed dataset metadata (issue 9.5): written as before, round-trips, and a damaged record fails
on read naming the key."""

from __future__ import annotations

import json

import pytest

from rbs_data.cases import CaseContext
from rbs_data.errors import SchemaVersionError
from rbs_data.metadata import DatasetMetadata, MetadataError
from rbs_data.schema import case_schema, dataset_metadata, decode_metadata, frequency_axis
from tests.test_data_common import tiny_sweep


def written(sweep=None) -> dict:
    """The decoded ``rbs.*`` metadata the generator writes into every case part of ``sweep``."""
    sweep = sweep or tiny_sweep()
    freqs = frequency_axis(sweep.settings)
    raw = dataset_metadata(sweep, case_schema(CaseContext(sweep), sweep.spectra_channels, len(freqs)), freqs)
    return decode_metadata({k.encode(): v.encode() for k, v in raw.items()})


def test_round_trip_and_typed_fields():
    sweep = tiny_sweep()
    plain = written(sweep)
    meta = DatasetMetadata.from_dict(plain, "tiny")
    assert meta.to_dict() == plain
    assert DatasetMetadata.from_dict(meta.to_dict()) == meta
    assert meta.sweep == sweep and meta.sweep_fingerprint == sweep.fingerprint
    assert meta.varied_columns == ("operating.speed_rpm", "friction_model")
    assert meta.input_columns[-1] == "friction_model" and meta.units["operating.speed_rpm"] == "r/min"
    assert meta.channels == ("theta_x_ddot", "theta_y_ddot") and len(meta.frequencies_hz) == 101
    encoded = {k.encode(): v.encode() for k, v in meta.to_schema_metadata().items()}
    assert DatasetMetadata.from_schema_metadata(encoded) == meta


@pytest.mark.parametrize(
    "damage, fragment",
    [
        (lambda d: d.pop("units"), "metadata lacks units"),
        (
            lambda d: d.update(frequencies_hz=[0.0, 10.0, 5.0]),
            "frequencies_hz = [0.0, 10.0, 5.0] must be an increasing",
        ),
        (
            lambda d: d.update(varied_columns=["operating.nothing", "friction_model"]),
            "varied_columns = ['operating.nothing', 'friction_model'] names ['operating.nothing'], which are not input",
        ),
        (lambda d: d.update(sweep_fingerprint="0" * 16), "does not match its sweep 'tiny'"),
        (lambda d: d["sweep"].update(friction_models=["coulomb"]), "metadata sweep is not a valid sweep"),
        (lambda d: d.update(output_columns="rms"), "output_columns = 'rms' must be a list of column names"),
        (lambda d: d["units"].pop("rms_theta_x_ddot"), "has no unit for ['rms_theta_x_ddot']"),
    ],
)
def test_damaged_metadata_fails_on_read_naming_the_key(damage, fragment):
    plain = json.loads(json.dumps(written()))
    damage(plain)
    with pytest.raises(MetadataError, match="^part-1.parquet: ") as info:
        DatasetMetadata.from_dict(plain, "part-1.parquet")
    assert fragment in str(info.value)


def test_another_schema_version_is_a_version_error():
    plain = written()
    plain["schema_version"] = "0"
    with pytest.raises(SchemaVersionError, match="schema version '0'"):
        DatasetMetadata.from_dict(plain, "old")
