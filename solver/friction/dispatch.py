"""Numba dispatch from a model's integer code to its kernel (used inside the dynamics)."""

from ..jit import inline_kernel

from . import analytical, none, palmgren, skf


@inline_kernel
def load_sums(q, q13):
    """(sum Q^(4/3), sum Q^(5/3)) of ball loads ``q`` (Z,) [N] with cube roots ``q13`` (Z,)."""
    s4 = 0.0
    s5 = 0.0
    for j in range(q.shape[0]):
        w = q[j] * q13[j]
        s4 += w
        s5 += w * q13[j]
    return s4, s5


@inline_kernel
def friction_components_sums(code, p, off, f_r, f_a, s4, s5):
    """The four torque components [N m] of model ``code`` for one bearing, from its loads and ball-load sums."""
    if code == palmgren.CODE:
        return palmgren.components(p, off, f_r, f_a, s4, s5)
    if code == skf.CODE:
        return skf.components(p, off, f_r, f_a, s4, s5)
    if code == analytical.CODE:
        return analytical.components(p, off, f_r, f_a, s4, s5)
    return none.components(p, off, f_r, f_a, s4, s5)


@inline_kernel
def friction_torque_sums(code, p, off, f_r, f_a, s4, s5):
    """Total friction torque [N m] of model ``code`` for one bearing, from its loads and ball-load sums."""
    c0, c1, c2, c3 = friction_components_sums(code, p, off, f_r, f_a, s4, s5)
    return c0 + c1 + c2 + c3


@inline_kernel
def friction_components(code, p, off, f_r, f_a, q, q13):
    """The four torque components [N m] of model ``code`` for one bearing with ball loads ``q`` (Z,)."""
    s4, s5 = load_sums(q, q13)
    return friction_components_sums(code, p, off, f_r, f_a, s4, s5)


@inline_kernel
def friction_torque(code, p, off, f_r, f_a, q, q13):
    """Total friction torque [N m] of model ``code`` for one bearing with ball loads ``q`` (Z,)."""
    c0, c1, c2, c3 = friction_components(code, p, off, f_r, f_a, q, q13)
    return c0 + c1 + c2 + c3
