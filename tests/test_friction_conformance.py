"""Conformance suite of the friction-model plug-ins, parametrised over every registered model
(issue 9.4, in the manner of scikit-learn's ``check_estimator``): a newly registered model is tested
here without anyone writing a test for it. Model-specific values are in ``test_friction.py``."""

import dataclasses
import math
import re

import numpy as np
import pytest
from numba import njit

from solver import (
    FrictionSpec,
    ParameterError,
    available_models,
    bearing_friction_torque,
    dynamics,
    get_model,
    replace_path,
)
from solver.friction import dispatch
from solver.friction.base import N_COMPONENTS, conformance_errors
from solver.friction.none import CODE as NO_FRICTION
from solver.geometry import bearing_constants
from solver.jit import DEFAULT_OPTIONS, loop_options
from solver.static import solve_bearing
from solver.vmath import flat_view

MODELS = available_models()
SPEEDS = (0.0, 500.0, 3000.0, 8000.0)  # r/min
LOADS = ((0.0, 0.0), (80.0, 0.0), (0.0, 60.0), (150.0, 40.0), (400.0, 300.0))  # (radial, axial) [N]


def components(name, system, speed, f_r, f_a, q=None):
    """(Python path, the model's own kernel, the dispatch) component tuples at one operating point."""
    m = get_model(name)
    if q is None:
        q = (
            solve_bearing(system, radial_load=f_r, axial_load=f_a).ball_loads
            if (f_r or f_a)
            else np.zeros(system.bearing.n_balls)
        )
    q = np.ascontiguousarray(q, dtype=float)
    blk = np.asarray(
        m.block(m.default_coefficients(), system, bearing_constants(system.bearing, system.material), speed),
        dtype=float,
    )
    python = bearing_friction_torque(name, system, speed, f_r, f_a, ball_loads=q)
    s4, s5 = dispatch.load_sums(q, np.cbrt(q))
    own = m.kernel(blk, 0, f_r, f_a, s4, s5, s4, s5, 0.0, 0.0)  # the kernels take contact-load sums
    routed = dispatch.friction_components(m.code, blk, 0, f_r, f_a, q, np.cbrt(q))
    return python, own, routed, blk


@pytest.mark.parametrize("name", MODELS)
def test_interface_conforms(name):
    m = get_model(name)
    assert conformance_errors(m) == []
    assert m.code in dispatch.HANDLED_CODES and m.display_name


@pytest.mark.parametrize("name", MODELS)
def test_four_finite_nonnegative_components_everywhere(system, name):
    """Every component is a finite, non-negative torque [N m] (each is a dissipation) over a grid of
    speeds and loads; the total is their sum."""
    for speed in SPEEDS:
        for f_r, f_a in LOADS:
            python, own, _, _ = components(name, system, speed, f_r, f_a)
            assert len(own) == N_COMPONENTS
            assert all(math.isfinite(c) and c >= 0.0 for c in own), (speed, f_r, f_a, own)
            assert python.total == pytest.approx(sum(own), rel=1e-15, abs=0.0)


@pytest.mark.parametrize("name", MODELS)
def test_python_path_equals_the_dispatched_kernel(system, name):
    """``bearing_friction_torque`` and the dispatch by code give the model's own kernel, to the last
    bits: they are separately compiled copies of one formula, and under the kernels' fast-math
    contraction the polynomials of ``solver.vmath`` may round differently in each (a few ulp allowed)."""
    for speed in SPEEDS[1:]:
        for f_r, f_a in LOADS:
            python, own, routed, _ = components(name, system, speed, f_r, f_a)
            assert tuple(routed) == pytest.approx(tuple(own), rel=2e-15, abs=0.0)
            for label, c in zip(get_model(name).component_names, own):
                if not label.startswith("unused"):
                    assert python.components[label] == pytest.approx(c, rel=2e-15, abs=0.0)


@pytest.mark.parametrize("name", MODELS)
def test_torque_does_not_decrease_with_load(system, name):
    """More radial or axial load never lowers the friction torque (at a fixed speed)."""
    for speed in (500.0, 3000.0):
        radial = [components(name, system, speed, f_r, 20.0)[0].total for f_r in (10.0, 50.0, 200.0, 800.0)]
        axial = [components(name, system, speed, 50.0, f_a)[0].total for f_a in (10.0, 50.0, 200.0, 800.0)]
        assert np.all(np.diff(radial) >= 0.0) and np.all(np.diff(axial) >= 0.0), (radial, axial)


