"""Storage and schema: metadata survives a write and a read, atomic parts, version checks, reader."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import solver
from rbs_data.errors import DatasetMismatchError, SchemaVersionError
from rbs_data.generate import generate
from rbs_data.reader import dataset_info, read_dataset
from rbs_data.schema import SCHEMA_VERSION, decode_metadata, frequency_axis
from rbs_data.storage import MANIFEST, part_files
from tests.test_data_common import tiny_sweep


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    path = tmp_path_factory.mktemp("ds") / "tiny"
    sweep = tiny_sweep()
    generate(sweep, path, workers=0, progress=False)
    return path, sweep


def test_schema_and_metadata_round_trip(tiny_dataset):
    path, sweep = tiny_dataset
    files = part_files(path)
    assert files and all(f.parent.name in ("friction_model=none", "friction_model=skf") for f in files)
    schema = pq.read_schema(files[0])
    meta = decode_metadata(schema.metadata)
    assert meta["schema_version"] == SCHEMA_VERSION and meta["solver_version"] == solver.SOLVER_VERSION
    np.testing.assert_array_equal(meta["frequencies_hz"], frequency_axis(sweep.settings))
    assert len(meta["frequencies_hz"]) == 101 and meta["frequencies_hz"][1] == 10.0
    assert type(sweep).from_dict(meta["sweep"]) == sweep
    assert meta["units"]["operating.speed_rpm"] == "r/min"
    assert meta["units"]["rms_theta_x_ddot"] == "rad/s^2"
    assert meta["units"]["spectrum_theta_x_ddot"] == "rad/s^2"
    assert meta["units"]["bearing.diametral_clearance"] == "m"
    assert meta["varied_columns"] == ["operating.speed_rpm", "friction_model"]
    assert meta["output_columns"] == list(solver.scalar_names())
    spec = schema.field("spectrum_theta_x_ddot")
    assert spec.type == pa.list_(pa.float32(), 101)
    assert schema.field("case_id").nullable is False and schema.field("bearing.n_balls").type == pa.int64()
    assert "friction_model" not in schema.names  # lives in the hive path
    data = read_dataset(path)
    assert data.metadata.to_dict() == meta
    assert data.sweep == sweep
    assert json.loads((path / MANIFEST).read_text())["sweep_fingerprint"] == sweep.fingerprint


def test_reader_frame_spectra_and_filters(tiny_dataset):
    path, _ = tiny_dataset
    data = read_dataset(path)
    f = data.frame
    assert len(data) == 6 and list(f["case_id"]) == sorted(f["case_id"])
    assert set(f["friction_model"]) == {"none", "skf"} and (f["status"] == "ok").all()
    assert set(data.input_columns) >= {"operating.speed_rpm", "bearing.diametral_clearance", "friction_model"}
    assert data.spectra["theta_x_ddot"].shape == (6, 101) and data.spectra["theta_x_ddot"].dtype == np.float32
    # each spectrum row belongs to its frame row: its peak is the row's dominant-peak scalar
    for ch in ("theta_x_ddot", "theta_y_ddot"):
        spec = data.spectra[ch]
        k = np.argmax(spec[:, 1:], axis=1) + 1
        np.testing.assert_array_equal(data.frequencies[k], f[f"peak_freq_{ch}"].to_numpy())
        np.testing.assert_allclose(spec[np.arange(6), k], f[f"peak_amp_{ch}"].to_numpy(), rtol=1e-6)
    sub = read_dataset(
        path,
        filters=[("friction_model", "==", "skf"), ("operating.speed_rpm", ">", 1500.0)],
        columns=["operating.speed_rpm", "rms_theta_x_ddot"],
        spectra=["theta_y_ddot"],
    )
    assert sorted(sub.frame["operating.speed_rpm"]) == [2000.0, 3000.0]
    assert list(sub.frame.columns) == [
        "case_id",
        "friction_model",
        "status",
        "error",
        "operating.speed_rpm",
        "rms_theta_x_ddot",
    ]
    assert list(sub.spectra) == ["theta_y_ddot"]
    mask = (f["friction_model"] == "skf") & (f["operating.speed_rpm"] > 1500.0)
    np.testing.assert_array_equal(sub.spectra["theta_y_ddot"], data.spectra["theta_y_ddot"][mask.to_numpy()])
    with pytest.raises(KeyError, match="'nope' is not a frame column"):
        read_dataset(path, columns=["nope"])
    with pytest.raises(KeyError, match="filter column 'speed'"):
        read_dataset(path, filters=[("speed", ">", 1.0)])
    with pytest.raises(ValueError, match="status = 'fine' is not a case status"):
        read_dataset(path, status="fine")


def test_reader_ignores_temporaries_and_checks_the_schema_version(tiny_dataset, tmp_path):
    src, _ = tiny_dataset
    path = tmp_path / "copy"
    shutil.copytree(src, path)
    part = part_files(path)[0]
    (part.parent / f".{part.name}.tmp").write_bytes(b"half a parquet file")  # a killed writer's leftover
    assert len(read_dataset(path)) == 6
    table = pq.read_table(part)
    meta = dict(table.schema.metadata)
    meta[b"rbs.schema_version"] = json.dumps("0").encode()
    pq.write_table(table.replace_schema_metadata(meta), part)
    with pytest.raises(SchemaVersionError, match="schema version '0'; this rbs_data reads version '1'"):
        read_dataset(path)


def test_existing_dataset_of_another_sweep_is_refused(tiny_dataset, tmp_path):
    src, sweep = tiny_dataset
    path = tmp_path / "copy"
    shutil.copytree(src, path)
    other = tiny_sweep(friction_models=["none"])
    with pytest.raises(DatasetMismatchError, match="belongs to sweep 'tiny'.*differs in friction_models"):
        generate(other, path, workers=0, progress=False)
    manifest = json.loads((path / MANIFEST).read_text())
    manifest["solver_version"] = "0.9"
    (path / MANIFEST).write_text(json.dumps(manifest))
    with pytest.raises(DatasetMismatchError, match="solver version '0.9'"):
        generate(sweep, path, workers=0, progress=False)


def test_info_summarises(tiny_dataset):
    path, _ = tiny_dataset
    info = dataset_info(path)
    assert info["rows"] == 6 and info["planned_cases"] == 6 and info["complete"]
    assert info["counts"] == {"none": {"ok": 3}, "skf": {"ok": 3}}
    assert info["input_ranges"] == {"operating.speed_rpm": [1000.0, 3000.0]}
    assert info["spectra"]["bins"] == 101 and info["failed"] == 0
    assert info["bytes_on_disk"] > 0 and info["case_files"] == len(part_files(path))
    json.dumps(info)
    data = read_dataset(path)
    assert info["output_ranges"]["rms_theta_x_ddot"] == [
        data.frame["rms_theta_x_ddot"].min(),
        data.frame["rms_theta_x_ddot"].max(),
    ]
    assert isinstance(data.frame, pd.DataFrame)


@pytest.fixture(scope="module")
def signals_dataset(tmp_path_factory):
    path = tmp_path_factory.mktemp("sig") / "ds"
    generate(tiny_sweep(store_signals=True, friction_models=["none"]), path, workers=0, progress=False)
    return path


def test_plain_tools_read_the_cases_only(signals_dataset):
    """Issue 13.8: with signals stored, pandas.read_parquet(root) and pyarrow.dataset(root) return the
    case rows alone (signals live under _signals, a path pyarrow skips), with the friction model."""
    import pyarrow.dataset as ds

    from rbs_data.reader import read_signals
    from rbs_data.storage import SIGNALS

    assert (signals_dataset / SIGNALS).is_dir() and not (signals_dataset / "signals").exists()
    ours = read_dataset(signals_dataset, status="all", spectra=False).frame
    plain = pd.read_parquet(signals_dataset)
    assert len(plain) == len(ours) and set(plain["case_id"]) == set(ours["case_id"])
    assert set(plain["friction_model"].astype(str)) == {"none"} and "time" not in plain.columns
    table = ds.dataset(signals_dataset, format="parquet", partitioning="hive").to_table(columns=["case_id"])
    assert table.num_rows == len(ours)
    sig = pd.read_parquet(signals_dataset / SIGNALS)
    assert set(sig["case_id"]) == set(read_signals(signals_dataset))


def test_old_signals_layout_is_read_and_migrated(signals_dataset, tmp_path):
    """A dataset written before the _signals layout (signals/) reads as before; the next writer moves it."""
    from rbs_data.reader import read_signals
    from rbs_data.storage import LEGACY_SIGNALS, SIGNALS

    old = tmp_path / "old"
    shutil.copytree(signals_dataset, old)
    (old / SIGNALS).rename(old / LEGACY_SIGNALS)
    want = read_signals(signals_dataset)
    got = read_signals(old)
    assert set(got) == set(want) and all(np.array_equal(got[c]["time"], want[c]["time"]) for c in want)
    summary = generate(tiny_sweep(store_signals=True, friction_models=["none"]), old, workers=0, progress=False)
    assert summary.n_computed == 0
    assert (old / SIGNALS).is_dir() and not (old / LEGACY_SIGNALS).exists()
    assert set(read_signals(old)) == set(want)


@pytest.mark.parametrize(
    "damage, fragment",
    [
        (lambda p: p.write_bytes(b""), "the dataset part file is empty (0 bytes)"),
        (lambda p: p.write_bytes(p.read_bytes()[:100]), "the dataset part file is not a readable Parquet file"),
        (lambda p: p.write_bytes(b"PAR1" + b"\x00" * 64 + b"PAR1"), "the dataset part file is not a readable Parquet"),
    ],
)
def test_damaged_part_file_is_named(tiny_dataset, tmp_path, damage, fragment):
    from rbs_data.jsonfile import CorruptFileError
    from rbs_data.storage import existing_ids

    path, _ = tiny_dataset
    copy = tmp_path / "copy"
    shutil.copytree(path, copy)
    bad = part_files(copy)[-1]
    damage(bad)
    for call in (lambda: read_dataset(copy), lambda: existing_ids(copy), lambda: dataset_info(copy)):
        with pytest.raises(CorruptFileError) as err:
            call()
        assert str(err.value).startswith(f"{bad}: {fragment}")


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("", "the dataset manifest is empty (0 bytes)"),
        (
            "{",
            "the dataset manifest is not valid JSON (Expecting property name enclosed in double quotes at line 1, "
            "column 2)",
        ),
        ("[]", "the dataset manifest holds a JSON list, expected an object"),
        ('{"schema_version": 1}', "the dataset manifest lacks solver_version, sweep_fingerprint, sweep"),
    ],
)
def test_damaged_manifest_is_named(tiny_dataset, tmp_path, text, fragment):
    from rbs_data.jsonfile import CorruptFileError

    path, sweep = tiny_dataset
    copy = tmp_path / "copy"
    shutil.copytree(path, copy)
    (copy / MANIFEST).write_text(text)
    with pytest.raises(CorruptFileError, match="the dataset manifest"):
        dataset_info(copy)
    with pytest.raises(CorruptFileError) as err:
        generate(sweep, copy, workers=0, progress=False)
    assert str(err.value) == f"{copy / MANIFEST}: {fragment}"


def test_atomic_json_leaves_no_temporary_and_replaces(tmp_path):
    from rbs_data.jsonfile import read_json_object, write_json_atomic

    target = tmp_path / "run.json"
    write_json_atomic({"a": 1}, target)
    write_json_atomic({"a": 2}, target, indent=1)
    assert read_json_object(target) == {"a": 2} and [p.name for p in tmp_path.iterdir()] == ["run.json"]
    with pytest.raises(ValueError):
        write_json_atomic({"a": float("nan")}, target)  # strict JSON by default
    assert read_json_object(target) == {"a": 2} and [p.name for p in tmp_path.iterdir()] == ["run.json"]


def test_oversized_sweep_is_refused_before_allocating(tmp_path):
    from rbs_data.generate import MAX_CASES, plan

    d = {
        "name": "big",
        "friction_models": ["none"],
        "design": {"kind": "lhs", "n_samples": 10**9},
        "parameters": {"operating.speed_rpm": {"low": 1000.0, "high": 2000.0}},
    }
    from rbs_data.sweep import SweepDefinition

    big = SweepDefinition.from_dict(d)
    for call in (lambda: plan(big, tmp_path / "ds"), lambda: generate(big, tmp_path / "ds", workers=0)):
        with pytest.raises(ValueError, match=f"1000000000 cases .* more than the limit {MAX_CASES}"):
            call()
    assert not (tmp_path / "ds").exists()
