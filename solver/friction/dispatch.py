"""Numba dispatch from a model's integer code to its kernel (used inside the dynamics)."""

from ..jit import inline_kernel

from . import analytical, none, palmgren, skf


@inline_kernel
def friction_components(code, p, off, f_r, f_a, q, q13):
    """The four torque components [N m] of model ``code`` for one bearing."""
    if code == palmgren.CODE:
        return palmgren.components(p, off, f_r, f_a, q, q13)
    if code == skf.CODE:
        return skf.components(p, off, f_r, f_a, q, q13)
    if code == analytical.CODE:
        return analytical.components(p, off, f_r, f_a, q, q13)
    return none.components(p, off, f_r, f_a, q, q13)


@inline_kernel
def friction_torque(code, p, off, f_r, f_a, q, q13):
    """Total friction torque [N m] of model ``code`` for one bearing."""
    c0, c1, c2, c3 = friction_components(code, p, off, f_r, f_a, q, q13)
    return c0 + c1 + c2 + c3
