"""Every process runs the machine code of numba's disk cache (solver.cached_compile).

A process that compiled ``run_blocks`` itself ran its non-inlined callees as compiled on their own, a process
that loaded it ran the copies linked into its library: with the ball centrifugal force the two gave 1x lines
differing by up to 7.2e-8 (relative), so a worker that compiled wrote other bits than a rerun that loaded
(docs/solver.md, SOLVER_VERSION 1.7.1/1.7.2). Now a cache miss is compiled by a child process and loaded.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from solver import cached_compile, jit

ROOT = Path(__file__).resolve().parents[1]

TOY = """
import math, os
from solver.jit import kernel

if os.environ.get("RBS_COMPILE_HERE") == "1" and os.environ.get("TOY_LOG"):
    with open(os.environ["TOY_LOG"], "a") as log:  # one line per process that imports this to compile
        log.write(f"{os.getpid()}\\n")


@kernel
def callee(x):
    s = 0.0
    for i in range(x.size):
        s += math.sqrt(abs(x[i])) / (1.0 + x[i] * x[i])
    return s


@kernel
def entry(x):
    return 2.0 * callee(x)
"""

PROBE = """
import json, numpy as np, toymod
value = toymod.entry(np.linspace(0.0, 1.0, 11))
print(json.dumps({"value": value, "hits": sum(toymod.entry.stats.cache_hits.values()),
                  "misses": sum(toymod.entry.stats.cache_misses.values())}))
"""


def _toy(tmp_path: Path) -> Path:
    (tmp_path / "toymod.py").write_text(TOY)
    (tmp_path / "probe.py").write_text(PROBE)
    return tmp_path


def _env(tmp_path: Path, **extra) -> dict:
    return {
        "PYTHONPATH": f"{ROOT}:{tmp_path}",
        "PATH": "",
        "HOME": str(tmp_path),
        "NUMBA_CACHE_DIR": str(tmp_path / "cache"),
        "TOY_LOG": str(tmp_path / "children.log"),
        **extra,
    }


def _probe(tmp_path: Path, **extra) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "probe.py"], cwd=tmp_path, env=_env(tmp_path, **extra), stdout=subprocess.PIPE, text=True
    )


def _result(proc: subprocess.Popen) -> dict:
    out, _ = proc.communicate(timeout=300)
    assert proc.returncode == 0
    return json.loads(out.strip().splitlines()[-1])


def _expected() -> float:
    import math

    xs = [i / 10 for i in range(11)]
    return 2.0 * sum(math.sqrt(x) / (1.0 + x * x) for x in xs)


def test_a_cache_miss_is_compiled_by_a_child_and_loaded_here(tmp_path):
    """On an empty cache the process itself records no compile, only a cache hit: the child compiled."""
    first = _result(_probe(_toy(tmp_path)))
    assert first == {"value": pytest.approx(_expected(), rel=1e-14), "hits": 1, "misses": 0}
    assert len((tmp_path / "children.log").read_text().split()) == 1
    again = _result(_probe(tmp_path))  # a second process loads as well, and nothing compiles
    assert again == first
    assert len((tmp_path / "children.log").read_text().split()) == 1


def test_a_terminal_is_told_once_that_kernels_compile(tmp_path):
    """With stderr on a terminal the process says, once, that it compiles (minutes of silence otherwise); with
    stderr in a pipe (logs, CI, the other tests here) it says nothing."""
    import os
    import pty

    _toy(tmp_path)
    master, slave = pty.openpty()
    proc = subprocess.Popen(
        [sys.executable, "probe.py"], cwd=tmp_path, env=_env(tmp_path), stdout=subprocess.PIPE, stderr=slave, text=True
    )
    os.close(slave)
    assert _result(proc)["misses"] == 0
    seen = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        seen += chunk
    os.close(master)
    assert seen.decode().strip() == cached_compile.NOTICE
    piped = subprocess.run(
        [sys.executable, "probe.py"],
        cwd=tmp_path,
        env=_env(tmp_path, NUMBA_CACHE_DIR=str(tmp_path / "other")),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert piped.returncode == 0 and piped.stderr == ""


def test_concurrent_misses_compile_once(tmp_path):
    """Three processes missing the same kernel at once: one child compiles, all three load (the lock file)."""
    _toy(tmp_path)
    procs = [_probe(tmp_path) for _ in range(3)]
    results = [_result(p) for p in procs]
    assert all(r["hits"] == 1 and r["misses"] == 0 for r in results)
    assert len((tmp_path / "children.log").read_text().split()) == 1


def test_compile_here_compiles_in_this_process(tmp_path):
    """``RBS_COMPILE_HERE=1`` (what the child runs with) compiles in the process, as numba does by itself."""
    res = _result(_probe(_toy(tmp_path), RBS_COMPILE_HERE="1", TOY_LOG=""))
    assert res["hits"] == 0 and res["misses"] == 1


def test_a_function_that_cannot_be_imported_back_compiles_here():
    """A kernel made in a closure has no module attribute the child could find: it compiles in the process."""

    def make():
        @jit.kernel
        def thrice(x):
            return 3.0 * x

        return thrice

    thrice = make()
    assert not cached_compile._importable(thrice)
    assert thrice(2.0) == 6.0
    assert sum(thrice.stats.cache_misses.values()) + sum(thrice.stats.cache_hits.values()) == 1


def test_a_function_of_a_main_script_compiles_here(tmp_path):
    """A kernel defined in the ``__main__`` of a script (a benchmark run with ``python -m``) is not looked up in
    the child, whose main module is another: it compiles in the process, with nothing on stderr."""
    (tmp_path / "script.py").write_text(
        "import json\nfrom solver.jit import kernel\n\n@kernel\ndef half(x):\n    return 0.5 * x\n\n"
        "print(json.dumps({'value': half(3.0), 'misses': sum(half.stats.cache_misses.values())}))\n"
    )
    out = subprocess.run(
        [sys.executable, "script.py"], cwd=tmp_path, env=_env(tmp_path), capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0 and out.stderr == ""
    assert json.loads(out.stdout.strip().splitlines()[-1]) == {"value": 1.5, "misses": 1}


def test_the_integrator_run_here_is_the_cached_one():
    """The solver's integrator in this test process was loaded from the cache, not compiled here (on a fresh
    clone this is the first process to need it, or one that waited for the child of another)."""
    import solver
    from solver.integrate import run_blocks

    solver.simulate(
        solver.liu2021(), solver.OperatingPoint(), "none", solver.SimulationSettings(dt=5e-5, t_end=2e-3, t_settle=0.0)
    )
    assert sum(run_blocks.stats.cache_hits.values()) >= 1
    assert not sum(run_blocks.stats.cache_misses.values())
    assert cached_compile.in_cache(run_blocks, next(iter(run_blocks.stats.cache_hits)))
