"""The one thing surrogates need from a dataset: frame, spectra, frequency axis and metadata.

:class:`SurrogateData` is an in-memory view that never touches Parquet, so models and metrics can be
built and tested on hand-made frames; :func:`load_dataset` fills it through ``rbs_data.read_dataset``.

Frame conventions (those of ``rbs_data``): one row per case, a ``friction_model`` column (str), input
columns named by dotted parameter path (``operating.speed_rpm`` [r/min], ``operating.force_x`` [N], ...),
every scalar solver output under its own name (``rms_theta_x_ddot`` [rad/s²], ``f_bpfo`` [Hz], ...).
``metadata`` carries ``inputs`` (list of swept input columns), ``parameter_ranges`` {path: [low, high]}
and ``friction_models`` (list); :func:`normalise_metadata` derives them from an ``rbs_data`` sweep.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

FRICTION_COLUMN = "friction_model"
SPEED_COLUMN = "operating.speed_rpm"
BASE_FREQUENCY_COLUMN = "f_bpfo"


@dataclass(frozen=True)
class SurrogateData:
    """A dataset as the surrogates see it.

    ``frame``: (n rows) inputs and scalar outputs; ``spectra``: {channel: (n, M) amplitude spectra};
    ``frequencies``: (M,) [Hz]; ``metadata``: dict with ``inputs``, ``parameter_ranges``, ``friction_models``.
    """

    frame: pd.DataFrame = field(repr=False)
    spectra: Mapping[str, np.ndarray] = field(repr=False)
    frequencies: np.ndarray = field(repr=False)
    metadata: Mapping[str, Any] = field(repr=False)

    def __post_init__(self):
        _validate(self)

    def __len__(self) -> int:
        return len(self.frame)

    @property
    def inputs(self) -> tuple[str, ...]:
        """Continuous input columns (dotted parameter paths), in the dataset's order."""
        return tuple(self.metadata["inputs"])

    @property
    def parameter_ranges(self) -> dict[str, tuple[float, float]]:
        """Declared (low, high) of every input, in the input's unit."""
        return {k: (float(v[0]), float(v[1])) for k, v in self.metadata["parameter_ranges"].items()}

    @property
    def friction_models(self) -> tuple[str, ...]:
        """Friction models of the dataset (declared order)."""
        declared = self.metadata.get("friction_models")
        if declared:
            return tuple(declared)
        return tuple(sorted(self.frame[FRICTION_COLUMN].unique()))

    def subset(self, rows: np.ndarray) -> "SurrogateData":
        """The cases at integer positions ``rows`` (same metadata and frequency axis)."""
        rows = np.asarray(rows, dtype=np.int64)
        return SurrogateData(
            self.frame.iloc[rows].reset_index(drop=True),
            {k: v[rows] for k, v in self.spectra.items()},
            self.frequencies,
            self.metadata,
        )

    def input_frame(self) -> pd.DataFrame:
        """The model inputs only: the continuous inputs and ``friction_model``."""
        return self.frame[list(self.inputs) + [FRICTION_COLUMN]]


def _validate(data: SurrogateData) -> None:
    frame, meta = data.frame, data.metadata
    if not isinstance(frame, pd.DataFrame):
        raise TypeError(f"frame must be a pandas DataFrame, got {type(frame).__name__}")
    for key in ("inputs", "parameter_ranges"):
        if key not in meta:
            raise ValueError(f"dataset metadata lacks {key!r} (has: {sorted(meta)})")
    missing = [c for c in list(meta["inputs"]) + [FRICTION_COLUMN] if c not in frame.columns]
    if missing:
        raise ValueError(f"dataset frame lacks the input column(s) {missing}")
    no_range = [c for c in meta["inputs"] if c not in meta["parameter_ranges"]]
    if no_range:
        raise ValueError(f"metadata parameter_ranges has no range for input(s) {no_range}")
    freqs = np.asarray(data.frequencies)
    if freqs.ndim != 1:
        raise ValueError(f"frequencies must be 1-D, got shape {freqs.shape}")
    for ch, arr in data.spectra.items():
        if np.shape(arr) != (len(frame), len(freqs)):
            raise ValueError(f"spectra[{ch!r}] has shape {np.shape(arr)}, expected ({len(frame)}, {len(freqs)})")


def from_arrays(
    frame: pd.DataFrame,
    spectra: Mapping[str, np.ndarray] | None,
    frequencies: np.ndarray | None,
    metadata: Mapping[str, Any],
) -> SurrogateData:
    """Build a :class:`SurrogateData` from in-memory pieces (the stand-in for a Parquet dataset)."""
    frequencies = np.zeros(0) if frequencies is None else np.asarray(frequencies, dtype=np.float64)
    spectra = {k: np.asarray(v) for k, v in (spectra or {}).items()}
    return SurrogateData(frame.reset_index(drop=True), spectra, frequencies, dict(metadata))


def as_surrogate_data(obj: Any) -> SurrogateData:
    """Accept a :class:`SurrogateData`, an ``rbs_data.Dataset``-like object or a dataset path."""
    if isinstance(obj, SurrogateData):
        return obj
    if isinstance(obj, (str, os.PathLike)):
        return load_dataset(obj)
    if all(hasattr(obj, a) for a in ("frame", "spectra", "frequencies", "metadata")):
        return _from_dataset(obj)
    raise TypeError(
        f"cannot use a {type(obj).__name__} as a dataset: pass a path, an rbs_data Dataset or a SurrogateData"
    )


