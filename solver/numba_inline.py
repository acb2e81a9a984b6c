"""numba's IR-level inlining (``inline="always"``) without its defensive deep copies: compile time only.

Why: ``InlineWorker.inline_ir`` deep-copies the callee's IR twice at every call site, block by block, each
block with a memo of its own, so the callee's whole scope (every variable of the function) is copied once per
block: quadratic in the callee's size. The integrator's right-hand side is a tree of inlined helpers, and in a
cProfile of its cold compile (SOLVER_VERSION 1.7.5, numba 0.68.1) 700 of 895 s were ``copy.deepcopy`` under
``copy_ir`` (numba issue #8989, open; numba-cuda pull request #689 drops the same copies).

What: :meth:`InlineWorker.inline_function`, the path of ``InlineInlinables`` (the untyped pass that inlines
``inline="always"`` dispatchers), builds a fresh IR of the callee (``run_untyped_passes``) for each call site
and drops the unmutated copy that ``inline_ir`` returns. Nothing else holds that IR, so the copies protect
nothing there. :func:`install` makes ``inline_ir`` skip them on that path only, by a thread-local switch that
numba's module-level ``copy.deepcopy`` is routed through; every other caller of ``inline_ir`` (the typed
``InlineOverloads`` pass, which inlines a cached IR) copies as before. The IR handed on is the same, statement
for statement, so the machine code is too (the golden cases pin it). The patch is process-wide: any other
``inline="always"`` function compiled in a process that imported ``solver`` takes the same path.

Only for numba versions whose ``inline_function`` and ``inline_ir`` are the ones this was written against
(their source is compared); with any other, :data:`ACTIVE` stays False and numba is left as it is. Set
``RBS_NUMBA_INLINE_COPIES=1`` to leave numba as it is anyway.
"""

from __future__ import annotations

import copy
import hashlib
import inspect
import os
import threading

from numba.core import inline_closurecall

# sha256 of inspect.getsource of numba 0.68.1's InlineWorker.inline_function and inline_ir
KNOWN_SOURCES = {
    "inline_function": "1b53f183258e659da3c7dd47a5cd6dfb342016a03e20a079fb24f469d7c6d1e1",
    "inline_ir": "26fd2b7600c9d9295c925c2dd4d498929ef6ae43c09bf285298255527da5362b",
}
OPT_OUT_ENV = "RBS_NUMBA_INLINE_COPIES"
ACTIVE = False  # True once install() has patched numba
ORIGINAL_INLINE_FUNCTION = inline_closurecall.InlineWorker.inline_function  # numba's own (for the tests)
_fresh = threading.local()  # .on: inside inline_ir called from inline_function


class _CopyModule:
    """Stands for the ``copy`` module inside ``numba.core.inline_closurecall``: ``deepcopy`` returns its
    argument itself while :data:`_fresh` is on, else it is ``copy.deepcopy``."""

    def __getattr__(self, name):
        return getattr(copy, name)

    @staticmethod
    def deepcopy(x, memo=None):
        if getattr(_fresh, "on", False):
            return x
        return copy.deepcopy(x, memo)


def source_digest(func) -> str:
    return hashlib.sha256(inspect.getsource(func).encode()).hexdigest()


def is_known() -> bool:
    """Whether this numba's ``inline_function`` and ``inline_ir`` are the ones of :data:`KNOWN_SOURCES` (False for a
    numba installed without its sources: nothing to compare)."""
    worker = inline_closurecall.InlineWorker
    try:
        return all(source_digest(getattr(worker, name)) == digest for name, digest in KNOWN_SOURCES.items())
    except (OSError, TypeError):
        return False


def _inline_function(self, caller_ir, block, i, function, arg_typs=None):
    """numba's ``InlineWorker.inline_function``, with ``inline_ir``'s copies of the fresh callee IR skipped."""
    callee_ir = self.run_untyped_passes(function)
    freevars = function.__code__.co_freevars
    _fresh.on = True
    try:
        return self.inline_ir(caller_ir, block, i, callee_ir, freevars, arg_typs=arg_typs)
    finally:
        _fresh.on = False


def install() -> bool:
    """Patch numba (once per process) if its inliner is the known one; return :data:`ACTIVE`."""
    global ACTIVE
    if ACTIVE or os.environ.get(OPT_OUT_ENV) == "1":
        return ACTIVE
    if not is_known():
        return False
    inline_closurecall.copy = _CopyModule()
    inline_closurecall.InlineWorker.inline_function = _inline_function
    ACTIVE = True
    return True
