"""The friction-model plug-in interface and its registry.

A friction model turns the instantaneous loads of one bearing into a friction torque
M_f [N m]. Each model is one module holding

* a frozen ``Coefficients`` dataclass (its empirical constants, each cited),
* a numba function ``components(p, off, f_r, f_a, s4, s5, s4o, s5o, sr, sro) -> (c0, c1, c2, c3)``
  reading its constants from ``p[off:]`` and returning its torque components [N m] for radial and axial
  bearing load ``f_r``, ``f_a`` [N] (the inner-contact resultant) and the contact-load sums over the
  balls: ``s4`` = sum Q_ij^(4/3), ``s5`` = sum Q_ij^(5/3) at the inner contacts, ``s4o``, ``s5o`` the same
  at the outer contacts (equal to ``s4``, ``s5`` unless the ball centrifugal force is on,
  physics-spec-realism 3.2), ``sr``, ``sro`` = sum Q^e_R over the loaded inner / outer contacts for the
  EHL rolling resistance (spec 4.7; summed only for a model that declares ``rolling`` coefficients, else the
  constant 0.0). Scalars, so that the batched
  dynamics call it once per case without per-ball arrays; a model that needs another function of the
  ball loads adds its sum to the contact loops of :mod:`solver.dynamics` and to
  :func:`solver.friction.dispatch.load_sums`,
* a :class:`FrictionModel` instance registered here by name (:func:`register` checks that it
  conforms to this interface).

The dynamics call the numba function through :func:`solver.friction.dispatch.friction_components_sums`
by the model's integer code (numba cannot call through a Python registry in the inner loop); that
dispatch is generated from this registry. Adding a model is therefore one module plus its import in
:mod:`solver.friction` (``from . import analytical, none, palmgren, skf``), which registers it
before the dispatch is generated; registering later is an error.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import textwrap
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import UnknownNameError


@dataclass(frozen=True)
class FrictionModel:
    """One registered friction model.

    ``block(coefficients, system, bearing_constants, speed_rpm) -> np.ndarray`` packs the model's
    constants, converted to the units its formulas use, and every factor that depends on speed
    and geometry only (constant during a run) into the float64 block the kernel reads.
    ``component_names`` label the four values returned by the kernel.
    """

    name: str
    code: int
    coefficients_type: type
    block: Callable[..., np.ndarray]
    component_names: tuple[str, str, str, str]
    kernel: Callable
    doc: str = ""
    needs_ball_loads: bool = False
    label: str = ""  # display name in reports and figures (default: ``name``)
    # load-independent part of the torque [N m] from the packed block (physics-spec-realism section 5:
    # shared uniformly by the balls under "split" sharing); None: the whole torque is load-dependent
    load_independent: Callable[[np.ndarray], float] | None = None
    # (a4, a5) [N m / N^(4/3), N m / N^(5/3)] from the block when the load-dependent torque is a sum of
    # per-ball terms a4 Q_j^(4/3) + a5 Q_j^(5/3) ("split" then gives each ball its own terms); None: the
    # load-dependent part is shared by load
    split_powers: Callable[[np.ndarray], tuple[float, float]] | None = None
    # the outer-contact part of ``split_powers`` (its terms take Q_o with the ball centrifugal force,
    # physics-spec-realism 3.2); None: (0, 0)
    split_powers_outer: Callable[[np.ndarray], tuple[float, float]] | None = None
    # (C_R,i, C_R,o) [N / N^e_R] of a model's EHL rolling force F_R = C_R Q^e_R (physics-spec-realism 4.7) from
    # the block: where either is nonzero the dynamics sum Q^e_R over the loaded contacts (``sr``, ``sro``);
    # None: the model does not use those sums
    rolling: Callable[[np.ndarray], tuple[float, float]] | None = None
    # (a_R,i, a_R,o) [N m / N^e_R]: the per-ball torque terms a_R,i Q_ij^e_R + a_R,o Q_oj^e_R of those sums under
    # "split" sharing (spec 5.2); None: (0, 0)
    split_rolling: Callable[[np.ndarray], tuple[float, float]] | None = None

    @property
    def display_name(self) -> str:
        return self.label or self.name

    def default_coefficients(self):
        return self.coefficients_type()


_REGISTRY: dict[str, FrictionModel] = {}
_SEALED = False  # set once the numba dispatch has been generated from the registry

KERNEL_ARGS = ("p", "off", "f_r", "f_a", "s4", "s5", "s4o", "s5o", "sr", "sro")
BLOCK_ARGS = 4  # block(coefficients, system, bearing_constants, speed_rpm)
N_COMPONENTS = 4


def conformance_errors(model: FrictionModel) -> list[str]:
    """What makes ``model`` not a valid plug-in (empty when it is): the fixed kernel signature
    ``components(p, off, f_r, f_a, s4, s5, s4o, s5o, sr, sro)`` returning a 4-tuple on every path, four component
    names, a frozen coefficients dataclass and a ``block(coefficients, system, bc, speed_rpm)``."""
    errors = []
    if not (isinstance(model.name, str) and model.name.isidentifier()):
        errors.append(f"name {model.name!r} must be an identifier")
    if isinstance(model.code, bool) or not isinstance(model.code, int) or model.code < 0:
        errors.append(f"code {model.code!r} must be an int >= 0")
    names = model.component_names
    if not (
        isinstance(names, tuple)
        and len(names) == N_COMPONENTS
        and all(isinstance(n, str) for n in names)
        and len(set(names)) == N_COMPONENTS
    ):
        errors.append(f"component_names {names!r} must be a tuple of {N_COMPONENTS} distinct strings")
    if not (
        dataclasses.is_dataclass(model.coefficients_type)
        and isinstance(model.coefficients_type, type)
        and model.coefficients_type.__dataclass_params__.frozen
    ):
        errors.append(f"coefficients_type {model.coefficients_type!r} must be a frozen dataclass")
    try:
        n_block = len(inspect.signature(model.block).parameters)
    except (TypeError, ValueError):
        n_block = None
    if n_block != BLOCK_ARGS:
        errors.append(f"block must take (coefficients, system, bearing_constants, speed_rpm), takes {n_block}")
    py_func = getattr(model.kernel, "py_func", None)
    if py_func is None:
        errors.append("kernel must be a numba function (decorated with solver.jit.inline_kernel)")
        return errors
    args = tuple(inspect.signature(py_func).parameters)
    if args != KERNEL_ARGS:
        errors.append(f"kernel arguments {args} must be {KERNEL_ARGS}")
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(py_func)))
    except (OSError, TypeError, SyntaxError):
        return errors
    returns = [n for n in ast.walk(tree) if isinstance(n, ast.Return)]
    if not returns or any(not (isinstance(r.value, ast.Tuple) and len(r.value.elts) == N_COMPONENTS) for r in returns):
        errors.append(f"kernel must return a tuple of {N_COMPONENTS} torques [N m] on every path")
    return errors


def register(model: FrictionModel) -> FrictionModel:
    """Add ``model`` to the registry after checking it conforms (:func:`conformance_errors`)."""
    if _SEALED:
        raise RuntimeError(
            f"friction model {model.name!r} registered after the numba dispatch was generated; "
            f"import its module in solver/friction/__init__.py before solver.friction.dispatch"
        )
    errors = conformance_errors(model)
    if errors:
        raise TypeError(f"friction model {model.name!r} does not conform: " + "; ".join(errors))
    if model.name in _REGISTRY:
        raise ValueError(f"friction model {model.name!r} is already registered")
    if any(m.code == model.code for m in _REGISTRY.values()):
        raise ValueError(f"friction model code {model.code} is already taken")
    _REGISTRY[model.name] = model
    return model


def registered_models() -> tuple[FrictionModel, ...]:
    """Every registered model, in code order."""
    return tuple(sorted(_REGISTRY.values(), key=lambda m: m.code))


def seal() -> tuple[FrictionModel, ...]:
    """Close the registry (the dispatch is generated from it) and return its models."""
    global _SEALED
    _SEALED = True
    return registered_models()


def get_model(name: str) -> FrictionModel:
    """The registered model called ``name``; an unknown name lists the known ones."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise UnknownNameError(f"unknown friction model {name!r}; known: {', '.join(available_models())}") from None


def available_models() -> tuple[str, ...]:
    """Registered model names in code order."""
    return tuple(m.name for m in registered_models())
