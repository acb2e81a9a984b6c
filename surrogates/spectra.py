"""Order-domain spectrum representation: amplitudes of the ball-pass harmonics, mapped back exactly.

The bearing's varying compliance makes the response periodic at the ball-pass frequency
f_b = Z f_c = BPFO (physics spec sections 8-9), so an amplitude spectrum is a set of lines at k f_b
seen through the solver's Hann window. A line of amplitude A at f0 shows in bin f as
A h((f - f0)/Δf) with the Hann kernel h(x) = |sinc(x) / (1 - x²)| (h(0) = 1, h(±1) = 1/2), for any f0,
on or between bins. So a spectrum is encoded as the K amplitudes A_k (least-squares fit of the kernel
to the bins around each k f_b) and decoded on the dataset's axis by summing the kernels. The peaks
move with speed by construction; a model only has to learn how their heights change.

What the lines do not explain (broadband content, sub-harmonics of a chaotic response) is measured by
:meth:`HarmonicBasis.residual_fraction` and reported, not modelled.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .data import BASE_FREQUENCY_COLUMN, SPEED_COLUMN, SurrogateData

_RATIO_TOL = 1e-9  # relative spread of f_b / f_shaft accepted as "f_b is proportional to speed"


def hann_kernel(x: np.ndarray) -> np.ndarray:
    """Amplitude response of the amplitude-corrected Hann window to a line offset by ``x`` bins."""
    x = np.asarray(x, dtype=np.float64)
    near_one = np.abs(np.abs(x) - 1.0) < 1e-8
    denom = np.where(near_one, 1.0, 1.0 - x * x)
    return np.where(near_one, 0.5, np.abs(np.sinc(x) / denom))


@dataclass(frozen=True)
class HarmonicBasis:
    """Spectrum on the axis f_j = j Δf (j = 0..M-1) as Σ_k A_k h((f_j - k f_b)/Δf), k = 1..K.

    ``fit_half_width``: bins each side of a line used to fit its amplitude; ``kernel_half_width``:
    bins each side over which a line is synthesised (the kernel is below -90 dB beyond 32 bins).
    """

    df: float
    n_bins: int
    n_harmonics: int
    fit_half_width: int = 2
    kernel_half_width: int = 32

    def __post_init__(self):
        if not self.df > 0:
            raise ValueError(f"frequency resolution df={self.df} Hz must be > 0")
        if self.n_bins < 2 or self.n_harmonics < 1:
            raise ValueError(f"need n_bins >= 2 and n_harmonics >= 1, got {self.n_bins}, {self.n_harmonics}")

    @classmethod
    def for_axis(
        cls, frequencies: np.ndarray, min_base_frequency: float, max_harmonics: int = 64, **kw
    ) -> "HarmonicBasis":
        """The basis covering the axis ``frequencies`` (M,) [Hz], uniform from 0, down to ``min_base_frequency``."""
        f = np.asarray(frequencies, dtype=np.float64)
        if f.ndim != 1 or len(f) < 2:
            raise ValueError("the spectra need a frequency axis of at least 2 bins")
        df = f[1] - f[0]
        if abs(f[0]) > 1e-9 * df or np.max(np.abs(np.diff(f) - df)) > 1e-6 * df:
            raise ValueError("the frequency axis must be uniform and start at 0 Hz")
        if not min_base_frequency > 0:
            raise ValueError(f"base frequency {min_base_frequency} Hz must be > 0 (is speed 0 in the range?)")
        k = int(np.floor((f[-1] + 0.5 * df) / min_base_frequency))
        return cls(float(df), len(f), max(1, min(k, max_harmonics)), **kw)

    @property
    def frequencies(self) -> np.ndarray:
        return np.arange(self.n_bins) * self.df

    def to_dict(self) -> dict:
        return {
            "df": self.df,
            "n_bins": self.n_bins,
            "n_harmonics": self.n_harmonics,
            "fit_half_width": self.fit_half_width,
            "kernel_half_width": self.kernel_half_width,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "HarmonicBasis":
        return cls(
            float(d["df"]),
            int(d["n_bins"]),
            int(d["n_harmonics"]),
            int(d["fit_half_width"]),
            int(d["kernel_half_width"]),
        )

    def harmonic_frequencies(self, f_base: np.ndarray) -> np.ndarray:
        """(n, K) [Hz] line frequencies k f_b."""
        return np.asarray(f_base, dtype=np.float64)[:, None] * np.arange(1, self.n_harmonics + 1)

    def valid(self, f_base: np.ndarray) -> np.ndarray:
        """(n, K) bool: the line falls on the axis (its nearest bin is 1..M-1)."""
        centre = np.rint(self.harmonic_frequencies(f_base) / self.df)
        return (centre >= 1) & (centre <= self.n_bins - 1)

    def _window(self, f_base: np.ndarray, half: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Bins (n, K, W) around each line, the kernel there, and which of them lie on the axis."""
        pos = self.harmonic_frequencies(f_base) / self.df  # (n, K) line position [bins]
        centre = np.rint(pos)
        delta = pos - centre  # in [-1/2, 1/2]
        offsets = np.arange(-half, half + 1, dtype=np.float64)
        j = centre[..., None] + offsets  # (n, K, W)
        inside = (j >= 0) & (j <= self.n_bins - 1)
        # h(x) = |sin(pi x)| / |pi x (1 - x^2)| with x = m - delta and |sin(pi (m - delta))| = |sin(pi delta)|:
        # one sine per line instead of one per bin; the removable points use the exact kernel.
        x = offsets - delta[..., None]
        den = np.abs(np.pi * x * (1.0 - x * x))
        special = den < 1e-6
        kern = np.abs(np.sin(np.pi * delta))[..., None] / np.where(special, 1.0, den)
        if special.any():
            kern[special] = hann_kernel(x[special])
        kern = np.where(inside, kern, 0.0)
        return np.clip(j, 0, self.n_bins - 1).astype(np.int64), kern, inside

    def encode(self, spectra: np.ndarray, f_base: np.ndarray) -> np.ndarray:
        """Line amplitudes (n, K) from spectra (n, M); NaN where the line is off the axis."""
        s = np.asarray(spectra, dtype=np.float64)
        if s.ndim != 2 or s.shape[1] != self.n_bins:
            raise ValueError(f"spectra must have shape (n, {self.n_bins}), got {s.shape}")
        j, kern, _ = self._window(f_base, self.fit_half_width)
        vals = np.take_along_axis(s[:, None, :], j.reshape(len(s), -1)[:, None, :], axis=2).reshape(j.shape)
        amps = np.sum(vals * kern, axis=-1) / np.maximum(np.sum(kern * kern, axis=-1), 1e-300)
        return np.where(self.valid(f_base), amps, np.nan)

    def decode(self, amps: np.ndarray, f_base: np.ndarray) -> np.ndarray:
        """Spectra (n, M) from line amplitudes (n, K); NaN amplitudes contribute nothing."""
        a = np.nan_to_num(np.asarray(amps, dtype=np.float64), nan=0.0) * self.valid(f_base)
        j, kern, _ = self._window(f_base, self.kernel_half_width)
        flat = (np.arange(len(a))[:, None, None] * self.n_bins + j).ravel()
        out = np.bincount(flat, weights=(a[..., None] * kern).ravel(), minlength=len(a) * self.n_bins)
        return out.reshape(len(a), self.n_bins)

    def residual_fraction(self, spectra: np.ndarray, f_base: np.ndarray) -> np.ndarray:
        """(n,) share of spectral energy (DC bin excluded) that the lines do not explain."""
        s = np.asarray(spectra, dtype=np.float64)
        rec = self.decode(self.encode(s, f_base), f_base)
        num = np.sum((s[:, 1:] - rec[:, 1:]) ** 2, axis=1)
        return num / np.maximum(np.sum(s[:, 1:] ** 2, axis=1), 1e-300)


