"""Model outputs: scalar targets in log space, standardised; spectral line amplitudes likewise.

Vibration amplitudes span many decades with the axial load (physics spec section 9), so every scalar
target is learned as log(y) and every spectral line as log(A_k); both are standardised per output
with the training mean and standard deviation. Targets that are not strictly positive are refused.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from .data import SurrogateData
from .spectra import CHARACTERISTIC_COLUMNS, BaseFrequency, HarmonicBasis, line_orders

DEFAULT_TARGET_PREFIXES = ("rms_", "ptp_")
DEFAULT_SPECTRAL_CHANNELS = ("theta_x_ddot", "theta_y_ddot")
LINE_SETS = ("auto", "characteristic", "harmonics")  # spectral_lines: "auto" = characteristic where the data can


def default_targets(frame: pd.DataFrame) -> tuple[str, ...]:
    """Every ``rms_<channel>`` and ``ptp_<channel>`` column, in the frame's order."""
    names = tuple(c for c in frame.columns if isinstance(c, str) and c.startswith(DEFAULT_TARGET_PREFIXES))
    if not names:
        raise ValueError("the dataset has no rms_* / ptp_* columns to learn; pass targets=[...]")
    return names


def log_targets(frame: pd.DataFrame, names: Sequence[str]) -> np.ndarray:
    """(n, T) natural log of the target columns; each must be finite and > 0."""
    missing = [c for c in names if c not in frame.columns]
    if missing:
        raise ValueError(f"target column(s) {missing} not in the dataset")
    y = frame[list(names)].to_numpy(dtype=np.float64)
    bad = ~(np.isfinite(y) & (y > 0))
    if bad.any():
        c = int(np.flatnonzero(bad.any(axis=0))[0])
        raise ValueError(
            f"target {names[c]!r} has {int(bad[:, c].sum())} value(s) that are not finite and > 0; "
            "targets are learned in log space"
        )
    return np.log(y)


@dataclass(frozen=True)
class Standardizer:
    """z = (v - mean) / std per column; columns with zero spread get std 1."""

    mean: np.ndarray
    std: np.ndarray

    @classmethod
    def fit(cls, v: np.ndarray, mask: np.ndarray | None = None) -> "Standardizer":
        v = np.asarray(v, dtype=np.float64)
        m = np.ones_like(v, dtype=bool) if mask is None else mask
        cnt = np.maximum(m.sum(axis=0), 1)
        w = np.where(m, v, 0.0)
        mean = w.sum(axis=0) / cnt
        var = (np.where(m, v - mean, 0.0) ** 2).sum(axis=0) / cnt
        std = np.sqrt(var)
        return cls(mean, np.where(std > 1e-12, std, 1.0))

    def transform(self, v: np.ndarray) -> np.ndarray:
        return (v - self.mean) / self.std

    def inverse(self, z: np.ndarray) -> np.ndarray:
        return z * self.std + self.mean

    def to_dict(self) -> dict:
        return {"mean": self.mean.tolist(), "std": self.std.tolist()}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Standardizer":
        return cls(np.asarray(d["mean"], dtype=np.float64), np.asarray(d["std"], dtype=np.float64))


