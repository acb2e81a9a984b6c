"""Elementary functions in plain arithmetic, so that a loop over cases calling them vectorises.

This numba build has no vector maths library: ``x ** y``, ``math.sin`` and ``np.cbrt`` inside a loop
are scalar library calls, which stop LLVM from vectorising the loop (and cost 15-25 ns each). The
friction laws of Palmgren and SKF need them once per bearing and RHS evaluation, so in the batched
kernel they cost more than the whole contact computation. The versions here use only multiply, add,
divide, compare/select and ``floor`` (an LLVM intrinsic with a vector form), no branches, and no
conversion between float64 and int64 (AVX2 has no vector form of it: LLVM scalarises it, or prices
the loop as not worth vectorising; integers are read from and written to a float's mantissa bits):

* :func:`vlog` ln x for normal x > 0: exponent and mantissa from the bits (an LLVM bitcast, which
  vectorises), mantissa in [sqrt(1/2), sqrt(2)), ln m = 2 atanh((m - 1)/(m + 1)) by its odd series
  to u^19 (truncation < 2.4e-17 relative);
* :func:`vexp` e^t: t = k ln 2 + r with |r| <= ln 2 / 2 (ln 2 in two parts, Cody–Waite), Taylor series
  of e^r to r^13 (truncation < 4.3e-18), times 2^k built from its exponent bits;
* :func:`vpow` x^y = e^(y ln x) for normal x > 0, 0 below (the friction laws' convention at zero load);
* :func:`vpow_third` x^(1/3 + d) = x^(1/3) e^(d ln x) from a known x^(1/3), for exponents near 1/3
  (the EHL rolling force's Q^0.3417): a shorter log series (to u^15) and one exponent factor suffice
  because ln x enters multiplied by the small d;
* :func:`vsin` sin x for |x| <= pi/2 by its Taylor series to x^21 (truncation < 1.2e-18 there).

Every polynomial is evaluated as a tree (Estrin) rather than a Horner chain: the friction laws call these once
per bearing on the 8 lanes of a block, a short loop whose time is the latency of its longest chain of dependent
multiply-adds, not their count (the Horner chains were 44 % of the SKF case, docs/solver.md "Fifteenth
session").

Accuracy: the kernels are compiled with fast-math reassociation, which may merge the two parts of
ln 2 (Cody–Waite), so e^t carries up to about (|t| / ln 2 + 4) ulp and ln x an absolute error of
(|log2 x| + 4) ulp; x^y has the relative error of e^(y ln x) in double precision, about
|y ln x| * 2^-52 (below 1e-14 for the friction laws' arguments) against libm's pow. Checked against
numpy in tests/test_vmath.py.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from .jit import inline_kernel

LN2_HI = 6.93147180369123816490e-01  # ln 2, upper bits (exact product with small integers; fdlibm)
LN2_LO = 1.90821492927058770002e-10  # ln 2 - LN2_HI (fdlibm)
INV_LN2 = 1.44269504088896338700e00  # 1 / ln 2
SQRT2 = 1.4142135623730951
EXP_MAX = 708.0  # e^t overflows beyond ~709.78; clamped here (result inf-free)
MANT_BITS = 52  # IEEE 754 binary64: mantissa bits
EXP_MASK = 0x7FF  # exponent field
EXP_BIAS = 1023
MANT_MASK = (1 << 52) - 1
ONE_BITS = 1023 << 52  # the bits of 1.0
TINY = 2.2250738585072014e-308  # smallest normal float64
TWO52 = float(2**MANT_BITS)
TWO52_BITS = (EXP_BIAS + MANT_BITS) << MANT_BITS  # the bits of 2^52
ROUND_MAGIC = 1.5 * TWO52  # an integer-valued float k + it holds k in its low mantissa bits
ROUND_MAGIC_BITS = TWO52_BITS | (1 << (MANT_BITS - 1))  # the bits of ROUND_MAGIC


@intrinsic
def _as_int(typingctx, x):
    """The bits of a float64 as an int64 (an LLVM bitcast, vectorisable)."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@intrinsic
