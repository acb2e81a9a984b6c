"""Design plug-ins: turn a sweep's varied parameters into design points.

Each design is a :class:`Design` subclass registered by name in :data:`DESIGNS`:

* ``grid``  full factorial over each parameter's ``values`` (or ``n`` points from low to high);
* ``lhs``   Latin hypercube (``scipy.stats.qmc.LatinHypercube``), ``n_samples`` points, seeded;
* ``sobol`` scrambled Sobol sequence (``scipy.stats.qmc.Sobol``), ``n_samples`` points, seeded
  (balance properties hold for powers of two; scipy warns otherwise).

A design yields its points in blocks (arrays (b, d), columns in ``sweep.paths`` order, each in the
parameter's unit), so a large grid is never materialised at once.

By default the points are crossed with every friction model of the sweep. With
``design.per_friction_model = true`` (lhs/sobol) friction model number i of ``sweep.friction_models``
gets its own ``n_samples`` points, drawn with the seed :func:`friction_model_seed` ``(design.seed, i)``;
:func:`point_blocks` yields the points together with the friction models they belong to.
"""

from __future__ import annotations

import itertools
from abc import ABC, abstractmethod
from collections.abc import Iterator
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import pandas as pd

if TYPE_CHECKING:
    from .sweep import SweepDefinition

# Design points design_points() materialises at once (8 bytes x varied parameters each).
MAX_POINTS = 1_000_000

DESIGNS: dict[str, type["Design"]] = {}


def register(cls: type["Design"]) -> type["Design"]:
    """Class decorator adding a design to :data:`DESIGNS` under ``cls.name``."""
    DESIGNS[cls.name] = cls
    return cls


def get_design(name: str) -> type["Design"]:
    """The design class called ``name``; an unknown name lists the known ones."""
    try:
        return DESIGNS[name]
    except KeyError:
        raise KeyError(f"unknown design {name!r}; known: {', '.join(DESIGNS)}") from None


class Design(ABC):
    """Interface of a design: a point count and the points, block by block."""

    name: ClassVar[str]
    continuous: ClassVar[bool]  # True: parameters need low/high and the design needs n_samples

    @classmethod
    @abstractmethod
    def n_points(cls, sweep: "SweepDefinition") -> int:
        """Number of design points."""

    @classmethod
    @abstractmethod
    def blocks(cls, sweep: "SweepDefinition", block_size: int = 4096, seed: int | None = None) -> Iterator[np.ndarray]:
        """Design points as arrays (b, len(sweep.paths)), b <= block_size, in a fixed order.
        ``seed``: the random designs' seed (default ``sweep.design.seed``); the grid ignores it."""


@register
class Grid(Design):
    """Full factorial grid; the last parameter varies fastest."""

    name = "grid"
    continuous = False

    @classmethod
    def n_points(cls, sweep):
        return int(np.prod([len(p.grid_values()) for p in sweep.parameters], dtype=np.int64))

    @classmethod
    def blocks(cls, sweep, block_size=4096, seed=None):
        axes = [p.grid_values() for p in sweep.parameters]
        it = itertools.product(*axes)
        while True:
            rows = list(itertools.islice(it, block_size))
            if not rows:
                return
            yield np.array(rows, dtype=object).reshape(len(rows), len(axes))


class _QMC(Design):
    continuous = True

    @classmethod
    def n_points(cls, sweep):
        return int(sweep.design.n_samples)

    @classmethod
    @abstractmethod
    def unit_sample(cls, d: int, n: int, seed: int) -> np.ndarray:
        """(n, d) points in [0, 1)^d."""

    @classmethod
    def blocks(cls, sweep, block_size=4096, seed=None):
        seed = sweep.design.seed if seed is None else seed
        u = cls.unit_sample(len(sweep.parameters), sweep.design.n_samples, seed)
        pts = np.column_stack([p.scale_unit(u[:, j]) for j, p in enumerate(sweep.parameters)])
        for start in range(0, len(pts), block_size):
            yield pts[start : start + block_size]


@register
class LatinHypercube(_QMC):
    """Latin hypercube: each parameter's range cut into n equal strata, one point per stratum."""

    name = "lhs"

    @classmethod
    def unit_sample(cls, d, n, seed):
        from scipy.stats import qmc

        return qmc.LatinHypercube(d, rng=np.random.default_rng(seed)).random(n)


