"""The on-disk layout of a dataset and crash-safe writing.

::

    DATASET/
      _dataset.json                         manifest: schema and solver version, sweep definition
      .lock                                 held (flock) while a generator writes
      cases/friction_model=<model>/part-<uuid>.parquet
      _signals/friction_model=<model>/part-<uuid>.parquet  (optional; same <uuid> as its cases part)

The time signals sit under ``_signals``: pyarrow (and so pandas) skip paths that start with ``_`` or
``.``, so ``pandas.read_parquet(DATASET)`` returns the case rows and nothing else. Datasets written
before this layout keep their signals in ``signals/``: the reader reads them there, and the next
writer renames the directory to ``_signals`` (one atomic rename, under the lock).

A part file is written as a hidden ``.part-<uuid>.parquet.tmp`` in the same directory, flushed to
disk and renamed (``os.replace``, atomic), so a reader never sees a half-written file and a killed
writer leaves at most a hidden temporary that the next writer removes. The cases part is the
commit point of a chunk: its signals part (if any) is written first, and a signals part whose
cases part is missing (a kill between the two renames) is removed on the next open.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator
from pathlib import Path

import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq

import solver

from .errors import DatasetMismatchError
from .jsonfile import CorruptFileError, read_json_object, write_json_atomic
from .jsonfile import fsync_dir as _fsync_dir
from .jsonfile import write_text_atomic as _write_text_atomic
from .schema import PARTITION, SCHEMA_VERSION
from .sweep import SweepDefinition, sweep_from_json

MANIFEST = "_dataset.json"
LOCK = ".lock"
CASES = "cases"
SIGNALS = "_signals"
LEGACY_SIGNALS = "signals"  # where datasets written before the _signals layout keep their signals
PART_SUFFIX = ".parquet"
TMP_SUFFIX = ".tmp"
MANIFEST_KEYS = ("schema_version", "solver_version", "sweep_fingerprint", "sweep")


def table_dir(root: "str | Path", table: str = CASES) -> Path:
    """The directory of ``table`` under a dataset root (old datasets: ``signals/`` for the signals)."""
    base = Path(root) / table
    if table == SIGNALS and not base.is_dir() and (Path(root) / LEGACY_SIGNALS).is_dir():
        return Path(root) / LEGACY_SIGNALS
    return base


def part_files(root: Path, table: str = CASES) -> list[Path]:
    """Committed part files of ``table`` under a dataset root, sorted."""
    base = table_dir(root, table)
    if not base.is_dir():
        return []
    return sorted(p for p in base.glob(f"{PARTITION}=*/part-*{PART_SUFFIX}") if p.is_file())


def partitioning() -> ds.Partitioning:
    return ds.partitioning(pa.schema([(PARTITION, pa.string())]), flavor="hive")


def part_problem(path: Path) -> "str | None":
    """What is wrong with a part file (empty, not Parquet, truncated, unreadable rows), or None."""
    try:
        size = path.stat().st_size
    except OSError as exc:
        return f"cannot be read ({exc.strerror or exc})"
    if size == 0:
        return "is empty (0 bytes)"
    try:
        pq.read_table(path)
    except (pa.ArrowException, OSError) as exc:
        reason = str(exc).split("\n")[0].rstrip(".")
        return f"is not a readable Parquet file ({size} bytes; {reason})"
    return None


def corrupt_part(path: Path, root: "str | Path") -> CorruptFileError:
    """The error for a part file that cannot be read."""
    return CorruptFileError(
        f"{path}: the dataset part file {part_problem(path) or 'cannot be read'}; move it out "
        f"of {root} and run rbs generate again to recompute its cases"
    )


def read_part_schema(path: Path, root: "str | Path") -> pa.Schema:
    """The Arrow schema (with the rbs metadata) of one part file, or :class:`CorruptFileError` naming it."""
    try:
        return pq.read_schema(path)
    except (pa.ArrowException, OSError):
        raise corrupt_part(path, root) from None


def read_parts(root: "str | Path", files: list[Path], table: str = CASES, **to_table) -> pa.Table:
    """``arrow_dataset(root, table, files).to_table(**to_table)``; a part file that cannot be read
    raises :class:`CorruptFileError` naming it instead of pyarrow's message."""
    try:
        return arrow_dataset(root, table, files).to_table(**to_table)
    except (pa.ArrowException, OSError):
        for f in files:
            if part_problem(f):
                raise corrupt_part(f, root) from None
        raise


