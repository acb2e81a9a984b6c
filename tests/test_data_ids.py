"""Case ids: the documented hash rule, stable across processes, sensitive to what changes numbers."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import subprocess
import sys

import solver
from rbs_data.cases import CaseContext, case_id, iter_cases
from tests.test_data_common import tiny_sweep

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_id_is_the_documented_hash():
    system, op = solver.liu2021(), solver.OperatingPoint(speed_rpm=2000.0)
    settings = solver.SimulationSettings(dt=5e-5, t_end=0.15, t_settle=0.05)
    inputs = {
        "operating.speed_rpm": 2000.0,
        "operating.force_x": 50.0,
        "operating.force_y": 50.0,
        "operating.force_z": 50.0,
        **solver.flatten(system),
    }
    spec = solver.FrictionSpec("skf")
    sett = {k: v for k, v in solver.flatten(settings).items() if k != "store_signals"}
    payload = {
        "friction": {"model": "skf", "coefficients": dataclasses.asdict(spec.coefficients), "sharing": spec.sharing},
        "inputs": inputs,
        "settings": sett,
        "solver_version": solver.SOLVER_VERSION,
    }
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
    expected = hashlib.sha256(text.encode()).hexdigest()[:16]
    assert case_id(system, op, "skf", settings) == expected


def test_id_from_design_equals_id_from_objects():
    s = tiny_sweep()
    ctx = CaseContext(s)
    for case in iter_cases(s, ctx):
        system, op = ctx.build(case.updates)
        assert case.case_id == case_id(system, op, case.friction_model, s.settings)


def test_id_ignores_representation_but_not_values():
    s = tiny_sweep()
    ctx = CaseContext(s)
    a = ctx.make_case({"operating.speed_rpm": 3000}, "skf").case_id
    assert ctx.make_case({"operating.speed_rpm": 3000.0}, "skf").case_id == a
    assert ctx.make_case({"operating.speed_rpm": 3000.0000001}, "skf").case_id != a
    assert ctx.make_case({"operating.speed_rpm": 3000.0}, "none").case_id != a
    system, op = ctx.build({"operating.speed_rpm": 3000.0})
    assert case_id(system, op, "skf", s.settings, solver_version="0.0.0-other") != a
    assert case_id(system, op, "skf", dataclasses.replace(s.settings, dt=2.5e-5)) != a
    assert case_id(system, op, "skf", dataclasses.replace(s.settings, store_signals=True)) == a
    other = solver.replace_path(system, {"bearing_damping": 4000.0})
    assert case_id(other, op, "skf", s.settings) != a


def test_ids_are_stable_across_processes():
    s = tiny_sweep()
    here = [c.case_id for c in iter_cases(s)]
    assert len(set(here)) == len(here) == 6
    code = (
        "from tests.test_data_common import tiny_sweep; from rbs_data.cases import iter_cases; "
        "print(' '.join(c.case_id for c in iter_cases(tiny_sweep())))"
    )
    for seed in ("1", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        out = subprocess.run(
            [sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, check=True
        )
        assert out.stdout.split() == here
