"""The friction extension point cannot fail silently (issue 9.2): the numba dispatch is generated
from the registry, an unknown code is an error (Python side) or NaN torques (kernel side), and a
model that does not have the fixed four-component signature is refused at registration."""

import math
from dataclasses import dataclass

import numpy as np
import pytest

from solver import OperatingPoint, SimulationSettings, available_models, get_model
from solver.api import build_problem
from solver.errors import UnknownNameError
from solver.friction import base, dispatch
from solver.friction.base import FrictionModel, conformance_errors, register
from solver.integrate import STATUS_NONFINITE
from solver.jit import inline_kernel
from solver.layout import pack

UNKNOWN_CODE = 1 + max(get_model(m).code for m in available_models())


@dataclass(frozen=True)
class _NoCoefficients:
    pass


@inline_kernel
def _constant_kernel(p, off, f_r, f_a, s4, s5, s4o, s5o, sr, sro):
    return 1.0, 2.0, 3.0, p[off]


@inline_kernel
def _three_components(p, off, f_r, f_a, s4, s5, s4o, s5o, sr, sro):
    return 1.0, 2.0, 3.0


@inline_kernel
def _wrong_arguments(p, off, f_r, f_a):
    return 0.0, 0.0, 0.0, 0.0


def _block(coefficients, system, bc, speed_rpm):
    return np.array([4.0])


def fake_model(kernel=_constant_kernel, names=("a", "b", "c", "d"), code=UNKNOWN_CODE, **kw):
    return FrictionModel("fifth", code, _NoCoefficients, kw.pop("block", _block), names, kernel, **kw)


def test_dispatch_has_a_branch_for_every_registered_model():
    assert dispatch.HANDLED_CODES == {get_model(m).code for m in available_models()}
    src = dispatch.dispatch_source(dispatch.MODELS)
    for m in available_models():
        assert f"if code == {get_model(m).code}:   # {m}" in src


def test_unknown_code_gives_nan_torques_in_the_kernel():
    q = np.full(8, 10.0)
    comps = dispatch.friction_components(UNKNOWN_CODE, np.zeros(4), 0, 50.0, 20.0, q, np.cbrt(q))
    assert len(comps) == 4 and all(math.isnan(c) for c in comps)


def test_unknown_code_is_refused_at_pack_time_naming_the_known_models(system):
    p, bc, _ = build_problem(system, OperatingPoint(), "skf", SimulationSettings())
    known = r"known: 'none' \(code 0\)"
    with pytest.raises(UnknownNameError, match=rf"code {UNKNOWN_CODE} has no dispatch branch.*{known}"):
        pack(system, OperatingPoint(), bc, UNKNOWN_CODE, "load", np.zeros(0), 0.0)


def test_integrator_stops_on_an_unknown_code(system):
    """Past the pack-time check (codes edited by hand), the NaN torques trip the non-finite check."""
    from solver.batch import integrate_batch, pack_batch, prepare, start_states

    settings = SimulationSettings(dt=5e-5, t_end=0.01, t_settle=0.0)
    case = prepare(system, OperatingPoint(), "skf", settings)
    batch = pack_batch([case])
    y0, _ = start_states(batch, [case], settings)
    batch.codes[:] = UNKNOWN_CODE
    run = integrate_batch(batch, y0, settings)
    assert run.status[0] == STATUS_NONFINITE and run.stop[0] <= 2


def test_a_fifth_model_needs_no_dispatch_edit():
    """The generator gives a new model its branch; the known ones keep theirs."""
    fifth = fake_model()
    generated = dispatch.generate_dispatch((*dispatch.MODELS, fifth))
    s4, s5 = 10.0 ** (4 / 3) * 8, 10.0 ** (5 / 3) * 8  # ball-load sums of eight 10 N balls
    assert generated(UNKNOWN_CODE, np.array([4.0]), 0, 1.0, 1.0, s4, s5, s4, s5, 0.0, 0.0) == (1.0, 2.0, 3.0, 4.0)
    p = get_model("palmgren")
    palmgren_block = np.array([5.0, 0.0, 0.0, 65.0, 24e3, 1.0])
    assert generated(p.code, palmgren_block, 0, 0.0, 0.0, s4, s5, s4, s5, 0.0, 0.0) == (5e-3, 0.0, 0.0, 0.0)
    assert all(math.isnan(c) for c in generated(UNKNOWN_CODE + 1, np.zeros(1), 0, 1.0, 1.0, s4, s5, s4, s5, 0.0, 0.0))


def test_generated_dispatch_is_cached_per_registry():
    a = dispatch.registry_tag(dispatch.MODELS)
    assert a == dispatch.registry_tag(dispatch.MODELS) != dispatch.registry_tag((*dispatch.MODELS, fake_model()))


def test_every_registered_model_conforms():
    for name in available_models():
        assert conformance_errors(get_model(name)) == []


@pytest.mark.parametrize(
    "model, fragment",
    [
        (fake_model(kernel=_three_components), "must return a tuple of 4 torques"),
        (fake_model(kernel=_wrong_arguments), "kernel arguments ('p', 'off', 'f_r', 'f_a') must be"),
        (fake_model(kernel=_constant_kernel.py_func), "must be a numba function"),
        (fake_model(names=("a", "b", "c")), "component_names ('a', 'b', 'c') must be a tuple of 4"),
        (fake_model(code=-1), "code -1 must be an int >= 0"),
        (fake_model(block=lambda coefficients, system: None), "block must take"),
    ],
)
def test_nonconforming_models_are_described(model, fragment):
    assert any(fragment in e for e in conformance_errors(model)), conformance_errors(model)


def test_register_refuses_nonconforming_and_late_models(monkeypatch):
    monkeypatch.setattr(base, "_SEALED", False)
    monkeypatch.setattr(base, "_REGISTRY", dict(base._REGISTRY))
    with pytest.raises(TypeError, match="'fifth' does not conform: kernel must return a tuple of 4"):
        register(fake_model(kernel=_three_components))
    with pytest.raises(ValueError, match="code 2 is already taken"):
        register(fake_model(code=get_model("skf").code))
    monkeypatch.setattr(base, "_SEALED", True)
    with pytest.raises(RuntimeError, match="registered after the numba dispatch was generated"):
        register(fake_model())
