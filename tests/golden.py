"""Golden values of the solver: a few short simulations, every friction model, both traction-sharing
modes, stored in ``tests/golden.json`` with the ``SOLVER_VERSION`` they belong to (issue 9.3).

``tests/test_golden.py`` fails when a stored number changes while ``SOLVER_VERSION`` did not (bump it
in ``solver/api.py``, then regenerate), and when the version changed but the file was not
regenerated. Regenerate with::

    python -m tests.golden --write

which refuses to store changed numbers under the version they were recorded for (bump first).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

GOLDEN_PATH = Path(__file__).with_name("golden.json")
REGENERATE = "python -m tests.golden --write"
RTOL = 1e-6  # relative change that counts as a changed number (rounding-level changes pass)
# The torque's std and ripple of a model whose torque barely varies are rounding noise of its mean:
# compared to within this fraction of the same bearing's mean torque instead.
NOISE_FLOOR = 1e-9

# 40 ms simulated at dt = 5e-5 s after 10 ms discarded: ~10 ms of wall time per case once compiled
SETTINGS = {"dt": 5e-5, "t_end": 0.05, "t_settle": 0.01}
# The paper's case without its 50 N axial load (the 20 N preload only): vibration of order 1 rad/s^2.
# With 50 N axial the vibration from the equilibrium start is ~1e-7 rad/s^2, set by the equilibrium
# solver's residual, and a 1e-13 change of the load moves it by 1e-5: not a reproducible number.
OPERATING = {"speed_rpm": 3000.0, "force_x": 50.0, "force_y": 50.0, "force_z": 0.0}
EXTRA_CASES = (  # (name, operating overrides, model, sharing, settings overrides)
    ("palmgren-load-1000rpm-axial-against-preload", {"speed_rpm": 1000.0, "force_z": -10.0}, "palmgren", "load", {}),
    (
        "skf-load-4000rpm-paper-start",
        {"speed_rpm": 4000.0, "force_x": 80.0, "force_z": 50.0},
        "skf",
        "load",
        {"initial": "paper"},
    ),
)

# Cases with realism options switched on: {case name: dotted-path overrides of liu2021}; each is also in
# EXTRA_CASES (its operating point, model, sharing and settings).
SYSTEM_OVERRIDES = {
    # EHL film (physics-spec-realism section 4): alone, under a radial load that unloads balls (with the film
    # preloading every ball the response is otherwise at round-off level, not a reproducible number), and
    # with waviness so that the film loop's waviness terms count
    "palmgren-load-ehl-film-1000rpm-radial": {"realism.ehl_film": 1},
    "analytical-split-ehl-film-waviness": {
        "realism.ehl_film": 1,
        "realism.waviness.race_amplitude": 2e-7,
        "realism.waviness.ball_diameter_max": 2.5e-7,
    },
    # ball centrifugal force with the per-ball equilibrium (section 3), alone and with waviness and the
    # analytical model's outer-contact terms under "split" sharing
    "none-load-ball-centrifugal": {"realism.ball_centrifugal": 1},
    "analytical-split-ball-centrifugal-waviness": {
        "realism.ball_centrifugal": 1,
        "realism.waviness.race_amplitude": 2e-7,
        "realism.waviness.ball_diameter_max": 2.5e-7,
    },
    # the film inside the per-ball equilibrium (section 4.3 with 3), balls unloaded by a radial load
    "none-load-film-ball-centrifugal-1000rpm-radial": {"realism.ehl_film": 1, "realism.ball_centrifugal": 1},
    # the analytical model's EHL rolling resistance (section 4.7) under "split" sharing, with ball waviness
    # (section 2.2, spin orders) beside race waviness
    "analytical-split-rolling-ehl-ball-waviness": {
        "realism.rolling_resistance_ehl": 1,
        "realism.waviness.race_amplitude": 2e-7,
        "realism.waviness.ball_amplitude": 5e-8,
    },
    # the waviness copy of the series loop without "split" or rolling sums (their literal-False inlining, 1.7.2),
    # with a model that uses its Q^(4/3), Q^(5/3) sums; and the rolling sums after the per-ball equilibrium (at
    # the paper's case without axial load: with 50 N its 1x lines are ~1e-8 m/s^2, rounding noise that moved by
    # 1e-6 between a kernel compiled in the process and a cached one, before solver.cached_compile)
    "analytical-load-waviness": {
        "realism.waviness.race_amplitude": 2e-7,
        "realism.waviness.ball_diameter_max": 2.5e-7,
    },
    "analytical-load-rolling-ehl-ball-centrifugal": {
        "realism.rolling_resistance_ehl": 1,
        "realism.ball_centrifugal": 1,
    },
}
EXTRA_CASES += (
    (
        "palmgren-load-ehl-film-1000rpm-radial",
        {"speed_rpm": 1000.0, "force_x": 300.0, "force_y": 0.0},
        "palmgren",
        "load",
        {},
    ),
    ("analytical-split-ehl-film-waviness", {"force_z": 50.0}, "analytical", "split", {}),
    ("none-load-ball-centrifugal", {}, "none", "load", {}),
    ("analytical-split-ball-centrifugal-waviness", {"force_z": 50.0}, "analytical", "split", {}),
    (
        "none-load-film-ball-centrifugal-1000rpm-radial",
        {"speed_rpm": 1000.0, "force_x": 300.0, "force_y": 0.0},
        "none",
        "load",
        {},
    ),
    ("analytical-split-rolling-ehl-ball-waviness", {"force_z": 50.0}, "analytical", "split", {}),
    ("analytical-load-waviness", {"force_z": 50.0}, "analytical", "load", {}),
    ("analytical-load-rolling-ehl-ball-centrifugal", {}, "analytical", "load", {}),
)


def cases() -> list[tuple[str, dict, str, str, dict]]:
    """(name, operating point, friction model, sharing, settings) of every golden case: every
    registered model with each sharing mode at the paper's case, plus :data:`EXTRA_CASES`."""
    from solver import available_models
    from solver.friction import SHARING_MODES

    out = [(f"{m}-{s}", dict(OPERATING), m, s, dict(SETTINGS)) for m in available_models() for s in SHARING_MODES]
    out += [(n, {**OPERATING, **op}, m, s, {**SETTINGS, **st}) for n, op, m, s, st in EXTRA_CASES]
    return out


