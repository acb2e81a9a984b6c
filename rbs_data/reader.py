"""Reading datasets: :func:`read_dataset` (frame + spectra + metadata) and :func:`dataset_info`."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.dataset as ds
import pyarrow.parquet as pq

from .metadata import DatasetMetadata
from .schema import PARTITION, STATUSES, check_schema_version, decode_metadata
from .storage import CASES, SIGNALS, disk_usage, part_files, read_manifest, read_part_schema, read_parts
from .sweep import SweepDefinition

_CONSISTENT_KEYS = (b"rbs.schema_version", b"rbs.solver_version", b"rbs.sweep_fingerprint", b"rbs.frequencies_hz")
ALWAYS = ("case_id", PARTITION, "status", "error")


@dataclass(frozen=True)
class Dataset:
    """A dataset in memory.

    ``frame``: one row per case, sorted by ``case_id``: ids, ``friction_model``, status, inputs,
    scalar outputs, ``wall_time_s`` (units in ``metadata.units``).
    ``spectra``: {channel: (n, M) float32}, row i belongs to ``frame.iloc[i]`` (NaN rows for failed cases).
    ``frequencies``: (M,) [Hz]. ``metadata``: the validated :class:`~rbs_data.metadata.DatasetMetadata`
    (a plain ``rbs.*`` metadata dict given here is validated into one).
    """

    frame: pd.DataFrame
    spectra: dict
    frequencies: np.ndarray
    metadata: DatasetMetadata
    path: str = ""

    def __post_init__(self):
        object.__setattr__(self, "metadata", DatasetMetadata.from_dict(self.metadata, self.path or "dataset"))

    def __len__(self) -> int:
        return len(self.frame)

    @property
    def input_columns(self) -> list[str]:
        return list(self.metadata.input_columns)

    @property
    def varied_columns(self) -> list[str]:
        return list(self.metadata.varied_columns)

    @property
    def output_columns(self) -> list[str]:
        return list(self.metadata.output_columns)

    @property
    def units(self) -> dict[str, str]:
        return dict(self.metadata.units)

    @property
    def sweep(self) -> SweepDefinition:
        return self.metadata.sweep


def _checked_parts(root: Path) -> tuple[list[Path], dict[str, Any], pa.Schema]:
    """Committed case parts, their shared metadata and schema; checks schema version and consistency."""
    if not root.exists():
        raise FileNotFoundError(f"no dataset at {root}")
    files = part_files(root, CASES)
    if not files:
        raise FileNotFoundError(f"{root} holds no case files (expected {CASES}/{PARTITION}=*/part-*.parquet)")
    first_schema = read_part_schema(files[0], root)
    first = first_schema.metadata or {}
    check_schema_version(decode_metadata(first), str(files[0]))
    for f in files[1:]:
        raw = read_part_schema(f, root).metadata or {}
        if any(raw.get(k) != first.get(k) for k in _CONSISTENT_KEYS):
            check_schema_version(decode_metadata(raw), str(f))
            bad = [k.decode() for k in _CONSISTENT_KEYS if raw.get(k) != first.get(k)]
            raise ValueError(
                f"{f} differs from {files[0]} in {', '.join(bad)}: the dataset mixes runs of "
                f"different sweeps or solver versions"
            )
    return files, decode_metadata(first), first_schema


def _status_filter(status: "str | Sequence[str] | None") -> ds.Expression | None:
    if status is None or status == "all":
        return None
    wanted = [status] if isinstance(status, str) else list(status)
    for s in wanted:
        if s not in STATUSES:
            raise ValueError(f"status = {s!r} is not a case status; known: {', '.join(STATUSES)}, or 'all'")
    return pc.field("status").isin(wanted)


def _filter_expression(filters: Any, names: set[str]) -> ds.Expression | None:
    if filters is None:
        return None
    if isinstance(filters, ds.Expression):
        return filters
    dnf = filters if filters and isinstance(filters[0], list) else [filters]
    for conj in dnf:
        for term in conj:
            if not (isinstance(term, (tuple, list)) and len(term) == 3):
                raise ValueError(f"filter term {term!r} must be (column, op, value)")
            if term[0] not in names:
                raise KeyError(f"filter column {term[0]!r} is not in the dataset; columns: {', '.join(sorted(names))}")
    return pq.filters_to_expression(filters)


def _spectra_array(col: pa.ChunkedArray, n_bins: int) -> np.ndarray:
    arr = col.combine_chunks() if col.num_chunks != 1 else col.chunk(0)
    n = len(arr)
    if arr.null_count == 0:
        return arr.flatten().to_numpy(zero_copy_only=False).astype(np.float32, copy=False).reshape(n, n_bins)
    out = np.full((n, n_bins), np.nan, dtype=np.float32)
    valid = arr.is_valid()
    out[valid.to_numpy(zero_copy_only=False)] = (
        arr.filter(valid).flatten().to_numpy(zero_copy_only=False).reshape(-1, n_bins)
    )
    return out


def read_dataset(
    path: "str | Path",
    filters: Any = None,
    columns: Iterable[str] | None = None,
    status: "str | Sequence[str] | None" = "ok",
    spectra: "bool | Iterable[str]" = True,
) -> Dataset:
    """Read a dataset (or part of it) written by :func:`rbs_data.generate`.

    ``filters``: a pyarrow expression or DNF tuples, e.g. ``[("friction_model", "==", "skf"),
    ("operating.speed_rpm", ">=", 2000)]``. ``columns``: frame columns to load (ids, friction model
    and status always come); None loads all. ``status``: "ok" (default), a status or list of
    statuses, or "all"/None. ``spectra``: True (every stored channel), False, or channel names.
    Raises :class:`~rbs_data.errors.SchemaVersionError` on a schema-version mismatch.
    """
    root = Path(path)
    files, meta, schema = _checked_parts(root)
    stored = dict(meta["spectra"])
    spectrum_cols = set(stored.values())
    names = {f.name for f in schema} | {PARTITION}
    if spectra is True:
        channels = list(stored)
    elif spectra is False or spectra is None:
        channels = []
    else:
        channels = list(spectra)
        for ch in channels:
            if ch not in stored:
                raise KeyError(f"spectrum channel {ch!r} is not stored; stored: {', '.join(stored) or 'none'}")
    if columns is None:
        frame_cols = [n for n in [f.name for f in schema] if n not in spectrum_cols and n not in ALWAYS]
    else:
        frame_cols = []
        for c in columns:
            if c not in names or c in spectrum_cols:
                raise KeyError(
                    f"column {c!r} is not a frame column of the dataset; columns: "
                    f"{', '.join(sorted(names - spectrum_cols))}"
                )
            if c not in ALWAYS and c not in frame_cols:
                frame_cols.append(c)

    expr = _filter_expression(filters, names)
    st = _status_filter(status)
    if st is not None:
        expr = st if expr is None else (expr & st)
    load = list(ALWAYS) + frame_cols + [stored[ch] for ch in channels]
    table = read_parts(root, files, columns=load, filter=expr)
    table = table.sort_by("case_id")
    ids = table.column("case_id")
    if len(pc.unique(ids)) != len(ids):
        raise ValueError(f"{root} holds duplicate case ids; it was not written by a single rbs generate")
    freqs = np.asarray(meta["frequencies_hz"], dtype=np.float64)
    spec = {ch: _spectra_array(table.column(stored[ch]), len(freqs)) for ch in channels}
    frame = table.drop_columns([stored[ch] for ch in channels]).to_pandas()
    return Dataset(frame, spec, freqs, meta, str(root))


def read_signals(path: "str | Path", case_ids: Iterable[str] | None = None) -> dict[str, dict[str, np.ndarray]]:
    """Stored time signals {case_id: {"time": (N,) s, channel or dof: (N,)}} (empty if none were stored)."""
    root = Path(path)
    files = part_files(root, SIGNALS)
    if not files:
        return {}
    expr = None if case_ids is None else pc.field("case_id").isin(list(case_ids))
    table = read_parts(root, files, SIGNALS, filter=expr)
    out: dict[str, dict[str, np.ndarray]] = {}
    names = [n for n in table.column_names if n not in ("case_id", PARTITION)]
    for i, cid in enumerate(table.column("case_id").to_pylist()):
        out[cid] = {n: np.asarray(table.column(n)[i].values.to_numpy(zero_copy_only=False)) for n in names}
    return out


HEADLINE_OUTPUTS = ("rms_theta_x_ddot", "rms_theta_y_ddot", "ptp_theta_x_ddot", "ptp_theta_y_ddot")


def dataset_info(path: "str | Path") -> dict[str, Any]:
    """A JSON-able summary: counts per friction model and status, failures, input and output ranges,
    metadata, files and size on disk."""
    root = Path(path)
    manifest = read_manifest(root)
    sweep = SweepDefinition.from_dict(manifest["sweep"], source=f"{root} manifest")
    info: dict[str, Any] = {
        "path": str(root),
        "schema_version": manifest["schema_version"],
        "solver_version": manifest["solver_version"],
        "sweep": sweep.name,
        "sweep_fingerprint": manifest["sweep_fingerprint"],
        "design": sweep.design.to_dict(),
        "planned_cases": sweep.n_cases(),
        "bytes_on_disk": disk_usage(root),
        "case_files": len(part_files(root, CASES)),
        "signal_files": len(part_files(root, SIGNALS)),
    }
    if not info["case_files"]:
        info.update(rows=0, ok=0, failed=0, complete=False, counts={}, failures=[], input_ranges={}, output_ranges={})
        return info
    data = read_dataset(root, status="all", spectra=False)
    f, meta = data.frame, data.metadata
    counts = {
        m: {s: int(n) for s, n in g["status"].value_counts().sort_index().items()}
        for m, g in f.groupby(PARTITION, sort=True)
    }
    failed = f[f["status"] != "ok"]
    ranges = {c: [_num(f[c].min()), _num(f[c].max())] for c in meta.varied_columns if c != PARTITION}
    ok = f[f["status"] == "ok"]
    outs = {c: [_num(ok[c].min()), _num(ok[c].max())] for c in HEADLINE_OUTPUTS if c in ok and len(ok)}
    freqs = data.frequencies
    info.update(
        rows=len(f),
        ok=int(len(ok)),
        failed=int(len(failed)),
        complete=len(f) >= info["planned_cases"],
        counts=counts,
        failures=[
            {"case_id": r.case_id, PARTITION: r.friction_model, "status": r.status, "error": r.error}
            for r in failed.head(10).itertuples()
        ],
        input_ranges=ranges,
        output_ranges=outs,
        units={c: meta.units[c] for c in list(ranges) + list(outs)},
        spectra={
            "channels": list(meta.spectra),
            "bins": len(freqs),
            "f_min_hz": float(freqs[0]) if len(freqs) else None,
            "f_max_hz": float(freqs[-1]) if len(freqs) else None,
            "df_hz": float(freqs[1] - freqs[0]) if len(freqs) > 1 else None,
        },
        settings=dict(meta.settings),
        wall_time_s_total=float(f["wall_time_s"].sum()),
    )
    return info


def _num(v: Any) -> Any:
    return v.item() if hasattr(v, "item") else v