@dataclass(frozen=True)
class SpectralTargets:
    """Spectra of ``channels`` as line amplitudes on ``basis``, lines placed by ``base``.

    Flattened target layout: channel-major, (C·K,) with column c·K + (k - 1) = ln A_k of channel c,
    less ln of the channel's ``reference`` scalar (its RMS) where one is given: the head then learns
    the shape of the spectrum, and the level comes from the scalar prediction, which is the more
    accurate of the two (one number against K lines spanning many decades).
    """

    channels: tuple[str, ...]
    basis: HarmonicBasis
    base: BaseFrequency
    reference: tuple[str | None, ...] = ()

    def __post_init__(self):
        if not self.reference:
            object.__setattr__(self, "reference", (None,) * len(self.channels))
        if len(self.reference) != len(self.channels):
            raise ValueError("one reference (or None) per spectral channel")

    @classmethod
    def build(
        cls,
        data: SurrogateData,
        channels: Sequence[str] | None,
        max_harmonics: int,
        scalar_targets: Sequence[str] = (),
        lines: str = "auto",
    ) -> "SpectralTargets":
        """Channels (default θ̈_x, θ̈_y where present); each is referred to its ``rms_<channel>``
        when that is among ``scalar_targets``. ``lines``: "harmonics" the ball-pass harmonics k f_b;
        "characteristic" every line of :func:`~solver.lines.characteristic_lines` (the lowest
        ``max_harmonics`` of them at the lowest speed of the box); "auto" the latter when the dataset
        has the characteristic-frequency columns, else the harmonics."""
        if lines not in LINE_SETS:
            raise ValueError(f"spectral_lines = {lines!r}; allowed: {list(LINE_SETS)}")
        if channels is None:
            channels = [c for c in DEFAULT_SPECTRAL_CHANNELS if c in data.spectra]
            if not channels:
                raise ValueError(
                    f"the dataset has none of the spectra {list(DEFAULT_SPECTRAL_CHANNELS)} "
                    f"(has {sorted(data.spectra)}); pass spectra=False"
                )
        missing = [c for c in channels if c not in data.spectra]
        if missing:
            raise ValueError(f"spectral channel(s) {missing} not in the dataset (has {sorted(data.spectra)})")
        base = BaseFrequency.fit(data)
        have = all(c in data.frame.columns for c in CHARACTERISTIC_COLUMNS)
        if lines == "characteristic" and not have:
            missing = [c for c in CHARACTERISTIC_COLUMNS if c not in data.frame.columns]
            raise ValueError(f"spectral_lines = 'characteristic' needs the dataset columns {missing}")
        if lines != "harmonics" and have:
            fb = data.frame["f_bpfo"].to_numpy(dtype=np.float64)
            scale = base.minimum(data.parameter_ranges) / fb[0]
            names, orders = line_orders(data.frame, float(data.frequencies[-1]), scale)
            basis = HarmonicBasis.for_lines(data.frequencies, names[:max_harmonics], orders[:max_harmonics])
        else:
            basis = HarmonicBasis.for_axis(data.frequencies, base.minimum(data.parameter_ranges), max_harmonics)
        ref = tuple(f"rms_{c}" if f"rms_{c}" in scalar_targets else None for c in channels)
        return cls(tuple(channels), basis, base, ref)

    @property
    def n_outputs(self) -> int:
        return len(self.channels) * self.basis.n_harmonics

    def encode(self, data: SurrogateData) -> tuple[np.ndarray, np.ndarray]:
        """(ln amplitudes less ln reference (n, C·K), 0 where masked; mask (n, C·K) bool)."""
        fb = self.base(data.frame)
        logs, masks = [], []
        for ch, ref in zip(self.channels, self.reference):
            amps = self.basis.encode(data.spectra[ch], fb)
            ok = np.isfinite(amps) & (amps > 0)
            level = log_targets(data.frame, [ref])[:, :1] if ref else 0.0
            logs.append(np.where(ok, np.log(np.where(ok, amps, 1.0)) - level, 0.0))
            masks.append(ok)
        return np.hstack(logs), np.hstack(masks)

    def add_reference(self, logs: np.ndarray, scalar_log: np.ndarray, scalar_names: Sequence[str]) -> np.ndarray:
        """Absolute ln amplitudes (n, C·K) from relative ones and the predicted ln scalars (n, T)."""
        k = self.basis.n_harmonics
        out = np.array(logs, dtype=np.float64, copy=True)
        names = list(scalar_names)
        for c, ref in enumerate(self.reference):
            if ref:
                out[:, c * k : (c + 1) * k] += scalar_log[:, [names.index(ref)]]
        return out

    def decode(self, log_amps: np.ndarray, f_base: np.ndarray) -> np.ndarray:
        """Spectra (n, C, M) on the dataset axis from log amplitudes (n, C·K)."""
        k = self.basis.n_harmonics
        return np.stack(
            [self.basis.decode(np.exp(log_amps[:, c * k : (c + 1) * k]), f_base) for c in range(len(self.channels))],
            axis=1,
        )

    def to_dict(self) -> dict:
        return {
            "channels": list(self.channels),
            "basis": self.basis.to_dict(),
            "base": self.base.to_dict(),
            "reference": list(self.reference),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "SpectralTargets":
        return cls(
            tuple(d["channels"]),
            HarmonicBasis.from_dict(d["basis"]),
            BaseFrequency.from_dict(d["base"]),
            tuple(d.get("reference", ())),
        )
