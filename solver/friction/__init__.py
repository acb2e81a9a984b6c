"""Bearing friction-torque models, chosen by name from a registry.

>>> from solver.friction import available_models
>>> available_models()
('none', 'palmgren', 'skf', 'analytical')
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ParameterError

# registration: every model module, imported before .dispatch, which is generated from the registry
from . import analytical, none, palmgren, skf  # noqa: F401
from .analytical import AnalyticalCoefficients
from .base import FrictionModel, available_models, get_model, register
from .dispatch import (
    friction_components,
    friction_components_contacts,
    friction_components_rolling,
    friction_torque,
    rolling_powers,
)
from .palmgren import PalmgrenCoefficients
from .skf import SKFCoefficients

SHARING_MODES = ("load", "uniform", "split")


@dataclass(frozen=True)
class FrictionSpec:
    """Which friction model the dynamics use, with its coefficients and traction sharing.

    ``sharing``: ``"load"`` shares the torque between the loaded inner-ring contacts in
    proportion to their ball loads (physics spec section 5); ``"uniform"`` shares it equally
    between all Z balls, so that a full complement adds a pure drag torque and no net lateral force;
    ``"split"`` (physics-spec-realism section 5) shares the model's load-independent part uniformly (a
    pure torque) and its load-dependent part by load.
    ``coefficients`` default to the model's own defaults.
    """

    model: str = "none"
    coefficients: Any = None
    sharing: str = "load"

    def __post_init__(self):
        m = get_model(self.model)
        if self.sharing not in SHARING_MODES:
            raise ParameterError(
                f"friction.sharing = {self.sharing!r} is not allowed; "
                f"expected one of {', '.join(map(repr, SHARING_MODES))}"
            )
        if self.coefficients is None:
            object.__setattr__(self, "coefficients", m.default_coefficients())
        elif not isinstance(self.coefficients, m.coefficients_type):
            raise ParameterError(
                f"friction.coefficients for model {self.model!r} must be "
                f"{m.coefficients_type.__name__}, got {type(self.coefficients).__name__}"
            )

    @property
    def registered(self) -> FrictionModel:
        return get_model(self.model)

    def block(self, system, bc, speed_rpm: float) -> np.ndarray:
        return np.asarray(self.registered.block(self.coefficients, system, bc, speed_rpm), dtype=np.float64)

    def load_independent_torque(self, block: np.ndarray) -> float:
        """The model's load-independent torque [N m] for its packed ``block`` (0 when it declares none)."""
        fn = self.registered.load_independent
        return 0.0 if fn is None else float(fn(block))

    def split_powers(self, block: np.ndarray) -> tuple[float, float]:
        """(a4, a5) of the model's per-ball torque terms a4 Q^(4/3) + a5 Q^(5/3) ((0, 0): shared by load)."""
        fn = self.registered.split_powers
        return (0.0, 0.0) if fn is None else tuple(float(v) for v in fn(block))

    def split_powers_outer(self, block: np.ndarray) -> tuple[float, float]:
        """The outer-contact part of :meth:`split_powers` ((0, 0) for a model that declares none)."""
        fn = self.registered.split_powers_outer
        return (0.0, 0.0) if fn is None else tuple(float(v) for v in fn(block))

    def rolling(self, block: np.ndarray) -> tuple[float, float]:
        """(C_R,i, C_R,o) [N / N^e_R] of the model's EHL rolling force (physics-spec-realism 4.7; (0, 0) when it
        has none, when its option is off or at zero speed)."""
        fn = self.registered.rolling
        return (0.0, 0.0) if fn is None else tuple(float(v) for v in fn(block))

    def split_rolling(self, block: np.ndarray) -> tuple[float, float]:
        """(a_R,i, a_R,o) [N m / N^e_R] of the per-ball rolling terms under "split" ((0, 0) for none)."""
        fn = self.registered.split_rolling
        return (0.0, 0.0) if fn is None else tuple(float(v) for v in fn(block))


def as_spec(friction: "str | FrictionSpec") -> FrictionSpec:
    return friction if isinstance(friction, FrictionSpec) else FrictionSpec(model=friction)


@dataclass(frozen=True)
class FrictionTorque:
    """Friction torque of one bearing: ``total`` [N m] and its named components [N m]."""

    model: str
    total: float
    components: dict = field(default_factory=dict)


def bearing_friction_torque(
    friction: "str | FrictionSpec",
    system,
    speed_rpm: float,
    radial_load: float,
    axial_load: float,
    ball_loads: "np.ndarray | None" = None,
    outer_ball_loads: "np.ndarray | None" = None,
) -> FrictionTorque:
    """Friction torque of one bearing of ``system`` at ``speed_rpm`` [r/min] under ``radial_load``
    and ``axial_load`` [N].

    ``ball_loads`` (Z,) [N] are needed by load-distribution models (``analytical``, also for its EHL rolling
    resistance, physics-spec-realism 4.7, when on); when omitted
    they come from the quasi-static bearing solver for the given loads (with the ball centrifugal force
    at ``speed_rpm`` when ``system.realism.ball_centrifugal`` is on). ``outer_ball_loads`` (Z,) [N]: the
    outer-contact loads where they differ from the inner ones (default: the solver's, or ``ball_loads``).
    """
    from ..geometry import bearing_constants
    from ..static import solve_bearing

    spec = as_spec(friction)
    if speed_rpm < 0 or radial_load < 0 or axial_load < 0:
        raise ParameterError(
            f"speed_rpm = {speed_rpm!r}, radial_load = {radial_load!r}, axial_load = "
            f"{axial_load!r} must all be >= 0 (r/min, N, N)"
        )
    bc = bearing_constants(system.bearing, system.material)
    blk = spec.block(system, bc, speed_rpm)
    if ball_loads is None:
        if spec.registered.needs_ball_loads and (radial_load > 0 or axial_load > 0):
            eq = solve_bearing(system, radial_load=radial_load, axial_load=axial_load, speed_rpm=speed_rpm)
            ball_loads = eq.ball_loads
            if outer_ball_loads is None:
                outer_ball_loads = eq.outer_ball_loads
        else:
            ball_loads = np.zeros(system.bearing.n_balls)
    q = np.ascontiguousarray(ball_loads, dtype=np.float64)
    q_o = q if outer_ball_loads is None else np.ascontiguousarray(outer_ball_loads, dtype=np.float64)
    args = (spec.registered.code, blk, 0, float(radial_load), float(axial_load), q, np.cbrt(q), q_o, np.cbrt(q_o))
    if any(spec.rolling(blk)):  # EHL rolling resistance (physics-spec-realism 4.7): sums of Q^e_R, loaded contacts
        comps = friction_components_rolling(*args, rolling_powers(q), rolling_powers(q_o))
    else:
        comps = friction_components_contacts(*args)
    names = spec.registered.component_names
    used = {n: float(c) for n, c in zip(names, comps) if not n.startswith("unused")}
    return FrictionTorque(spec.model, float(sum(comps)), used)


__all__ = [
    "FrictionModel",
    "FrictionSpec",
    "FrictionTorque",
    "available_models",
    "get_model",
    "register",
    "bearing_friction_torque",
    "friction_components",
    "friction_components_contacts",
    "friction_components_rolling",
    "friction_torque",
    "as_spec",
    "PalmgrenCoefficients",
    "SKFCoefficients",
    "AnalyticalCoefficients",
    "SHARING_MODES",
]
