"""Generate a dataset from a sweep: compute the missing cases and commit them chunk by chunk.

Resume semantics: a case is done when a row with its id (any status) is committed to the dataset.
:func:`generate` reads the committed ids, streams the sweep's cases, skips the done ones and runs
the rest in chunks (one friction model per chunk) on the chosen backend; each finished chunk is
written as one part file by this process alone (atomic rename). Killing the run at any point
(including ``kill -9``) loses at most the chunks in flight; running it again computes exactly the
missing cases, so the dataset ends with every case once.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

from solver.dynamics import BLOCK

from .backends import Backend, check_backend_args, make_backend
from .cases import Case, CaseContext, iter_cases
from .progress import GenerationProgress
from .schema import case_schema, dataset_metadata, frequency_axis
from .storage import DatasetWriter, existing_ids
from .sweep import SweepDefinition, load_sweep
from .worker import ChunkTask, run_chunk

MAX_CHUNK = 64  # cases per chunk at most (a chunk is one part file and one batch of the kernel)
CHUNKS_PER_WORKER = 8  # aim for this many chunks per worker, for load balance
# A chunk is integrated in blocks of solver.dynamics.BLOCK lanes, a short last block padded with copies
# of its last case: chunk sizes are multiples of it, so that no lane is computed for nothing.
LANES = BLOCK
# Cases one sweep may hold. Planning keeps every case id in memory (about 100 bytes each) and at
# ~0.1 s per case a million cases is a day of 2-core compute; larger sweeps are refused up front.
MAX_CASES = 1_000_000


def check_size(sweep: SweepDefinition) -> int:
    """The sweep's case count, or ValueError if it exceeds :data:`MAX_CASES` (checked before any allocation)."""
    n = sweep.n_cases()
    if n > MAX_CASES:
        raise ValueError(
            f"sweep {sweep.name!r} has {n} cases ({sweep.n_points()} points x "
            f"{len(sweep.friction_models)} friction models), more than the limit {MAX_CASES} "
            "(rbs_data.generate.MAX_CASES); split it or lower design.n_samples / the grid's n"
        )
    return n


@dataclass(frozen=True)
class GenerateSummary:
    """What a :func:`generate` run did. Counts are cases; times in seconds; sizes in bytes."""

    path: str
    sweep: str
    n_cases: int  # distinct cases in the sweep
    n_existing: int  # of those, already in the dataset when the run started
    n_computed: int  # computed and committed by this run
    n_failed: int  # of those, recorded with a failure status
    n_remaining: int  # still missing after this run (because of ``limit``)
    wall_time_s: float
    backend: str
    n_workers: int
    bytes_written: int
    chunk_size: int

    @property
    def cases_per_second(self) -> float:
        return self.n_computed / self.wall_time_s if self.wall_time_s > 0 else float("nan")

    def to_dict(self) -> dict:
        return {**asdict(self), "cases_per_second": self.cases_per_second}


@dataclass(frozen=True)
class Plan:
    """Case counts of a sweep against a dataset directory (nothing is computed)."""

    n_cases: int
    n_existing: int

    @property
    def n_missing(self) -> int:
        return self.n_cases - self.n_existing


def plan(sweep: "SweepDefinition | str | Path", out_dir: "str | Path") -> Plan:
    """How many of the sweep's cases ``out_dir`` already holds."""
    sweep = load_sweep(sweep)
    check_size(sweep)
    done = existing_ids(Path(out_dir))
    ids = {c.case_id for c in iter_cases(sweep)}
    return Plan(len(ids), len(ids & done))


