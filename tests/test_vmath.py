"""The arithmetic elementary functions of the batched friction laws against numpy's (libm) ones, to
the accuracy stated in solver/vmath.py."""

import numpy as np
import pytest
from numba import njit

from solver.ehl import ROLLING_EXCESS, ROLLING_LOAD_EXPONENT
from solver.jit import DEFAULT_OPTIONS
from solver.vmath import lane_view, vexp, vlog, vpow, vpow_third, vsin

ULP = 2.0**-52


@pytest.fixture(scope="module")
def rng():
    return np.random.default_rng(11)


def test_log_and_exp(rng):
    x = np.concatenate([10.0 ** rng.uniform(-300, 300, 2000), rng.uniform(0.5, 2.0, 2000), [1.0, 2.0, 0.5]])
    err = np.abs(np.array([vlog(v) for v in x]) - np.log(x))
    assert np.all(err <= (np.abs(np.log2(x)) + 4.0) * ULP)
    assert vlog(1.0) == 0.0
    t = np.concatenate([rng.uniform(-700, 700, 2000), rng.uniform(-1, 1, 2000), [0.0]])
    rel = np.abs(np.array([vexp(v) for v in t]) / np.exp(t) - 1.0)
    assert np.all(rel <= (np.abs(t) / np.log(2.0) + 4.0) * ULP)
    assert vexp(0.0) == 1.0


def test_pow_over_the_friction_laws_arguments(rng):
    """x^y for loads of 1e-8 .. 1e7 N and load ratios, the exponents of Palmgren and SKF."""
    x = 10.0 ** rng.uniform(-8, 7, 4000)
    for y in (0.55, 0.24, 0.54, 1.0 / 3.0, 1.96, 2.5):
        rel = np.abs(np.array([vpow(v, y) for v in x]) / x**y - 1.0)
        assert np.all(rel <= (2.0 * np.abs(y * np.log(x)) + 8.0) * ULP), y
    assert vpow(0.0, 0.55) == 0.0 and vpow(-1.0, 0.5) == 0.0 and vpow(1e-310, 0.5) == 0.0 and vpow(1.0, 0.7) == 1.0


def test_pow_near_a_third_from_the_cube_root(rng):
    """x^(1/3 + d) from x^(1/3): the EHL rolling force's Q^e_R (d = e_R - 1/3 = 0.0084) over loads of 1e-8 ..
    1e7 N to a few ulp of numpy's power (its documented bound: the cube root's error, |t| 2^-52, |ln x| 1.9e-17 for
    1/3 as a double, |d| 1.1e-14 for the log series), and other exponents over every binade; 0 at and below the
    smallest normal number, as vpow."""
    assert ROLLING_EXCESS == ROLLING_LOAD_EXPONENT - 1.0 / 3.0 and 0.008 < ROLLING_EXCESS < 0.009
    x = 10.0 ** rng.uniform(-8, 7, 4000)
    rel = np.abs(np.array([vpow_third(v, np.cbrt(v), ROLLING_EXCESS) for v in x]) / x**ROLLING_LOAD_EXPONENT - 1.0)
    assert np.all(rel <= 10.0 * ULP), rel.max()
    for d, top in ((ROLLING_EXCESS, 307), (-0.2, 307), (0.5, 307), (1.0, 230)):  # x^(4/3) normal: 1e-230 .. 1e230
        x = 10.0 ** rng.uniform(-top, top, 4000)
        t = np.abs(d * np.log(x))
        bound = (4.0 + 2.0 * t) * ULP + np.abs(np.log(x)) * 1.9e-17 + abs(d) * 1.1e-14
        rel = np.abs(np.array([vpow_third(v, np.cbrt(v), d) for v in x]) / x ** (1.0 / 3.0 + d) - 1.0)
        assert np.all(rel <= bound), (d, rel.max())
    assert vpow_third(0.0, 0.0, ROLLING_EXCESS) == 0.0 and vpow_third(1e-310, 1e-103, ROLLING_EXCESS) == 0.0
    assert vpow_third(1.0, 1.0, ROLLING_EXCESS) == 1.0 and vpow_third(8.0, 2.0, 0.0) == 2.0


def test_sin_on_its_range(rng):
    x = np.concatenate([rng.uniform(-np.pi / 2, np.pi / 2, 4000), [0.0, 1e-300, np.pi / 2]])
    np.testing.assert_allclose([vsin(v) for v in x], np.sin(x), rtol=4 * ULP, atol=1e-300)


@njit(**DEFAULT_OPTIONS)
def _elementwise(x, y, x13, out):
    """vlog, vexp, vpow and vpow_third over arrays (``x13`` the cube roots of ``x``): a loop LLVM vectorises (the
    kernels' form, 4 or 8 lanes a vector)."""
    for i in range(x.shape[0]):
        out[0, i] = vlog(x[i])
        out[1, i] = vexp(y[i])
        out[2, i] = vpow(x[i], 0.54)
        out[3, i] = vpow_third(x[i], x13[i], ROLLING_EXCESS)


def test_the_vector_form_keeps_the_accuracy(rng):
    """The vectorised loop (exponents read from and written to mantissa bits, no integer conversion) to the
    accuracy of the scalar calls above, over every binade of the kernels' range and e^t's full range."""
    x = np.concatenate([10.0 ** rng.uniform(-307, 307, 4000), [2.2250738585072014e-308, 1.0, 2.0, 0.5]])
    t = np.concatenate([rng.uniform(-708, 708, x.size - 4), [0.0, -708.0, 708.0, 1.0]])
    out = np.empty((4, x.size))
    _elementwise(x, t, np.cbrt(x), out)
    assert np.all(np.abs(out[0] - np.log(x)) <= (np.abs(np.log2(x)) + 4.0) * ULP)
    assert np.all(np.abs(out[1] / np.exp(t) - 1.0) <= (np.abs(t) / np.log(2.0) + 4.0) * ULP)
    assert np.all(np.abs(out[2] / x**0.54 - 1.0) <= (2.0 * np.abs(0.54 * np.log(x)) + 8.0) * ULP)
    bound = (
        (4.0 + 2.0 * np.abs(ROLLING_EXCESS * np.log(x))) * ULP + np.abs(np.log(x)) * 1.9e-17 + ROLLING_EXCESS * 1.1e-14
    )
    assert np.all(np.abs(out[3] / x**ROLLING_LOAD_EXPONENT - 1.0) <= bound)


@njit(**DEFAULT_OPTIONS)
def _read_view(a, start, step, n):
    v = lane_view(a, start, step, n)
    out = np.empty(v.shape[0])
    for i in range(v.shape[0]):
        out[i] = v[i]
    return out


def test_lane_view_reads_every_step_th_element():
    a = np.arange(64.0)
    np.testing.assert_array_equal(_read_view(a, 3, 8, 5), a[3::8][:5])
    np.testing.assert_array_equal(_read_view(a, 0, 1, 4), a[:4])
