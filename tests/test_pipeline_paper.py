"""Paper reproduction: study sweeps, claim verdicts on hand-made results, the summary; the real run is slow."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
import pytest

from pipelines.paper import MODELS, STATS, Claim, evaluate_claims, render_summary, study_sweep


@dataclass
class FakeResult:
    scalars: dict
    signals: dict
    frequencies: np.ndarray


def case(values: dict, peak: float = 153.0, bpfo: float = 153.3) -> dict:
    """Results at the paper's case: RMS/PTP ``values[model]`` for every statistic, one waveform shape."""
    t = np.linspace(0, 0.1, 2001)
    shape = np.sin(2 * np.pi * bpfo * t)
    out = {}
    for m, v in values.items():
        sc = {s: v for s in STATS}
        sc.update(
            peak_amp_theta_x_ddot=v / 2,
            peak_amp_theta_y_ddot=v / 2,
            f_bpfo=bpfo,
            peak_freq_theta_x_ddot=peak,
            peak_freq_theta_y_ddot=peak,
        )
        out[m] = FakeResult(sc, {"time": t, "theta_x_ddot": v * shape}, np.arange(0.0, 1001.0))
    return out


def frame(column: str, points, value) -> pd.DataFrame:
    rows = [{"friction_model": m, column: p, **{s: value(m, p) for s in STATS}} for m in MODELS for p in points]
    return pd.DataFrame(rows)


K = {"none": 0.0, "palmgren": 0.01, "skf": 0.02, "analytical": 0.03}


@pytest.fixture()
def claims():
    c = case({"none": 4.0, "analytical": 3.0, "palmgren": 2.5, "skf": 2.0})
    # speed: grows with n; friction lowers below 2000 r/min and raises above, more for larger k
    speed = frame(
        "operating.speed_rpm", np.arange(1000.0, 4001.0, 500.0), lambda m, n: n / 1000 * (1 + K[m] * (n - 2000) / 1000)
    )
    # load: grows with F_x, friction raises it, spread grows with load
    load = frame("operating.force_x", np.arange(25.0, 101.0, 25.0), lambda m, f: f * (1 + K[m] * f / 25))
    return {x.id: x for x in evaluate_claims(c, speed, load)}


def test_case_claims(claims):
    assert claims["fig2-none-largest"].verdict == "agrees" and claims["fig2-none-largest"].total == 12
    assert claims["fig2-order"].verdict == "agrees"  # analytical 3 > Palmgren 2.5 > SKF 2
    assert claims["fig2-waveform"].verdict == "agrees"  # identical shapes: correlation 1
    assert claims["fig2-amplitude"].verdict == "agrees"  # (4 - 2) / 2 = 100 % >= 20 %
    assert claims["fig3-peak"].verdict == "agrees"  # |153 - 153.3| <= 1 Hz bin
    assert claims["fig3-frequency"].verdict == "agrees"
    assert claims["fig3-amplitudes"].verdict == "agrees"  # peak amplitudes rank as the RMS
    assert claims["fig3-closer"].verdict == "agrees"  # peaks: |1.5 - 1.25| < |1.5 - 1|
    assert claims["magnitude"].verdict == "agrees"  # 2-4 rad/s² within a decade


def test_speed_claims(claims):
    assert claims["fig4-increase"].verdict == "agrees"
    assert claims["fig4-low"].verdict == "agrees" and claims["fig4-low"].total == 2 * 4 * 3  # 1000, 1500 r/min
    assert claims["fig4-high"].verdict == "agrees"
    # at 3000 r/min: analytical > skf > palmgren > none, the opposite of the paper's ranking
    assert claims["fig4-order-3000"].verdict == "disagrees"
    assert "3000 r/min: analytical > SKF > Palmgren > no friction" in claims["fig4-order-3000"].measured
    assert claims["fig4-order-1000"].verdict == "disagrees"  # none > palmgren > skf > analytical here
    assert claims["fig4-spread"].verdict == "disagrees"  # the spread vanishes at 2000 r/min
    # |a - p| = 0.02 x, |a - s| = 0.01 x: analytical is closer to SKF at every speed but 2000 (ties)
    assert claims["fig4-closer"].verdict == "disagrees"


def test_load_claims(claims):
    assert claims["fig5-increase"].verdict == "agrees"
    assert claims["fig5-above"].verdict == "agrees"
    assert claims["fig5-order-large"].verdict == "agrees"  # analytical > skf > palmgren > none
    assert claims["fig5-order-small"].verdict == "disagrees"  # the paper has SKF first at 25-50 N
    assert claims["fig5-spread"].verdict == "agrees"
    assert claims["fig5-closer-large"].verdict == "agrees"
    assert claims["fig5-closer-small"].verdict == "disagrees"


def test_verdict_words():
    assert Claim("x", "f", "p", "m", 3, 3).verdict == "agrees"
    assert Claim("x", "f", "p", "m", 0, 3).verdict == "disagrees"
    assert Claim("x", "f", "p", "m", 1, 3).verdict == "partly (1/3)"


def test_summary_table_and_honest_magnitude():
    c = case({"none": 7.7e-7, "analytical": 7.5e-7, "palmgren": 7.0e-7, "skf": 7.6e-7}, peak=154.0, bpfo=153.79)
    speed = frame("operating.speed_rpm", np.arange(1000.0, 4001.0, 500.0), lambda m, n: 1e-7 * n / 1000)
    load = frame("operating.force_x", np.arange(25.0, 101.0, 25.0), lambda m, f: 1e-8 * f)
    claims = evaluate_claims(c, speed, load)
    assert {x.id: x for x in claims}["magnitude"].verdict == "disagrees"
    text = render_summary(
        claims, c, "fast", {"speed": study_sweep("paper_speed", "fast"), "load": study_sweep("paper_load", "fast")}
    )
    rows = [line for line in text.splitlines() if line.startswith("| ") and line[2].isdigit()]
    assert len(rows) == len(claims) == 24
    assert all(line.count(" | ") == 4 for line in rows)  # no stray pipes inside cells
    n = sum(x.held == x.total for x in claims)
    assert f"**{n} of 24 claims agree fully.**" in text and "six orders of magnitude" in text


def test_study_sweeps():
    s = study_sweep("paper_speed", "fast")
    assert s.settings_preset == "fast" and s.n_cases() == 124 and s.name == "paper_speed-fast"
    assert study_sweep("paper_load", "paper").settings.dt == 1e-5
    with pytest.raises(ValueError, match="preset = 'slow' is not allowed; expected one of fast, paper"):
        study_sweep("paper_speed", "slow")


@pytest.mark.slow
def test_reproduce_paper_fast_preset(tmp_path):
    """The real studies with the fast preset (about a minute on 2 cores)."""
    from pipelines.paper import reproduce_paper

    s = reproduce_paper(tmp_path, "fast", progress=False)
    for f in (
        "figure2_time_signals.png",
        "figure3_spectra.png",
        "figure4_speed.png",
        "figure5_load.png",
        "summary.md",
        "claims.json",
    ):
        assert (tmp_path / f).is_file()
    claims = {c["id"]: c for c in s["claims"]}
    assert claims["fig3-peak"]["verdict"] == "agrees"  # the dominant peak is BPFO (spec section 8)
    assert claims["magnitude"]["verdict"] == "disagrees"  # spec section 9: ~1e-6 rad/s²
