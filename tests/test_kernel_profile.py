"""pipelines/benchmarks/kernel_profile.py: the helpers that name the functions of the compiled code."""

from pipelines.benchmarks.kernel_profile import _function_of, _short


def test_short_names_come_from_numbas_itanium_mangled_names():
    mangled = "_ZN6solver8dynamics20centrifugal_contactsB4v175B122c8tJTIeFIjxB2IKSgI4CrvSCKg1"
    assert _short(mangled) == "solver.dynamics.centrifugal_contacts"
    assert _short("_ZN7cpython6solver9integrate10run_blocksB2v1") == "cpython.solver.integrate.run_blocks"
    assert _short("NRT_incref") == "NRT_incref"  # not mangled: unchanged


def test_an_address_belongs_to_the_last_function_starting_at_or_below_it():
    symbols = [(0x1000, "a"), (0x2000, "b"), (0x9000, "NRT_incref")]
    assert _function_of(0x0FFF, symbols) == "?"
    assert _function_of(0x1000, symbols) == "a"
    assert _function_of(0x1FFF, symbols) == "a"
    assert _function_of(0x2400, symbols) == "b"
    assert _function_of(0x9008, symbols) == "NRT_incref"
    assert _function_of(0x9100, symbols) == "?"  # past the runtime's tiny function: not attributed to it
