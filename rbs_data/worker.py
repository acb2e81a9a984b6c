"""Running a chunk of cases in a worker (local process, Dask worker or in-process).

:func:`run_chunk` is the one function every backend runs. It simulates each case of the chunk,
turns solver failures into rows with a status and the error text (a failed case never stops the
chunk), and returns the rows as an Arrow table in the dataset's schema, plus the optional time
signals. It holds no global state apart from the once-per-process numba warm-up.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pyarrow as pa

import solver

from .cases import Case, CaseContext
from .schema import WALL_TIME, signals_schema, spectrum_column

_WARM = False


def ensure_warm() -> None:
    """Compile (or load from numba's cache) the solver kernels once per process.

    Keeps compilation out of the first case's wall time; a no-op after the first call.
    """
    global _WARM
    if _WARM:
        return
    tiny = solver.SimulationSettings(dt=5e-5, t_end=2e-3, t_settle=1e-3, store_signals=True)
    solver.simulate(solver.liu2021(), solver.OperatingPoint(), "none", tiny)
    _WARM = True


@dataclass(frozen=True)
class ChunkTask:
    """Cases of one friction model, with what a worker needs to run and record them."""

    friction_model: str
    cases: tuple[Case, ...]
    context: CaseContext
    schema: pa.Schema  # case table schema (field metadata only)
    frequencies: np.ndarray  # (M,) [Hz] expected frequency axis
    channels: tuple[str, ...]  # spectra to store


@dataclass(frozen=True)
class ChunkResult:
    """Rows of one chunk: ``cases`` in the case schema; ``signals`` or None; failure count."""

    friction_model: str
    cases: pa.Table
    signals: pa.Table | None
    n_failed: int


def _classify(exc: BaseException) -> str:
    if isinstance(exc, solver.SimulationDiverged):
        return "diverged"
    if isinstance(exc, solver.EquilibriumError):
        return "equilibrium_failed"
    if isinstance(exc, solver.ParameterError):
        return "invalid_parameters"
    return "error"


def build_case(task: ChunkTask, case: Case):
    """The solver objects (system, operating point) of one case, or the exception that makes it invalid."""
    try:
        return task.context.build(case.updates)
    except MemoryError:
        raise
    except Exception as exc:  # noqa: BLE001 - an invalid case becomes a recorded row
        return exc


def _row(case: Case, outcome, wall: float) -> dict:
    status, error = "ok", None
    if isinstance(outcome, BaseException):
        status = _classify(outcome)
        error = str(outcome) if status != "error" else f"{type(outcome).__name__}: {outcome}"
    return {"case_id": case.case_id, "status": status, "error": error, WALL_TIME: wall}


def run_chunk(task: ChunkTask) -> ChunkResult:
    """Simulate every case of ``task`` in one batch; never raises for a failed case."""
    ensure_warm()
    t0 = time.perf_counter()
    built = [build_case(task, case) for case in task.cases]
    todo = [i for i, b in enumerate(built) if not isinstance(b, BaseException)]
    outcomes = list(built)
    if todo:
        try:
            sims = solver.simulate_batch(
                [(*built[i], task.cases[i].friction_model) for i in todo], task.context.settings
            )
        except MemoryError:
            raise
        except Exception as exc:  # noqa: BLE001 - a batch-level failure is recorded on each of its cases
            sims = [exc] * len(todo)
        for i, out in zip(todo, sims):
            outcomes[i] = out
    wall = (time.perf_counter() - t0) / max(1, len(task.cases))
    rows, results = [], []
    for case, out in zip(task.cases, outcomes):
        res = None if isinstance(out, BaseException) else out
        if res is not None and not np.array_equal(res.frequencies, task.frequencies):
            raise RuntimeError(
                f"case {case.case_id}: the solver's frequency axis ({len(res.frequencies)} bins) "
                f"differs from the dataset's ({len(task.frequencies)} bins)"
            )
        rows.append(_row(case, out, wall))
        results.append(res)
    cases = _case_table(task, rows, results)
    signals = _signals_table(task, results) if task.context.settings.store_signals else None
    return ChunkResult(task.friction_model, cases, signals, sum(r is None for r in results))


def _case_table(task: ChunkTask, rows: list[dict], results: list) -> pa.Table:
    n, m = len(rows), len(task.frequencies)
    ok = np.array([r is not None for r in results], dtype=bool)
    inputs = [task.context.inputs(c.updates) for c in task.cases]
    arrays = []
    for f in task.schema:
        name = f.name
        role = f.metadata[b"role"].decode()
        if role in ("id", "status", "timing"):
            arrays.append(pa.array([r[name] for r in rows], type=f.type))
        elif role == "input":
            arrays.append(pa.array([inp[name] for inp in inputs], type=f.type))
        elif role == "output":
            arrays.append(pa.array([res.scalars[name] if res is not None else None for res in results], type=f.type))
        elif role == "spectrum":
            ch = name[len(spectrum_column("")) :]
            values = np.zeros((n, m), dtype=np.float32)
            for i, res in enumerate(results):
                if res is not None:
                    values[i] = res.spectra[ch]
            arrays.append(pa.FixedSizeListArray.from_arrays(pa.array(values.reshape(-1)), m, mask=pa.array(~ok)))
        else:  # pragma: no cover - schema and worker are written together
            raise RuntimeError(f"column {name!r} has unknown role {role!r}")
    return pa.Table.from_arrays(arrays, schema=task.schema)


def _signals_table(task: ChunkTask, results: list) -> pa.Table | None:
    done = [(c, r) for c, r in zip(task.cases, results) if r is not None and r.signals]
    if not done:
        return None
    names = tuple(done[0][1].signals)
    schema = signals_schema(names, task.context.settings.dt)
    arrays = [pa.array([c.case_id for c, _ in done], type=pa.string())]
    for name in names:
        parts = [np.asarray(r.signals[name], dtype=np.float64) for _, r in done]
        offsets = np.concatenate([[0], np.cumsum([len(p) for p in parts])]).astype(np.int32)
        arrays.append(pa.ListArray.from_arrays(pa.array(offsets), pa.array(np.concatenate(parts))))
    return pa.Table.from_arrays(arrays, schema=schema)
