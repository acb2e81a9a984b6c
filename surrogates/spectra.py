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

Line sets (issue 12.5). Under the realistic parameter sets the spectra also carry the 1x line
(unbalance), the cage line and its harmonics (ball-diameter variation) and the waviness tones
(physics-spec-realism section 2.3): :func:`characteristic_lines` derives every such line from the
case's characteristic frequencies (:meth:`solver.geometry.BearingConstants.characteristic_frequencies`,
the dataset's ``f_shaft``, ``f_cage``, ``f_bpfo``, ``f_bpfi``, ``f_ball_spin`` columns). All of them are
fixed multiples of the shaft speed, so a basis holds them as ``orders`` relative to f_b = BPFO and they
move with speed as the harmonics do. Lines of a set can lie close to each other (at low speed within a
bin): their amplitudes are then fitted jointly (least squares over the bins around every line, with
a small ridge :data:`LINE_RIDGE`), so two lines in one bin share its content instead of both taking it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from solver.lines import CHARACTERISTIC_COLUMNS, characteristic_lines

from .data import BASE_FREQUENCY_COLUMN, SPEED_COLUMN, SurrogateData

_RATIO_TOL = 1e-9  # relative spread of f_b / f_shaft accepted as "f_b is proportional to speed"
LINE_RIDGE = 1e-6  # ridge of the joint line fit, relative to the mean diagonal of the normal matrix [-]
LINE_RATIO_TOL = 1e-6  # relative spread of f_x / f_bpfo accepted as one bearing geometry [-]
ORDER_DIGITS = 12  # significant digits of a line order (its round-off over the rows is ~1e-16)
_FIT_ELEMENTS = 2**22  # elements of one block of the joint fit's dense (cases, lines, bins) design matrix


def line_orders(
    frame, max_frequency_at_min_speed: float, speed_scale: float
) -> tuple[tuple[str, ...], tuple[float, ...]]:
    """(names, orders relative to f_bpfo) of the characteristic lines of a dataset ``frame`` holding
    :data:`CHARACTERISTIC_COLUMNS`; each ratio f_x / f_bpfo must be the same in every case (one
    bearing geometry). ``speed_scale`` = (lowest f_bpfo of the box) / (f_bpfo of the first case): the
    set is the one that covers the axis (up to ``max_frequency_at_min_speed`` [Hz]) at the lowest speed."""
    fo = frame["f_bpfo"].to_numpy(dtype=np.float64)
    ratios = {}
    for c in CHARACTERISTIC_COLUMNS:
        r = frame[c].to_numpy(dtype=np.float64) / fo
        if np.ptp(r) > LINE_RATIO_TOL * max(abs(float(np.mean(r))), 1e-300):
            raise ValueError(f"{c} / f_bpfo varies over the dataset (a bearing geometry parameter is swept?)")
        ratios[c] = float(np.mean(r))
    f_min = {c: ratios[c] * fo[0] * speed_scale for c in CHARACTERISTIC_COLUMNS}
    lines = characteristic_lines(f_min, max_frequency_at_min_speed)
    base = f_min["f_bpfo"]
    # orders rounded to ORDER_DIGITS: the same bearing gives the same basis whatever rows it is fitted on
    return tuple(n for n, _ in lines), tuple(float(f"{f / base:.{ORDER_DIGITS}g}") for _, f in lines)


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
    orders: tuple[float, ...] = ()
    line_names: tuple[str, ...] = ()

    def __post_init__(self):
        if not self.df > 0:
            raise ValueError(f"frequency resolution df={self.df} Hz must be > 0")
        if self.n_bins < 2 or self.n_harmonics < 1:
            raise ValueError(f"need n_bins >= 2 and n_harmonics >= 1, got {self.n_bins}, {self.n_harmonics}")
        if self.orders and len(self.orders) != self.n_harmonics:
            raise ValueError(f"{len(self.orders)} line orders for n_harmonics = {self.n_harmonics}")
        if self.line_names and len(self.line_names) != self.n_harmonics:
            raise ValueError(f"{len(self.line_names)} line names for n_harmonics = {self.n_harmonics}")

    @classmethod
    def for_lines(
        cls, frequencies: np.ndarray, names: tuple[str, ...], orders: tuple[float, ...], **kw
    ) -> "HarmonicBasis":
        """The basis of a line set on the axis ``frequencies`` (M,) [Hz]: line l at ``orders[l]`` f_b."""
        f = np.asarray(frequencies, dtype=np.float64)
        base = cls.for_axis(f, 1.0, 1, **kw)
        if not orders:
            raise ValueError("a line set needs at least one line")
        half = (base.fit_half_width, base.kernel_half_width)
        return cls(base.df, base.n_bins, len(orders), *half, tuple(orders), tuple(names))

    @property
    def line_orders(self) -> np.ndarray:
        """(K,) line frequency / f_b: the orders of the line set, or 1..K (the ball-pass harmonics)."""
        return np.asarray(self.orders, dtype=np.float64) if self.orders else np.arange(1, self.n_harmonics + 1.0)

    @property
    def names(self) -> tuple[str, ...]:
        return self.line_names or tuple(f"bpfo{k}" for k in range(1, self.n_harmonics + 1))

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
            **({"orders": list(self.orders), "line_names": list(self.line_names)} if self.orders else {}),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "HarmonicBasis":
        return cls(
            float(d["df"]),
            int(d["n_bins"]),
            int(d["n_harmonics"]),
            int(d["fit_half_width"]),
            int(d["kernel_half_width"]),
            tuple(float(v) for v in d.get("orders", ())),
            tuple(d.get("line_names", ())),
        )

    def harmonic_frequencies(self, f_base: np.ndarray) -> np.ndarray:
        """(n, K) [Hz] line frequencies (k f_b, or the line set's orders times f_b)."""
        return np.asarray(f_base, dtype=np.float64)[:, None] * self.line_orders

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
        if self.orders:
            return np.where(self.valid(f_base), self._joint_fit(s, f_base), np.nan)
        j, kern, _ = self._window(f_base, self.fit_half_width)
        vals = np.take_along_axis(s[:, None, :], j.reshape(len(s), -1)[:, None, :], axis=2).reshape(j.shape)
        amps = np.sum(vals * kern, axis=-1) / np.maximum(np.sum(kern * kern, axis=-1), 1e-300)
        return np.where(self.valid(f_base), amps, np.nan)

    def _joint_fit(self, s: np.ndarray, f_base: np.ndarray) -> np.ndarray:
        """(n, K) amplitudes of all lines fitted together: least squares of the windowed kernels (the
        bins within ``fit_half_width`` of each line) against the spectrum, ridge :data:`LINE_RIDGE`."""
        n, k = len(s), self.n_harmonics
        out = np.empty((n, k))
        chunk = max(1, _FIT_ELEMENTS // (k * self.n_bins))
        for a in range(0, n, chunk):
            b = min(n, a + chunk)
            j, kern, _ = self._window(f_base[a:b], self.fit_half_width)
            H = np.zeros((b - a, k, self.n_bins))
            rows = np.arange(b - a)[:, None, None]
            cols = np.arange(k)[None, :, None]
            np.add.at(H, (rows, cols, j), kern * self.valid(f_base[a:b])[..., None])
            G = H @ H.transpose(0, 2, 1)
            ridge = LINE_RIDGE * np.maximum(np.trace(G, axis1=1, axis2=2) / k, 1e-300)
            G += ridge[:, None, None] * np.eye(k)
            rhs = (H @ s[a:b, :, None])[..., 0]
            out[a:b] = np.linalg.solve(G, rhs[..., None])[..., 0]
        return out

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
