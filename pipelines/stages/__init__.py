"""The stages of ``rbs run``, registered by name (see :mod:`pipelines.stages.base`).

A new stage is one module here with a :class:`~pipelines.stages.base.Stage` subclass decorated with
:func:`~pipelines.stages.base.register_stage` (its ``order`` places it in the pipeline), plus its
import below; the conformance suite (tests/test_pipeline_stages.py) then covers it.
"""

from .base import (STAGES, Reporter, RunInfo, Stage, StageContext, available_stages, get_stage, register_stage,
                   run_tags, tracked_run)
from . import data, train, evaluate, register, design_loop, report  # noqa: E402,F401,I001 - registrations

__all__ = ["STAGES", "Reporter", "RunInfo", "Stage", "StageContext", "available_stages", "get_stage",
           "register_stage", "run_tags", "tracked_run"]
