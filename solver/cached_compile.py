"""Compile a kernel in a child process, so that every process runs the machine code of numba's disk cache.

Why: a process that compiles a kernel which calls other, non-inlined kernels (``run_blocks`` calls
``friction_block``, ``centrifugal_contacts``, ...) runs the callees as they were compiled on their own, while
a process that loads the same kernel from the cache runs the copies that were linked, and optimised once
more, into the caller's library. The two are different machine code and round differently: with the ball
centrifugal force, 1x line amplitudes differed by up to 1.8e-8 and phases by 7.2e-8 (relative), deterministic
per mode (measured at SOLVER_VERSION 1.7.1 and 1.7.2, docs/solver.md). So a worker that had to compile gave
other bits than a rerun that loaded.

How: :func:`install` replaces a dispatcher's ``compile``. On a cache miss it compiles the same signature in a
child process (:func:`_run`), which writes the cache, and then loads from the cache like
any other process. Concurrent processes missing the same kernel wait on a lock file next to the cache
index, so one child compiles and the others load. It falls back to compiling in this process (the old
behaviour) when the function cannot be imported by its module and name, when the cache is disabled or not
writable, when the child fails (its error then shows in this process's own compile), and inside the child
(``RBS_COMPILE_HERE=1``, which a user may also set).
"""

from __future__ import annotations

import contextlib
import importlib
import os
import pickle
import subprocess
import sys
import threading
from pathlib import Path

HERE_ENV = "RBS_COMPILE_HERE"  # "1": compile in this process (set in the child)
NOTICE = (
    "rbs: compiling the solver's numba kernels (once per solver version and machine; the integrator takes "
    "about 2 minutes on one core; later runs load them from the cache) ..."
)
_noticed = False  # the notice is shown once per process
_local = threading.local()  # depth of compiles running in this thread (callees compile here, inside them)


def install(dispatcher) -> None:
    """Route ``dispatcher``'s compiles through :func:`compile_cached` (functions that a child cannot import back by
    module and qualified name, such as closures and generated sources, then compile in the process as before)."""
    original = dispatcher.compile

    def compile(sig):
        return compile_cached(dispatcher, original, sig)

    dispatcher.compile = compile


@contextlib.contextmanager
def _here():
    _local.depth = getattr(_local, "depth", 0) + 1
    try:
        yield
    finally:
        _local.depth -= 1


def _importable(dispatcher) -> bool:
    """Whether a child process can find ``dispatcher`` by its module and qualified name (not for ``__main__``:
    the child's main module is another script)."""
    func = dispatcher.py_func
    if func.__module__ in (None, "__main__", "__mp_main__"):
        return False
    try:
        obj = importlib.import_module(func.__module__)
        for part in func.__qualname__.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError):
        return False
    return obj is dispatcher


def in_cache(dispatcher, sig) -> bool:
    """Whether numba's cache index of ``dispatcher`` holds an entry for ``sig`` (without loading it)."""
    cache = dispatcher._cache
    if not getattr(cache, "_enabled", False):
        return False
    dispatcher.targetctx.refresh()
    key = cache._index_key(sig, dispatcher.targetctx.codegen())
    return cache._cache_file._load_index().get(key) is not None


def _cache_writable(dispatcher) -> bool:
    cache = dispatcher._cache
    if not getattr(cache, "_enabled", False):
        return False
    try:
        cache._impl.locator.ensure_cache_path()
    except OSError:
        return False
    return True


def compile_cached(dispatcher, original, sig):
    """``original(sig)`` (numba's compile, which loads from the cache when it can) after making sure the cache
    holds ``sig``: compiled by a child process when it does not."""
    if getattr(_local, "depth", 0) or os.environ.get(HERE_ENV) == "1":
        with _here():
            return original(sig)
    args = _normalized(sig)
    if dispatcher.overloads.get(args) is None and _importable(dispatcher) and _cache_writable(dispatcher):
        with _lock(dispatcher):
            if not in_cache(dispatcher, sig):
                _compile_in_child(dispatcher, sig)
    with _here():
        return original(sig)


def _normalized(sig) -> tuple:
    from numba.core import sigutils

    args, _ = sigutils.normalize_signature(sig)
    return tuple(args)


@contextlib.contextmanager
def _lock(dispatcher):
    """An exclusive lock on a file next to the cache index (none where ``fcntl`` is missing)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    path = Path(dispatcher._cache._cache_path) / f".{dispatcher.py_func.__qualname__}.compile-lock"
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _compile_in_child(dispatcher, sig) -> bool:
    """Compile ``dispatcher`` for ``sig`` in a child process; True when it exited cleanly."""
    func = dispatcher.py_func
    # the parent's import path, so that the child finds the same solver (a copy, a source tree); the job
    # itself is unpickled only after that path is set
    try:
        job = pickle.dumps((func.__module__, func.__qualname__, sig, os.getpid()))
    except (pickle.PicklingError, TypeError, AttributeError):  # a signature with unpicklable types
        return False
    payload = pickle.dumps((list(sys.path), job))
    env = {**os.environ, HERE_ENV: "1"}
    _notice()
    try:
        done = subprocess.run(
            [sys.executable, "-c", _CHILD],
            input=payload,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            env=env,
            check=False,
        )
    except (OSError, ValueError):  # no interpreter to start (an embedded Python)
        return False
    if done.returncode == 0:
        sys.stderr.write(done.stderr.decode(errors="replace"))  # the compile's warnings, as if compiled here
        return True
    return False  # the compile here that follows shows the error, if it was one


def _notice() -> None:
    """One line on stderr before the first compile of this process, when stderr is a terminal (a person waits
    minutes otherwise without a word; logs, pipes and the tests' captures stay as they are)."""
    global _noticed
    if _noticed:
        return
    _noticed = True
    try:
        if sys.stderr is not None and sys.stderr.isatty():
            print(NOTICE, file=sys.stderr, flush=True)
    except (AttributeError, ValueError, OSError):  # a closed or replaced stderr
        pass


def _die_with_parent(parent: int) -> None:
    """Ask Linux to kill this process when its parent dies; exit if that has already happened."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            import signal

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):  # pragma: no cover
            pass
    if os.getppid() != parent:
        raise SystemExit(3)


_CHILD = (
    "import pickle, sys; path, job = pickle.loads(sys.stdin.buffer.read()); sys.path[:] = path; "
    "import solver.cached_compile as c; c._run(job)"
)


def _run(job: bytes) -> None:
    """The child's work: compile the function named in ``job`` (which writes numba's cache)."""
    module, qualname, sig, parent = pickle.loads(job)
    _die_with_parent(parent)
    obj = importlib.import_module(module)
    for part in qualname.split("."):
        obj = getattr(obj, part)
    obj.compile(sig)
