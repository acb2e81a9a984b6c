"""Per-option cost of the realism options (issue 10): the fast-preset paper case (3000 r/min,
F = 50, 50, 50 N) with each option of liu2021_realistic on alone, all on, and all off, as the kernel's
wall time relative to the all-off baseline timed in turn in the same process (min of ``--repeat`` runs).
Also the batch of 64 cases (one model) per case, and that per-case time against issue 10's "today": the
scalar kernel of solver 1.1.0 (``batch_bench.scalar_rk4``, one case per call, the ideal model with the same
friction model; its fast case was the issue's 57-93 ms) on ``--batch`` cases of the same speeds, one call
each, timed in turn with the rest. The issue's target is that column <= 2 for "all of liu2021_realistic"
(the last row, liu2021_realistic_ehl, adds the EHL film inside the per-ball equilibrium and its damping).
Not a test: prints a table. ``--waviness-orders``: instead,
the cost of the race waviness against its number of orders (liu2021_realistic's waviness with orders 2 .. N,
ball diameters only, and none; 32 cases per batch), which separates the per-order cost from the fixed one.

    PYTHONPATH=. python pipelines/benchmarks/realism_bench.py [--repeat 5] [--friction analytical]
    PYTHONPATH=. python pipelines/benchmarks/realism_bench.py --waviness-orders [--friction none]
    PYTHONPATH=. python pipelines/benchmarks/realism_bench.py --per-friction [--repeat 2]

``--per-friction``: instead, the target's column for "all of liu2021_realistic" under each friction model
(the 1.1.0 scalar kernel's ideal case of the same model timed in turn with the batch).
"""

from __future__ import annotations

import argparse
import dataclasses
import time

from solver import OperatingPoint, fast_settings, liu2021, parameter_set, replace_path, simulate_batch

PAPER_CASE = OperatingPoint(speed_rpm=3000, force_x=50, force_y=50, force_z=50)


def variants() -> dict:
    real = parameter_set("liu2021_realistic").realism
    base = liu2021()
    return {
        "all off (liu2021)": base,
        "unbalance G2.5": dataclasses.replace(
            base, realism=dataclasses.replace(base.realism, unbalance=real.unbalance)
        ),
        "waviness + ball diameters": dataclasses.replace(
            base, realism=dataclasses.replace(base.realism, waviness=real.waviness)
        ),
        "split sharing": replace_path(base, {"realism.friction_sharing": 3}),
        "ball centrifugal force": replace_path(base, {"realism.ball_centrifugal": 1}),
        "all of liu2021_realistic": parameter_set("liu2021_realistic"),
        "all of liu2021_realistic_ehl": parameter_set("liu2021_realistic_ehl"),
    }


def waviness_variants() -> dict:
    """liu2021 with liu2021_realistic's race waviness and ball diameters, its highest order varied."""
    wav = parameter_set("liu2021_realistic").realism.waviness
    base = liu2021()

    def with_wav(**kw):
        return dataclasses.replace(
            base, realism=dataclasses.replace(base.realism, waviness=dataclasses.replace(wav, **kw))
        )

    return {
        "no waviness": base,
        "ball diameters only": with_wav(race_amplitude=0.0),
        "orders 2-2": with_wav(order_max=2),
        "orders 2-10 (liu2021_realistic)": with_wav(),
        "orders 2-20": with_wav(order_max=20),
    }


def waviness_orders(repeat: int, friction: str) -> None:
    settings = fast_settings()
    systems = waviness_variants()
    cases = {
        k: [(v, dataclasses.replace(PAPER_CASE, speed_rpm=1000 + 40 * i), friction) for i in range(32)]
        for k, v in systems.items()
    }
    for cs in cases.values():  # compile and warm every path
        simulate_batch(cs[:8], dataclasses.replace(settings, t_end=0.12))
    best = {k: float("inf") for k in systems}
    for _ in range(repeat):
        for k, cs in cases.items():  # in turn, so drifts of the machine hit every variant alike
            best[k] = min(best[k], simulate_batch(cs, settings)[0].wall_time)
    print(f"friction {friction!r}, fast preset, per case in a batch of 32 (kernel time), min of {repeat}")
    print("| race waviness | ms per case | ratio |")
    print("|---|---|---|")
    for k in systems:
        print(f"| {k} | {best[k] * 1e3:.1f} | {best[k] / best['no waviness']:.2f} |")