@register
class Sobol(_QMC):
    """Scrambled Sobol low-discrepancy sequence."""

    name = "sobol"

    @classmethod
    def unit_sample(cls, d, n, seed):
        from scipy.stats import qmc

        return qmc.Sobol(d, scramble=True, rng=np.random.default_rng(seed)).random(n)


def friction_model_seed(seed: int, index: int) -> int:
    """The design seed of friction model number ``index`` of a ``per_friction_model`` sweep:
    the first 32-bit word of ``numpy.random.SeedSequence([seed, index])``.

    A hash of both numbers rather than ``seed + index``, so that it does not coincide
    systematically with the plain seed of another sweep (``seed + 1`` is the natural choice for
    the next sweep, and would repeat model 1's points).
    """
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1)[0])


def point_blocks(sweep: "SweepDefinition", block_size: int = 4096) -> Iterator[tuple[tuple[str, ...], np.ndarray]]:
    """The sweep's design points as ``(friction models, block)`` pairs, each point of a block to be
    run with each of the models.

    A crossed design gives ``(sweep.friction_models, block)``; a ``per_friction_model`` design gives,
    block by block (``block_size`` points), ``((model,), block)`` for each model in turn: the model's
    own points, drawn with :func:`friction_model_seed`.
    """
    design = get_design(sweep.design.kind)
    models = tuple(sweep.friction_models)
    if not sweep.design.per_friction_model:
        for block in design.blocks(sweep, block_size):
            yield models, block
        return
    streams = [
        design.blocks(sweep, block_size, seed=friction_model_seed(sweep.design.seed, i)) for i in range(len(models))
    ]
    for blocks in zip(*streams):  # every model has n_samples points: the blocks line up
        for model, block in zip(models, blocks):
            yield (model,), block


def design_points(sweep: "SweepDefinition", seed: int | None = None, n: int | None = None) -> pd.DataFrame:
    """All design points of ``sweep`` (a :class:`~rbs_data.sweep.SweepDefinition`; load a file with
    :func:`rbs_data.load_sweep` first) as a DataFrame (one column per varied path, in its unit).

    ``seed`` / ``n`` override the design's seed and sample count (lhs/sobol), e.g. for a fresh
    evaluation set. A crossed design gives its ``n_points()`` points, each run with every friction
    model. A ``per_friction_model`` design gives ``n_points()`` rows per friction model, model by
    model in the sweep's order, with a column ``friction_model`` naming the model they belong to.
    Holds every point in memory: for huge grids iterate :meth:`Design.blocks`.
    """
    if not hasattr(sweep, "design"):
        raise TypeError(
            f"design_points needs a SweepDefinition, got {type(sweep).__name__}; "
            "load a sweep file with rbs_data.load_sweep first"
        )
    if seed is not None or n is not None:
        sweep = sweep.with_design(seed=seed, n_samples=n)
    if sweep.n_points() > MAX_POINTS:
        raise ValueError(
            f"sweep {sweep.name!r} has {sweep.n_points()} design points, more than the limit "
            f"{MAX_POINTS} that design_points holds in memory (rbs_data.designs.MAX_POINTS); "
            "iterate Design.blocks instead, or lower design.n_samples / the grid's n"
        )
    per_model: dict[str, list[np.ndarray]] = {}  # model -> its blocks ("": a crossed design)
    for models, block in point_blocks(sweep):
        per_model.setdefault(models[0] if sweep.design.per_friction_model else "", []).append(block)
    frames = []
    for model, blocks in per_model.items():
        data = np.concatenate(blocks)
        frame = pd.DataFrame(data, columns=list(sweep.paths))
        if sweep.design.per_friction_model:
            frame["friction_model"] = model
        frames.append(frame)
    if frames:
        frame = pd.concat(frames, ignore_index=True)
    else:
        frame = pd.DataFrame(np.empty((0, len(sweep.paths))), columns=list(sweep.paths))
    for p in sweep.parameters:
        frame[p.path] = frame[p.path].astype("int64" if p.integer else "float64")
    return frame
