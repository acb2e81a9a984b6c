"""The stage interface of ``rbs run``, its registry and what every stage shares.

A stage is a :class:`Stage` subclass registered by name with :func:`register_stage`. It declares the
entries of the run's state it ``requires`` and those it ``provides``; :meth:`Stage.run` is its pure
core (no MLflow: files under the output directory and the outputs it returns) and
:meth:`Stage.run_tracked` the same work inside its MLflow child run(s), logged. The runner
(:func:`pipelines.run.run_pipeline`) calls the registered stages in ``order``; a stage whose
:meth:`Stage.enabled` is false for the config provides None for each of its outputs.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

STAGES: dict[str, type["Stage"]] = {}
INITIAL_STATE = ("stage_seconds",)  # what the runner itself puts in the state: {stage: seconds}


def register_stage(cls: type["Stage"]) -> type["Stage"]:
    """Class decorator adding a stage to :data:`STAGES` under ``cls.name``."""
    if cls.name in STAGES and STAGES[cls.name] is not cls:
        raise ValueError(f"a stage named {cls.name!r} is already registered ({STAGES[cls.name].__name__})")
    STAGES[cls.name] = cls
    return cls


def get_stage(name: str) -> "Stage":
    """A new instance of the stage called ``name``; an unknown name lists the known ones."""
    try:
        return STAGES[name]()
    except KeyError:
        raise KeyError(f"unknown pipeline stage {name!r}; known: {', '.join(available_stages())}") from None


def available_stages() -> tuple[str, ...]:
    """Names of the registered stages in the order the pipeline runs them."""
    return tuple(sorted(STAGES, key=lambda n: STAGES[n].order))


@dataclass(frozen=True)
class RunInfo:
    """The MLflow side of a run as the stages see it ("" everywhere for an untracked run)."""

    tracking_uri: str = ""
    experiment_id: str = ""
    run_id: str = ""  # the parent run


@dataclass(frozen=True)
class StageContext:
    """What every stage of one run shares: the validated ``config``, the output directory ``out``,
    ``retrain``, the reproducibility record ``repro`` (``pipelines.tracking.reproducibility_info``),
    the progress ``reporter``, the MLflow ``run`` and the run's start time ``t_start`` [s, perf_counter]."""

    config: Any  # pipelines.config.PipelineConfig
    out: Path
    retrain: bool = False
    repro: Mapping[str, Any] = field(default_factory=dict, hash=False)
    reporter: "Reporter | None" = None
    run: RunInfo = RunInfo()
    t_start: float = field(default_factory=time.perf_counter)

    def say(self, stage: str, msg: str) -> None:
        if self.reporter is not None:
            self.reporter.stage(stage, msg)


class Stage:
    """Interface of a pipeline stage (see the module docstring)."""

    name: ClassVar[str] = ""
    order: ClassVar[int] = 0  # position in the pipeline (ascending)
    requires: ClassVar[tuple[str, ...]] = ()  # state entries read
    provides: ClassVar[tuple[str, ...]] = ()  # state entries written (may update one it requires)

    def enabled(self, ctx: StageContext) -> bool:
        """Whether the config runs this stage."""
        return True

    def run(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        """The pure core: the stage's work without MLflow; returns {name: value} for ``provides``."""
        raise NotImplementedError

    def run_tracked(self, ctx: StageContext, inputs: Mapping[str, Any]) -> dict[str, Any]:
        """The core inside the stage's MLflow child run(s) of the active parent run, logged."""
        raise NotImplementedError

    def work(self, outputs: Mapping[str, Any]) -> int:
        """How much expensive work the run did (cases computed, models fitted): 0 on a re-run."""
        return 0

    def summary(self, outputs: Mapping[str, Any]) -> Any:
        """A JSON-able digest of the outputs that a re-run with the same inputs reproduces."""
        raise NotImplementedError


# --------------------------------------------------------------------------- shared helpers


class Reporter:
    """Stage headlines on stderr (rich), numbered by the stage's place in the pipeline; silent when off."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        if enabled:
            from rich.console import Console

            self.console = Console(stderr=True)

    def stage(self, stage: str, msg: str) -> None:
        if self.enabled:
            names = available_stages()
            self.console.print(f"[bold cyan][{names.index(stage) + 1}/{len(names)}][/] {msg}")

    def done(self, result) -> None:
        if self.enabled:
            self.console.print(
                f"[bold green]done[/] in {result.wall_time_s:.0f} s: best {result.best}, "
                f"champion {result.champion['uri']} = version {result.champion['version']}; "
                f"report {result.report}"
            )


@contextmanager
def tracked_run(**kwargs):
    """``mlflow.start_run`` that marks the run KILLED (not FAILED) on Ctrl-C."""
    import mlflow

    with mlflow.start_run(**kwargs) as run:
        try:
            yield run
        except KeyboardInterrupt:
            mlflow.end_run("KILLED")
            raise


def run_tags(ctx: StageContext, stage: str) -> dict[str, str]:
    """The tags of every run of the pipeline: stage, config and its fingerprint, versions, git."""
    cfg, repro = ctx.config, ctx.repro
    tags = {
        "rbs.stage": stage,
        "rbs.config": cfg.name,
        "rbs.config_fingerprint": cfg.fingerprint,
        "rbs.version": repro["rbs_version"],
        "rbs.solver_version": repro["solver_version"],
        "rbs.git_dirty": repro["git_dirty"],
    }
    if repro["git_commit"] != "none":
        tags["mlflow.source.git.commit"] = repro["git_commit"]
    if stage == "pipeline":
        tags.update({f"rbs.{k}": v for k, v in repro.items() if k.startswith("lib.") or k in ("python", "platform")})
    return tags


def digest_columns(frame, varied_columns) -> list[str]:
    """The columns a dataset digest covers: id, friction model, varied inputs, rms_/ptp_ outputs."""
    varied = [c for c in varied_columns if c in frame.columns and c != "friction_model"]
    outputs = [c for c in frame.columns if isinstance(c, str) and c.startswith(("rms_", "ptp_"))]
    return ["case_id", "friction_model"] + varied + outputs
