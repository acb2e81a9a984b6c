"""MLflow tracking: store set-up, reproducibility metadata, the surrogate as a pyfunc model, the
registry (versions, the champion alias) and :func:`resolve_model` for ``rbs predict --model URI``.

The only module of the project that imports MLflow besides the CLI commands. The store defaults to
SQLite in the working directory (``sqlite:///<cwd>/mlflow.db``) with artifacts in ``<cwd>/mlruns``;
``MLFLOW_TRACKING_URI`` or an explicit ``tracking_uri`` (e.g. ``http://host:5000``) points it at a
server instead. A server is first asked to answer within :data:`TRACKING_TIMEOUT_S` seconds
(``RBS_TRACKING_TIMEOUT`` or ``--tracking-timeout`` overrides it), so an unreachable one fails in
seconds with one line instead of after MLflow's minutes of retries.

Logged surrogates are MLflow models from code (:mod:`pipelines.pyfunc_model`): no pickle is written,
and loading one runs that file's code, which only reads the saved surrogate's JSON and weights.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import platform
import shutil
import socket
import subprocess
import sys
import tempfile
import warnings
from collections.abc import Iterable, Mapping
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

DB_FILE = "mlflow.db"
ARTIFACT_DIR = "mlruns"
PYFUNC_ARTIFACT = "surrogate"  # key of the saved surrogate directory inside the pyfunc model
FINGERPRINT_TAG = "rbs.model_fingerprint"
LIBRARIES = ("numpy", "scipy", "numba", "pandas", "pyarrow", "torch", "scikit-learn", "mlflow", "dask", "matplotlib")
_MODEL_URI_SCHEMES = ("models:/", "runs:/", "mlflow-artifacts:/")
TRACKING_TIMEOUT_S = 10.0  # default wait for a tracking server to answer [s]
TRACKING_TIMEOUT_ENV = "RBS_TRACKING_TIMEOUT"
HTTP_RETRIES = 1  # MLflow's HTTP retries once the server has answered
MODEL_CODE = Path(__file__).with_name("pyfunc_model.py")


def tracking_timeout(timeout: float | None = None) -> float:
    """Seconds to wait for a tracking server: ``timeout``, else ``$RBS_TRACKING_TIMEOUT``, else the default."""
    from rbs_data.backends import seconds_setting

    return seconds_setting(timeout, TRACKING_TIMEOUT_ENV, TRACKING_TIMEOUT_S, "--tracking-timeout")


def check_server(uri: str, timeout: float | None = None) -> None:
    """For an ``http(s)://`` tracking URI: connect to the server within ``timeout`` seconds (see
    :func:`tracking_timeout`) or raise ConnectionError saying what was waited for; then bound
    MLflow's own HTTP timeout and retries the same way (unless the user set them). Other URIs: no-op."""
    from urllib.parse import urlsplit

    if not uri.startswith(("http://", "https://")):
        return
    wait = tracking_timeout(timeout)
    parts = urlsplit(uri)
    host = parts.hostname or "localhost"
    port = parts.port or (443 if parts.scheme == "https" else 80)
    if sys.stderr.isatty():
        print(f"waiting up to {wait:g} s for the MLflow tracking server {uri}", file=sys.stderr)
    try:
        with socket.create_connection((host, port), timeout=wait):
            pass
    except OSError as exc:
        why = "timed out" if isinstance(exc, TimeoutError) else (exc.strerror or type(exc).__name__).lower()
        raise ConnectionError(
            f"MLflow tracking server {uri} did not answer within {wait:g} s ({why}); "
            f"check the address, or wait longer with --tracking-timeout / "
            f"${TRACKING_TIMEOUT_ENV}"
        ) from None
    os.environ.setdefault("MLFLOW_HTTP_REQUEST_TIMEOUT", str(max(1, math.ceil(wait))))
    os.environ.setdefault("MLFLOW_HTTP_REQUEST_MAX_RETRIES", str(HTTP_RETRIES))


# --------------------------------------------------------------------------- store


