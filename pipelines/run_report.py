"""The markdown report of an ``rbs run`` (``report.md`` in the output directory): data, models and
their figures, champion, design loop, provenance. Written by the ``report`` stage (:mod:`pipelines.stages.report`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .config import PipelineConfig
    from .results import PipelineResult


def adaptive_lines(adaptive, rel) -> list[str]:
    """The report's adaptive-sampling section: rounds, stop reason, error against cases (both curves)."""
    if not adaptive:
        return []
    c = adaptive["curve"]
    lines = [
        "## Adaptive sampling",
        "",
        f"Model `{adaptive['model']}`, acquisition `{adaptive['acquisition']}`: {len(c['adaptive'])} rounds, "
        f"{adaptive['n_cases']} training cases; stopped on {adaptive['stop'] or 'nothing'}. Held-out error on "
        f"the fresh cases of `{rel(adaptive['holdout'])}` (not the evaluation set), mean over the targets.",
        "",
        "| cases | adaptive median | adaptive p95 | space-filling median | space-filling p95 |",
        "|---|---|---|---|---|",
    ]
    sf = {p["n_cases"]: p["metrics"] for p in c["spacefill"]}
    for p in c["adaptive"]:
        m, s = p["metrics"], sf.get(p["n_cases"], {})
        lines.append(
            f"| {p['n_cases']} | {_pct(m['median_rel_error'])} | {_pct(m['p95_rel_error'])} | "
            f"{_pct(s.get('median_rel_error'))} | {_pct(s.get('p95_rel_error'))} |"
        )
    return lines + ["", f"![held-out error against cases]({rel(adaptive['figure'])})", ""]


