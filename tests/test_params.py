"""Parameter objects: validation messages name the field, the value and the allowed range."""

import dataclasses

import pytest

from solver import (
    BearingGeometry,
    OperatingPoint,
    ParameterError,
    SimulationSettings,
    field_info,
    flatten,
    parameter_set,
    replace_path,
)
from solver.errors import UnknownNameError


def test_liu2021_is_table_1(system):
    b = system.bearing
    assert (b.n_balls, b.ball_diameter, b.pitch_diameter) == (8, 15.081e-3, 65e-3)
    assert (b.inner_groove_radius, b.outer_groove_radius, b.diametral_clearance) == (7.665e-3, 8.01e-3, 5e-6)
    assert system.rotor.mass == 3.5 and system.rotor.inertia_transverse == 0.5177
    assert system.housing.stiffness == 2.9911e7 and system.bearing_damping == 5000.0
    assert system.lubricant.kinematic_viscosity * 1e6 == pytest.approx(385.4, abs=0.1)  # mm^2/s
    assert parameter_set("liu2021") == system


def test_frozen(system):
    with pytest.raises(dataclasses.FrozenInstanceError):
        system.rotor.mass = 1.0


@pytest.mark.parametrize(
    "kwargs, field, fragment",
    [
        (dict(speed_rpm=-1.0), "operating.speed_rpm", "[0, 100000] r/min"),
        (dict(force_x=float("nan")), "operating.force_x", "allowed"),
    ],
)
def test_operating_point_errors_name_field_and_range(kwargs, field, fragment):
    with pytest.raises(ParameterError) as err:
        OperatingPoint(**kwargs)
    assert field in str(err.value) and fragment in str(err.value)


def test_geometry_cross_checks():
    with pytest.raises(ParameterError, match="bearing.inner_groove_radius .* must exceed ball_diameter/2"):
        BearingGeometry(inner_groove_radius=7.0e-3)
    with pytest.raises(ParameterError, match="bearing.n_balls = 20 balls"):
        BearingGeometry(n_balls=20)
    with pytest.raises(ParameterError, match="bearing.n_balls = 8.5 must be an integer"):
        BearingGeometry(n_balls=8.5)
    with pytest.raises(ParameterError, match="diametral_clearance"):
        BearingGeometry(diametral_clearance=2e-3)


def test_settings_checks():
    with pytest.raises(ParameterError, match="t_settle = 2.0 s must be below t_end"):
        SimulationSettings(t_end=1.0, t_settle=2.0)
    with pytest.raises(ParameterError, match="Nyquist"):
        SimulationSettings(dt=1e-3, t_end=2.0, t_settle=1.0, f_max=1000.0)
    with pytest.raises(ParameterError, match="settings.initial = 'rest' is not allowed; expected one of"):
        SimulationSettings(initial="rest")


def test_dotted_paths_round_trip(system):
    flat = flatten(system)
    assert flat["bearing.diametral_clearance"] == 5e-6 and flat["lubricant.dynamic_viscosity"] == 0.37
    changed = replace_path(system, {"bearing.diametral_clearance": 10e-6, "bearing_damping": 100.0})
    assert changed.bearing.diametral_clearance == 10e-6 and changed.bearing_damping == 100.0
    assert changed.rotor == system.rotor
    assert field_info(system, "housing.stiffness")["unit"] == "N/m"
    with pytest.raises(ParameterError, match="housing.mass"):
        replace_path(system, {"housing.mass": -1.0})
    with pytest.raises(KeyError, match="unknown parameter 'housing.colour'"):
        replace_path(system, {"housing.colour": 1.0})
    with pytest.raises(KeyError, match="is a group"):
        replace_path(system, {"housing": 1.0})


def test_unknown_parameter_set_lists_known():
    with pytest.raises(UnknownNameError, match="known: liu2021"):
        parameter_set("harris")
