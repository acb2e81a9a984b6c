"""Dataset generation for the rotor–bearing solver: sweeps, designs, case ids, local/Dask execution,
partitioned Parquet storage and reading.

Typical use::

    import rbs_data
    sweep = rbs_data.load_sweep("paper_speed")            # or a path to a TOML/YAML sweep file
    summary = rbs_data.generate(sweep, "out/paper_speed")  # resumable; workers=None: all cores
    data = rbs_data.read_dataset("out/paper_speed")        # frame, spectra, frequencies, metadata

See ``docs/data.md`` for the sweep format, the schema, the id rule and the resume semantics.
"""

from .cases import Case, CaseContext, case_id, hash_case, iter_cases, point_cases
from .designs import DESIGNS, Design, design_points, friction_model_seed, get_design, point_blocks, register
from .errors import DatasetMismatchError, SchemaVersionError, SweepError
from .generate import GenerateSummary, Plan, generate, plan, run_sweep
from .point_sweep import generate_points, point_sweep, read_points, unit_points, write_points
from .reader import Dataset, dataset_info, read_dataset, read_signals
from .schema import PARTITION, SCHEMA_VERSION, STATUSES, spectrum_column
from .sweep import DesignSpec, ParameterSpec, SweepDefinition, load_sweep, parse_sweep_text, shipped_sweeps
from .sweep_ops import fresh_sweep, sweep_sources, union_sweep

__all__ = [
    "Case",
    "CaseContext",
    "case_id",
    "hash_case",
    "iter_cases",
    "point_cases",
    "DESIGNS",
    "Design",
    "design_points",
    "friction_model_seed",
    "get_design",
    "point_blocks",
    "register",
    "DatasetMismatchError",
    "SchemaVersionError",
    "SweepError",
    "GenerateSummary",
    "Plan",
    "generate",
    "plan",
    "run_sweep",
    "generate_points",
    "point_sweep",
    "read_points",
    "unit_points",
    "write_points",
    "Dataset",
    "dataset_info",
    "read_dataset",
    "read_signals",
    "PARTITION",
    "SCHEMA_VERSION",
    "STATUSES",
    "spectrum_column",
    "DesignSpec",
    "ParameterSpec",
    "SweepDefinition",
    "load_sweep",
    "parse_sweep_text",
    "shipped_sweeps",
    "fresh_sweep",
    "sweep_sources",
    "union_sweep",
]
