"""``quasi_static``: the static solver's view of the operating point as derived input features (issue 12.4).

Per bearing (left, right): loaded balls, load-zone extent [deg], largest ball load [N], radial, axial
and tilt stiffness [N/m, N/m, N m/rad]; for the rotor: the tilting-mode frequency [Hz] and its ratio to
BPFO [-] (definitions: :mod:`solver.static_features`, which computes them for a whole batch at once).
Nobody chose these for this dataset: they are what the quasi-static solver knows, offered next to
the hand-found ``bearing_load_ratio`` so that the pipeline can compare the two on held-out cases
(``[features] compare``).

The exact values cost a static solve and a 22 x 22 eigenproblem per row (about 1.5e3 rows/s on one
core, ``pipelines/benchmarks/predict_bench.py``), too slow for the prediction path (>= 1e5 rows/s).
So a model sees them through an emulator built once per input box (:meth:`QuasiStatic.compute_in_box`):
the exact features on a regular grid of at most :data:`TABLE_NODES` nodes over the box's continuous
inputs (:data:`MIN_NODES_PER_AXIS` per axis at least), multilinear interpolation between them (the
ratio as interpolated f_tilt over interpolated BPFO, which is linear in the speed), a query outside
the box clamped to its faces. Training and prediction use the same emulator, so the model never sees
two versions of a feature; the table is rebuilt, identically, in each process that needs it (a few
seconds), not stored with the model.

The system is the solver's default parameter set with every numeric parameter path the data holds
fixed or varies (text-valued options, e.g. a realism parameter set's names, are not recorded in the
data and stay at their defaults); the friction model is ``none`` (zero velocities: friction takes no
part in the static balance).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .derived import Box, DerivedFeature, register

OPERATING = ("operating.speed_rpm", "operating.force_x", "operating.force_y", "operating.force_z")
FRICTION = "none"  # friction model of the static solve (see the module docstring)
TABLE_NODES = 4096  # grid nodes of the emulator at most [-]
MIN_NODES_PER_AXIS = 3  # [-]


@lru_cache(maxsize=1)
def _system_defaults() -> dict:
    import solver

    return solver.flatten(solver.RotorBearingSystem())


def _n_rows(params) -> int:
    sizes = [np.size(v) for v in params.values() if np.ndim(v) > 0]
    return max(sizes) if sizes else 1


def exact(params) -> np.ndarray:
    """(n, 15) the exact features of :func:`solver.static_features.feature_names` and BPFO [Hz] of rows
    ``params`` ({path: (n,) array or scalar}), one batched solve per distinct system."""
    import solver
    from solver.batch import prepare
    from solver.static_features import feature_names, operating_features

    n = _n_rows(params)
    defaults = _system_defaults()
    cols = {k: np.broadcast_to(np.asarray(v, dtype=np.float64), (n,)) for k, v in params.items()}
    base_op = solver.OperatingPoint()
    op = {k: cols[k] if k in cols else np.full(n, getattr(base_op, k.split(".", 1)[1])) for k in OPERATING}
    system_paths = sorted(k for k in cols if k in defaults and not isinstance(defaults[k], bool))
    keys = np.column_stack([cols[k] for k in system_paths]) if system_paths else np.zeros((n, 0))
    uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    out = np.empty((n, len(feature_names()) + 1))
    for g, row in enumerate(uniq):
        sel = np.flatnonzero(inverse == g)
        updates = {
            k: int(round(v)) if isinstance(defaults[k], int) else float(v)
            for k, v in zip(system_paths, row)
            if v != defaults[k]
        }
        system = solver.replace_path(solver.RotorBearingSystem(), updates) if updates else solver.RotorBearingSystem()
        base = prepare(system, solver.OperatingPoint(), FRICTION, solver.SimulationSettings())
        f = operating_features(base, *(op[k][sel] for k in OPERATING))
        bpfo = base.bc.n_balls * base.bc.cage_ratio() * op["operating.speed_rpm"][sel] / 60.0  # Z f_c [Hz]
        out[sel, :-1] = f.values
        out[sel, -1] = bpfo
    return out


@lru_cache(maxsize=8)
def _table(box: Box):
    """(axes, interpolator) of the emulator of ``box`` (see the module docstring)."""
    from scipy.interpolate import RegularGridInterpolator

    axes_idx = [i for i, (lo, hi) in enumerate(zip(box.lows, box.highs)) if hi > lo]
    d = len(axes_idx)
    per_axis = max(MIN_NODES_PER_AXIS, int(np.floor(TABLE_NODES ** (1.0 / d) + 1e-9))) if d else 1
    axes = [np.linspace(box.lows[i], box.highs[i], per_axis) for i in axes_idx]
    params: dict = dict(box.fixed)
    for i, c in enumerate(box.inputs):
        params[c] = float(box.lows[i])
    if d:
        mesh = np.meshgrid(*axes, indexing="ij")
        for j, i in enumerate(axes_idx):
            params[box.inputs[i]] = mesh[j].ravel()
    values = exact(params)
    if not np.isfinite(values).all():
        bad = int((~np.isfinite(values).all(axis=1)).sum())
        raise ValueError(
            f"derived feature 'quasi_static': no quasi-static equilibrium at {bad} of {len(values)} grid "
            "points of the input box; this feature needs an equilibrium everywhere in the box"
        )
    if not d:
        return axes_idx, values[0]
    return axes_idx, RegularGridInterpolator(axes, values.reshape(*(len(a) for a in axes), -1), method="linear")


@register
class QuasiStatic(DerivedFeature):
    """The quasi-static solver's features at the operating point (see the module docstring)."""

    name = "quasi_static"
    requires = OPERATING
    names = (
        "n_loaded_left",
        "n_loaded_right",
        "load_zone_deg_left",
        "load_zone_deg_right",
        "q_max_left",
        "q_max_right",
        "k_radial_left",
        "k_radial_right",
        "k_axial_left",
        "k_axial_right",
        "k_tilt_left",
        "k_tilt_right",
        "f_tilt",
        "tilt_bpfo_ratio",
    )
    auto = False  # a choice to compare (``[features] compare``), not a default

    @classmethod
    def compute(cls, params):
        """The exact features (one static solve per row, batched)."""
        return _finish(exact(params))

    @classmethod
    def compute_in_box(cls, params, box):
        """The emulated features (see the module docstring); exact when no box is given."""
        if box is None:
            return cls.compute(params)
        axes_idx, table = _table(box)
        n = _n_rows(params)
        if not axes_idx:
            return np.broadcast_to(_finish(table[None, :]), (n, len(cls.names)))
        cols = [np.broadcast_to(np.asarray(params[box.inputs[i]], dtype=np.float64), (n,)) for i in axes_idx]
        q = np.column_stack([np.clip(c, box.lows[i], box.highs[i]) for c, i in zip(cols, axes_idx)])
        return _finish(table(q))


def _finish(values: np.ndarray) -> np.ndarray:
    """The 14 feature columns from the 15 of :func:`exact` (ratio = f_tilt / BPFO)."""
    out = values[:, :-1].copy()
    bpfo = values[:, -1]
    out[:, -1] = np.where(bpfo > 0, out[:, -2] / np.where(bpfo > 0, bpfo, 1.0), np.nan)
    return out