def feature_set_lines(info) -> list[str]:
    """The section "Feature sets" (stage ``features``): one row per compared set."""
    if not info:
        return []
    lines = [
        "## Feature sets",
        "",
        f"Model `{info['model']}` refitted on the training data with each set of derived inputs and scored "
        "on the fresh evaluation cases (mean over the evaluation targets); prediction throughput batched "
        "over 1e5 in-box rows, this machine.",
        "",
        "| feature set | features | median rel. err | p95 rel. err | peak bin θ̈x | fit [s] | predictions/s |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in info["sets"]:
        m = row["metrics"]
        lines.append(
            f"| {row['set']} | {row['n_features']} | {_pct(m.get('eval.median_rel_error'))} | "
            f"{_pct(m.get('eval.p95_rel_error'))} | {_pct(m.get('eval.theta_x_ddot.peak_same_bin_rate'))} | "
            f"{row['fit_seconds']:.1f} | {row['predict_rows_per_s']:.3g} |"
        )
    return lines + [""]


def stage_time_lines(result: PipelineResult, adaptive=None) -> list[str]:
    """The section "Wall time by stage": seconds and share of each stage so far (the report's own time
    is in ``run.json``), and the adaptive stage's split when it ran."""
    sec = dict(result.stage_seconds or {})
    if not sec:
        return []
    total = result.wall_time_s or sum(sec.values())
    lines = ["## Wall time by stage", "", "| stage | seconds | share |", "|---|---|---|"]
    for k, v in sec.items():
        lines.append(f"| {k} | {v:.1f} | {v / total:.0%} |")
    lines.append(f"| **total** (set-up included) | {total:.1f} | |")
    split = (adaptive or {}).get("seconds")
    if split:
        lines += ["", "Adaptive stage: " + ", ".join(f"{k} {v:.1f} s" for k, v in split.items()) + "."]
    return lines + [""]


def write_pipeline_report(
    result: PipelineResult, cfg: PipelineConfig, path: Path, adaptive=None, feature_sets=None
) -> Path:
    """The pipeline's markdown report: data, models and their figures, champion, design loop, provenance
    (and ``adaptive``, the adaptive stage's info, and ``feature_sets``, the feature comparison, when
    they ran), and the wall time by stage."""
    out = path.parent
    rel = lambda p: Path(p).resolve().relative_to(out.resolve()).as_posix()  # noqa: E731
    r = result.reproducibility
    sweeps = cfg.train_sweeps()
    lines = [
        f"# rbs pipeline `{cfg.name}`",
        "",
        cfg.description,
        "",
        f"MLflow run `{result.run_id}` in {result.tracking_uri} (experiment {cfg.experiment!r}); "
        f"config fingerprint `{result.config_fingerprint}`; rbs {r['rbs_version']}, solver {r['solver_version']}, "
        f"git {r['git_commit'][:12]}{' (dirty)' if r['git_dirty'] == 'true' else ''}.",
        "",
        "## Data",
        "",
        "| dataset | sweep | cases ok | planned | computed now | failed | digest |",
        "|---|---|---|---|---|---|---|",
    ]
    for d in result.datasets.values():
        where = f"joins {', '.join(d.parts)}" if d.parts else f"`{rel(d.path)}`"
        lines.append(
            f"| {d.role} ({where}) | {d.sweep} | {d.n_cases} | {d.n_planned} | {d.n_computed} | "
            f"{d.n_failed} | `{d.digest}` |"
        )
    lines += [
        "",
        "Evaluation cases are fresh solver runs drawn inside the training ranges with another design "
        "and seed; none of them is a training case.",
        "",
    ]
    figs_dir = out / "figures" / "data"  # one subfolder per training sweep when there are several
    for f in sorted(figs_dir.rglob("*.png")):
        lines += [f"![{f.relative_to(figs_dir).with_suffix('').as_posix()}]({rel(f)})", ""]
    lines += adaptive_lines(adaptive, rel)
    metric = cfg.selection.metric
    lines += [
        "## Models",
        "",
        f"Figures are the mean over {', '.join(cfg.evaluation.targets)} on the fresh cases; relative error "
        f"= |predicted − true| / true; R² on log10 values; coverage of the {cfg.evaluation.level:.0%} interval "
        f"(models with uncertainty). Selection by `{metric}` "
        f"({'higher' if cfg.selection.higher_is_better else 'lower'} is better).",
        "",
        "| model | architecture | fit [s] | reused | median rel. err | p95 rel. err | max rel. err | R² log10 | "
        "coverage | version | report |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for o in result.models.values():
        m = o.metrics
        star = " **best**" if o.name == result.best else ""
        lines.append(
            f"| {o.name}{star} | {o.architecture} | {o.fit_seconds:.1f} | {'yes' if o.reused else 'no'} | "
            f"{_pct(m.get('eval.median_rel_error'))} | {_pct(m.get('eval.p95_rel_error'))} | "
            f"{_pct(m.get('eval.max_rel_error'))} | {_num(m.get('eval.r2_log10'))} | "
            f"{_pct(m.get('eval.coverage'))} | {o.version} | [report]({rel(o.report)}) |"
        )
    c = result.champion
    lines += [
        "",
        "## Champion",
        "",
        f"`{c['uri']}` is version {c['version']} ({c['reason']}; {'moved' if c['changed'] else 'unchanged'} "
        f"by this run). Query it with",
        "",
        "```bash",
        f"rbs predict --model {c['uri']} --speed 3000 --fx 50 --fy 50 --fz 50 --friction skf",
        "```",
        "",
    ]
    best = result.models[result.best]
    scatter = Path(best.report).parent / "scatter.png"
    if scatter.is_file():
        lines += [f"Predicted against true on the fresh cases ({best.name}):", "", f"![scatter]({rel(scatter)})", ""]
    for f in sorted((out / "figures").glob("training_*.png")):
        lines += [f"![{f.stem}]({rel(f)})", ""]
    if result.design_loop:
        from .design_loop import report_lines

        lines += report_lines(result.design_loop, rel)
    lines += feature_set_lines(feature_sets)
    lines += stage_time_lines(result, adaptive)
    lines += [
        "## Reproduce",
        "",
        "```bash",
        f"rbs run {cfg.source if Path(cfg.source).is_file() else cfg.name}",
        "```",
        "",
        "Re-running reuses the datasets and the trained models (same fingerprints) and gives the same "
        "figures; `--retrain` refits with the same seeds.",
        "",
        "Seeds: training design "
        + ", ".join(f"{s.design.seed}" + (f" ({s.name})" if len(sweeps) > 1 else "") for s in sweeps)
        + ", evaluation design "
        + str(cfg.eval_sweep().design.seed)
        + ", models "
        + ", ".join(f"{m.name} {dict(m.params).get('seed', '-')}" for m in cfg.models)
        + ".",
        "",
        "Libraries: " + ", ".join(f"{k[4:]} {v}" for k, v in r.items() if k.startswith("lib.")) + ".",
        "",
    ]
    path.write_text("\n".join(lines))
    return path


def _pct(v) -> str:
    return "–" if v is None or not math.isfinite(v) else f"{100 * v:.2f} %"


def _num(v) -> str:
    return "–" if v is None or not math.isfinite(v) else f"{v:.4f}"
