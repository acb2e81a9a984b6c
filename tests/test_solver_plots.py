"""The spectrum plot's characteristic lines and its PNG output."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from pipelines.solver_plots import plot_spectra, spectral_lines
from solver import RotorBearingSystem
from solver.geometry import bearing_constants


def _scalars(speed_rpm: float) -> dict:
    system = RotorBearingSystem()
    bc = bearing_constants(system.bearing, system.material)
    return bc.characteristic_frequencies(speed_rpm)


def test_lines_match_the_wardle_yhland_table_for_the_6308():
    """physics-spec-realism table 2.3 (Wardle 1988; Yhland 1992), 6308 at 3000 r/min: outer race
    153.79 / 307.58 Hz, inner race 196.21 / 296.21 / 442.42 / 542.42 Hz, ball order 2 184.78 / 223.22 Hz,
    order 4 388.78 / 427.22 Hz, ball-diameter variation 19.22 Hz, unbalance 50 Hz (to 0.01 Hz)."""
    lines = spectral_lines(_scalars(3000.0), 600.0)
    assert lines[""] == pytest.approx([50.0, 100.0])
    assert lines["cage"] == pytest.approx([19.224, 38.448, 57.672], abs=0.01)
    assert lines["bpfo"][:2] == pytest.approx([153.79, 307.58], abs=0.01)
    assert lines["bpfi"] == pytest.approx([196.21, 246.21, 296.21, 442.42, 492.42, 542.42], abs=0.01)
    assert lines["ball"][:6] == pytest.approx([184.78, 204.00, 223.22, 388.78, 408.00, 427.22], abs=0.01)
    assert all(0 < f <= 600.0 for fs in lines.values() for f in fs)


def test_lines_scale_with_speed_and_stop_at_the_top():
    low, high = spectral_lines(_scalars(1000.0), 300.0), spectral_lines(_scalars(3000.0), 900.0)
    for family in low:
        assert np.allclose(np.array(low[family]) * 3.0, high[family][: len(low[family])])
    assert max(f for fs in low.values() for f in fs) <= 300.0


def test_plot_spectra_writes_a_png(tmp_path):
    freqs = np.linspace(0.0, 1000.0, 1001)
    spec = {ch: 1e-3 + np.exp(-((freqs - 153.8) ** 2)) for ch in ("theta_x_ddot", "theta_y_ddot")}
    res = SimpleNamespace(frequencies=freqs, spectra=spec, scalars=_scalars(3000.0))
    out = plot_spectra({"none": res, "skf": res}, tmp_path / "spectra.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
