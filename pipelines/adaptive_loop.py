"""The adaptive-sampling loop of stage ``adaptive`` (pure: files under its directory, no MLflow).

Layout under ``root`` (``<out>/data/adaptive``):

* ``holdout/``     fresh Latin-hypercube cases inside the box: the held-out error the loop stops on;
* ``calibration/`` (``calibration`` > 0) fresh cases on which the loop's model, and later every model
  of the run that takes a calibration set, is calibrated: a Latin hypercube (another seed), or with
  ``calibration_groups`` that many cases in each group (:meth:`AdaptiveLoop.calibration_points`);
* ``round-000/``   the initial Sobol design; ``round-<r>/`` the batch round r chose. Each round is a
  dataset of explicit points (:func:`rbs_data.generate_points`) whose ``points.json`` is written
  *before* any case is simulated, and whose ``record.json`` (cases, held-out metrics, acquisition
  figures, stop reason) is written after the round's model was trained and the next batch planned;
* ``spacefill/``   (``compare``) nested prefixes of one Sobol design at the rounds' case counts,
  trained the same way: the space-filling curve of the report.

Resume: a rerun reads each planned point list, lets ``generate`` compute only the missing cases,
and skips the training of every round that has its record, so ``kill -9`` anywhere loses only the
chunks in flight and the training of the round that was running. Rounds are deterministic given the
seed and the data (seeded designs, seeded models), and a planned batch is never re-planned.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rbs_data.jsonfile import read_json_object, write_json_atomic

RECORD = "record.json"
CALIBRATION_POOL_CHUNK = 1024  # Sobol points scored per step of the grouped calibration design [-]
CALIBRATION_POOL_MAX = 256  # pool points per calibration point wanted, at most [-]


@dataclass
class RoundRecord:
    """One round: ``n_cases`` trained on, held-out ``metrics``, ``acquisition`` figures of the batch it
    planned, ``n_planned_next``, ``stop`` (reason, "" to go on), ``elapsed_s`` of the stage so far, ``fit_s``."""

    round: int
    n_cases: int
    metrics: dict[str, float]
    acquisition: dict[str, float] = field(default_factory=dict)
    n_planned_next: int = 0
    stop: str = ""
    elapsed_s: float = 0.0
    fit_s: float = 0.0

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class AdaptiveOutcome:
    """What the loop did: the round ``records``, the round dataset directories ``round_dirs``, the
    ``holdout`` directory, the ``spacefill`` curve [{n_cases, metrics}], cases computed ``n_computed``."""

    records: list[RoundRecord]
    round_dirs: list[Path]
    holdout: Path
    calibration: Path | None = None  # the calibration dataset (``calibration`` > 0)
    spacefill: list[dict] = field(default_factory=list)
    n_computed: int = 0
    trained: int = 0
    seconds: dict[str, float] = field(default_factory=dict)  # wall time of this run by part [s]
    # the model of the last round when this run trained it (on every round's cases), else None; with
    # its fit time [s]: the train stage takes it over instead of fitting the same model again
    final_model: Any = None
    final_fit_s: float = 0.0


def _seed(*words: int) -> int:
    return int(np.random.SeedSequence([int(w) for w in words]).generate_state(1)[0])


def sobol_unit(d: int, n: int, seed: int) -> np.ndarray:
    import warnings

    from rbs_data.designs import Sobol

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # balance warning for n not a power of two (prefixes still nested)
        return Sobol.unit_sample(d, n, seed)


def crossed(box, unit: np.ndarray) -> list[tuple[str, dict]]:
    """Every point of ``unit`` with every friction model of the box (points outer, models inner)."""
    import rbs_data

    pts = rbs_data.unit_points(box, unit)
    return [(m, p) for p in pts for m in box.friction_models]


def relative_errors(model, data, targets) -> dict[str, float]:
    """Held-out figures: per target and mean over ``targets``, the median and p95 relative error."""
    pred = model.predict(data.input_frame(), extrapolation="ignore")
    names = list(model.target_names_)
    out, med, p95 = {}, [], []
    for t in targets:
        if t not in names:
            continue
        truth = data.frame[t].to_numpy(dtype=float)
        err = np.abs(pred[:, names.index(t)] - truth) / np.abs(truth)
        out[f"{t}.median_rel_error"], out[f"{t}.p95_rel_error"] = float(np.median(err)), float(np.percentile(err, 95))
        med.append(out[f"{t}.median_rel_error"])
        p95.append(out[f"{t}.p95_rel_error"])
    out["median_rel_error"], out["p95_rel_error"] = float(np.mean(med)), float(np.mean(p95))
    return out


def fit_model(model_cfg, data, previous=None, calibration=None):
    """A fitted model of ``model_cfg`` on ``data``: warm (``previous`` refitted with ``warm_start``) where
    the architecture has that parameter, else a fresh one; calibrated on ``calibration`` (a dataset)
    when given and the model takes one. Returns (model, fit seconds)."""
    from .stages.train import _quiet

    warm = previous is not None and "warm_start" in previous.get_params(deep=False)
    model = previous if warm else model_cfg.build()
    _quiet(model)
    kw = {"calibration_data": calibration} if calibration is not None and model.takes_calibration_data else {}
    t0 = time.perf_counter()
    if warm:  # warm for this fit only: the model keeps its config's hyperparameters
        configured = model.get_params(deep=False)["warm_start"]
        model.set_params(warm_start=True)
        try:
            model.fit(data, **kw)
        finally:
            model.set_params(warm_start=configured)
    else:
        model.fit(data, **kw)
    return model, time.perf_counter() - t0


def candidate_frame(box, data, unit: np.ndarray):
    """Model inputs of the candidates: each point of ``unit`` with each friction model, the inputs the
    box does not vary at their base values."""
    import pandas as pd

    import rbs_data

    ctx = rbs_data.CaseContext(box)
    rows, points = [], crossed(box, unit)
    for m, p in points:
        row = {c: ctx.base_inputs.get(c) for c in data.inputs}
        row.update({k: v for k, v in p.items() if k in row})
        row["friction_model"] = m
        rows.append(row)
    return pd.DataFrame(rows, columns=list(data.inputs) + ["friction_model"]), points


class AdaptiveLoop:
    """The loop (module docstring). ``simulate(sweep, points, out_dir) -> GenerateSummary`` computes
    cases (default :func:`rbs_data.generate_points` with ``gen_kwargs``); ``on_round(record)`` is told
    each finished round (MLflow logging); ``t0`` [perf_counter] starts the wall-time budget."""

    def __init__(
        self,
        acfg,
        box,
        model_cfg,
        targets,
        root: Path,
        *,
        gen_kwargs: Mapping[str, Any] | None = None,
        simulate: Callable | None = None,
        on_round: Callable[[RoundRecord], None] | None = None,
        say: Callable[[str], None] | None = None,
    ):
        self.a, self.box, self.model_cfg, self.targets = acfg, box, model_cfg, tuple(targets)
        self.root = Path(root)
        self.gen_kwargs = dict(gen_kwargs or {})
        self.simulate = simulate or self._generate
        self.on_round = on_round or (lambda r: None)
        self.say = say or (lambda m: None)
        self.n_models = len(box.friction_models)
        self.d = len(box.parameters)
        self.seconds = {"solver": 0.0, "training": 0.0, "acquisition": 0.0, "space-filling comparison": 0.0}
        self._backend = None  # the worker pool of this run's solver calls (see _generate)

    # -- solver
    def _generate(self, sweep, points, out_dir):
        """Compute the missing cases with one worker pool for the whole loop (started on first use,
        closed by :meth:`run`): each dataset starting its own pool cost about 3 s."""
        import rbs_data
        from rbs_data.backends import make_backend

        kw = dict(self.gen_kwargs)
        if self._backend is None:
            self._backend = make_backend(kw.get("workers"), kw.get("scheduler"), kw.get("dask_workers"))
        kw = {k: v for k, v in kw.items() if k not in ("workers", "scheduler", "dask_workers")}
        return rbs_data.generate_points(sweep, points, out_dir, backend=self._backend, **kw)

    def _close_backend(self, failed: bool) -> None:
        from rbs_data.generate import abort_backend

        be, self._backend = self._backend, None
        if be is not None and failed:
            abort_backend(be)  # chunks in flight are not committed; a rerun computes them
        elif be is not None:
            be.close()

    def _dataset(self, label: str, points, out_dir: Path) -> int:
        """Write the point list (first run only) and compute its missing cases; returns cases computed."""
        import rbs_data

        if rbs_data.read_points(out_dir) is None:
            if points is None:
                raise FileNotFoundError(
                    f"{out_dir} has no {rbs_data.point_sweep.__module__}.POINTS_FILE; its round was never planned"
                )
            rbs_data.write_points(out_dir, points)
        points = rbs_data.read_points(out_dir)
        sweep = rbs_data.point_sweep(self.box, f"{self.box.name}-adaptive-{label}")
        t0 = time.perf_counter()
        try:
            return int(self.simulate(sweep, points, out_dir).n_computed)
        finally:
            self.seconds["solver"] += time.perf_counter() - t0

    def scaler(self):
        from rbs_data.sweep_ops import parameter_range
        from surrogates.acquisition import InputScaler

        return InputScaler(
            {p.path: parameter_range(p) for p in self.box.parameters},
            self.box.friction_models,
            log=[p.path for p in self.box.parameters if p.scale == "log"],
        )

    # -- the loop
    def run(self, t0: float | None = None) -> AdaptiveOutcome:
        """Run (or resume) the loop; see the module docstring."""
        try:
            out = self._run(t0)
        except BaseException:
            self._close_backend(failed=True)
            raise
        self._close_backend(failed=False)
        return out

    def _run(self, t0: float | None) -> AdaptiveOutcome:
        import rbs_data
        from rbs_data.designs import LatinHypercube
        from surrogates import concat, load_dataset
        from surrogates.acquisition import acquisition_figures, get_acquisition, select_batch

        a = self.a
        t0 = time.perf_counter() if t0 is None else t0
        acquire = get_acquisition(a.acquisition)
        computed = 0
        hold_dir = self.root / "holdout"
        hold_pts = crossed(
            self.box, LatinHypercube.unit_sample(self.d, math.ceil(a.holdout / self.n_models), _seed(a.seed, 1))
        )
        computed += self._dataset("holdout", hold_pts, hold_dir)
        holdout = load_dataset(hold_dir)
        cal_dir, calibration = None, None
        if a.calibration:
            cal_dir = self.root / "calibration"
            planned = rbs_data.read_points(cal_dir) is not None  # planned once, never re-planned
            computed += self._dataset("calibration", None if planned else self.calibration_points(holdout), cal_dir)
            calibration = load_dataset(cal_dir)

        n0 = math.ceil(a.initial / self.n_models)
        first = crossed(self.box, sobol_unit(self.d, n0, _seed(a.seed, 0)))
        records, dirs, model, trained, parts = [], [], None, 0, []
        elapsed_before = 0.0
        r = 0
        while True:
            rdir = self.root / f"round-{r:03d}"
            computed += self._dataset(f"round-{r:03d}", first if r == 0 else None, rdir)
            dirs.append(rdir)
            parts.append(load_dataset(rdir))
            data = concat(parts)
            rec_path = rdir / RECORD
            if rec_path.is_file():
                rec = RoundRecord(**read_json_object(rec_path, "adaptive round record"))
                records.append(rec)
                elapsed_before = rec.elapsed_s
                t0 = time.perf_counter()
                model = None  # a later round trains cold (nothing warm to reuse)
                if rec.stop:
                    break
                r += 1
                continue
            self.say(f"adaptive round {r}: train {self.model_cfg.name} on {len(data)} cases")
            model, fit_s = fit_model(self.model_cfg, data, model, calibration)
            self.seconds["training"] += fit_s
            t_acq = time.perf_counter()
            trained += 1
            metrics = relative_errors(model, holdout, self.targets)
            n_planned = sum(len(rbs_data.read_points(d)) for d in dirs)
            elapsed = elapsed_before + time.perf_counter() - t0
            stop = self._stop(records, metrics, n_planned, elapsed)
            acq, n_next = {}, 0
            if not stop:
                k = min(a.batch, a.max_cases - n_planned)
                unit = sobol_unit(self.d, a.candidates, _seed(a.seed, 2, r))
                frame, points = candidate_frame(self.box, data, unit)
                sc = self.scaler()
                scores = acquire(
                    model, frame, train=data.input_frame(), scaler=sc, rng=np.random.default_rng(_seed(a.seed, 3, r))
                )
                chosen = select_batch(scores, sc.transform(frame), k, existing=sc.transform(data.input_frame()))
                acq = acquisition_figures(scores, chosen)
                nxt = self.root / f"round-{r + 1:03d}"
                if rbs_data.read_points(nxt) is None:  # a planned batch is never re-planned
                    rbs_data.write_points(nxt, [points[i] for i in chosen])
                n_next = len(chosen)
            self.seconds["acquisition"] += time.perf_counter() - t_acq
            rec = RoundRecord(r, len(data), metrics, acq, n_next, stop, elapsed, fit_s)
            write_json_atomic(rec.to_dict(), rec_path, allow_nan=True)
            records.append(rec)
            self.on_round(rec)
            if stop:
                break
            r += 1
        out = AdaptiveOutcome(
            records, dirs, hold_dir, cal_dir, n_computed=computed, trained=trained, seconds=self.seconds
        )
        if model is not None:  # trained in this run on all the rounds' cases
            out.final_model, out.final_fit_s = model, records[-1].fit_s
        if a.compare:
            before = self.seconds["solver"]
            t_sf = time.perf_counter()
            self._spacefill(out, holdout, calibration)
            # its solver runs are counted in the comparison, not in the rounds' solver time
            self.seconds["space-filling comparison"] = time.perf_counter() - t_sf
            self.seconds["solver"] = before
        return out

    def calibration_points(self, holdout) -> list[tuple[str, dict]]:
        """The calibration design: ``calibration`` cases of a Latin hypercube (seeded), or with
        ``calibration_groups`` that many in each group of the grouping, the first points of one Sobol
        sequence that fall in it (uniform inside each group, as fresh cases of that group are), its
        prefix grown by :data:`CALIBRATION_POOL_CHUNK` points up to :data:`CALIBRATION_POOL_MAX` per
        point wanted. ``holdout`` gives the parameters the box holds fixed (the grouping sees the system
        the cases run on)."""
        from rbs_data.designs import LatinHypercube

        a = self.a
        n_pts = math.ceil(a.calibration / self.n_models)
        if a.calibration_groups is None:
            return crossed(self.box, LatinHypercube.unit_sample(self.d, n_pts, _seed(a.seed, 4)))
        import rbs_data
        from surrogates.calibration_groups import get_grouping
        from surrogates.features import FeatureSpec

        grouping = get_grouping(a.calibration_groups)
        fixed = dict(FeatureSpec.from_data(holdout).fixed)
        chosen: list[list[np.ndarray]] = [[] for _ in grouping.groups]
        m, limit = 0, CALIBRATION_POOL_MAX * n_pts
        while any(len(c) < n_pts for c in chosen) and m < limit:
            unit = sobol_unit(self.d, m + CALIBRATION_POOL_CHUNK, _seed(a.seed, 4))[m:]
            pts = rbs_data.unit_points(self.box, unit)
            params = {**fixed, **{k: np.array([p[k] for p in pts], dtype=np.float64) for k in pts[0]}}
            for u, g in zip(unit, grouping.assign(params, len(unit))):
                if len(chosen[g]) < n_pts:
                    chosen[g].append(u)
            m += CALIBRATION_POOL_CHUNK
        short = [f"{name} ({len(c)})" for name, c in zip(grouping.groups, chosen) if len(c) < n_pts]
        if short:
            raise ValueError(
                f"adaptive.calibration_groups = {a.calibration_groups!r}: fewer than {n_pts} of {m} Sobol points "
                f"of the box fall in {', '.join(short)}; lower adaptive.calibration or drop the grouping"
            )
        return crossed(self.box, np.vstack([np.asarray(c) for c in chosen]))

    def _stop(self, records: list[RoundRecord], metrics: Mapping[str, float], n_planned: int, elapsed: float) -> str:
        a = self.a
        if n_planned >= a.max_cases:
            return f"max_cases ({n_planned} >= {a.max_cases})"
        if elapsed >= a.max_wall_s:
            return f"max_wall_s ({elapsed:.0f} s >= {a.max_wall_s:g} s)"
        history = [rec.metrics["p95_rel_error"] for rec in records] + [metrics["p95_rel_error"]]
        if len(history) > a.patience:
            best_before = min(history[: -a.patience])
            if min(history[-a.patience :]) > best_before * (1 - a.min_improvement):
                return f"no improvement of the held-out p95 error by {a.min_improvement:g} in {a.patience} rounds"
        return ""

    def _spacefill(self, out: AdaptiveOutcome, holdout, calibration) -> None:
        """The same case counts from nested prefixes of the initial design's Sobol sequence, trained the same way."""
        import rbs_data
        from surrogates import load_dataset

        counts = [rec.n_cases for rec in out.records]
        n_pts = math.ceil(max(counts) / self.n_models)
        # the initial design's own Sobol sequence: at the initial case count both curves are the same
        # data (a fair start), after it the next Sobol points compete with the points the rounds chose
        pts = crossed(self.box, sobol_unit(self.d, n_pts, _seed(self.a.seed, 0)))
        sdir = self.root / "spacefill"
        out.n_computed += self._dataset("spacefill", pts, sdir)
        full = load_dataset(sdir)
        ids = [c.case_id for c in rbs_data.point_cases(rbs_data.point_sweep(self.box, "x"), pts)]
        pos = {cid: i for i, cid in enumerate(full.frame["case_id"])}
        for n in counts:
            rec_path = sdir / f"curve-{n}.json"
            if rec_path.is_file():
                out.spacefill.append(read_json_object(rec_path, "space-filling record"))
                continue
            rows = np.array([pos[c] for c in ids[:n] if c in pos], dtype=np.int64)
            model, fit_s = fit_model(self.model_cfg, full.subset(rows), calibration=calibration)
            out.trained += 1
            rec = {"n_cases": int(len(rows)), "metrics": relative_errors(model, holdout, self.targets), "fit_s": fit_s}
            write_json_atomic(rec, rec_path, allow_nan=True)
            out.spacefill.append(rec)
