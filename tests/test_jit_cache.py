"""The numba disk cache is keyed on the solver's sources and the jit options (issue 9.1, issue 11).

numba by itself invalidates a cached function only when its own file changes; the kernels inline
functions of other files, so an edited friction formula used to leave ``simulate()`` and
``bearing_friction_torque()`` returning the old value from the cache.
"""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import solver
from solver import jit
from solver.integrate import run_blocks

SOLVER_DIR = Path(solver.__file__).resolve().parent

PROBE = """
import json
from solver import OperatingPoint, SimulationSettings, bearing_friction_torque, liu2021, simulate
from solver.integrate import run_blocks
import solver.jit
r = simulate(liu2021(), OperatingPoint(), "skf", SimulationSettings(dt=5e-5, t_end=0.01, t_settle=0.0))
print(json.dumps({"mean": r.scalars["friction_torque_mean_left"],
                  "python": bearing_friction_torque("skf", liu2021(), 3000.0, 80.0, 20.0).total,
                  "hits": sum(run_blocks.stats.cache_hits.values()), "file": solver.__file__,
                  "cache": str(solver.jit.CACHE_DIR)}))
"""


def copy_solver(dst: Path) -> Path:
    shutil.copytree(SOLVER_DIR, dst / "solver", ignore=shutil.ignore_patterns("__pycache__"))
    return dst / "solver"


def probe(root: Path) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", PROBE],
        check=True,
        capture_output=True,
        text=True,
        cwd=root,
        env={"PYTHONPATH": str(root), "PATH": "", "OMP_NUM_THREADS": "1", "HOME": str(root)},
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_source_hash_covers_every_solver_source(tmp_path):
    """Editing any solver source (here a constant of friction/skf.py) changes the hash; an
    identical copy elsewhere has the same hash (the hash is over relative paths and contents)."""
    copy = copy_solver(tmp_path)
    assert jit.source_hash(copy) == jit.SOURCE_HASH
    skf = copy / "friction" / "skf.py"
    skf.write_text(skf.read_text().replace("NMM_TO_NM = 1e-3", "NMM_TO_NM = 2e-3", 1))
    assert jit.source_hash(copy) != jit.SOURCE_HASH


def test_solver_kernels_are_cached_under_the_source_hash():
    path = Path(run_blocks._cache.cache_path)
    assert path.relative_to(jit.CACHE_DIR).parts[0] == jit.options_tag({**jit.DEFAULT_OPTIONS, "nogil": True})


def test_jit_options_select_the_cache_directory():
    """Two kernels from one factory differing only in ``parallel=`` get different cache directories
    (numba's own index does not tell them apart; issue 11)."""

    def factory(parallel):
        @jit.jit(parallel=parallel)
        def twice(x):
            return 2.0 * x

        return twice

    serial, parallel = factory(False), factory(True)
    assert serial._cache.cache_path != parallel._cache.cache_path
    assert jit.options_tag({"parallel": True}) == jit.options_tag({"parallel": True})


def test_functions_outside_the_solver_keep_numbas_locators():
    import numpy as np  # noqa: F401  (a file outside solver/)

    assert jit.SolverCacheLocator.from_function(np.cos, str(Path(np.__file__))) is None


@pytest.mark.slow
def test_edited_friction_formula_is_seen_after_the_cache_was_filled(tmp_path):
    """A copy of the solver fills its cache; the same copy with the N mm -> N m factor of the SKF
    kernel doubled must give twice the torque, from the integrator (``simulate``, to the 1e-3 the
    changed traction moves the loads) and from ``bearing_friction_torque`` (exactly), in a fresh
    process. Without the source-keyed cache both came back unchanged. Two cold compilations (~30 s)."""
    copy = copy_solver(tmp_path)
    before = probe(tmp_path)
    assert Path(before["file"]).resolve().parent == copy
    again = probe(tmp_path)
    assert again["hits"] >= 1 and again["mean"] == before["mean"]  # the cache was filled and is used
    skf = copy / "friction" / "skf.py"
    skf.write_text(skf.read_text().replace("NMM_TO_NM = 1e-3", "NMM_TO_NM = 2e-3", 1))
    after = probe(tmp_path)
    assert after["cache"] != before["cache"]
    assert after["python"] == pytest.approx(2.0 * before["python"], rel=1e-12)
    assert after["mean"] == pytest.approx(2.0 * before["mean"], rel=1e-3)
    assert not Path(before["cache"]).exists()  # the stale directory was pruned
