"""Feature scaling, one-hot encoding and the checks on what a user passes to predict."""

import warnings

import numpy as np
import pandas as pd
import pytest

from surrogates.features import ExtrapolationWarning, FeatureSpec

SPEC = FeatureSpec(
    ("operating.speed_rpm", "operating.force_z"),
    (1000.0, 0.0),
    (4000.0, 100.0),
    ("none", "skf", "palmgren"),
    (("axial_preload", 20.0),),
)


def frame(**cols):
    base = {
        "operating.speed_rpm": [2500.0, 4000.0],
        "operating.force_z": [0.0, 75.0],
        "friction_model": ["skf", "palmgren"],
    }
    base.update(cols)
    return pd.DataFrame(base)


def test_scaling_and_one_hot_by_hand():
    x = SPEC.transform(frame())
    np.testing.assert_allclose(x, [[0.0, -1.0, 0, 1, 0], [1.0, 0.5, 0, 0, 1]])


def test_mapping_and_array_inputs_give_the_same_features():
    a = SPEC.transform({"operating.speed_rpm": 2500.0, "operating.force_z": 0.0, "friction_model": "skf"})
    b = SPEC.transform(np.array([[2500.0, 0.0, "skf"]], dtype=object))
    np.testing.assert_array_equal(a, b)
    np.testing.assert_allclose(a, [[0.0, -1.0, 0, 1, 0]])


def test_array_of_wrong_width_names_the_expected_columns():
    with pytest.raises(ValueError, match="operating.speed_rpm"):
        SPEC.transform(np.zeros((2, 2)))


def test_unknown_friction_model_lists_the_known_ones():
    with pytest.raises(ValueError, match=r"\['analytical'\].*\['none', 'skf', 'palmgren'\]"):
        SPEC.transform(frame(friction_model=["skf", "analytical"]))


def test_missing_column_is_named():
    with pytest.raises(ValueError, match="operating.force_z"):
        SPEC.transform(frame().drop(columns="operating.force_z"))


def test_parameter_column_the_model_never_varied_is_refused():
    with pytest.raises(ValueError, match="operating.force_x.*not an input"):
        SPEC.transform(frame(**{"operating.force_x": [50.0, 50.0]}))


def test_fixed_parameter_is_accepted_at_its_value_only():
    SPEC.transform(frame(axial_preload=[20.0, 20.0]))
    with pytest.raises(ValueError, match="axial_preload.*25.*trained at \\(20\\)"):
        SPEC.transform(frame(axial_preload=[20.0, 25.0]))


def test_out_of_range_warns_naming_column_value_and_range():
    msg = r"operating.speed_rpm = 5000 outside the training range \[1000, 4000\]"
    with pytest.warns(ExtrapolationWarning, match=msg):
        SPEC.transform(frame(**{"operating.speed_rpm": [2500.0, 5000.0]}))


def test_out_of_range_policies():
    f = frame(**{"operating.force_z": [-5.0, 50.0]})
    with pytest.raises(ValueError, match="operating.force_z = -5"):
        SPEC.transform(f, extrapolation="error")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        SPEC.transform(f, extrapolation="ignore")
    with pytest.raises(ValueError, match="extrapolation='maybe'"):
        SPEC.transform(f, extrapolation="maybe")


def test_bounds_themselves_are_not_extrapolation():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        SPEC.transform(frame(**{"operating.speed_rpm": [1000.0, 4000.0], "operating.force_z": [0.0, 100.0]}))


def test_non_finite_and_non_numeric_inputs_are_errors():
    with pytest.raises(ValueError, match="non-finite"):
        SPEC.transform(frame(**{"operating.force_z": [np.nan, 1.0]}))
    with pytest.raises(ValueError, match="numeric"):
        SPEC.transform(frame(**{"operating.force_z": ["a", "b"]}))


def test_single_friction_model_may_be_omitted():
    spec = FeatureSpec(("operating.speed_rpm",), (1000.0,), (4000.0,), ("skf",))
    np.testing.assert_allclose(spec.transform(pd.DataFrame({"operating.speed_rpm": [1000.0]})), [[-1.0, 1.0]])
    with pytest.raises(ValueError, match="friction_model"):
        SPEC.transform(frame().drop(columns="friction_model"))


def test_dict_round_trip():
    assert FeatureSpec.from_dict(SPEC.to_dict()) == SPEC
