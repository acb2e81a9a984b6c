"""solver.jit.borrowed: a view of an array without its owner, for the integration loop (no atomic refcounts)."""

import numpy as np
import pytest
from numba import njit
from numba.core.errors import TypingError

from solver.jit import borrowed


@njit
def _scale_through_view(a, factor):
    view = borrowed(a)
    for i in range(view.shape[0]):
        for j in range(view.shape[1]):
            view[i, j] *= factor
    return view.sum(), view.strides[0], view.shape[1]


@njit
def _first_of_view(x):
    return borrowed(x)[0]


def test_a_borrowed_view_is_the_same_memory_with_the_same_layout():
    a = np.arange(12.0).reshape(3, 4)
    total, row_stride, n_cols = _scale_through_view(a, 2.0)
    assert np.array_equal(a, 2.0 * np.arange(12.0).reshape(3, 4))  # written through the view
    assert total == 2.0 * 66.0 and row_stride == 32 and n_cols == 4


def test_borrowed_refuses_what_is_not_an_array():
    with pytest.raises(TypingError):
        _first_of_view(1.0)
