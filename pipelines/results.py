"""What a pipeline run produces, stage by stage: the datasets, each model's outcome, the run summary
(``run.json``). Plain records shared by the stages (:mod:`pipelines.stages`) and the CLI."""

from __future__ import annotations

import hashlib
from dataclasses import asdict, dataclass, field


@dataclass(frozen=True)
class DatasetInfo:
    """One dataset of the run. ``digest``: sha256 of case ids, friction models, varied inputs and
    rms/ptp outputs (16 hex); ``ids_digest``: of the sorted case ids alone.

    With several training sweeps each is a dataset of role ``train/<sweep name>``, and the role
    ``train`` is their join: ``parts`` names their roles, ``path`` is the run's data folder, the
    counts are sums (``n_cases``: distinct successful cases), and the digests hash the parts'
    digests in order, so a model's fingerprint covers every part."""

    role: str
    path: str
    sweep: str
    n_cases: int  # successful cases read back
    n_planned: int
    n_computed: int  # computed by this run (0 when reused)
    n_failed: int  # failed cases in the dataset (not trained or evaluated on)
    digest: str
    ids_digest: str
    wall_time_s: float
    parts: tuple[str, ...] = ()


@dataclass
class ModelOutcome:
    """What happened to one configured model: trained (or reused), evaluated, registered."""

    name: str
    architecture: str
    model_dir: str
    fingerprint: str
    reused: bool
    fit_seconds: float
    metrics: dict = field(default_factory=dict)  # eval.<figure> -> value
    selection_value: float = float("nan")
    report: str = ""
    model_uri: str = ""
    version: str = ""
    version_created: bool = False
    train_run_id: str = ""
    eval_run_id: str = ""


@dataclass
class PipelineResult:
    """Summary of a pipeline run (``run.json``)."""

    config: str
    config_fingerprint: str
    output_dir: str
    tracking_uri: str
    experiment_id: str
    run_id: str
    datasets: dict
    models: dict
    best: str
    champion: dict
    design_loop: dict | None
    report: str
    reproducibility: dict
    wall_time_s: float = 0.0
    stage_seconds: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        from surrogates.io import json_safe

        d = asdict(self)
        d["datasets"] = {k: asdict(v) for k, v in self.datasets.items()}
        d["models"] = {k: asdict(v) for k, v in self.models.items()}
        return json_safe(d)


def digest(parts) -> str:
    """sha256 (16 hex) of the parts' string forms, in order."""
    h = hashlib.sha256()
    for p in parts:
        h.update(str(p).encode())
        h.update(b"\x1e")
    return h.hexdigest()[:16]
