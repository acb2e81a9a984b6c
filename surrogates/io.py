"""Saving and loading models: a directory with ``config.json`` and the weights, no pickled code.

``config.json`` holds the format version, the architecture name, the hyperparameters and every learned
piece of state that is not an array (feature ranges, target scalers, training history...). Arrays go to
``weights.pt`` (a torch state dict, read back with ``torch.load(weights_only=True)``) for torch models and
to ``weights.npz`` (read with ``allow_pickle=False``) for the scikit-learn baselines. The weights are
written first and ``config.json`` last, each to a temporary name and renamed, so a directory with a
``config.json`` always holds a complete model.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np


class CorruptFileError(ValueError):
    """A saved model's file exists but cannot be read or does not fit; the message names the file."""


FORMAT = "rbs-surrogate"
FORMAT_VERSION = 1
CONFIG_FILE = "config.json"
WEIGHT_FILES = ("weights.pt", "weights.npz")


def json_safe(obj: Any) -> Any:
    """A JSON-serialisable copy: mappings become dicts with str keys, tuples lists, numpy scalars and
    arrays numbers and lists, non-finite floats None, anything else unknown its repr."""
    if isinstance(obj, Mapping):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if obj is None or isinstance(obj, (str, int, float, bool)):
        return obj
    return repr(obj)


def encode_params(value: Any) -> Any:
    """Hyperparameters as JSON: tuples and nested estimators are tagged so they decode exactly."""
    from .models.base import Surrogate

    if isinstance(value, Surrogate):
        return {"__surrogate__": value.architecture, "params": encode_params(value.get_params(deep=False))}
    if isinstance(value, tuple):
        return {"__tuple__": [encode_params(v) for v in value]}
    if isinstance(value, list):
        return [encode_params(v) for v in value]
    if isinstance(value, dict):
        return {str(k): encode_params(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        return value.item()
    return value


def decode_params(value: Any) -> Any:
    from .models.registry import get_architecture

    if isinstance(value, dict):
        if "__tuple__" in value:
            return tuple(decode_params(v) for v in value["__tuple__"])
        if "__surrogate__" in value:
            return get_architecture(value["__surrogate__"])(**decode_params(value["params"]))
        return {k: decode_params(v) for k, v in value.items()}
    if isinstance(value, list):
        return [decode_params(v) for v in value]
    return value


def save_model(model, path: str | os.PathLike) -> Path:
    """Write ``model`` (fitted) into the directory ``path`` (created; an existing model is replaced)."""
    import sklearn
    import torch

    model._check_fitted()
    out = Path(path)
    out.mkdir(parents=True, exist_ok=True)
    state, arrays = model._state()
    fmt = model.weights_format
    weights = f"weights.{fmt}"
    tmp = out / f".{weights}.tmp"
    with open(tmp, "wb") as fh:
        if fmt == "pt":
            torch.save({k: torch.as_tensor(v) for k, v in arrays.items()}, fh)
        else:
            np.savez(fh, **{k: np.asarray(v) for k, v in arrays.items()})
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, out / weights)
    config = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "architecture": model.architecture,
        "weights": weights,
        "params": encode_params(model.get_params(deep=False)),
        "state": state,
        "versions": {"torch": torch.__version__, "scikit-learn": sklearn.__version__, "numpy": np.__version__},
    }
    # fsynced temporary + rename + directory fsync: a config.json on disk always names complete weights
    write_text_atomic(json.dumps(config, indent=1, allow_nan=False), out / CONFIG_FILE)
    return out


