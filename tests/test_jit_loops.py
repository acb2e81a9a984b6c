"""The LLVM loop options of ``solver.jit``: a kernel's loop over a block's lanes is vectorised as a whole, and
only the solver's own compiles take them.

Without them LLVM unrolls a short lane loop completely and, numba's SLP vectoriser being off, runs it as
``BLOCK`` scalar copies (docs/solver.md, "Twelfth session")."""

import math
import re

import numpy as np
from numba import njit

from solver import dynamics, jit
from solver.jit import DEFAULT_OPTIONS


def _lane_loop():
    """A fresh dispatcher of an 8-lane loop over rows of one flat workspace at constant offsets, as in the
    kernels."""

    @njit(**DEFAULT_OPTIONS)
    def lanes(wf):
        for c in range(8):
            wf[8 + c] = math.sqrt(wf[c] * wf[c] + 1.0) * wf[c]

    return lanes


def _sqrt_calls(dispatcher) -> tuple[int, int]:
    """(vector, scalar) square-root calls in the optimised IR of ``dispatcher``, compiled now."""
    dispatcher(np.ones(16))
    ir = next(iter(dispatcher.inspect_llvm().values()))
    vector = re.findall(r"call [^\n]*<\d+ x double> @llvm\.sqrt", ir)
    scalar = re.findall(r"call [^<\n]*double @llvm\.sqrt", ir)
    return len(vector), len(scalar)


def test_the_lane_loop_trip_count_is_the_block():
    assert jit.LANE_LOOP_TRIP_COUNT == dynamics.BLOCK
    assert f"-vectorizer-min-trip-count={dynamics.BLOCK}" in jit.LLVM_LOOP_OPTIONS


def test_a_lane_loop_is_vectorised_under_the_options_and_unrolled_scalar_outside():
    """Under :func:`solver.jit.loop_options` the 8-lane loop is vector square roots only; compiled outside
    it, in the same process (solver.jit imported), the same loop is 8 scalar ones: LLVM's defaults, which
    the options do not leak into."""
    assert _sqrt_calls(_lane_loop()) == (0, dynamics.BLOCK)
    with jit.loop_options(True):
        vector, scalar = _sqrt_calls(_lane_loop())
        with jit.loop_options(False):  # nested: defaults inside, the options again after
            assert _sqrt_calls(_lane_loop()) == (0, dynamics.BLOCK)
        assert _sqrt_calls(_lane_loop())[1] == 0
    assert vector >= 1 and scalar == 0
    assert _sqrt_calls(_lane_loop()) == (0, dynamics.BLOCK)


def test_only_the_solvers_functions_compile_under_the_options():
    assert jit.in_solver(dynamics.friction_block.py_func) and jit.in_solver(dynamics.load_waviness.py_func)
    assert not jit.in_solver(_lane_loop().py_func)
