"""Shared fixtures. Simulations in the default run use short simulated times."""

import matplotlib
import pytest

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def system():
    from solver import liu2021

    return liu2021()


@pytest.fixture(scope="session")
def short_settings():
    """0.15 s at dt = 5e-5 s, 0.05 s discarded: about 10 ms of wall time per case once compiled."""
    from solver import SimulationSettings

    return SimulationSettings(dt=5e-5, t_end=0.15, t_settle=0.05)