def write_text_atomic(text: str, path: Path) -> None:
    """Write via a hidden fsynced temporary, rename over ``path`` and fsync the directory."""
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    try:
        fd = os.open(path.parent, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _read_json_object(path: Path, what: str) -> dict:
    """The JSON object in ``path``; :class:`CorruptFileError` naming the file and what is wrong."""
    raw = path.read_bytes()
    if not raw.strip():
        raise CorruptFileError(f"{path}: the {what} is empty ({len(raw)} bytes)")
    try:
        value = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise CorruptFileError(f"{path}: the {what} is not UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise CorruptFileError(
            f"{path}: the {what} is not valid JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})"
        ) from None
    if not isinstance(value, dict):
        raise CorruptFileError(f"{path}: the {what} holds a JSON {type(value).__name__}, expected an object")
    return value


def read_config(path: str | os.PathLike) -> dict:
    """The parsed ``config.json`` of a saved model, format checked."""
    cfg_path = Path(path) / CONFIG_FILE
    if not cfg_path.exists():
        raise FileNotFoundError(f"no saved model at {os.fspath(path)!r} (no {CONFIG_FILE})")
    config = _read_json_object(cfg_path, "model config")
    if config.get("format") != FORMAT:
        raise ValueError(f"{cfg_path} is not an rbs surrogate config (format={config.get('format')!r})")
    if config.get("format_version") != FORMAT_VERSION:
        raise ValueError(
            f"{cfg_path} has format_version {config.get('format_version')!r}; this version reads {FORMAT_VERSION}"
        )
    return config


def load_model(path: str | os.PathLike):
    """Rebuild a model saved by :func:`save_model`; needs no training data. A file that is unreadable
    or inconsistent raises :class:`CorruptFileError` (a ValueError) naming it."""
    from .models.registry import get_architecture

    config = read_config(path)
    cfg_path = Path(path) / CONFIG_FILE
    for key, kind, what in (
        ("architecture", str, "a string"),
        ("params", dict, "an object"),
        ("state", dict, "an object"),
    ):
        if key not in config:
            raise CorruptFileError(f"{cfg_path}: the model config lacks {key!r}")
        if not isinstance(config[key], kind):
            raise CorruptFileError(f"{cfg_path}: {key} must be {what}, not {type(config[key]).__name__}")
    cls = get_architecture(config["architecture"])
    try:
        model = cls(**decode_params(config["params"]))
    except (TypeError, KeyError, AttributeError) as exc:
        raise CorruptFileError(
            f"{cfg_path}: params do not fit architecture {config['architecture']!r} ({' '.join(str(exc).split())})"
        ) from None
    weights = config.get("weights")
    if weights not in WEIGHT_FILES:
        raise ValueError(
            f"{Path(path) / CONFIG_FILE}: weights = {weights!r} is not allowed; "
            f"expected one of {', '.join(WEIGHT_FILES)} inside the model directory"
        )
    wpath = Path(path) / weights
    if wpath.is_symlink() or not wpath.resolve().parent == Path(path).resolve():
        raise ValueError(f"{wpath}: the weights file must lie in the model directory, not point elsewhere")
    if not wpath.is_file():
        raise FileNotFoundError(f"saved model at {os.fspath(path)!r} lacks its weights file {config['weights']}")
    arrays = _read_weights(wpath)
    try:
        model._set_state(config["state"], arrays)
    except (KeyError, ValueError, TypeError, IndexError, RuntimeError) as exc:
        raise CorruptFileError(
            f"{cfg_path} and {wpath.name} do not make a model: their state does not match "
            f"({type(exc).__name__}: {' '.join(str(exc).split())[:200]})"
        ) from None
    return model


def _read_weights(wpath: Path) -> dict:
    """The arrays of a weights file (no pickle is ever executed); :class:`CorruptFileError` naming the file."""
    import torch

    size = wpath.stat().st_size
    if size == 0:
        raise CorruptFileError(f"{wpath}: the weights file is empty (0 bytes)")
    try:
        if wpath.suffix == ".pt":
            with warnings.catch_warnings():  # torch warns about foreign pickle protocols: the error says it
                warnings.simplefilter("ignore")
                arrays = torch.load(wpath, map_location="cpu", weights_only=True)
        else:
            with np.load(wpath, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
    except Exception as exc:  # noqa: BLE001 - torch's message suggests weights_only=False: never repeat it
        raise CorruptFileError(
            f"{wpath}: not a readable {'torch' if wpath.suffix == '.pt' else 'numpy'} weights "
            f"file ({size} bytes, {type(exc).__name__}); it may be truncated, corrupted or "
            "hold pickled code, which is never loaded; retrain or restore the model"
        ) from None
    if not isinstance(arrays, dict):
        raise CorruptFileError(f"{wpath}: the weights file holds a {type(arrays).__name__}, not named arrays")
    return arrays
