"""The numba decorators of the kernels, and a disk cache keyed on the solver's own sources.

``cache=True`` so a second process loads the compiled code from disk. The fast-math flags let
LLVM reassociate and contract floating-point expressions, but deliberately exclude ``nnan`` and
``ninf``: the integrator's divergence check relies on NaN and infinity behaving as IEEE says.

Why a custom cache location: numba invalidates a cached function only when the file that defines
it changes, but the kernels inline functions from other files (a friction formula in
``friction/skf.py`` is compiled into ``integrate.rk4_batch``), so an edit there left ``simulate()``
returning the old numbers. :class:`SolverCacheLocator` puts the cache of every function defined
under ``solver/`` in a directory named by :data:`SOURCE_HASH`, a SHA-256 over the path and content
of every ``solver/**/*.py`` computed at import: any edit of any solver source selects a fresh,
empty directory (older ones are removed, best effort). The locator is registered in numba's list
of cache locators when this module is imported, so it works whether or not numba was imported
(and its config read) before; functions outside ``solver/`` keep numba's own locators.

The directory also carries the jit options of the decorator (:func:`jit`): numba's cache index
does not include options such as ``parallel=``, so two kernels built by one factory that differ
only in their options would otherwise load each other's machine code.

A cache miss is compiled by a child process (:mod:`solver.cached_compile`), and the process then loads
what the child wrote: a process that compiled a kernel itself ran other machine code for its non-inlined
callees than a process that loaded it, and rounded differently.

Where: ``solver/__pycache__/numba-<hash>/<options>/<subpackage>`` in the source tree; under
``$NUMBA_CACHE_DIR/rbs-solver/`` when that is set; under the user cache directory when the tree is
not writable.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import tempfile
from pathlib import Path

import llvmlite.binding as llvm
from numba import njit, types
from numba.core import caching, cgutils, config
from numba.extending import intrinsic

from . import numba_inline
from .cached_compile import install

numba_inline.install()  # before any kernel compiles: see the module

# LLVM's loop passes, for the kernels' loops over a block's lanes (``for c in range(BLOCK)``, BLOCK = 8; measured
# 2026-12-21 on an AVX2 machine, docs/solver.md "Twelfth session"). By default LLVM unrolls such a loop
# completely when its body is small, and the loop vectoriser never sees it (numba leaves the SLP vectoriser
# off), so it runs as 8 scalar copies; and a loop of fewer than 16 iterations is vectorised only if the cost
# model finds it worth it without a remainder. With full unrolling limited to 4 iterations and loops of BLOCK
# iterations vectorised like any other, each lane loop is vectorised as a whole (every lane the same vector
# operations, so a case's numbers still do not depend on its lane): the ideal kernel 16-20 % faster, the golden
# numbers bit for bit. LLVM's command-line options are global to the process, so they are set only while a
# function defined under ``solver/`` compiles (:func:`loop_options`, around every compile of a :func:`jit`
# dispatcher) and put back to LLVM's defaults after it: other numba code, such as the benchmarks' copy of the
# old scalar kernel, compiles as it would without the solver.
LANE_LOOP_TRIP_COUNT = 8  # = solver.dynamics.BLOCK (tests/test_jit_loops.py checks)
FULL_UNROLL_MAX_COUNT = 4  # constant-trip loops unrolled completely up to this many iterations
LLVM_LOOP_OPTIONS = (
    f"-vectorizer-min-trip-count={LANE_LOOP_TRIP_COUNT}",
    f"-unroll-full-max-count={FULL_UNROLL_MAX_COUNT}",
)
# LLVM's own values (LoopVectorize's TinyTripCountVectorThreshold 16; LoopUnroll's FullUnrollMaxCount UINT_MAX)
LLVM_DEFAULT_LOOP_OPTIONS = ("-vectorizer-min-trip-count=16", f"-unroll-full-max-count={2**32 - 1}")
# How many vector iterations of a vectorised loop LLVM interleaves (runs side by side in one iteration): 0 lets
# its cost model choose (LLVM's default). A function compiled with ``jit(vector_interleave=2)`` has every
# vectorised loop interleaved twice: a lane loop of BLOCK = 8 iterations on 4-wide vectors (AVX2) then runs its
# two halves side by side instead of one after the other, which halves the time of a loop bound by the latency
# of one long chain of dependent operations (the friction laws', docs/solver.md "Fifteenth session").
DEFAULT_VECTOR_INTERLEAVE = 0
MAX_VECTOR_INTERLEAVE = 8  # more would only unroll a BLOCK-lane loop past its trip count
_loop_state = [(False, DEFAULT_VECTOR_INTERLEAVE)]  # the options set now (numba compiles one function at a time)


def _set_loop_options(on: bool, interleave: int = DEFAULT_VECTOR_INTERLEAVE) -> None:
    state = (on, interleave if on else DEFAULT_VECTOR_INTERLEAVE)
    if state != _loop_state[0]:
        for option in LLVM_LOOP_OPTIONS if on else LLVM_DEFAULT_LOOP_OPTIONS:
            llvm.set_option("", option)
        llvm.set_option("", f"-force-vector-interleave={state[1]}")
        _loop_state[0] = state


@contextlib.contextmanager
def loop_options(on: bool = True, interleave: int = DEFAULT_VECTOR_INTERLEAVE):
    """LLVM's loop options for the compiles inside: :data:`LLVM_LOOP_OPTIONS` (``on``), with vectorised loops
    interleaved ``interleave`` times (0: as LLVM's cost model chooses), or LLVM's defaults; the previous ones
    after."""
    previous = _loop_state[0]
    _set_loop_options(on, interleave)
    try:
        yield
    finally:
        _set_loop_options(*previous)


def in_solver(func) -> bool:
    """Whether ``func`` is defined under this package (its compiles take :data:`LLVM_LOOP_OPTIONS`)."""
    return (func.__module__ or "").split(".")[0] == __package__


PACKAGE_DIR = Path(__file__).resolve().parent
CACHE_PREFIX = "numba-"
OPTIONS_ATTR = "__rbs_jit_options__"


def source_hash(package_dir: Path = PACKAGE_DIR) -> str:
    """SHA-256 (hex, 16 characters) over the relative path and bytes of every ``*.py`` under
    ``package_dir``, in sorted order."""
    h = hashlib.sha256()
    for path in sorted(package_dir.rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        h.update(path.relative_to(package_dir).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]


SOURCE_HASH = source_hash()


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
        return True
    except OSError:
        return False


def _cache_root() -> Path:
    """Directory holding one ``numba-<hash>`` directory per source version."""
    if config.CACHE_DIR:
        return Path(config.CACHE_DIR) / "rbs-solver" / hashlib.sha1(str(PACKAGE_DIR).encode()).hexdigest()[:12]
    in_tree = PACKAGE_DIR / "__pycache__"
    if _writable(in_tree):
        return in_tree
    user = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return user / "rbs-solver" / hashlib.sha1(str(PACKAGE_DIR).encode()).hexdigest()[:12]


CACHE_ROOT = _cache_root()
CACHE_DIR = CACHE_ROOT / f"{CACHE_PREFIX}{SOURCE_HASH}"


def _prune_stale(root: Path = CACHE_ROOT, keep: Path = CACHE_DIR) -> None:
    """Remove the cache directories of other source versions (best effort)."""
    try:
        entries = list(root.iterdir())
    except OSError:
        return
    for entry in entries:
        if entry.is_dir() and entry.name.startswith(CACHE_PREFIX) and entry != keep:
            shutil.rmtree(entry, ignore_errors=True)


_prune_stale()


def options_tag(options: dict) -> str:
    """Short, stable name of a set of jit options (part of the cache directory)."""
    text = repr(sorted((k, sorted(v) if isinstance(v, (set, frozenset)) else v) for k, v in options.items()))
    return "opt-" + hashlib.sha256(text.encode()).hexdigest()[:12]


class SolverCacheLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
    """numba cache locator for functions defined under ``solver/``: the cache directory is named by
    the hash of every solver source (:data:`SOURCE_HASH`) and the function's jit options."""

    def __init__(self, py_func, py_file):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        tag = getattr(py_func, OPTIONS_ATTR, "opt-untagged")
        rel = _solver_subpath(py_file)
        if rel is None:  # a function outside solver/ decorated with :func:`jit`
            rel = Path("external") / self.get_suitable_cache_subpath(py_file)
        self._cache_path = str(CACHE_DIR / tag / rel)

    def get_cache_path(self):
        return self._cache_path

    @classmethod
    def from_function(cls, py_func, py_file):
        if _solver_subpath(py_file) is None and not hasattr(py_func, OPTIONS_ATTR):
            return None  # neither a solver function nor decorated by jit(): numba's own locators
        return super().from_function(py_func, py_file)


def _solver_subpath(py_file: str) -> "Path | None":
    """Directory of ``py_file`` relative to the solver package, or None when outside it."""
    try:
        return Path(py_file).resolve().parent.relative_to(PACKAGE_DIR)
    except (ValueError, OSError):
        return None


def _register_locator() -> None:
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    # drop a locator registered by an earlier import of a solver copy (tests import copies)
    impl._locator_classes[:] = [c for c in impl._locator_classes if c.__name__ != SolverCacheLocator.__name__]
    impl._locator_classes.insert(0, SolverCacheLocator)


_register_locator()

FASTMATH_FLAGS = {"nsz", "arcp", "contract", "afn", "reassoc"}
DEFAULT_OPTIONS = dict(fastmath=FASTMATH_FLAGS, error_model="numpy")


def jit(cache_tag: str = "", vector_interleave: int = DEFAULT_VECTOR_INTERLEAVE, **options):
    """``njit(cache=True, **options)`` with the cache directory keyed on ``options`` (see module doc).

    Use this, not ``numba.njit``, for every kernel under ``solver/``, including kernels built by a
    factory with varying options (``parallel=``, ``fastmath=``). ``cache_tag`` adds whatever else
    distinguishes generated kernels whose bytecode is the same (numba keys its index on bytecode).
    ``vector_interleave``: how many times LLVM interleaves the function's vectorised loops (see
    :data:`DEFAULT_VECTOR_INTERLEAVE`; 0, the cost model's choice); it applies to the function's own
    loops and those inlined into it, not to the functions it calls.
    """
    if not (type(vector_interleave) is int and 0 <= vector_interleave <= MAX_VECTOR_INTERLEAVE):
        raise ValueError(
            f"vector_interleave={vector_interleave!r}: an integer in 0 .. {MAX_VECTOR_INTERLEAVE} (0: LLVM's choice)"
        )
    opts = {**DEFAULT_OPTIONS, **options}
    tagged = {**opts, "vector_interleave": vector_interleave} if vector_interleave else opts
    tag = options_tag(tagged) + (f"-{cache_tag}" if cache_tag else "")

    def decorate(func):
        setattr(func, OPTIONS_ATTR, tag)
        dispatcher = njit(cache=True, **opts)(func)
        install(dispatcher)  # a cache miss is compiled by a child process, the code run is the cache's
        compile_ = dispatcher.compile
        on = in_solver(func)

        def compile(sig):
            with loop_options(on, vector_interleave):
                return compile_(sig)

        dispatcher.compile = compile
        return dispatcher

    return decorate


kernel = jit()

# Functions called inside the integration loop: inlined into their caller at numba-IR level, so
# that LLVM optimises the whole right-hand side at once (numba otherwise calls them through
# function pointers). They stay callable from Python.
inline_kernel = jit(inline="always")


@intrinsic
def borrowed(typingctx, array):
    """The same array (data, shape, strides) without its owner: a view whose reference count numba does not keep.

    numba increfs and decrefs an array's owner (an atomic operation) wherever IR-level inlining hands it to a
    helper's parameter, which its reference-count pruning does not remove inside the integration loop: with
    the workspace and the parameter arrays, ~10 atomic pairs per RK stage and block, 6-8 % of a friction-free
    kernel's time (measured with perf, SOLVER_VERSION 1.7.1). On a borrowed view they are calls that return at
    once. The caller must keep the owner alive, with a use after the last use of the view."""
    if not isinstance(array, types.Array):
        return None

    def codegen(context, builder, signature, args):
        view = cgutils.create_struct_proxy(signature.return_type)(context, builder, value=args[0])
        view.meminfo = cgutils.get_null_value(view.meminfo.type)
        view.parent = cgutils.get_null_value(view.parent.type)
        return view._getvalue()

    return array(array), codegen
