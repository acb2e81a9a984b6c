"""The typed summary of an evaluation (:func:`surrogates.evaluation.evaluate`): the contract between
the evaluation and its readers (the markdown report, the pipeline's metrics, the CLI).

:class:`EvaluationSummary` holds the model and fresh-set records, the per-output and per-spectrum
blocks (plain ``{figure: value}`` tables of :mod:`surrogates.metrics`), the regimes, the baselines and
the acceptance checks (:class:`TargetCheck`); ``to_dict`` is its JSON form (``metrics.json``) and
``from_dict`` validates one read back.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class TargetCheck:
    """One acceptance target: the measured ``value``, the ``rule`` ("<=", ">=" or "in") against
    ``threshold`` (a number, or (low, high) for "in") and whether it ``passed``."""

    target: str
    value: float
    rule: str
    threshold: float | tuple[float, float]
    passed: bool

    def to_dict(self) -> dict:
        thr = list(self.threshold) if isinstance(self.threshold, tuple) else self.threshold
        return {"target": self.target, "value": self.value, "rule": self.rule, "threshold": thr, "pass": self.passed}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "TargetCheck":
        thr = d["threshold"]
        return cls(
            str(d["target"]),
            float(d["value"]),
            str(d["rule"]),
            tuple(float(x) for x in thr) if isinstance(thr, (list, tuple)) else float(thr),
            bool(d["pass"]),
        )


@dataclass(frozen=True)
class ModelInfo:
    """The evaluated model: its ``name``, ``architecture`` and the number of cases it was trained on."""

    name: str
    architecture: str
    n_train_cases: int


@dataclass(frozen=True)
class FreshInfo:
    """The fresh cases: how many, per friction model, their input ranges [input units], and the
    sweep and design they came from (None when the dataset records no sweep)."""

    n_cases: int
    per_friction_model: Mapping[str, int] = field(hash=False)
    input_ranges: Mapping[str, tuple[float, float]] = field(hash=False)
    design: Mapping[str, Any] | None = field(default=None, hash=False)
    sweep: str | None = None

    def to_dict(self) -> dict:
        out = {
            "n_cases": self.n_cases,
            "per_friction_model": dict(self.per_friction_model),
            "input_ranges": {k: list(v) for k, v in self.input_ranges.items()},
        }
        if self.design is not None or self.sweep is not None:
            out.update(design=dict(self.design) if self.design is not None else None, sweep=self.sweep)
        return out


SUMMARY_KEYS = ("model", "fresh", "level", "floor_db", "predict_seconds", "scalars", "spectra", "regimes", "targets")


@dataclass(frozen=True)
class EvaluationSummary:
    """Every figure of an evaluation, the contract between :func:`evaluate` and its readers (the
    report, the pipeline's metrics, the CLI).

    ``scalars``: {output: {"all": figures, "by_friction_model": {model: figures}}} with the figures
    of :func:`surrogates.metrics.error_summary` (and ``coverage`` of the ``level`` interval for
    models with uncertainty); ``spectra``: {channel: {"all", "by_friction_model", "representation"}};
    ``regimes``: {name: {"n", "share", "inside", "outside", "input_ranges"}}; ``baselines``:
    {name: {"architecture", "scalars"}}; ``targets``: the acceptance checks; ``predict_seconds``:
    wall time of the scalar prediction [s]; ``floor_db``: the log-spectral distance floor [dB].
    """

    model: ModelInfo
    fresh: FreshInfo
    level: float
    floor_db: float
    predict_seconds: float
    scalars: Mapping[str, Mapping[str, Any]] = field(hash=False)
    spectra: Mapping[str, Mapping[str, Any]] = field(hash=False)
    regimes: Mapping[str, Mapping[str, Any]] = field(hash=False)
    targets: tuple[TargetCheck, ...] = ()
    baselines: Mapping[str, Mapping[str, Any]] = field(default_factory=dict, hash=False)

    def figure(self, output: str, name: str, friction_model: str | None = None) -> float | None:
        """One figure of a scalar output (over all cases, or one friction model's); None if absent."""
        block = self.scalars.get(output)
        if block is None:
            return None
        figures = block["all"] if friction_model is None else block["by_friction_model"].get(friction_model, {})
        value = figures.get(name)
        return None if value is None else float(value)

    def mean_figure(self, outputs, name: str) -> float | None:
        """The mean of a figure over ``outputs``; None unless every one of them has it."""
        values = [self.figure(t, name) for t in outputs]
        if not values or any(v is None for v in values):
            return None
        return float(np.mean(values))

    def to_dict(self) -> dict:
        """The JSON-able form (``metrics.json``); :meth:`from_dict` of it gives an equal summary."""
        out = {
            "model": {
                "name": self.model.name,
                "architecture": self.model.architecture,
                "n_train_cases": self.model.n_train_cases,
            },
            "fresh": self.fresh.to_dict(),
            "level": self.level,
            "floor_db": self.floor_db,
            "predict_seconds": self.predict_seconds,
            "scalars": _plain(self.scalars),
            "spectra": _plain(self.spectra),
            "regimes": _plain(self.regimes),
            "targets": [t.to_dict() for t in self.targets],
        }
        if self.baselines:
            out["baselines"] = _plain(self.baselines)
        return out

    def __getitem__(self, key: str) -> Any:
        """Read access in the plain form, for callers of the former summary dict
        (``summary["targets"]`` is ``to_dict()["targets"]``); prefer the attributes."""
        return self.to_dict()[key]

    def get(self, key: str, default: Any = None) -> Any:
        return self.to_dict().get(key, default)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "EvaluationSummary":
        """Validate the plain form (e.g. a ``metrics.json`` read back): every key present, the
        blocks tables, the level in (0, 1); raises ValueError naming what is wrong."""
        if isinstance(d, EvaluationSummary):
            return d
        missing = [k for k in SUMMARY_KEYS if k not in d]
        if missing:
            raise ValueError(f"evaluation summary lacks {', '.join(missing)} (has: {', '.join(sorted(d))})")
        for key in ("scalars", "spectra", "regimes") + (("baselines",) if "baselines" in d else ()):
            if not isinstance(d[key], Mapping):
                raise ValueError(f"evaluation summary {key} = {d[key]!r:.100} must be a table")
        if not 0 < float(d["level"]) < 1:
            raise ValueError(f"evaluation summary level = {d['level']!r} must lie in (0, 1)")
        m, f = d["model"], d["fresh"]
        fresh = FreshInfo(
            int(f["n_cases"]),
            {str(k): int(v) for k, v in f["per_friction_model"].items()},
            {k: (float(v[0]), float(v[1])) for k, v in f["input_ranges"].items()},
            f.get("design"),
            f.get("sweep"),
        )
        return cls(
            ModelInfo(str(m["name"]), str(m["architecture"]), int(m["n_train_cases"])),
            fresh,
            float(d["level"]),
            float(d["floor_db"]),
            float(d["predict_seconds"]),
            _plain(d["scalars"]),
            _plain(d["spectra"]),
            _plain(d["regimes"]),
            tuple(TargetCheck.from_dict(t) for t in d["targets"]),
            _plain(d.get("baselines", {})),
        )


def _plain(obj: Any) -> Any:
    """A nested block as plain dicts and lists (a copy)."""
    if isinstance(obj, Mapping):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


__all__ = ["EvaluationSummary", "FreshInfo", "ModelInfo", "TargetCheck"]
