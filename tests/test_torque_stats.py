"""Friction-torque statistics accumulate stably (issue 9.8): the std used to be E[M^2] - mean^2,
which cancels when the fluctuation is small against the mean, so that a case reported a standard
deviation larger than its max - min."""

import numpy as np
import pytest

from solver import OperatingPoint, available_models, simulate
from solver.integrate import N_STATS, ST_TORQUE_M2, ST_TORQUE_MEAN, accumulate_torque


def test_welford_update_matches_numpy_where_the_naive_formula_cancels():
    m = 0.5 + 1e-9 * np.sin(np.arange(4000) * 0.37)  # mean 0.5 N m, fluctuation 1e-9 N m
    stats = np.zeros((2, N_STATS))
    for i, x in enumerate(m):
        accumulate_torque(stats, 1, i + 1, x)
    assert stats[1, ST_TORQUE_MEAN] == pytest.approx(m.mean(), rel=1e-15)
    assert np.sqrt(stats[1, ST_TORQUE_M2] / m.size) == pytest.approx(m.std(), rel=1e-6)
    naive = np.sqrt(max(np.mean(m * m) - m.mean() ** 2, 0.0))
    assert naive > 0.5 * (m.max() - m.min())  # the old formula: a std beyond what the range allows


@pytest.mark.parametrize("model", available_models())
def test_torque_std_is_within_half_the_range(system, short_settings, model):
    """Popoviciu's inequality: std <= (max - min) / 2 for any sample, so in every simulated case."""
    r = simulate(system, OperatingPoint(speed_rpm=3000.0, force_z=50.0), model, short_settings).scalars
    for side in ("left", "right"):
        std, ripple = r[f"friction_torque_std_{side}"], r[f"friction_torque_ripple_{side}"]
        assert 0.0 <= std <= 0.5 * ripple * (1 + 1e-12)
