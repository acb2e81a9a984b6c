"""Surrogates of the rotor–bearing physics: torch models of RMS/PTP and spectra, baselines, evaluation.

Typical use::

    from surrogates import load_dataset, make_model, load_model
    data = load_dataset("data/default")                 # through rbs_data.read_dataset
    model = make_model("ensemble").fit(data)
    model.save("models/ens")
    model = load_model("models/ens")
    model.predict(frame)                               # (n, T) RMS/PTP in physical units
    model.predict_spectra(frame)                       # (n, C, M) on model.frequencies_

See docs/surrogates.md.
"""

from .data import SurrogateData, as_surrogate_data, concat, from_arrays, load_dataset
from .features import ExtrapolationWarning, FeatureSpec
from .io import load_model, save_model
from .models import (
    EnsembleSurrogate,
    GPSurrogate,
    HGBSurrogate,
    MLPSurrogate,
    NotFittedError,
    Surrogate,
    available_architectures,
    get_architecture,
    make_model,
)

__all__ = [
    "SurrogateData",
    "as_surrogate_data",
    "concat",
    "from_arrays",
    "load_dataset",
    "ExtrapolationWarning",
    "FeatureSpec",
    "load_model",
    "save_model",
    "EnsembleSurrogate",
    "GPSurrogate",
    "HGBSurrogate",
    "MLPSurrogate",
    "NotFittedError",
    "Surrogate",
    "available_architectures",
    "get_architecture",
    "make_model",
]
