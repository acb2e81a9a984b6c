"""Training time and accuracy of the ``large`` run's accurate models, old settings against new.

Trains the ensemble and the distilled model of ``pipelines/configs/large.toml`` ("new") and of the
settings before issue 12.2 ("old", written out below) on the same training datasets, evaluates each
on the same fresh dataset, and prints, per model: training wall time, CPU time (this process and its
worker processes), the 1-minute load average before and after, and the accuracy figures of the
issue's targets (median / 95th percentile relative error of RMS and PTP of θ̈x, θ̈y; 90 % interval
coverage; dominant spectral peak in the right bin), side by side.

Make the datasets once with the existing tools (about 3 min of solver time on 2 cores)::

    rbs generate large-uniform --out /tmp/sc/large-uniform
    rbs generate large-contact-loss --out /tmp/sc/large-contact-loss
    python -c "import rbs_data; from pipelines.config import load_config; \\
        rbs_data.generate(load_config('large').eval_sweep(), '/tmp/sc/eval-2022')"   # the run's 1024 fresh cases

then::

    python -m pipelines.benchmarks.train_bench --data /tmp/sc/large-uniform /tmp/sc/large-contact-loss \\
        --fresh /tmp/sc/eval-2022 --out /tmp/sc/bench [--variants old new] [--models ensemble distilled]

The distilled model's teacher is the variant's ensemble with the same hyperparameters and seed, so
its fit is the ensemble's fit: it is trained once and handed to the distilled model as a fitted
``teacher`` (which the old code could not take: the old pipeline trained it twice, and the old
distilled time is reported as teacher + students). Fitted models are saved under ``--out`` with
their timings; ``--reuse`` evaluates saved ones again without training.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import time
from pathlib import Path

import numpy as np

from surrogates import load_dataset, load_model, make_model, save_model
from surrogates.evaluation import HEADLINE, evaluate

MLP_OLD = dict(
    hidden=(256, 256, 256, 256),
    batch_size=32,
    learning_rate=3e-3,
    weight_decay=1e-3,
    schedule="plateau",
    lr_patience=40,
    patience=400,
    max_epochs=4000,
)
OLD = {  # pipelines/configs/large.toml and the model defaults before issue 12.2
    "ensemble": ("ensemble", dict(n_members=5, n_jobs=2, estimator=("mlp", MLP_OLD))),
    "distilled": (
        "distilled",
        dict(
            n_synthetic=16000,
            box_share=0.5,
            jitter=0.05,
            teacher=("ensemble", dict(n_members=5, n_jobs=2, estimator=("mlp", MLP_OLD))),
            student=("mlp", {**MLP_OLD, "batch_size": 128, "patience": 400}),
            spread_student=("mlp", {**MLP_OLD, "hidden": (64, 64), "batch_size": 128, "patience": 200}),
        ),
    ),
}


def _build(spec):
    arch, params = spec
    return make_model(
        arch,
        **{
            k: _build(v) if isinstance(v, tuple) and len(v) == 2 and isinstance(v[1], dict) else v
            for k, v in params.items()
        },
    )


def variant_models(variant: str) -> dict:
    """{model name: unfitted model} of a variant: "old" (above) or "new" (pipelines/configs/large.toml)."""
    if variant == "old":
        return {name: _build(spec) for name, spec in OLD.items()}
    if variant == "new":
        from pipelines.config import load_config

        return {m.name: m.build() for m in load_config("large").models if m.name in ("ensemble", "distilled")}
    raise ValueError(f"variant = {variant!r}; known: old, new")


def _cpu() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def timed_fit(model, data) -> dict:
    load0 = os.getloadavg()[0]
    c0, t0 = _cpu(), time.perf_counter()
    model.fit(data)
    return {
        "wall_s": time.perf_counter() - t0,
        "cpu_s": _cpu() - c0,
        "load_before": load0,
        "load_after": os.getloadavg()[0],
    }


def figures(model, fresh) -> dict:
    s = evaluate(model, fresh, level=0.9).summary
    out = {}
    for t in HEADLINE:
        a = s["scalars"][t]["all"]
        out[t] = {"median": a["median_rel_error"], "p95": a["p95_rel_error"], "coverage": a.get("coverage")}
    out["peak_bin"] = {ch: b["all"]["peak_same_bin_rate"] for ch, b in s["spectra"].items()}
    out["lsd_p95_db"] = {ch: b["all"]["lsd_db"]["p95"] for ch, b in s["spectra"].items()}
    cl = s["regimes"].get("contact_loss", {}).get("inside", {}).get("rms_theta_x_ddot")
    if cl:
        out["contact_loss_rms_x"] = {
            "median": cl["median_rel_error"],
            "p95": cl["p95_rel_error"],
            "coverage": cl.get("coverage"),
        }
    return out


def run_variant(variant: str, data, fresh, out: Path, models: list[str], reuse: bool) -> dict:
    built = variant_models(variant)
    results = {}
    fitted = {}
    for name in models:
        d = out / variant / name
        if reuse and (d / "timing.json").is_file():
            model = load_model(d)
            timing = json.loads((d / "timing.json").read_text())
        else:
            model = built[name]
            teacher = fitted.get("ensemble")
            note = ""
            if name == "distilled" and teacher is not None and model.accepts_teacher(teacher):
                model.set_params(teacher=teacher)
                note = "teacher = the fitted ensemble"
            model.set_params(progress=False) if "progress" in model.get_params(deep=False) else None
            print(f"[{variant}] fitting {name} ...", flush=True)
            timing = timed_fit(model, data)
            if note:
                timing["note"] = note
                timing["teacher_wall_s"] = results["ensemble"]["timing"]["wall_s"]
                timing["teacher_cpu_s"] = results["ensemble"]["timing"]["cpu_s"]
            save_model(model, d)
            (d / "timing.json").write_text(json.dumps(timing))
        fitted[name] = model
        results[name] = {"timing": timing, "figures": figures(model, fresh)}
        print(f"[{variant}] {name}: {json.dumps(results[name]['timing'])}", flush=True)
    return results


def _pct(x) -> str:
    return "–" if x is None or (isinstance(x, float) and np.isnan(x)) else f"{100 * x:.2f}"


def print_table(all_results: dict) -> None:
    rows = []
    for variant, res in all_results.items():
        for name, r in res.items():
            t, f = r["timing"], r["figures"]
            wall, cpu = t["wall_s"], t["cpu_s"]
            if "teacher_wall_s" in t:  # the distilled model's own fit excluded its teacher
                wall_total, cpu_total = wall + t["teacher_wall_s"], cpu + t["teacher_cpu_s"]
                time_txt = f"{wall_total:.0f} ({wall:.0f} + teacher {t['teacher_wall_s']:.0f})"
                cpu_txt = f"{cpu_total:.0f}"
            else:
                time_txt, cpu_txt = f"{wall:.0f}", f"{cpu:.0f}"
            cells = [f"{variant} {name}", time_txt, cpu_txt, f"{t['load_before']:.1f}/{t['load_after']:.1f}"]
            for tg in HEADLINE:
                cells.append(f"{_pct(f[tg]['median'])} / {_pct(f[tg]['p95'])}")
            cov = [f[tg]["coverage"] for tg in ("rms_theta_x_ddot", "rms_theta_y_ddot")]
            cells.append(" / ".join(_pct(c) for c in cov))
            cells.append(" / ".join(_pct(v) for v in f["peak_bin"].values()))
            cl = f.get("contact_loss_rms_x")
            cells.append(f"{_pct(cl['median'])} / {_pct(cl['p95'])}" if cl else "–")
            rows.append(cells)
    head = [
        "model",
        "train wall [s]",
        "CPU [s]",
        "load 1 min",
        "RMS θ̈x",
        "RMS θ̈y",
        "PTP θ̈x",
        "PTP θ̈y",
        "coverage x / y",
        "peak bin x / y",
        "contact loss RMS θ̈x",
    ]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for cells in rows:
        print("| " + " | ".join(cells) + " |")
    print(
        "\nrelative errors: median / 95th percentile [%]; coverage of the 90 % interval [%]; "
        "train wall of a distilled model fed its variant's fitted ensemble: total (students + teacher)"
    )


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--data", nargs="+", required=True, help="training dataset directories (joined)")
    p.add_argument("--fresh", required=True, help="fresh evaluation dataset directory")
    p.add_argument("--out", required=True, help="directory for the fitted models and results.json")
    p.add_argument("--variants", nargs="+", default=["old", "new"])
    p.add_argument("--models", nargs="+", default=["ensemble", "distilled"])
    p.add_argument("--reuse", action="store_true", help="load models saved by an earlier run instead of training")
    a = p.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    data, fresh = load_dataset(a.data), load_dataset(a.fresh)
    print(f"training cases: {len(data)}; fresh cases: {len(fresh)}; cores: {os.cpu_count()}", flush=True)
    out = Path(a.out)
    results = {}
    path = out / "results.json"
    if path.is_file():
        results = json.loads(path.read_text())
    for v in a.variants:
        results[v] = run_variant(v, data, fresh, out, a.models, a.reuse)
        out.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(results, indent=1, default=float))
    print_table({v: results[v] for v in a.variants})


if __name__ == "__main__":
    main()
