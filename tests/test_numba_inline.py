"""solver.numba_inline: numba's ``inline="always"`` path without its deep copies of the callee IR."""

import copy

import numpy as np
import pytest
from numba import njit
from numba.core import inline_closurecall

from solver import numba_inline


def test_active_exactly_when_numba_is_the_known_one():
    worker = inline_closurecall.InlineWorker
    known = numba_inline.is_known()
    if numba_inline.ACTIVE:
        assert worker.inline_function is numba_inline._inline_function
        assert isinstance(inline_closurecall.copy, numba_inline._CopyModule)
    else:
        assert not known or numba_inline.os.environ.get(numba_inline.OPT_OUT_ENV) == "1"


def test_numba_without_its_sources_is_left_alone(monkeypatch):
    def no_source(func):
        raise OSError("could not get source code")

    monkeypatch.setattr(numba_inline, "ACTIVE", False)
    monkeypatch.setattr(numba_inline, "source_digest", no_source)
    assert numba_inline.install() is False


def test_copy_module_copies_outside_the_inline_function_path():
    x = {"a": [1, 2]}
    shim = numba_inline._CopyModule()
    y = shim.deepcopy(x)
    assert y == x and y is not x and y["a"] is not x["a"]
    assert shim.copy is copy.copy
    numba_inline._fresh.on = True
    try:
        assert shim.deepcopy(x) is x
    finally:
        numba_inline._fresh.on = False


def _leaf(a, i, s):
    a[i] += s * i
    return a[i] * 0.5


_leaf_j = njit(inline="always")(_leaf)


def _middle(a, s):
    t = 0.0
    for i in range(a.shape[0]):
        t += _leaf_j(a, i, s)
    return t + _leaf_j(a, 0, -s)


_middle_j = njit(inline="always")(_middle)


def _top(a):
    return _middle_j(a, 2.0) - _middle_j(a, 3.0) + _leaf_j(a, 1, 1.0)


def _compiled_copies(monkeypatch):
    """Compile a fresh dispatcher of _top; its result on arange(5) and the type names that were deep-copied."""
    calls = []
    real = copy.deepcopy

    def counting(x, memo=None):
        calls.append(type(x).__name__)
        return real(x, memo)

    with monkeypatch.context() as m:
        m.setattr(copy, "deepcopy", counting)
        a = np.arange(5.0)
        out = njit(_top)(a)
    return out, a, calls


@pytest.mark.skipif(not numba_inline.ACTIVE, reason="numba is not the version the patch was written for")
def test_nested_inlined_helpers_compile_to_the_same_results(monkeypatch):
    """Three levels of inline="always" helpers, one called at several sites, in a loop, on an array it mutates
    (statements that inline_ir rewrites in place): the patched inliner deep-copies no block of a callee's IR,
    numba's own copies them, and both compiled functions give the numbers of plain Python."""

    def middle(a, s):  # _middle in plain Python
        return sum(_leaf(a, i, s) for i in range(a.shape[0])) + _leaf(a, 0, -s)

    a_py = np.arange(5.0)
    expected = middle(a_py, 2.0) - middle(a_py, 3.0) + _leaf(a_py, 1, 1.0)  # _top in plain Python

    out, a, calls = _compiled_copies(monkeypatch)
    assert out == expected
    np.testing.assert_array_equal(a, a_py)
    assert "Block" not in calls

    worker = inline_closurecall.InlineWorker
    monkeypatch.setattr(worker, "inline_function", numba_inline.ORIGINAL_INLINE_FUNCTION)
    out, a, calls = _compiled_copies(monkeypatch)
    assert out == expected
    np.testing.assert_array_equal(a, a_py)
    assert "Block" in calls  # the counting sees numba's own copies
