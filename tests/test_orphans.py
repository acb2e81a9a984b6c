"""No process outlives its command (issue 13.5): SIGTERM or SIGKILL to `rbs generate`'s own PID
takes its pool workers (and multiprocessing's resource tracker) with it, and a dataset directory
that a failed start created is not left behind."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

ROOT = Path(__file__).resolve().parents[1]

SWEEP = """
name = "orphans"
friction_models = ["none"]
[settings]
preset = "fast"
dt = 5e-5
t_end = 0.5
t_settle = 0.05
[parameters."operating.force_x"]
low = 25.0
high = 100.0
n = 400
"""

START_WAIT_S = 120.0  # bound on waiting for the pool to start on a loaded machine (not a speed check)
EXIT_WAIT_S = 20.0  # bound on waiting for the children to go: parent-death signal, watchdog 1 s


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.update(OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    return env


def _start(tmp_path: Path, workers: int = 2) -> tuple[subprocess.Popen, list[psutil.Process]]:
    sweep = tmp_path / "orphans.toml"
    sweep.write_text(SWEEP)
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pipelines.cli",
            "generate",
            str(sweep),
            "--out",
            str(tmp_path / "ds"),
            "--workers",
            str(workers),
            "-q",
        ],
        cwd=tmp_path,
        env=_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    parent = psutil.Process(proc.pid)
    deadline = time.monotonic() + START_WAIT_S
    kids: list[psutil.Process] = []
    while time.monotonic() < deadline and proc.poll() is None:
        kids = parent.children(recursive=True)
        # the pool's workers plus the resource tracker, and the workers have started computing
        if len(kids) >= workers + 1 and any((tmp_path / "ds" / "cases").glob("*/part-*.parquet")):
            break
        time.sleep(0.2)
    else:
        proc.kill()
        pytest.fail(f"rbs generate did not start its pool: rc {proc.poll()}, {proc.stderr.read().decode()[-500:]}")
    return proc, kids


def _alive(procs: list[psutil.Process]) -> list[psutil.Process]:
    _, alive = psutil.wait_procs(procs, timeout=EXIT_WAIT_S)
    return [p for p in alive if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="process-tree checks written for Linux")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_generate_children_die_with_the_parent(tmp_path, sig):
    proc, kids = _start(tmp_path)
    assert kids
    os.kill(proc.pid, sig)
    proc.wait(timeout=EXIT_WAIT_S)
    left = _alive(kids)
    for p in left:  # clean up before failing
        p.kill()
    assert not left, f"{len(left)} children outlived rbs generate after {sig.name}: {[p.cmdline()[:3] for p in left]}"
    if sig == signal.SIGTERM:
        assert proc.returncode == 128 + signal.SIGTERM
        err = proc.stderr.read().decode().strip().splitlines()
        # the stderr in the message: a traceback here was seen once in a full CI run (2026-12-21) and not again
        # in 18 tries alone or under load, so whoever meets it next has the text
        assert err[-1] == "error: terminated" and not any("Traceback" in line for line in err), "\n".join(err[-40:])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="process-tree checks written for Linux")
def test_sigterm_while_the_workers_compile_ends_everything_at_once(tmp_path):
    """SIGTERM while the pool's workers still warm up, i.e. compile the kernels from an empty numba cache (minutes;
    the compile runs in a child of a worker, solver.cached_compile): the command and every process under it end
    within EXIT_WAIT_S. Before, the interpreter's exit joined the workers only after their compile."""
    sweep = tmp_path / "orphans.toml"
    sweep.write_text(SWEEP)
    env = _env()
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")  # nothing compiled: the workers' start-up compiles
    cmd = [sys.executable, "-m", "pipelines.cli", "generate", str(sweep), "--out", str(tmp_path / "ds")]
    proc = subprocess.Popen(
        cmd + ["--workers", "2", "-q"], cwd=tmp_path, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
    )
    parent = psutil.Process(proc.pid)
    deadline = time.monotonic() + START_WAIT_S
    kids: list[psutil.Process] = []
    while time.monotonic() < deadline and proc.poll() is None:
        kids = parent.children(recursive=True)
        if any("solver.cached_compile" in " ".join(_cmdline(k)) for k in kids):
            break
        time.sleep(0.2)
    else:
        proc.kill()
        pytest.fail(f"no compile started under rbs generate: rc {proc.poll()}, {proc.stderr.read().decode()[-500:]}")
    os.kill(proc.pid, signal.SIGTERM)
    proc.wait(timeout=EXIT_WAIT_S)
    left = _alive(kids)
    for p in left:
        p.kill()
    assert not left, f"{len(left)} processes outlived rbs generate: {[_cmdline(p)[:3] for p in left]}"
    assert proc.returncode == 128 + signal.SIGTERM
    assert not (tmp_path / "ds").exists()  # nothing was committed, so nothing is left behind
    err = proc.stderr.read().decode().strip().splitlines()
    assert err[-2:] == [
        f"interrupted before any case was committed; nothing was written to {tmp_path / 'ds'}",
        "error: terminated",
    ]


def _cmdline(proc: psutil.Process) -> list[str]:
    try:
        return proc.cmdline()
    except (psutil.NoSuchProcess, psutil.ZombieProcess, psutil.AccessDenied):
        return []


def test_failed_start_leaves_no_dataset_directory(tmp_path, capsys):
    """A scheduler that does not answer (a closed localhost port): one line naming it and the wait,
    and the dataset directory, lock and manifest that opening created are removed again."""
    import socket

    from pipelines.cli import main

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    sweep = tmp_path / "orphans.toml"
    sweep.write_text(SWEEP)
    out = tmp_path / "new" / "ds"
    assert (
        main(
            ["generate", str(sweep), "--out", str(out), "--scheduler", f"tcp://127.0.0.1:{port}", "--dask-timeout", "1"]
        )
        == 2
    )
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: Dask scheduler tcp://127.0.0.1:{port} did not answer within 1 s") and "\n" not in err
    assert not (tmp_path / "new").exists()
