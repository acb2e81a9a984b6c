"""Execution backends: where chunks run. All run the same :func:`rbs_data.worker.run_chunk`.

* :class:`InlineBackend` - in this process, one chunk after another (``workers=0``; debugging, tests);
* :class:`ProcessBackend` - a pool of local spawned processes (default: one per core), each warmed
  up (numba kernels compiled / loaded from cache) once when it starts;
* :class:`DaskBackend` - a Dask distributed cluster: an existing scheduler (``address``) or a
  ``LocalCluster`` of ``n_workers`` single-threaded worker processes started for the run.

:meth:`Backend.map_unordered` keeps at most ``max_in_flight`` chunks submitted, pulling tasks
lazily from an iterator, so a large sweep is streamed and never held in memory at once.

No worker outlives its parent: each pool process asks the kernel for SIGKILL when its parent dies
(``prctl(PR_SET_PDEATHSIG)`` on Linux) and runs a watchdog thread that exits the process once its
parent process id changes (every platform, within :data:`WATCHDOG_INTERVAL_S`). Connecting to a Dask
scheduler waits at most :data:`DASK_CONNECT_TIMEOUT_S` seconds (``RBS_DASK_TIMEOUT`` overrides it).
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import math
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator
from typing import Any


class Backend(ABC):
    """A context manager that runs ``fn(task)`` for many tasks and yields results as they finish."""

    name: str = "backend"
    n_workers: int = 1

    def __enter__(self) -> "Backend":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:  # noqa: B027 - optional hook: a backend without resources needs none
        """Release workers / cluster."""

    @abstractmethod
    def submit(self, fn: Callable, task: Any) -> Any:
        """Start ``fn(task)``; returns a future."""

    @abstractmethod
    def wait_any(self, futures: set) -> tuple[set, set]:
        """(done, pending) once at least one future has finished."""

    @abstractmethod
    def result(self, future: Any) -> Any:
        """The future's value (re-raising the task's exception)."""

    @abstractmethod
    def cancel(self, futures: set) -> None:
        """Cancel unfinished futures."""

    def map_unordered(self, fn: Callable, tasks: Iterable, max_in_flight: int) -> Iterator:
        """Yield ``fn(task)`` for every task in completion order, with at most ``max_in_flight`` running."""
        it = iter(tasks)
        pending: set = set()
        try:
            for task in it:
                pending.add(self.submit(fn, task))
                if len(pending) >= max_in_flight:
                    break
            while pending:
                done, pending = self.wait_any(pending)
                for fut in done:
                    yield self.result(fut)
                    nxt = next(it, None)
                    if nxt is not None:
                        pending.add(self.submit(fn, nxt))
        finally:
            if pending:
                self.cancel(pending)


class _Done:
    """An already-finished future (for the inline backend)."""

    def __init__(self, fn, task):
        self.value, self.error = None, None
        try:
            self.value = fn(task)
        except Exception as exc:  # noqa: BLE001 - re-raised by result()
            self.error = exc


class InlineBackend(Backend):
    """Runs each chunk in the calling process."""

    name = "inline"
    n_workers = 1

    def __init__(self):
        from .worker import ensure_warm

        ensure_warm()

    def submit(self, fn, task):
        return _Done(fn, task)

    def wait_any(self, futures):
        return set(futures), set()

    def result(self, future):
        if future.error is not None:
            raise future.error
        return future.value

    def cancel(self, futures):
        pass


def _hold(seconds: float) -> None:
    """Keep a fresh worker busy briefly, so that each start-up task lands on its own process."""
    import time

    time.sleep(seconds)


WATCHDOG_INTERVAL_S = 1.0  # how often a pool worker checks that its parent is alive [s]
DASK_CONNECT_TIMEOUT_S = 10.0  # default wait for a Dask scheduler to answer [s]
DASK_TIMEOUT_ENV = "RBS_DASK_TIMEOUT"
PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def seconds_setting(value: float | None, env_var: str, default: float, flag: str) -> float:
    """A positive number of seconds: ``value`` (given as ``flag``), else ``$env_var``, else ``default``;
    anything else is a ValueError naming where it came from."""
    where = flag
    if value is None:
        raw = os.environ.get(env_var)
        if raw is None or not raw.strip():
            return default
        where = f"${env_var}"
        try:
            value = float(raw)
        except ValueError:
            raise ValueError(f"{where} = {raw!r} is not a number of seconds") from None
    if isinstance(value, bool) or not (math.isfinite(value) and value > 0):
        raise ValueError(f"{where} = {value!r} must be a positive number of seconds")
    return float(value)


def dask_timeout(timeout: float | None = None) -> float:
    """Seconds to wait for a Dask scheduler: ``timeout``, else ``$RBS_DASK_TIMEOUT``, else the default."""
    return seconds_setting(timeout, DASK_TIMEOUT_ENV, DASK_CONNECT_TIMEOUT_S, "timeout")


def die_with_parent(parent_pid: int, interval: float = WATCHDOG_INTERVAL_S) -> None:
    """Make this process end when ``parent_pid`` does: a parent-death signal (Linux) and a watchdog thread."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the watchdog remains
            pass
    if os.getppid() != parent_pid:  # the parent died before the signal was armed
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(interval)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="rbs-parent-watchdog", daemon=True).start()


