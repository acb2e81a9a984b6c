"""Spectra from line amplitudes, shared by the torch models (a single network and the ensemble).

A host class provides ``spectral_`` (:class:`~surrogates.targets.SpectralTargets` or None) and
``_spectral_log(features) -> (n, C·K)`` ln line amplitudes; this mixin turns them into spectra on the
dataset's axis.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..targets import SpectralTargets


class SpectralMixin:
    """``predict_spectra`` / ``predict_harmonics`` and the spectral axis, for models with ``spectral_``."""

    @property
    def supports_spectra(self) -> bool:
        return self.is_fitted and self.spectral_ is not None

    @property
    def spectral_channels_(self) -> tuple[str, ...]:
        return self._spectral().channels

    @property
    def frequencies_(self) -> np.ndarray:
        """(M,) [Hz] the frequency axis of :meth:`predict_spectra`."""
        return self._spectral().basis.frequencies

    def _spectral(self) -> SpectralTargets:
        self._check_fitted()
        if self.spectral_ is None:
            raise ValueError("this model was trained without spectra")
        return self.spectral_

    def _spectral_inputs(self, X: Any, extrapolation: str) -> tuple[np.ndarray, np.ndarray]:
        """(ln line amplitudes (n, C·K), base frequency f_b (n,) [Hz]) of validated inputs."""
        spec = self._spectral()
        values, idx = self.feature_spec_.check(X, extrapolation)
        fb = spec.base(dict(zip(self.feature_spec_.inputs, values.T)), n=len(values))
        return self._spectral_log(self.feature_spec_.encode(values, idx)), fb

    def predict_harmonics(self, X: Any, extrapolation: str = "warn") -> tuple[np.ndarray, np.ndarray]:
        """(line amplitudes (n, C, K) in the channel's unit, ball-pass frequency f_b (n,) [Hz]).

        Line k of channel c sits at k·f_b; lines beyond the axis are NaN.
        """
        spec = self._spectral()
        logs, fb = self._spectral_inputs(X, extrapolation)
        amps = np.exp(logs).reshape(len(fb), len(spec.channels), spec.basis.n_harmonics)
        return np.where(spec.basis.valid(fb)[:, None, :], amps, np.nan), fb

    def predict_spectra(self, X: Any, extrapolation: str = "warn") -> np.ndarray:
        """(n, C, M) amplitude spectra of ``spectral_channels_`` on ``frequencies_`` [Hz]."""
        logs, fb = self._spectral_inputs(X, extrapolation)
        return self._spectral().decode(logs, fb)
