"""Shared helpers of the surrogate tests (no tests here): tiny models and a tiny physics dataset."""

from __future__ import annotations

import copy

from surrogates.models import make_model

TINY_MLP = dict(hidden=(16, 16), max_epochs=30, batch_size=32, patience=30, progress=False)

# 0.1 s analysed at dt = 5e-5 s: 10 Hz bins to 1000 Hz; about 10 ms per case once compiled.
TINY_SWEEP = {
    "name": "surr-tiny",
    "friction_models": ["none", "skf"],
    "settings": {"preset": "fast", "dt": 5e-5, "t_end": 0.15, "t_settle": 0.05},
    "design": {"kind": "lhs", "seed": 3, "n_samples": 6},
    "parameters": {
        "operating.speed_rpm": {"low": 1500.0, "high": 3500.0},
        "operating.force_z": {"low": 10.0, "high": 60.0},
    },
}


def tiny_mlp(**changes):
    return make_model("mlp", **{**TINY_MLP, **changes})


def tiny_sweep_dict(**changes) -> dict:
    d = copy.deepcopy(TINY_SWEEP)
    d.update(changes)
    return d
