"""Reference physics of a rigid rotor on two deep-groove ball bearings with bearing friction.

Typical use::

    from solver import liu2021, OperatingPoint, simulate, fast_settings
    result = simulate(liu2021(), OperatingPoint(speed_rpm=3000), friction="analytical",
                      settings=fast_settings())
    result.scalars["rms_theta_x_ddot"]

Many cases at once (one kernel call; each entry a result or the exception that stopped that case)::

    from solver import simulate_batch
    results = simulate_batch([(liu2021(), OperatingPoint(speed_rpm=n), "skf") for n in (1000, 2000, 3000)],
                             fast_settings())
"""

from .api import SOLVER_VERSION, SimulationResult, scalar_names, scalar_unit, simulate
from .batch import simulate_batch
from .errors import EquilibriumError, ParameterError, SimulationDiverged, UnknownNameError
from .friction import FrictionSpec, available_models, bearing_friction_torque, get_model
from .geometry import BearingConstants, bearing_constants
from .layout import CHANNEL_UNITS, CHANNELS
from .parameter_sets import (
    PARAMETER_SETS,
    SETTINGS_PRESETS,
    fast_settings,
    liu2021,
    paper_settings,
    parameter_set,
    settings_preset,
)
from .params import (
    BearingGeometry,
    Housing,
    Lubricant,
    Material,
    OperatingPoint,
    Rotor,
    RotorBearingSystem,
    SimulationSettings,
    field_info,
    flatten,
    replace_path,
)
from .static import BearingEquilibrium, SystemEquilibrium, solve_bearing

__all__ = [
    "SOLVER_VERSION",
    "SimulationResult",
    "scalar_names",
    "scalar_unit",
    "simulate",
    "simulate_batch",
    "EquilibriumError",
    "ParameterError",
    "SimulationDiverged",
    "UnknownNameError",
    "FrictionSpec",
    "available_models",
    "bearing_friction_torque",
    "get_model",
    "BearingConstants",
    "bearing_constants",
    "CHANNELS",
    "CHANNEL_UNITS",
    "PARAMETER_SETS",
    "SETTINGS_PRESETS",
    "fast_settings",
    "liu2021",
    "paper_settings",
    "parameter_set",
    "settings_preset",
    "BearingGeometry",
    "Housing",
    "Lubricant",
    "Material",
    "OperatingPoint",
    "Rotor",
    "RotorBearingSystem",
    "SimulationSettings",
    "field_info",
    "flatten",
    "replace_path",
    "BearingEquilibrium",
    "SystemEquilibrium",
    "solve_bearing",
]
