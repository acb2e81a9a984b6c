"""A synthetic dataset with a known answer, in the layout of an ``rbs_data`` dataset (no solver).

Inputs: ``operating.speed_rpm`` in [1000, 4000] r/min and ``operating.force_z`` in [0, 100] N (s, z:
the same scaled to [-1, 1]) and the friction models "none" and "skf". Targets::

    rms_theta_x_ddot = exp(-3 + 1.5 s + 0.8 s² - 2 z) · (1.1 for "skf")        [rad/s²]
    ptp_theta_x_ddot = 2.9 · rms_theta_x_ddot · (1 + 0.1 z)                     [rad/s²]
    line k of the θ̈_x spectrum: A_k = rms_theta_x_ddot · exp(-0.6 (k - 1) + 0.3 s k), at k f_b,
    f_b = 3.0758 n / 60 Hz (a ball-pass order like the liu2021 bearing's)

with the spectrum drawn through the Hann kernel on a 0..f_max axis (``df`` Hz bins). Used by the tests
(a model must beat a constant predictor on it) and by the prediction benchmark.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .data import SurrogateData, from_arrays
from .spectra import HarmonicBasis

BPFO_ORDER = 3.0758
RANGES = {"operating.speed_rpm": (1000.0, 4000.0), "operating.force_z": (0.0, 100.0)}
MODELS = ("none", "skf")


def truth(speed_rpm: np.ndarray, force_z: np.ndarray, friction: np.ndarray) -> dict[str, np.ndarray]:
    """The known answer: {column: (n,)} for rms_theta_x_ddot, ptp_theta_x_ddot and f_bpfo."""
    s = 2 * (np.asarray(speed_rpm) - 1000.0) / 3000.0 - 1
    z = 2 * np.asarray(force_z) / 100.0 - 1
    rms = np.exp(-3 + 1.5 * s + 0.8 * s * s - 2 * z) * np.where(np.asarray(friction) == "skf", 1.1, 1.0)
    return {
        "rms_theta_x_ddot": rms,
        "ptp_theta_x_ddot": 2.9 * rms * (1 + 0.1 * z),
        "f_bpfo": BPFO_ORDER * np.asarray(speed_rpm) / 60.0,
    }


def line_amplitudes(speed_rpm: np.ndarray, rms: np.ndarray, n_lines: int) -> np.ndarray:
    """(n, K) amplitudes of the θ̈_x lines."""
    s = 2 * (np.asarray(speed_rpm) - 1000.0) / 3000.0 - 1
    k = np.arange(1, n_lines + 1)
    return rms[:, None] * np.exp(-0.6 * (k - 1) + 0.3 * s[:, None] * k)


def synthetic_dataset(n: int = 200, seed: int = 0, df: float = 10.0, f_max: float = 1000.0) -> SurrogateData:
    """``n`` cases at seeded uniform random inputs, both friction models alternating."""
    rng = np.random.default_rng(seed)
    speed = rng.uniform(*RANGES["operating.speed_rpm"], n)
    fz = rng.uniform(*RANGES["operating.force_z"], n)
    friction = np.array([MODELS[i % 2] for i in range(n)])
    cols = truth(speed, fz, friction)
    freqs = np.arange(int(round(f_max / df)) + 1) * df
    basis = HarmonicBasis.for_axis(freqs, BPFO_ORDER * RANGES["operating.speed_rpm"][0] / 60.0)
    amps = line_amplitudes(speed, cols["rms_theta_x_ddot"], basis.n_harmonics)
    spectra = basis.decode(amps, cols["f_bpfo"]).astype(np.float32)
    frame = pd.DataFrame(
        {
            "case_id": [f"syn{i:05d}" for i in range(n)],
            "friction_model": friction,
            "status": "ok",
            "operating.speed_rpm": speed,
            "operating.force_z": fz,
            **cols,
        }
    )
    frame["peak_freq_theta_x_ddot"] = freqs[np.argmax(spectra[:, 1:], axis=1) + 1]
    frame["unloaded_fraction_left"] = 0.0
    frame["unloaded_fraction_right"] = 0.0
    meta = {
        "inputs": list(RANGES),
        "parameter_ranges": {k: list(v) for k, v in RANGES.items()},
        "friction_models": list(MODELS),
        "units": {"rms_theta_x_ddot": "rad/s^2", "ptp_theta_x_ddot": "rad/s^2", "f_bpfo": "Hz"},
    }
    return from_arrays(frame, {"theta_x_ddot": spectra}, freqs, meta)