def load_dataset(path: "str | os.PathLike | Sequence[str | os.PathLike]", filters: Any = None) -> SurrogateData:
    """Read a dataset written by ``rbs generate`` (successful cases only); several paths are
    read and joined with :func:`concat`."""
    import rbs_data  # imported here so that models and metrics never depend on Parquet

    if not isinstance(path, (str, os.PathLike)):
        paths = list(path)
        if not paths:
            raise ValueError("no dataset path given")
        return concat([load_dataset(p, filters) for p in paths]) if len(paths) > 1 else load_dataset(paths[0], filters)
    if not os.path.exists(path):
        raise FileNotFoundError(f"no dataset at {os.fspath(path)!r}")
    return _from_dataset(rbs_data.read_dataset(path, filters=filters, status="ok"))


def concat(parts: Sequence[SurrogateData]) -> SurrogateData:
    """The cases of several datasets as one (e.g. one sweep per friction model with its own design,
    or an extra sweep that samples a hard region more densely).

    The parts must vary the same inputs, share the frequency axis and, where recorded, the solver
    version and settings. The declared ranges become their union, the friction models the union in
    order of appearance; a case id present twice is kept once. The metadata is the first part's, with
    ``sweep`` widened to the union (so that a fresh evaluation draws over all of it) and
    ``sources`` listing every part's sweep name and design.
    """
    parts = list(parts)
    if len(parts) == 1:
        return parts[0]
    first = parts[0]
    for i, p in enumerate(parts[1:], 1):
        if set(p.inputs) != set(first.inputs):
            raise ValueError(f"dataset {i} varies {list(p.inputs)}, dataset 0 varies {list(first.inputs)}")
        if len(p.frequencies) != len(first.frequencies) or not np.allclose(p.frequencies, first.frequencies):
            raise ValueError(f"dataset {i} has another frequency axis than dataset 0 (other solver settings?)")
        for key in ("solver_version", "settings"):
            if key in first.metadata and p.metadata.get(key) != first.metadata[key]:
                raise ValueError(f"dataset {i} differs from dataset 0 in {key}; they are different physics")
        if set(p.spectra) != set(first.spectra):
            raise ValueError(f"dataset {i} stores spectra {sorted(p.spectra)}, dataset 0 {sorted(first.spectra)}")
    frame = pd.concat([p.frame for p in parts], ignore_index=True)
    spectra = {k: np.concatenate([np.asarray(p.spectra[k]) for p in parts]) for k in first.spectra}
    if "case_id" in frame.columns:
        keep = ~frame["case_id"].duplicated().to_numpy()
        frame = frame[keep]
        spectra = {k: v[keep] for k, v in spectra.items()}
    ranges = {}
    for c in first.inputs:
        lows, highs = zip(*(p.parameter_ranges[c] for p in parts))
        ranges[c] = [min(lows), max(highs)]
    models = list(dict.fromkeys(m for p in parts for m in p.friction_models))
    meta = dict(first.metadata)
    meta.update(
        parameter_ranges=ranges,
        friction_models=models,
        inputs=list(first.inputs),
        sources=[
            {
                "sweep": (p.metadata.get("sweep") or {}).get("name"),
                "design": (p.metadata.get("sweep") or {}).get("design"),
                "n_cases": len(p),
            }
            for p in parts
        ],
    )
    sweep = meta.get("sweep")
    if isinstance(sweep, Mapping):  # the one union rule of rbs_data (its sweeps' union_sweep)
        from rbs_data.sweep_ops import widened

        meta["sweep"] = widened(sweep, ranges, models, len(parts) - 1)
    return from_arrays(frame, spectra, first.frequencies, meta)


def _from_dataset(ds: Any) -> SurrogateData:
    meta = normalise_metadata(ds.metadata)
    frame, spectra = ds.frame, ds.spectra
    if "status" in frame.columns:
        ok = (frame["status"] == "ok").to_numpy()
        if not ok.all():
            frame = frame[ok]
            spectra = {k: np.asarray(v)[ok] for k, v in spectra.items()}
    return from_arrays(frame, spectra, ds.frequencies, meta)


def normalise_metadata(metadata: Mapping[str, Any]) -> dict:
    """Add ``inputs``, ``parameter_ranges`` and ``friction_models`` derived from an ``rbs_data`` sweep.

    ``rbs_data`` stores the sweep definition (``metadata["sweep"]``) and the varied columns; the
    inputs are the varied parameters, their ranges the sweep's low/high (or the extremes of a grid's
    values), the friction models the sweep's list.
    """
    meta = metadata.to_dict() if hasattr(metadata, "to_dict") else dict(metadata)  # rbs_data.DatasetMetadata
    sweep = meta.get("sweep") or {}
    if "inputs" not in meta:
        varied = meta.get("varied_columns")
        if varied is None:
            varied = list(sweep.get("parameters", {}))
        meta["inputs"] = [c for c in varied if c != FRICTION_COLUMN]
    if "parameter_ranges" not in meta:
        ranges = {}
        for path, spec in sweep.get("parameters", {}).items():
            if "values" in spec:
                ranges[path] = [float(min(spec["values"])), float(max(spec["values"]))]
            else:
                ranges[path] = [float(spec["low"]), float(spec["high"])]
        meta["parameter_ranges"] = ranges
    if "friction_models" not in meta and "friction_models" in sweep:
        meta["friction_models"] = list(sweep["friction_models"])
    return meta