@pytest.mark.parametrize("name", MODELS)
def test_torque_at_zero_load_is_the_limit_of_small_loads(system, name):
    """The load-dependent part vanishes continuously as the load goes to zero (no jump, no NaN from
    a 0^y or a division by the load), and at zero speed and load the torque is the smallest of the
    grid: no model creates torque as load or speed fall. The no-friction model is zero everywhere."""
    eps = 1e-9  # [N]; ball loads scaled from the 1 N equilibrium (the static solver does not reach 1e-9 N)
    q_small = eps * solve_bearing(system, radial_load=1.0).ball_loads
    for speed in SPEEDS:
        zero = components(name, system, speed, 0.0, 0.0)[0].total
        small = components(name, system, speed, eps, 0.0, q=q_small)[0].total
        assert small == pytest.approx(zero, abs=1e-6)
    rest = components(name, system, 0.0, 0.0, 0.0)[0].total
    grid = [components(name, system, s, f_r, f_a)[0].total for s in SPEEDS for f_r, f_a in LOADS]
    assert rest <= min(grid)
    if get_model(name).code == NO_FRICTION:
        assert max(grid) == 0.0


@pytest.mark.parametrize("name", MODELS)
def test_kernel_reads_only_its_block(system, name):
    """The block has the same size at every speed and for another bearing, and the kernel reads
    nothing outside it: placed between NaNs in a larger vector, it gives the same finite torques."""
    sizes = {components(name, system, s, 80.0, 20.0)[3].size for s in SPEEDS}
    other = replace_path(system, {"bearing.n_balls": 9, "bearing.pitch_diameter": 0.07})
    sizes.add(components(name, other, 3000.0, 80.0, 20.0)[3].size)
    assert len(sizes) == 1
    _, own, _, blk = components(name, system, 3000.0, 150.0, 40.0)
    pad = 7
    p = np.concatenate([np.full(pad, np.nan), blk, np.full(pad, np.nan)])
    q = solve_bearing(system, radial_load=150.0, axial_load=40.0).ball_loads
    s4, s5 = dispatch.load_sums(q, np.cbrt(q))
    assert get_model(name).kernel(p, pad, 150.0, 40.0, s4, s5, s4, s5, 0.0, 0.0) == own


@pytest.mark.parametrize("name", MODELS)
def test_coefficients_are_frozen_validated_and_typed(system, name):
    m = get_model(name)
    c = m.default_coefficients()
    assert isinstance(c, m.coefficients_type) and FrictionSpec(name).coefficients == c
    fields = dataclasses.fields(c)
    if fields:
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(c, fields[0].name, 1.0)
    for other in MODELS:
        if get_model(other).coefficients_type is not m.coefficients_type:
            with pytest.raises(ParameterError, match=f"must be {m.coefficients_type.__name__}"):
                FrictionSpec(name, coefficients=get_model(other).default_coefficients())
            break
    for sharing in ("load", "uniform"):
        assert (
            FrictionSpec(name, sharing=sharing)
            .block(system, bearing_constants(system.bearing, system.material), 3000.0)
            .dtype
            == np.float64
        )


@pytest.mark.parametrize("rolling", [False, True])
@pytest.mark.parametrize("name", MODELS)
def test_the_batched_lane_loop_vectorises(name, rolling):
    """The model's law in the batched kernel's loop over a block's lanes (``dynamics.friction_lanes``, with
    and without the EHL rolling sums) compiles to vector arithmetic only: no scalar floating-point operation is
    left in the optimised LLVM IR. A law with a libm call (``x ** y``, ``math.sin``; use ``solver.vmath``), a
    branch, or constants LLVM prices as gathers leaves the loop scalar; on an AVX2 machine that made the SKF
    kernel 1.9x slower (solver 1.7.5). A model without arithmetic (no friction) has neither kind."""
    namespace = {"flat_view": flat_view, "friction_lanes": dynamics.friction_lanes}
    exec(f"def lanes(ws):\n    friction_lanes(flat_view(ws), {int(get_model(name).code)}, {rolling})\n", namespace)
    lanes = njit(**DEFAULT_OPTIONS)(namespace["lanes"])
    with loop_options(True):  # as the kernels compile (solver.jit)
        lanes(np.zeros((dynamics.workspace_rows(8), dynamics.BLOCK)))
    ir = next(iter(lanes.inspect_llvm().values()))
    scalar = re.findall(r"= (?:fadd|fsub|fmul|fdiv)\b[^<\n]* double [^\n]*", ir)
    assert not scalar, f"{len(scalar)} scalar floating-point operations, e.g. {scalar[0].strip()}"
    if get_model(name).code != NO_FRICTION:
        assert re.search(r"= (?:fadd|fsub|fmul|fdiv)\b[^\n]*<\d+ x double>", ir)