def _as_float(typingctx, i):
    """The float64 with the bits of an int64 (an LLVM bitcast, vectorisable)."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


def _array(context, builder, typ, value):
    """The array structure of ``value`` (numba type ``typ``) in the code being generated."""
    from numba.np.arrayobj import make_array

    return make_array(typ)(context, builder, value)


def _view(context, builder, typ, data, n, step):
    """A 1-D float64 array of type ``typ`` over ``n`` elements from the pointer ``data``, every ``step`` elements,
    without a reference count (meminfo null): the code of :func:`flat_view` and :func:`lane_view`."""
    from numba.np.arrayobj import make_array, populate_array

    dst = make_array(typ)(context, builder)
    itemsize = context.get_constant(types.intp, 8)
    populate_array(
        dst,
        data=data,
        shape=cgutils.pack_array(builder, [n]),
        strides=cgutils.pack_array(builder, [builder.mul(step, itemsize)]),
        itemsize=itemsize,
        meminfo=None,
    )
    return dst._getvalue()


@intrinsic
def flat_view(typingctx, a):
    """A 1-D view of every element of the C-contiguous 2-D float64 array ``a`` (row r, column c at
    ``r * a.shape[1] + c``), without a reference of its own (the caller keeps ``a`` alive): numba's
    ``reshape`` calls a library helper and counts references, ~70 ns per call in the kernel's loop."""
    if not (isinstance(a, types.Array) and a.ndim == 2 and a.layout == "C" and a.dtype == types.float64):
        return None
    out = types.Array(types.float64, 1, "C")

    def codegen(context, builder, signature, args):
        src = _array(context, builder, signature.args[0], args[0])
        rows, cols = cgutils.unpack_tuple(builder, src.shape, 2)
        return _view(context, builder, out, src.data, builder.mul(rows, cols), context.get_constant(types.intp, 1))

    return out(a), codegen


@intrinsic
def lane_view(typingctx, a, start, step, n):
    """A 1-D view of ``n`` elements of the C-contiguous 1-D float64 array ``a``, from index ``start`` every
    ``step`` elements (``a[start + i * step]`` as ``view[i]``), without a reference of its own (the caller keeps
    ``a`` alive). With constant ``step`` and ``start`` = row offset + lane, consecutive lanes' views read
    consecutive addresses: a loop over the lanes loads each constant as one vector."""
    if not (isinstance(a, types.Array) and a.ndim == 1 and a.layout == "C" and a.dtype == types.float64):
        return None
    out = types.Array(types.float64, 1, "A")

    def codegen(context, builder, signature, args):
        src = _array(context, builder, signature.args[0], args[0])
        start_v, step_v, n_v = (context.cast(builder, v, t, types.intp) for v, t in zip(args[1:], signature.args[1:]))
        return _view(context, builder, out, builder.gep(src.data, [start_v]), n_v, step_v)

    return out(a, start, step, n), codegen


@inline_kernel
def _reduce(x):
    """(m, e) with x = m 2^e, m in [sqrt(1/2), sqrt(2)), for a normal x > 0: exponent and mantissa
    read from the bits (IEEE 754 binary64), then folded (branch-free)."""
    bits = _as_int(x)
    # the biased exponent (0 .. 2047) to a float without an integer conversion (none in AVX2's vector set):
    # as the low bits of 2^52's mantissa
    e = _as_float(((bits >> MANT_BITS) & EXP_MASK) | TWO52_BITS) - (TWO52 + EXP_BIAS)
    m = _as_float((bits & MANT_MASK) | ONE_BITS)  # in [1, 2)
    hi = m >= SQRT2
    m = m * 0.5 if hi else m
    e = e + 1.0 if hi else e
    return m, e


@inline_kernel
def _pow2(k):
    """2^k for an integer-valued float k, -1022 <= k <= 1023, from its exponent bits: k as an integer read
    from the low bits of k + 1.5 * 2^52 (no float-to-integer conversion, which AVX2 lacks for vectors)."""
    return _as_float((_as_int(k + ROUND_MAGIC) - ROUND_MAGIC_BITS + EXP_BIAS) << MANT_BITS)


@inline_kernel
def vlog(x):
    """Natural logarithm of x > 0 (normal numbers)."""
    m, e = _reduce(x)
    u = (m - 1.0) / (m + 1.0)
    u2 = u * u
    u4 = u2 * u2
    # 2 atanh(u) = 2 (u + u^3/3 + ... + u^19/19), |u| <= 0.1716: the next term is below 2.4e-17 of the sum; the
    # polynomial in u^2 as a tree (Estrin), 4 dependent multiply-adds instead of Horner's 8
    s = ((1.0 / 3.0 + u2 * (1.0 / 5.0)) + u4 * (1.0 / 7.0 + u2 * (1.0 / 9.0))) + (u4 * u4) * (
        ((1.0 / 11.0 + u2 * (1.0 / 13.0)) + u4 * (1.0 / 15.0 + u2 * (1.0 / 17.0))) + (u4 * u4) * (1.0 / 19.0)
    )
    log_m = 2.0 * u + 2.0 * u * u2 * s
    return e * LN2_HI + (log_m + e * LN2_LO)


