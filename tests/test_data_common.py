"""Shared helpers of the rbs_data tests (no tests here): tiny sweeps that run in milliseconds per case."""

from __future__ import annotations

import copy

from rbs_data.sweep import SweepDefinition

# 0.1 s analysed at dt = 5e-5 s: 10 Hz bins, 101 bins to 1000 Hz; about 10 ms per case once compiled.
TINY_SETTINGS = {"preset": "fast", "dt": 5e-5, "t_end": 0.15, "t_settle": 0.05}


def tiny_dict(**changes) -> dict:
    """A 3-speed x 2-model grid sweep as a plain dict; keyword arguments replace top-level keys."""
    d = {
        "name": "tiny",
        "friction_models": ["none", "skf"],
        "settings": dict(TINY_SETTINGS),
        "design": {"kind": "grid"},
        "parameters": {"operating.speed_rpm": {"values": [1000.0, 2000.0, 3000.0]}},
        "fixed": {"operating.force_z": 50.0},
    }
    d.update(copy.deepcopy(changes))
    return d


def tiny_sweep(**changes) -> SweepDefinition:
    return SweepDefinition.from_dict(tiny_dict(**changes), source="test sweep")