def auto_chunk_size(n_todo: int, n_workers: int) -> int:
    """Cases per chunk: about :data:`CHUNKS_PER_WORKER` chunks per worker, rounded up to a multiple of
    :data:`LANES`, at most :data:`MAX_CHUNK`."""
    want = math.ceil(n_todo / (max(1, n_workers) * CHUNKS_PER_WORKER))
    return max(LANES, min(MAX_CHUNK, -(-want // LANES) * LANES))


def _chunks(
    sweep: SweepDefinition, cases: Iterable[Case], done: set[str], limit: int | None, size: int, make_task
) -> Iterator[ChunkTask]:
    buffers: dict[str, list] = {m: [] for m in sweep.friction_models}
    emitted = 0
    for case in cases:
        if case.case_id in done:
            continue
        if limit is not None and emitted >= limit:
            break
        done.add(case.case_id)  # a point the design repeats is still computed once
        emitted += 1
        buf = buffers[case.friction_model]
        buf.append(case)
        if len(buf) >= size:
            yield make_task(case.friction_model, tuple(buf))
            buffers[case.friction_model] = []
    for model, buf in buffers.items():
        if buf:
            yield make_task(model, tuple(buf))


def generate(
    sweep: "SweepDefinition | str | Path",
    out_dir: "str | Path",
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    dask_workers: int | None = None,
    progress: bool = True,
    limit: int | None = None,
    chunk_size: int | None = None,
    backend: Backend | None = None,
    cases: "Sequence[Case] | None" = None,
) -> GenerateSummary:
    """Compute every case of ``sweep`` missing from the dataset at ``out_dir`` and commit it.

    ``sweep``: a :class:`SweepDefinition`, a sweep file path or a shipped sweep's name.
    Backend: ``workers`` local processes (None: all cores; 0: in this process), or Dask via a
    ``scheduler`` address or a LocalCluster of ``dask_workers`` processes; or a ready ``backend``.
    ``limit``: compute at most this many missing cases (the rest stay missing for a later run).
    ``chunk_size``: cases per chunk / part file (default :func:`auto_chunk_size`).
    ``cases``: explicit cases on top of the sweep's base (:func:`rbs_data.point_cases`, e.g. the
    points an adaptive round chose) instead of the sweep's design; their friction models must be
    the sweep's. See :func:`rbs_data.point_sweep.generate_points`.
    Returns a :class:`GenerateSummary`; raises DatasetMismatchError (a ValueError) if ``out_dir``
    holds a dataset of another sweep or solver version.
    """
    t0 = time.perf_counter()
    sweep = load_sweep(sweep)
    check_size(sweep)
    if limit is not None and (isinstance(limit, bool) or limit < 0):
        raise ValueError(f"limit = {limit!r} must be an integer >= 0")
    if chunk_size is not None and chunk_size < 1:
        raise ValueError(f"chunk_size = {chunk_size!r} must be >= 1")
    check_backend_args(workers, scheduler, dask_workers)
    out = Path(out_dir)
    context = CaseContext(sweep)
    if cases is not None:
        cases = tuple(cases)
        unknown = sorted({c.friction_model for c in cases} - set(sweep.friction_models))
        if unknown:
            raise ValueError(
                f"cases use friction models {unknown} that sweep {sweep.name!r} does not have "
                f"({', '.join(sweep.friction_models)})"
            )

    def source() -> Iterable[Case]:
        return iter(cases) if cases is not None else iter_cases(sweep, context)

    freqs = frequency_axis(context.settings)
    schema = case_schema(context, sweep.spectra_channels, len(freqs))
    metadata = dataset_metadata(sweep, schema, freqs)

    with DatasetWriter(out, sweep) as writer:
        done = existing_ids(out)
        sweep_ids = {c.case_id for c in source()}
        n_existing = len(sweep_ids & done)
        n_missing = len(sweep_ids) - n_existing
        n_todo = n_missing if limit is None else min(limit, n_missing)
        del sweep_ids

        own = backend is None and n_todo > 0
        be = backend
        n_done = n_failed = written = 0
        size = chunk_size or 1
        try:
            if own:
                be = make_backend(workers, scheduler, dask_workers)
            size = chunk_size or auto_chunk_size(n_todo, be.n_workers if be else 1)

            def make_task(model, cases):
                return ChunkTask(model, cases, context, schema, freqs, sweep.spectra_channels)

            if n_todo:
                tasks = _chunks(sweep, source(), done, limit, size, make_task)
                with GenerationProgress(n_todo, f"{sweep.name} [{be.name} x{be.n_workers}]", progress) as bar:
                    for res in be.map_unordered(run_chunk, tasks, max_in_flight=2 * be.n_workers):
                        written += writer.write_chunk(res.friction_model, res.cases, res.signals, metadata)
                        n_done += res.cases.num_rows
                        n_failed += res.n_failed
                        bar.advance(res.cases.num_rows, res.n_failed)
        except BaseException:
            if own and be is not None:
                abort_backend(be)
            if n_done == 0:
                writer.abandon_if_empty()  # a run that committed nothing leaves no new directory behind
            raise
        else:
            if own:
                be.close()
    return GenerateSummary(
        str(out),
        sweep.name,
        n_existing + n_missing,
        n_existing,
        n_done,
        n_failed,
        n_missing - n_done,
        time.perf_counter() - t0,
        be.name if be else "none",
        be.n_workers if be else 0,
        written,
        size,
    )


def abort_backend(backend: Backend) -> None:
    """Stop a backend after an error or Ctrl-C without waiting for chunks in flight (they are not committed)."""
    terminate = getattr(backend, "terminate_workers", None)  # local processes; Dask's close() stops its own
    if terminate is not None:
        terminate()
    try:
        backend.close()
    except Exception:  # noqa: BLE001 - already failing; the original error matters
        pass


def run_sweep(
    sweep: "SweepDefinition | str | Path",
    out_dir: "str | Path",
    *,
    seed: int | None = None,
    n: int | None = None,
    **kwargs,
) -> GenerateSummary:
    """:func:`generate` with the design's seed / sample count replaced (e.g. a fresh evaluation set)."""
    sweep = load_sweep(sweep)
    if seed is not None or n is not None:
        sweep = sweep.with_design(seed=seed, n_samples=n)
    return generate(sweep, out_dir, **kwargs)
