"""The one numba decorator of the kernels.

``cache=True`` so a second process loads the compiled code from disk. The fast-math flags let
LLVM reassociate and contract floating-point expressions, but deliberately exclude ``nnan`` and
``ninf``: the integrator's divergence check relies on NaN and infinity behaving as IEEE says.
"""

from numba import njit

FASTMATH_FLAGS = {"nsz", "arcp", "contract", "afn", "reassoc"}

kernel = njit(cache=True, fastmath=FASTMATH_FLAGS, error_model="numpy")