@inline_kernel
def _exp_series(r):
    """e^r for |r| <= ln 2 / 2 by its Taylor series to r^13/13! (remainder < 4.3e-18 relative), evaluated as a
    tree (Estrin): 4 dependent multiply-adds instead of Horner's 13."""
    r2 = r * r
    r4 = r2 * r2
    p = ((1.0 + r) + r2 * (0.5 + r * (1.0 / 6.0))) + r4 * (
        (1.0 / 24.0 + r * (1.0 / 120.0)) + r2 * (1.0 / 720.0 + r * (1.0 / 5040.0))
    )
    return p + (r4 * r4) * (
        ((1.0 / 40320.0 + r * (1.0 / 362880.0)) + r2 * (1.0 / 3628800.0 + r * (1.0 / 39916800.0)))
        + r4 * (1.0 / 479001600.0 + r * (1.0 / 6227020800.0))
    )


@inline_kernel
def vexp(t):
    """e^t for |t| <= EXP_MAX."""
    t = min(max(t, -EXP_MAX), EXP_MAX)
    k = np.floor(t * INV_LN2 + 0.5)
    p = _exp_series((t - k * LN2_HI) - k * LN2_LO)
    # times 2^k, |k| <= 1022: two exact factors 2^(k1), 2^(k - k1) built from their exponent bits, so that no
    # intermediate over- or underflows before the result does
    k1 = np.floor(k * 0.5)
    return (p * _pow2(k1)) * _pow2(k - k1)


@inline_kernel
def vpow(x, y):
    """x^y for normal x > 0 (e^(y ln x)); 0 for x below the smallest normal number (2.2e-308)."""
    ok = x >= TINY
    v = vexp(y * vlog(x if ok else 1.0))
    return v if ok else 0.0


@inline_kernel
def vpow_third(x, x13, d):
    """x^(1/3 + d) for normal x > 0, given ``x13`` = x^(1/3) (as the contact laws have it, K^(1/3) delta^(1/2));
    0 for x below the smallest normal number, as :func:`vpow`. For |d| <= 1, meant for small ones.

    x^(1/3 + d) = x13 e^t, t = d ln x, |t| <= 745 |d|. ln x as :func:`vlog` with its series cut at u^15 (a
    remainder below 1.1e-14 absolute, so below 1.1e-14 |d| relative in e^t); e^t as :func:`vexp` with one
    exponent factor (|k| <= 1075 |d|) and its Taylor series to r^13 (remainder < 4.3e-18, :func:`_exp_series`),
    both polynomials evaluated as trees (Estrin), as everywhere in this module. Relative
    error against the exact power: that of ``x13``, plus about |t| 2^-52 and |ln x| 1.9e-17 (1/3 as a double),
    below 2e-15 for d = 0.0084 and x in 1e-8 .. 1e7 (tests/test_vmath.py)."""
    ok = x >= TINY
    m, e = _reduce(x if ok else 1.0)
    u = (m - 1.0) / (m + 1.0)
    u2 = u * u
    u4 = u2 * u2
    # 2 atanh(u) = 2 (u + u^3/3 + ... + u^15/15), |u| <= 0.1716
    s = ((1.0 / 3.0 + u2 * (1.0 / 5.0)) + u4 * (1.0 / 7.0 + u2 * (1.0 / 9.0))) + (u4 * u4) * (
        (1.0 / 11.0 + u2 * (1.0 / 13.0)) + u4 * (1.0 / 15.0)
    )
    log_m = 2.0 * u + 2.0 * u * u2 * s
    t = d * (e * LN2_HI + (log_m + e * LN2_LO))
    k = np.floor(t * INV_LN2 + 0.5)
    p = _exp_series((t - k * LN2_HI) - k * LN2_LO)
    v = x13 * (p * _pow2(k))
    return v if ok else 0.0


@inline_kernel
def vsin(x):
    """sin x for |x| <= pi/2 (Taylor series to x^21, the next term below 1.2e-18; the polynomial in x^2 as a tree,
    Estrin)."""
    x2 = x * x
    x4 = x2 * x2
    s = ((-1.0 / 6.0 + x2 * (1.0 / 120.0)) + x4 * (-1.0 / 5040.0 + x2 * (1.0 / 362880.0))) + (x4 * x4) * (
        (
            (-1.0 / 39916800.0 + x2 * (1.0 / 6227020800.0))
            + x4 * (-1.0 / 1307674368000.0 + x2 * (1.0 / 355687428096000.0))
        )
        + (x4 * x4) * (-1.0 / 121645100408832000.0 + x2 * (1.0 / 51090942171709440000.0))
    )
    return x + x * x2 * s