def default_tracking_uri(workdir: "str | Path | None" = None) -> str:
    """``MLFLOW_TRACKING_URI`` if set, else a SQLite store ``mlflow.db`` in ``workdir`` (default: cwd)."""
    env = os.environ.get("MLFLOW_TRACKING_URI")
    if env:
        return env
    root = Path(workdir or os.getcwd()).resolve()
    return f"sqlite:///{root / DB_FILE}"


def configure(tracking_uri: str | None = None, experiment: str = "rbs", workdir: "str | Path | None" = None) -> str:
    """Point MLflow at ``tracking_uri`` (default :func:`default_tracking_uri`) and select (create if
    needed) ``experiment``; returns its id. With a local SQLite store, artifacts go to
    ``<workdir>/mlruns`` (the sqlite file sits beside it); a server keeps its own artifact root."""
    import mlflow

    uri = tracking_uri or default_tracking_uri(workdir)
    check_server(uri)
    os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")
    mlflow.set_tracking_uri(uri)
    mlflow.set_registry_uri(uri)
    exp = mlflow.get_experiment_by_name(experiment)
    if exp is None:
        location = None
        if uri.startswith("sqlite:"):
            db = Path(uri[len("sqlite:///") :]) if uri.startswith("sqlite:///") else Path(workdir or os.getcwd())
            location = (db.parent / ARTIFACT_DIR).resolve().as_uri()
        exp_id = mlflow.create_experiment(experiment, artifact_location=location)
    else:
        if exp.lifecycle_stage == "deleted":
            raise ValueError(
                f"MLflow experiment {experiment!r} is deleted in {uri}; restore it "
                "(mlflow experiments restore) or choose another experiment name"
            )
        exp_id = exp.experiment_id
    mlflow.set_experiment(experiment_id=exp_id)
    return exp_id


# --------------------------------------------------------------------------- reproducibility


def git_commit(path: "str | Path | None" = None) -> tuple[str | None, bool | None]:
    """(HEAD commit, working tree dirty?) of the git checkout holding ``path`` (default: this
    package); (None, None) outside a checkout or without git."""
    cwd = Path(path) if path is not None else Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return None, None
        status = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=10,
        )
        return head.stdout.strip(), bool(status.stdout.strip()) if status.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None, None


def library_versions(names: Iterable[str] = LIBRARIES) -> dict[str, str]:
    """Installed versions of ``names`` ("not installed" when absent)."""
    out = {}
    for n in names:
        try:
            out[n] = metadata.version(n)
        except metadata.PackageNotFoundError:
            out[n] = "not installed"
    return out