def arrow_dataset(root: Path, table: str = CASES, files: list[Path] | None = None) -> ds.Dataset:
    """A pyarrow dataset over the committed parts of ``table`` (the partition column restored)."""
    files = part_files(root, table) if files is None else files
    return ds.dataset(
        [str(f) for f in files],
        format="parquet",
        partitioning=partitioning(),
        partition_base_dir=str(table_dir(root, table)),
    )


def existing_ids(root: Path) -> set[str]:
    """Ids of every case already committed to the dataset."""
    files = part_files(root)
    if not files:
        return set()
    col = read_parts(root, files, columns=["case_id"]).column("case_id")
    return set(col.to_pylist())


def write_atomic(table: pa.Table, path: Path) -> int:
    """Write ``table`` to ``path`` via a hidden temporary and a rename; returns the file's bytes."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}{TMP_SUFFIX}")
    with open(tmp, "wb") as fh:
        pq.write_table(table, fh, compression="zstd")
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)
    return path.stat().st_size


def write_text_atomic(text: str, path: Path) -> None:
    """Write ``text`` via a hidden fsynced temporary and an atomic rename (:mod:`rbs_data.jsonfile`)."""
    _write_text_atomic(text, path)


class DatasetWriter:
    """Exclusive writer of one dataset directory (a context manager holding the lock).

    On open: creates the layout and manifest, or checks that an existing dataset belongs to the same
    sweep, solver version and schema version (else :class:`DatasetMismatchError`), then removes the
    leftovers of a killed writer.
    """

    def __init__(self, root: "str | Path", sweep: SweepDefinition):
        self.root = Path(root)
        self.sweep = sweep
        self._lock_fh = None
        self._created: list[Path] = []

    def __enter__(self) -> "DatasetWriter":
        if self.root.exists() and not self.root.is_dir():
            raise NotADirectoryError(f"dataset path {self.root} exists and is not a directory")
        created = []  # directories this call made, removed again if opening fails
        for d in reversed([self.root, *self.root.parents]):
            if not d.exists():
                created.append(d)
        self.root.mkdir(parents=True, exist_ok=True)
        self._created = created
        try:
            self._lock()
        except BaseException:
            self._remove_created(lock=False)
            raise
        try:
            self._manifest()
            self._migrate()
            self._clean()
        except BaseException:
            self._unlock()
            self._remove_created(lock=True)
            raise
        return self

    def _remove_created(self, lock: bool) -> None:
        """Undo the directories (and lock and manifest) an open that failed had created."""
        if not self._created:
            return
        for name in (LOCK, MANIFEST) if lock else ():
            (self.root / name).unlink(missing_ok=True)
        for d in reversed(self._created):
            try:
                d.rmdir()  # only empty ones: nothing else is ever removed
            except OSError:
                break

    def abandon_if_empty(self) -> None:
        """Remove what opening created (directories, lock, manifest) if no case was committed:
        for a run that failed before its first chunk (e.g. the scheduler did not answer)."""
        if self._created and not part_files(self.root, CASES) and not part_files(self.root, SIGNALS):
            self._unlock()
            self._remove_created(lock=True)
            self._created = []

    def __exit__(self, *exc) -> None:
        self._unlock()

    # -- lock
    def _lock(self) -> None:
        self._lock_fh = open(self.root / LOCK, "a+")
        try:
            import fcntl
        except ImportError:  # pragma: no cover - non-POSIX: no cross-process lock
            return
        try:
            fcntl.flock(self._lock_fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._lock_fh.close()
            self._lock_fh = None
            raise DatasetMismatchError(
                f"another process is writing to dataset {self.root} (its {LOCK} is locked); wait for it or stop it"
            ) from None

    def _unlock(self) -> None:
        if self._lock_fh is not None:
            self._lock_fh.close()  # closing releases the flock
            self._lock_fh = None

    # -- manifest
    def _manifest(self) -> None:
        path = self.root / MANIFEST
        mine = {
            "schema_version": SCHEMA_VERSION,
            "solver_version": solver.SOLVER_VERSION,
            "sweep_fingerprint": self.sweep.fingerprint,
            "sweep": self.sweep.to_dict(),
        }
        if not path.exists():
            if part_files(self.root):
                raise DatasetMismatchError(
                    f"{self.root} holds case files but no {MANIFEST}; it was not written by rbs generate"
                )
            # not sort_keys: the sweep's parameter order is the design's column order
            write_json_atomic(mine, path, indent=2)
            return
        theirs = read_manifest(self.root)
        for key, what in (("schema_version", "dataset schema version"), ("solver_version", "solver version")):
            if theirs.get(key) != mine[key]:
                raise DatasetMismatchError(
                    f"dataset {self.root} was written with {what} {theirs.get(key)!r}, this run uses "
                    f"{mine[key]!r}; generate into a new directory"
                )
        if theirs.get("sweep_fingerprint") != mine["sweep_fingerprint"]:
            other = theirs.get("sweep", {})
            diff = sorted(k for k in set(other) | set(mine["sweep"]) if other.get(k) != mine["sweep"].get(k))
            raise DatasetMismatchError(
                f"dataset {self.root} belongs to sweep {other.get('name')!r} (fingerprint "
                f"{theirs.get('sweep_fingerprint')}); this sweep {self.sweep.name!r} differs in "
                f"{', '.join(diff) or 'its definition'}; generate into a new directory"
            )

    def _migrate(self) -> None:
        """Move the signals of a dataset written before the ``_signals`` layout to ``_signals``."""
        legacy, new = self.root / LEGACY_SIGNALS, self.root / SIGNALS
        if legacy.is_dir() and not legacy.is_symlink() and not new.exists():
            os.rename(legacy, new)
            _fsync_dir(self.root)

    def _clean(self) -> None:
        for table in (CASES, SIGNALS):
            base = self.root / table
            if base.is_dir():
                for tmp in base.glob(f"{PARTITION}=*/.part-*{TMP_SUFFIX}"):
                    tmp.unlink(missing_ok=True)
        committed = {p.name for p in part_files(self.root, CASES)}
        for sig in part_files(self.root, SIGNALS):
            if sig.name not in committed:
                sig.unlink(missing_ok=True)

    # -- writing
    def write_chunk(
        self, friction_model: str, cases: pa.Table, signals: pa.Table | None, metadata: dict[str, str]
    ) -> int:
        """Commit one chunk (signals first, then cases); returns bytes written."""
        name = f"part-{uuid.uuid4().hex}{PART_SUFFIX}"
        size = 0
        part_dir = f"{PARTITION}={friction_model}"
        if signals is not None and signals.num_rows:
            size += write_atomic(signals, self.root / SIGNALS / part_dir / name)
        size += write_atomic(cases.replace_schema_metadata(metadata), self.root / CASES / part_dir / name)
        return size


def read_manifest(root: "str | Path") -> dict:
    """The dataset's manifest (raises FileNotFoundError if ``root`` is not a dataset, and
    :class:`~rbs_data.jsonfile.CorruptFileError` naming the file if it is unreadable or incomplete)."""
    path = Path(root) / MANIFEST
    if not path.exists():
        if not Path(root).exists():
            raise FileNotFoundError(f"{root} is not an rbs dataset (no such directory)")
        raise FileNotFoundError(f"{root} is not an rbs dataset (no {MANIFEST})")
    manifest = read_json_object(path, "dataset manifest")
    missing = [k for k in MANIFEST_KEYS if k not in manifest]
    if missing:
        raise CorruptFileError(f"{path}: the dataset manifest lacks {', '.join(missing)}")
    if not isinstance(manifest["sweep"], dict):
        raise CorruptFileError(f"{path}: the dataset manifest's sweep is not an object")
    return manifest


def manifest_sweep(root: "str | Path") -> SweepDefinition:
    """The sweep definition recorded in the dataset's manifest."""
    import json

    return sweep_from_json(json.dumps(read_manifest(root)["sweep"]), source=f"{root}/{MANIFEST}")


def disk_usage(root: "str | Path") -> int:
    """Bytes of every file under ``root``."""
    return sum(p.stat().st_size for p in Path(root).rglob("*") if p.is_file())


def iter_part_metadata(root: Path, table: str = CASES) -> Iterator[tuple[Path, dict]]:
    for f in part_files(root, table):
        yield f, read_part_schema(f, root).metadata or {}
