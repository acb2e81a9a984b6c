"""The LLVM loop options of ``solver.jit``: a kernel's loop over a block's lanes is vectorised as a whole, and
only the solver's own compiles take them.

Without them LLVM unrolls a short lane loop completely and, numba's SLP vectoriser being off, runs it as
``BLOCK`` scalar copies (docs/solver.md, "Twelfth session")."""

import math
import re

import numpy as np
import pytest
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


def _long_lane_loop(n_ops: int = 40):
    """A fresh dispatcher of an 8-lane loop whose body is one chain of ``n_ops`` square roots and divisions: too
    long for LLVM to unroll its two 4-lane vector iterations (AVX2) after vectorising it."""
    body = "\n".join(f"        x = math.sqrt(x * x + {i + 1}.0) / (x + 1.0)" for i in range(n_ops))
    namespace = {"math": math}
    exec(f"def lanes(wf):\n    for c in range(8):\n        x = wf[c]\n{body}\n        wf[8 + c] = x\n", namespace)
    return njit(**DEFAULT_OPTIONS)(namespace["lanes"])


def _lanes_in_the_body(dispatcher, n_ops: int) -> int:
    """How many lanes' square roots the optimised loop body of :func:`_long_lane_loop` holds (the vector widths of
    its square-root calls summed, over the ``n_ops`` of one lane's chain)."""
    ir = next(iter(dispatcher.inspect_llvm().values()))
    assert not re.findall(r"call [^<\n]*double @llvm\.sqrt", ir)  # no scalar square root
    return sum(int(w) for w in re.findall(r"call [^\n]*<(\d+) x double> @llvm\.sqrt", ir)) // n_ops


def test_interleave_two_puts_both_halves_of_a_long_lane_loop_in_one_iteration():
    """With ``interleave=2`` the loop body holds twice the lanes' chains it holds with LLVM's choice (0), up to all 8:
    on 4-wide vectors (AVX2) both halves of the block, run side by side instead of one after the other (on 8-wide
    vectors the body holds all 8 either way). The numbers are the same, and the option does not outlive its
    compile."""
    n_ops = 40
    x = np.linspace(0.1, 3.0, 16)
    a, b = x.copy(), x.copy()
    with jit.loop_options(True):
        default = _long_lane_loop(n_ops)
        default(a)
    with jit.loop_options(True, interleave=2):
        interleaved = _long_lane_loop(n_ops)
        interleaved(b)
    assert jit._loop_state[0] == (False, jit.DEFAULT_VECTOR_INTERLEAVE)
    lanes_default = _lanes_in_the_body(default, n_ops)  # the vector width: 4 on AVX2
    assert lanes_default >= 2
    assert _lanes_in_the_body(interleaved, n_ops) == min(2 * lanes_default, dynamics.BLOCK)
    assert np.array_equal(a, b)


def test_the_interleave_is_part_of_the_cache_key():
    """Two kernels differing only in ``vector_interleave`` must not load each other's machine code."""

    def f(x):
        return x

    def g(x):
        return x

    a, b = jit.jit()(f), jit.jit(vector_interleave=2)(g)
    assert getattr(a.py_func, jit.OPTIONS_ATTR) != getattr(b.py_func, jit.OPTIONS_ATTR)
    assert dynamics.FRICTION_VECTOR_INTERLEAVE == 2


@pytest.mark.parametrize("bad", [-1, 9, 2.0, "2", True])
def test_an_invalid_interleave_names_the_value_and_the_range(bad):
    with pytest.raises(ValueError, match=r"vector_interleave=.*an integer in 0 \.\. 8"):
        jit.jit(vector_interleave=bad)
