"""The realism parameters as a whole (physics-spec-realism sections 6 and 7): defaults off, every new
parameter addressable by its dotted name, the liu2021_realistic set, the shipped 'realistic' sweep."""

from pathlib import Path

import numpy as np
import pytest

from solver import (
    PARAMETER_SETS,
    OperatingPoint,
    fast_settings,
    field_info,
    flatten,
    liu2021,
    parameter_set,
    replace_path,
)
from solver.api import build_problem
from solver.params import Realism

SWEEP = Path(__file__).resolve().parents[1] / "rbs_data" / "sweeps" / "realistic.toml"
NEW_SCALARS = {
    "realism.unbalance.static": 1e-5,
    "realism.unbalance.grade": 2.5,
    "realism.unbalance.plane": 0.05,
    "realism.unbalance.phase": 1.0,
    "realism.unbalance.couple": 1e-7,
    "realism.unbalance.couple_phase": 0.5,
    "realism.waviness.race_amplitude": 1e-7,
    "realism.waviness.order_min": 3,
    "realism.waviness.order_max": 9,
    "realism.waviness.bearings": 1,
    "realism.waviness.ball_diameter_max": 1e-7,
    "realism.waviness.seed": 7,
    "realism.waviness.amplitude_scale": 0.5,
    "realism.waviness.left_inner": "7:1e-7:0",
    "realism.waviness.right_ball_diameters": "2:1e-7",
    "realism.friction_sharing": 3,
    "realism.ball_centrifugal": 1,
    "realism.ball_density": 3200.0,
    "realism.ball_newton_tol": 1e-12,
    "realism.rolling_resistance_ehl": 1,
}


def test_every_realism_default_is_off():
    r = Realism()
    assert not r.unbalance.active and not r.waviness.active and r.friction_sharing_name == "spec"
    assert liu2021().realism == r


def test_every_new_parameter_is_addressable_by_its_dotted_name():
    flat = flatten(liu2021(), include_text=True)
    assert {p for p in flat if p.startswith("realism.")} >= set(NEW_SCALARS) - {"realism.unbalance.static"}
    numeric = flatten(liu2021())  # dataset inputs: numbers only (the free-text lists are left out)
    assert all(isinstance(v, (int, float)) for k, v in numeric.items() if k.startswith("realism."))
    assert "realism.unbalance.static" in flat
    for path, value in NEW_SCALARS.items():
        if path == "realism.unbalance.static":
            continue  # exclusive with the grade, tested alone below
        assert flatten(replace_path(liu2021(), {path: value}), include_text=True)[path] == value
    assert flatten(replace_path(liu2021(), {"realism.unbalance.static": 1e-5}))["realism.unbalance.static"] == 1e-5
    assert field_info(liu2021(), "realism.waviness.race_amplitude")["unit"] == "m"


def test_choices_are_validated_naming_the_field():
    from solver import ParameterError

    with pytest.raises(ParameterError, match=r"realism.friction_sharing = 4 is out of range; allowed \[0, 3\]"):
        replace_path(liu2021(), {"realism.friction_sharing": 4})
    with pytest.raises(ParameterError, match="realism.waviness.left_inner"):
        replace_path(liu2021(), {"realism.waviness.left_inner": "7:1e-7"})


def test_zero_amplitudes_pack_exactly_the_ideal_problem():
    """Section 6: switched on at zero amplitude (grade 0, waviness scale 0) the kernel receives exactly the
    ideal model's parameter vector, so every number is today's."""
    zero = replace_path(
        liu2021(),
        {
            "realism.unbalance.grade": 0.0,
            "realism.waviness.race_amplitude": 2e-7,
            "realism.waviness.amplitude_scale": 0.0,
        },
    )
    op = OperatingPoint()
    p0, _, y0 = build_problem(liu2021(), op, "skf", fast_settings())
    p1, _, y1 = build_problem(zero, op, "skf", fast_settings())
    np.testing.assert_array_equal(p0, p1)
    np.testing.assert_array_equal(y0, y1)


def test_liu2021_realistic_values():
    """Section 7's table (the parts implemented): G2.5 at a_u = 0, waviness 2-10 with A_2 = 0.2 um, ball
    diameters +-0.25 um, seed 2024, ball centrifugal force with rho_b = 7850 kg/m^3, 'split' sharing, the
    analytical model's EHL rolling resistance (section 4.7); the rest is liu2021."""
    s = parameter_set("liu2021_realistic")
    assert "liu2021_realistic" in PARAMETER_SETS
    u, w = s.realism.unbalance, s.realism.waviness
    assert (u.grade, u.plane, u.phase, u.static, u.couple) == (2.5, 0.0, 0.0, 0.0, 0.0)
    assert (w.race_amplitude, w.order_min, w.order_max, w.bearings, w.ball_diameter_max, w.seed) == (
        0.2e-6,
        2,
        10,
        0,
        0.25e-6,
        2024,
    )
    assert s.realism.friction_sharing_name == "split"
    assert (s.realism.ball_centrifugal, s.realism.ball_density) == (1, 7850.0)
    assert s.realism.rolling_resistance_ehl == 1
    assert (
        replace_path(
            s,
            {
                "realism.unbalance.grade": 0.0,
                "realism.waviness.race_amplitude": 0.0,
                "realism.waviness.ball_diameter_max": 0.0,
                "realism.friction_sharing": 0,
                "realism.ball_centrifugal": 0,
                "realism.rolling_resistance_ehl": 0,
            },
        )
        == liu2021()
    )


def test_realistic_sweep_accepts_the_new_dotted_names():
    from rbs_data.cases import iter_cases
    from rbs_data.sweep import load_sweep

    sw = load_sweep(SWEEP)
    assert sw.parameter_set == "liu2021_realistic"
    paths = {p.path for p in sw.parameters}
    assert {"realism.unbalance.grade", "realism.waviness.amplitude_scale", "operating.speed_rpm"} <= paths
    cases = list(iter_cases(sw))
    assert len(cases) == 64 * 4
    assert len({c.case_id for c in cases}) == len(cases)