def reproducibility_info() -> dict[str, Any]:
    """Everything needed to trace and repeat a run: package and solver version, git commit,
    Python, platform and library versions."""
    import solver

    try:
        rbs_version = metadata.version("rbs")
    except metadata.PackageNotFoundError:
        rbs_version = "not installed"
    commit, dirty = git_commit()
    return {
        "rbs_version": rbs_version,
        "solver_version": solver.SOLVER_VERSION,
        "git_commit": commit or "none",
        "git_dirty": "unknown" if dirty is None else str(dirty).lower(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        **{f"lib.{k}": v for k, v in library_versions().items()},
    }


def pip_requirements() -> list[str]:
    """Pinned requirements of a logged surrogate model (the ``rbs`` package itself is not on PyPI)."""
    return [
        f"{k}=={v}"
        for k, v in library_versions(("numpy", "pandas", "scipy", "torch", "scikit-learn", "mlflow", "pyarrow")).items()
        if v != "not installed"
    ]


# --------------------------------------------------------------------------- metrics and inputs


def log_step_metrics(
    history: Iterable[Mapping[str, Any]], prefix: str = "", step_key: str = "epoch", run_id: str | None = None
) -> int:
    """Log a training history (one mapping per step, e.g. {"epoch", "train_loss", "val_loss_scalar"})
    as step metrics of the active (or given) run, in batches; returns the number of values logged."""
    import time

    import mlflow
    from mlflow.entities import Metric

    run_id = run_id or mlflow.active_run().info.run_id
    now = int(time.time() * 1000)
    batch: list = []
    n = 0
    client = mlflow.MlflowClient()
    for row in history:
        step = int(row[step_key])
        for k, v in row.items():
            if k == step_key or v is None or not np.isfinite(v):
                continue
            batch.append(Metric(f"{prefix}{k}", float(v), now, step))
            if len(batch) == 1000:
                client.log_batch(run_id, metrics=batch)
                n += len(batch)
                batch = []
    if batch:
        client.log_batch(run_id, metrics=batch)
        n += len(batch)
    return n


def log_dataset(frame, path: "str | Path", name: str, context: str, digest: str) -> None:
    """Log a dataset as an MLflow dataset input of the active run: its frame (scalars only),
    source = the dataset directory, ``digest`` = the rbs content digest."""
    import mlflow
    import mlflow.data

    with warnings.catch_warnings():
        # A local directory "can be interpreted in multiple ways" by MLflow's source registry; it is one.
        warnings.filterwarnings("ignore", message="The specified dataset source", category=UserWarning)
        ds = mlflow.data.from_pandas(frame, source=str(Path(path).resolve()), name=name, digest=digest)
    mlflow.log_input(ds, context=context)


def frame_digest(frame, columns: Iterable[str]) -> str:
    """sha256 (16 hex) of the given columns of ``frame`` in row order (values as float64 / str)."""
    h = hashlib.sha256()
    for c in columns:
        h.update(c.encode())
        col = frame[c]
        if col.dtype.kind in "fiub":
            h.update(np.ascontiguousarray(col.to_numpy(dtype=np.float64)).tobytes())
        else:
            h.update("\x1f".join(map(str, col.tolist())).encode())
    return h.hexdigest()[:16]


# --------------------------------------------------------------------------- the pyfunc model

try:
    import mlflow.pyfunc as _pyfunc

    _PythonModel = _pyfunc.PythonModel
except Exception:  # pragma: no cover - mlflow is a dependency; keep import errors out of the CLI path
    _PythonModel = object


class SurrogatePyfunc(_PythonModel):
    """MLflow pyfunc wrapper of a saved surrogate directory (the ``surrogate`` artifact).

    ``predict(frame)`` takes the model's input columns (dotted parameter paths plus
    ``friction_model``) and returns one column per target in its physical unit. Params:
    ``extrapolation`` ("warn", "error" or "ignore").
    """

    # MLflow would wrap ``predict`` for type-hint validation and warn that it has no hints; the
    # signature logged with the model validates the inputs instead.
    _skip_type_hint_validation = True

    def load_context(self, context) -> None:
        from surrogates import load_model

        self.model = load_model(context.artifacts[PYFUNC_ARTIFACT])

    def predict(self, context, model_input, params: dict | None = None):
        extrapolation = (params or {}).get("extrapolation", "warn")
        return self.model.predict_frame(model_input, extrapolation=extrapolation)


def log_surrogate(
    model, model_dir: "str | Path", input_example, name: str = "model", tags: Mapping[str, str] | None = None
):
    """Log the surrogate saved in ``model_dir`` as a pyfunc model of the active run, with a
    signature inferred from ``input_example`` (a DataFrame of inputs) and its prediction.
    Returns MLflow's ``ModelInfo`` (``model_uri``, ``model_id``)."""
    import mlflow
    from mlflow.models import infer_signature

    example = input_example.reset_index(drop=True)
    output = model.predict_frame(example, extrapolation="ignore")
    signature = infer_signature(example, output, params={"extrapolation": "warn"})
    # Models from code: MLflow stores pipelines/pyfunc_model.py instead of a cloudpickle of the wrapper.
    return mlflow.pyfunc.log_model(
        name=name,
        python_model=str(MODEL_CODE),
        artifacts={PYFUNC_ARTIFACT: str(model_dir)},
        signature=signature,
        input_example=example,
        pip_requirements=pip_requirements(),
        tags=dict(tags or {}),
    )


# --------------------------------------------------------------------------- registry


def find_version(name: str, fingerprint: str):
    """The registered version of ``name`` tagged with ``fingerprint`` (the newest), or None."""
    import mlflow

    client = mlflow.MlflowClient()
    try:
        versions = client.search_model_versions(f"name = '{name}'")
    except Exception:  # noqa: BLE001 - no such model yet
        return None
    hits = [v for v in versions if (v.tags or {}).get(FINGERPRINT_TAG) == fingerprint]
    return max(hits, key=lambda v: int(v.version)) if hits else None


def register(model_uri: str, name: str, fingerprint: str, tags: Mapping[str, str]) -> tuple[Any, bool]:
    """Register ``model_uri`` as a version of ``name`` unless a version with the same model
    ``fingerprint`` exists (the same data, architecture, parameters and seeds give the same model):
    (version, created?)."""
    import mlflow

    existing = find_version(name, fingerprint)
    if existing is not None:
        return existing, False
    client = mlflow.MlflowClient()
    mv = mlflow.register_model(model_uri, name, tags={FINGERPRINT_TAG: fingerprint, **dict(tags)})
    client.set_registered_model_tag(name, "rbs.kind", "surrogate")
    return client.get_model_version(name, mv.version), True


def champion(name: str, alias: str = "champion"):
    """The version holding ``alias``, or None."""
    import mlflow

    try:
        return mlflow.MlflowClient().get_model_version_by_alias(name, alias)
    except Exception:  # noqa: BLE001 - MlflowException when the alias or model does not exist
        return None


def promote_if_better(
    name: str, version: str, metric: str, value: float, higher_is_better: bool, alias: str = "champion"
) -> dict[str, Any]:
    """Give ``version`` the ``alias`` if it beats the current holder on ``metric`` (read from the
    holder's ``rbs.metric.<metric>`` tag) or nobody holds it. Ties keep the current holder.
    Returns {"alias", "version" (the holder afterwards), "previous", "changed", "reason"}."""
    import mlflow

    client = mlflow.MlflowClient()
    current = champion(name, alias)
    if current is not None and str(current.version) == str(version):
        return {
            "alias": alias,
            "version": str(version),
            "previous": str(version),
            "changed": False,
            "reason": "already the champion",
        }
    old = None
    if current is not None:
        raw = (current.tags or {}).get(f"rbs.metric.{metric}")
        old = float(raw) if raw is not None else None
    better = (
        current is None or old is None or not np.isfinite(old) or (value > old if higher_is_better else value < old)
    )
    if better:
        client.set_registered_model_alias(name, alias, str(version))
        why = (
            "no champion yet"
            if current is None
            else f"{metric} {value:.6g} beats version {current.version}'s {old:.6g}"
            if old is not None
            else f"version {current.version} has no {metric}"
        )
        return {
            "alias": alias,
            "version": str(version),
            "previous": None if current is None else str(current.version),
            "changed": True,
            "reason": why,
        }
    return {
        "alias": alias,
        "version": str(current.version),
        "previous": str(current.version),
        "changed": False,
        "reason": f"{metric} {value:.6g} does not beat version {current.version}'s {old:.6g}",
    }


# --------------------------------------------------------------------------- resolving model URIs


def resolve_model(
    uri: "str | Path", dst: "str | Path | None" = None, tracking_uri: str | None = None, timeout: float | None = None
) -> Path:
    """A local directory holding a saved surrogate (``surrogates.load_model`` reads it).

    ``uri``: ``models:/NAME@ALIAS``, ``models:/NAME/VERSION``, ``runs:/RUN_ID/PATH`` or another
    MLflow artifact URI (downloaded to ``dst``, default a temporary directory), a local MLflow model
    directory (one with an ``MLmodel`` file), or a saved surrogate directory (returned as is).
    ``tracking_uri``: the store to resolve against (default :func:`default_tracking_uri`); a server
    must answer within ``timeout`` seconds (:func:`tracking_timeout`). A temporary directory is the
    caller's to remove: :func:`resolved_model` does that. Raises FileNotFoundError for a path that
    holds neither, ValueError for a URI MLflow cannot find, ConnectionError for a server that does not answer.
    """
    text = str(uri)
    if text.startswith(_MODEL_URI_SCHEMES):
        import mlflow
        from mlflow.exceptions import MlflowException

        store = tracking_uri or default_tracking_uri()
        check_server(store, timeout)
        os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")
        mlflow.set_tracking_uri(store)
        mlflow.set_registry_uri(store)
        made = dst is None
        target = Path(tempfile.mkdtemp(prefix="rbs-model-")) if made else Path(dst)
        target.mkdir(parents=True, exist_ok=True)
        try:
            local = mlflow.artifacts.download_artifacts(artifact_uri=text, dst_path=str(target))
            return _surrogate_dir(Path(local), text)
        except MlflowException as exc:
            if made:
                shutil.rmtree(target, ignore_errors=True)
            raise ValueError(
                f"cannot resolve model {text!r} in {mlflow.get_tracking_uri()}: {one_line(exc.message)}"
            ) from None
        except BaseException:
            if made:
                shutil.rmtree(target, ignore_errors=True)
            raise
    path = Path(text).expanduser()
    if not path.exists():
        raise FileNotFoundError(
            f"no model at {text!r}: give a saved surrogate directory, an MLflow model "
            "directory or a models:/NAME@ALIAS, models:/NAME/VERSION or runs:/ URI"
        )
    return _surrogate_dir(path, text)


@contextmanager
def resolved_model(uri: "str | Path", tracking_uri: str | None = None, timeout: float | None = None):
    """:func:`resolve_model` as a context manager: yields the surrogate directory and removes the
    temporary download (if one was made) on exit, so ``rbs predict --model models:/...`` leaves nothing."""
    text = str(uri)
    if not text.startswith(_MODEL_URI_SCHEMES):
        yield resolve_model(text, tracking_uri=tracking_uri, timeout=timeout)
        return
    tmp = Path(tempfile.mkdtemp(prefix="rbs-model-"))
    try:
        yield resolve_model(text, dst=tmp, tracking_uri=tracking_uri, timeout=timeout)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def one_line(text: object) -> str:
    """``text`` folded onto one line (MLflow's messages can span several)."""
    return " ".join(str(text).split())


def _surrogate_dir(path: Path, uri: str) -> Path:
    if (path / "config.json").is_file():
        return path
    mlmodel = path / "MLmodel"
    if mlmodel.is_file():
        import yaml

        try:
            spec = yaml.safe_load(mlmodel.read_text())
        except (yaml.YAMLError, UnicodeDecodeError) as exc:
            raise ValueError(f"{mlmodel}: not a readable MLmodel file ({one_line(exc)})") from None
        if not isinstance(spec, dict):
            raise ValueError(f"{mlmodel}: not an MLmodel file (holds no mapping)")
        rel = (
            spec.get("flavors", {}).get("python_function", {}).get("artifacts", {}).get(PYFUNC_ARTIFACT, {}).get("path")
        )
        if rel and (path / rel / "config.json").is_file():
            return path / rel
        raise ValueError(f"{uri!r} is an MLflow model but not an rbs surrogate (no {PYFUNC_ARTIFACT!r} artifact)")
    raise FileNotFoundError(
        f"{uri!r} ({path}) holds neither a saved surrogate (config.json) nor an MLflow model (MLmodel)"
    )


def json_params(d: Mapping[str, Any]) -> dict[str, str]:
    """Values as MLflow param strings (JSON for non-strings), keys unchanged."""
    return {k: v if isinstance(v, str) else json.dumps(v, default=repr) for k, v in d.items()}


__all__ = [
    "configure",
    "default_tracking_uri",
    "reproducibility_info",
    "git_commit",
    "library_versions",
    "log_step_metrics",
    "log_dataset",
    "frame_digest",
    "SurrogatePyfunc",
    "log_surrogate",
    "register",
    "find_version",
    "champion",
    "promote_if_better",
    "resolve_model",
    "resolved_model",
    "check_server",
    "tracking_timeout",
]
