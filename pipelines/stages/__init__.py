"""The stages of ``rbs run``, registered by name (see :mod:`pipelines.stages.base`).

A new stage is one module here with a :class:`~pipelines.stages.base.Stage` subclass decorated with
:func:`~pipelines.stages.base.register_stage` (its ``order`` places it in the pipeline), plus its
import below; the conformance suite (tests/test_pipeline_stages.py) then covers it.
"""

from . import adaptive, data, design_loop, evaluate, features, register, report, train  # noqa: F401 - each module registers its stage
from .base import (
    STAGES,
    Reporter,
    RunInfo,
    Stage,
    StageContext,
    available_stages,
    get_stage,
    register_stage,
    run_tags,
    tracked_run,
)

__all__ = [
    "STAGES",
    "Reporter",
    "RunInfo",
    "Stage",
    "StageContext",
    "available_stages",
    "get_stage",
    "register_stage",
    "run_tags",
    "tracked_run",
]