def per_friction(repeat: int, batch: int) -> None:
    """All of liu2021_realistic per friction model: per case in a batch against the 1.1.0 scalar kernel's ideal
    case of the same model, timed in turn (min of ``repeat``)."""
    from solver import available_models

    settings = fast_settings()
    real = parameter_set("liu2021_realistic")
    print(f"all of liu2021_realistic, fast preset, per case in a batch of {batch}, min of {repeat}")
    print("| friction | 1.1.0 scalar kernel, ideal [ms] | batched, all of liu2021_realistic [ms] | ratio |")
    print("|---|---|---|---|")
    for model in available_models():
        cases = [(real, dataclasses.replace(PAPER_CASE, speed_rpm=1000 + 40 * i), model) for i in range(batch)]
        simulate_batch(cases[:8], dataclasses.replace(settings, t_end=0.12))  # compile / load
        scalar = scalar_baseline(batch, model, settings)
        scalar()
        t_old = t_new = float("inf")
        for _ in range(repeat):
            t0 = time.perf_counter()
            scalar()
            t_old = min(t_old, (time.perf_counter() - t0) / batch)
            t_new = min(t_new, simulate_batch(cases, settings)[0].wall_time)
        print(f"| {model} | {1e3 * t_old:.1f} | {1e3 * t_new:.1f} | {t_new / t_old:.2f} |", flush=True)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--friction", default="analytical")
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--waviness-orders", action="store_true", help="the race waviness' cost per order instead")
    ap.add_argument(
        "--per-friction", action="store_true", help="all of liu2021_realistic against the scalar case, per model"
    )
    args = ap.parse_args(argv)
    if args.per_friction:
        per_friction(args.repeat, args.batch)
        return
    if args.waviness_orders:
        waviness_orders(args.repeat, args.friction)
        return
    settings = fast_settings()
    systems = variants()
    for sys_ in systems.values():  # compile and warm every path
        simulate_batch([(sys_, PAPER_CASE, args.friction)], dataclasses.replace(settings, t_end=0.12))
    scalar = scalar_baseline(args.batch, args.friction, settings)
    scalar()  # compile / load
    old = []
    one = {k: [] for k in systems}
    many = {k: [] for k in systems}
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        scalar()
        old.append((time.perf_counter() - t0) / args.batch)
        for k, sys_ in systems.items():  # in turn, so drifts of the machine hit every variant alike
            one[k].append(simulate_batch([(sys_, PAPER_CASE, args.friction)], settings)[0].wall_time)
            rs = simulate_batch(
                [
                    (sys_, dataclasses.replace(PAPER_CASE, speed_rpm=1000 + 40 * i), args.friction)
                    for i in range(args.batch)
                ],
                settings,
            )
            many[k].append(rs[0].wall_time)
    b1, bm = min(one["all off (liu2021)"]), min(many["all off (liu2021)"])
    t_old = min(old)
    print(f"friction {args.friction!r}, fast preset (1.1 s simulated), min of {args.repeat}")
    print(f"the 1.1.0 scalar kernel, all off: {t_old * 1e3:.1f} ms a case (one call each)")
    print(
        f"| options | one case [ms] | ratio | per case in a batch of {args.batch} [ms] | ratio | "
        "against the 1.1.0 scalar kernel |"
    )
    print("|---|---|---|---|---|---|")
    for k in systems:
        t1, tm = min(one[k]), min(many[k])
        print(f"| {k} | {t1 * 1e3:.1f} | {t1 / b1:.2f} | {tm * 1e3:.2f} | {tm / bm:.2f} | {tm / t_old:.2f} |")


def scalar_baseline(n: int, friction: str, settings):
    """A callable running the 1.1.0 scalar kernel over ``n`` ideal cases (liu2021, the batch's speeds)."""
    from pipelines.benchmarks.batch_bench import _packed, _scalar_run

    cases = [(liu2021(), dataclasses.replace(PAPER_CASE, speed_rpm=1000 + 40 * i), friction) for i in range(n)]
    _, y0, prepared = _packed(cases, settings)
    return _scalar_run(prepared, y0, settings)


if __name__ == "__main__":
    main()
