"""Golden values: a number that changes must come with a SOLVER_VERSION bump (issue 9.3).

The stored numbers (``tests/golden.json``, see :mod:`tests.golden`) are this solver's own outputs
recorded at a given ``SOLVER_VERSION``, not an independent truth: they guard against unannounced
changes. Regenerate with ``python -m tests.golden --write`` after bumping the version.
"""

import pytest

from solver import SOLVER_VERSION
from tests import golden


@pytest.fixture(scope="module")
def stored():
    return golden.load()


def test_golden_file_belongs_to_this_solver_version(stored):
    assert stored["solver_version"] == SOLVER_VERSION, (
        f"tests/golden.json holds the numbers of SOLVER_VERSION {stored['solver_version']}, the solver is "
        f"{SOLVER_VERSION}: regenerate with `{golden.REGENERATE}`"
    )


def test_golden_cases_cover_every_model_and_sharing_mode(stored):
    assert sorted(stored["cases"]) == sorted(name for name, *_ in golden.cases()), (
        f"the golden cases changed (a friction model or sharing mode was added?): regenerate with `{golden.REGENERATE}`"
    )


def test_simulated_numbers_match_the_golden_values(stored):
    diff = golden.differences(stored["cases"], golden.compute())
    assert not diff, (
        f"{len(diff)} simulated numbers differ from the golden values of SOLVER_VERSION "
        f"{stored['solver_version']}. If the change is intended, bump SOLVER_VERSION in solver/api.py and "
        f"regenerate with `{golden.REGENERATE}`. First differences:\n  " + "\n  ".join(diff[:15])
    )


def test_differences_detects_a_changed_number(stored):
    """The comparison itself can fail: a relative change of 10 RTOL in one scalar is reported."""
    case = sorted(stored["cases"])[0]
    changed = {c: dict(v) for c, v in stored["cases"].items()}
    changed[case]["rms_theta_x_ddot"] *= 1 + 10 * golden.RTOL
    assert golden.differences(stored["cases"], changed) == [
        f"{case}: rms_theta_x_ddot = {changed[case]['rms_theta_x_ddot']!r}, "
        f"golden {stored['cases'][case]['rms_theta_x_ddot']!r}"
    ]
    assert golden.differences(stored["cases"], stored["cases"]) == []


def test_write_refuses_changed_numbers_under_the_same_version(tmp_path, monkeypatch, stored):
    path = tmp_path / "golden.json"
    bad = {c: {k: v * 2 for k, v in s.items()} for c, s in stored["cases"].items()}
    path.write_text(__import__("json").dumps({**stored, "cases": bad}))
    monkeypatch.setattr(golden, "compute", lambda: stored["cases"])
    with pytest.raises(SystemExit, match=f"changed but SOLVER_VERSION is still {SOLVER_VERSION}"):
        golden.write(path)