@dataclass(frozen=True)
class BaseFrequency:
    """The ball-pass frequency as a function of the inputs: f_b = ratio · n / 60 [Hz], n in r/min.

    The ratio is the bearing's BPFO order Z (1 - γ) / 2, fitted once from the dataset's ``f_bpfo``
    column and checked to be exact; with speed not an input, f_b is the dataset's constant value.
    """

    ratio: float | None = None
    constant: float | None = None

    @classmethod
    def fit(cls, data: SurrogateData) -> "BaseFrequency":
        frame = data.frame
        if BASE_FREQUENCY_COLUMN not in frame.columns:
            raise ValueError(f"spectral targets need the {BASE_FREQUENCY_COLUMN!r} column (ball-pass frequency, Hz)")
        fb = frame[BASE_FREQUENCY_COLUMN].to_numpy(dtype=np.float64)
        if SPEED_COLUMN in data.inputs:
            shaft = frame[SPEED_COLUMN].to_numpy(dtype=np.float64) / 60.0
            if np.any(shaft <= 0):
                raise ValueError("spectral targets need a shaft speed > 0 r/min in every case")
            r = fb / shaft
            if np.ptp(r) > _RATIO_TOL * np.mean(r):
                raise ValueError(
                    "f_bpfo is not proportional to speed in this dataset (a bearing geometry "
                    "parameter is swept?); the order-domain spectra need a fixed BPFO order. "
                    "Train with spectra=False"
                )
            return cls(ratio=float(np.mean(r)))
        if np.ptp(fb) > _RATIO_TOL * np.mean(fb):
            raise ValueError("f_bpfo varies although speed is not an input; cannot place the spectral lines")
        return cls(constant=float(np.mean(fb)))

    def __call__(self, values: Mapping[str, np.ndarray] | Any, n: int | None = None) -> np.ndarray:
        """(n,) base frequency [Hz] for a frame/mapping of inputs holding ``operating.speed_rpm``."""
        if self.ratio is not None:
            return self.ratio * np.asarray(values[SPEED_COLUMN], dtype=np.float64) / 60.0
        return np.full(len(values) if n is None else n, float(self.constant))

    def minimum(self, ranges: Mapping[str, tuple[float, float]]) -> float:
        """Lowest f_b [Hz] inside the declared ranges."""
        if self.ratio is not None:
            return self.ratio * ranges[SPEED_COLUMN][0] / 60.0
        return float(self.constant)

    def to_dict(self) -> dict:
        return {"ratio": self.ratio, "constant": self.constant}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "BaseFrequency":
        return cls(d.get("ratio"), d.get("constant"))