def compute() -> dict[str, dict[str, float]]:
    """Every scalar of every golden case, {case: {scalar: value}}."""
    from solver import FrictionSpec, OperatingPoint, SimulationSettings, liu2021, replace_path, simulate

    system = liu2021()
    return {
        name: dict(
            simulate(
                replace_path(system, SYSTEM_OVERRIDES.get(name, {})),
                OperatingPoint(**op),
                FrictionSpec(model, sharing=sharing),
                SimulationSettings(**st),
            ).scalars
        )
        for name, op, model, sharing, st in cases()
    }


def load(path: Path = GOLDEN_PATH) -> dict:
    return json.loads(path.read_text())


def differences(stored: dict[str, dict[str, float]], current: dict[str, dict[str, float]]) -> list[str]:
    """Human-readable list of the numbers that changed beyond RTOL (and of added/removed cases/scalars)."""
    out = []
    for case in sorted(set(stored) ^ set(current)):
        out.append(f"case {case!r} is {'new' if case in current else 'gone'}")
    for case in sorted(set(stored) & set(current)):
        old, new = stored[case], current[case]
        for k in sorted(set(old) ^ set(new)):
            out.append(f"{case}: scalar {k!r} is {'new' if k in new else 'gone'}")
        for k in sorted(set(old) & set(new)):
            a, b = old[k], new[k]
            floor = 0.0
            if k.startswith(("friction_torque_std_", "friction_torque_ripple_")):
                floor = NOISE_FLOOR * abs(old.get("friction_torque_mean_" + k.rsplit("_", 1)[1], 0.0))
            if not (math.isclose(a, b, rel_tol=RTOL, abs_tol=floor) or (math.isnan(a) and math.isnan(b))):
                out.append(f"{case}: {k} = {b!r}, golden {a!r}")
    return out


def write(path: Path = GOLDEN_PATH, force: bool = False) -> str:
    """Store the current numbers with the current SOLVER_VERSION; refuses changed numbers under an
    unchanged version unless ``force``."""
    from solver import SOLVER_VERSION

    current = compute()
    if path.exists() and not force:
        old = load(path)
        diff = differences(old["cases"], current)
        if diff and old["solver_version"] == SOLVER_VERSION:
            raise SystemExit(
                f"{len(diff)} golden numbers changed but SOLVER_VERSION is still {SOLVER_VERSION}: "
                f"bump it in solver/api.py first (or --force). First changes:\n  " + "\n  ".join(diff[:10])
            )
    payload = {
        "solver_version": SOLVER_VERSION,
        "regenerate": REGENERATE,
        "settings": SETTINGS,
        "rtol": RTOL,
        "cases": current,
    }
    path.write_text(json.dumps(payload, indent=1, sort_keys=True) + "\n")
    return f"wrote {len(current)} golden cases for SOLVER_VERSION {SOLVER_VERSION} to {path}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tests.golden", description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="regenerate tests/golden.json")
    ap.add_argument("--force", action="store_true", help="overwrite changed numbers without a version bump")
    args = ap.parse_args(argv)
    if args.write:
        print(write(force=args.force))
        return 0
    from solver import SOLVER_VERSION

    old = load()
    diff = differences(old["cases"], compute())
    print(
        f"golden.json: SOLVER_VERSION {old['solver_version']} (current {SOLVER_VERSION}); {len(diff)} changed numbers"
    )
    print("\n".join(diff[:50]))
    return 1 if diff else 0


if __name__ == "__main__":
    sys.exit(main())
