"""The numba decorators of the kernels.

``cache=True`` so a second process loads the compiled code from disk. The fast-math flags let
LLVM reassociate and contract floating-point expressions, but deliberately exclude ``nnan`` and
``ninf``: the integrator's divergence check relies on NaN and infinity behaving as IEEE says.
"""

from numba import njit

FASTMATH_FLAGS = {"nsz", "arcp", "contract", "afn", "reassoc"}

kernel = njit(cache=True, fastmath=FASTMATH_FLAGS, error_model="numpy")

# Functions called inside the integration loop: inlined into their caller at numba-IR level, so
# that LLVM optimises the whole right-hand side at once (numba otherwise calls them through
# function pointers). They stay callable from Python.
inline_kernel = njit(cache=True, fastmath=FASTMATH_FLAGS, error_model="numpy", inline="always")