def _init_process_worker(parent_pid: int | None = None) -> None:
    if parent_pid is not None:
        die_with_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    # One numba/BLAS thread per process: the pool is the parallelism.
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    from .worker import ensure_warm

    ensure_warm()


class ProcessBackend(Backend):
    """A spawn-context ``ProcessPoolExecutor`` of ``n_workers`` processes."""

    name = "processes"

    def __init__(self, n_workers: int):
        if n_workers < 1:
            raise ValueError(f"workers = {n_workers} must be >= 1 (0 runs in-process)")
        self.n_workers = n_workers
        self.pool = cf.ProcessPoolExecutor(
            max_workers=n_workers,
            mp_context=mp.get_context("spawn"),
            initializer=_init_process_worker,
            initargs=(os.getpid(),),
        )
        # Start (and warm) every worker now rather than on demand, so start-up is paid here once.
        try:
            for fut in [self.pool.submit(_hold, 0.2) for _ in range(n_workers)]:
                fut.result()  # re-raises a worker that failed to start
        except BaseException:
            # Ctrl-C or SIGTERM while the workers warm up (minutes when numba compiles the kernels): stop them
            # now; the interpreter's exit would otherwise join them only once their start-up had finished
            self.terminate_workers()
            self.pool.shutdown(wait=False, cancel_futures=True)
            raise

    def terminate_workers(self) -> None:
        """End every worker process at once (SIGTERM), whatever it is running."""
        for proc in list((getattr(self.pool, "_processes", None) or {}).values()):
            proc.terminate()

    def submit(self, fn, task):
        return self.pool.submit(fn, task)

    def wait_any(self, futures):
        done, pending = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
        return set(done), set(pending)

    def result(self, future):
        return future.result()

    def cancel(self, futures):
        for f in futures:
            f.cancel()

    def close(self):
        self.pool.shutdown(wait=True, cancel_futures=True)


class DaskBackend(Backend):
    """Dask distributed: connect to ``address`` or start a ``LocalCluster`` of ``n_workers`` processes.

    Workers of a remote cluster must have this project installed (same solver version).
    """

    name = "dask"

    def __init__(self, address: str | None = None, n_workers: int | None = None, timeout: float | None = None):
        from distributed import Client, LocalCluster

        self.cluster = None
        if address:
            wait = dask_timeout(timeout)
            try:
                self.client = Client(address, timeout=f"{wait}s")
            except (OSError, TimeoutError) as exc:
                raise ConnectionError(
                    f"Dask scheduler {address} did not answer within {wait:g} s "
                    f"(set ${DASK_TIMEOUT_ENV} or --dask-timeout to wait longer): "
                    f"{' '.join(str(exc).split())[:200] or type(exc).__name__}"
                ) from None
        else:
            n = n_workers or os.cpu_count() or 1
            self.cluster = LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR
            )
            self.client = Client(self.cluster)
        self.n_workers = max(1, sum(w["nthreads"] for w in self.client.scheduler_info()["workers"].values()))
        from .worker import ensure_warm

        self.client.run(ensure_warm)  # load the numba kernels on every worker before timing starts
        self.address = self.client.scheduler.address

    def submit(self, fn, task):
        return self.client.submit(fn, task, pure=False)

    def wait_any(self, futures):
        from distributed import wait

        res = wait(list(futures), return_when="FIRST_COMPLETED")
        return set(res.done), set(res.not_done)

    def result(self, future):
        out = future.result()
        future.release()
        return out

    def cancel(self, futures):
        self.client.cancel(list(futures))

    def close(self):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def check_backend_args(
    workers: int | None = None, scheduler: str | None = None, dask_workers: int | None = None
) -> None:
    """Raise ValueError for a contradictory or out-of-range backend choice (before any work starts)."""
    if scheduler and dask_workers:
        raise ValueError("give either a Dask scheduler address or a number of local Dask workers, not both")
    if (scheduler or dask_workers is not None) and workers is not None:
        raise ValueError(
            "workers applies to local processes; with Dask the cluster decides "
            "(use dask_workers / --dask-local N for a LocalCluster)"
        )
    if dask_workers is not None and (isinstance(dask_workers, bool) or dask_workers < 1):
        raise ValueError(f"dask workers = {dask_workers!r} must be >= 1")
    if workers is not None and (isinstance(workers, bool) or workers < 0):
        raise ValueError(f"workers = {workers!r} must be >= 0 (0 runs in-process)")


def make_backend(workers: int | None = None, scheduler: str | None = None, dask_workers: int | None = None) -> Backend:
    """Pick a backend: ``scheduler`` address -> Dask; ``dask_workers`` -> Dask LocalCluster;
    else ``workers`` local processes (None: all cores; 0: in this process)."""
    check_backend_args(workers, scheduler, dask_workers)
    if scheduler or dask_workers:
        return DaskBackend(address=scheduler, n_workers=dask_workers)
    if workers is None:
        workers = os.cpu_count() or 1
    return InlineBackend() if workers == 0 else ProcessBackend(workers)
