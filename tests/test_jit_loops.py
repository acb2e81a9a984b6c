"""The LLVM loop options of ``solver.jit``: a kernel's loop over a block's lanes is vectorised as a whole.

Without them LLVM unrolls a short lane loop completely and, numba's SLP vectoriser being off, runs it as
``BLOCK`` scalar copies (docs/solver.md, "Twelfth session")."""

import subprocess
import sys

from solver import dynamics, jit

# a block's lanes: rows of one flat workspace at constant offsets, as in the kernels; prints the (vector, scalar)
# square-root calls of the optimised IR
LANE_LOOP = r"""
import math, re
import numpy as np
from numba import njit

@njit(fastmath={"nsz", "arcp", "contract", "afn", "reassoc"}, error_model="numpy")
def lanes(wf):
    for c in range(8):
        wf[8 + c] = math.sqrt(wf[c] * wf[c] + 1.0) * wf[c]

lanes(np.ones(16))
ir = next(iter(lanes.inspect_llvm().values()))
vector = re.findall(r"call [^\n]*<\d+ x double> @llvm\.sqrt", ir)
scalar = re.findall(r"call [^<\n]*double @llvm\.sqrt", ir)
print(len(vector), len(scalar))
"""


def _sqrt_calls(prelude: str) -> tuple[int, int]:
    """(vector, scalar) square-root calls in the lane loop's optimised IR, compiled in a fresh process."""
    out = subprocess.run([sys.executable, "-c", prelude + LANE_LOOP], capture_output=True, text=True, check=True)
    vector, scalar = out.stdout.split()
    return int(vector), int(scalar)


def test_the_lane_loop_trip_count_is_the_block():
    assert jit.LANE_LOOP_TRIP_COUNT == dynamics.BLOCK
    assert f"-vectorizer-min-trip-count={dynamics.BLOCK}" in jit.LLVM_LOOP_OPTIONS


def test_a_lane_loop_is_vectorised_with_the_options_and_unrolled_scalar_without():
    """With solver.jit imported (its options set) the 8-lane loop is vector square roots only; in a process
    without them the same loop is 8 scalar ones (so the first assertion can fail)."""
    vector, scalar = _sqrt_calls("import solver.jit\n")
    assert vector >= 1 and scalar == 0
    assert _sqrt_calls("") == (0, dynamics.BLOCK)
