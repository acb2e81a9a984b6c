"""Where the batched kernel spends its time, instruction by instruction (perf samples on its machine code).

numba's compiled code has no symbols that ``perf`` can read, so this script does the mapping itself:

1. ``run`` integrates a batch of cases for ``--seconds`` and, while the compiled code is mapped, writes the
   disassembly (``objdump``) of every anonymous executable mapping of the process to ``DIR/code.dis``;
2. ``report`` reads the samples of that run (``perf script``) and prints the hottest ``--bin``-byte regions of
   the code with each instruction's sample count, so that a scalar loop (``vmovsd``, ``vdivsd``), a vector
   loop (``zmm``) or an atomic reference count (the samples in ``NRT_incref``/``NRT_decref``, two tiny
   functions outside the kernel) can be told apart.

    perf record -e cpu-clock -F 4000 -o DIR/perf.data \\
        .venv/bin/python -m pipelines.benchmarks.kernel_profile run DIR [--model none] [--batch 64] [--variant V]
    .venv/bin/python -m pipelines.benchmarks.kernel_profile report DIR [--top 12] [--bin 256]

``perf`` needs no hardware counters (``cpu-clock`` works in a virtual machine). Samples land a few
instructions after the one that stalls (skid): in a loop bound by square roots, on the instructions that
wait for their results. The kernel comes from numba's cache when it is warm (no compile in the profile).
"""

from __future__ import annotations

import argparse
import collections
import ctypes
import re
import subprocess
import sys
import time
from pathlib import Path

_LINE = re.compile(r"\s*([0-9a-f]+):\t(.*)")


def _code_maps() -> list[tuple[int, int]]:
    """(start, end) of every anonymous executable mapping of this process (where numba's code lies)."""
    maps = []
    for line in Path("/proc/self/maps").read_text().splitlines():
        fields = line.split()
        lo, hi = (int(x, 16) for x in fields[0].split("-"))
        if fields[1].startswith("r-x") and len(fields) < 6 and hi - lo < 64 << 20:
            maps.append((lo, hi))
    return maps


def dump_code(out: Path) -> int:
    """Disassemble every anonymous executable mapping into ``out``; returns the number of mappings."""
    maps = _code_maps()
    raw = out.with_suffix(".bin")
    with out.open("w") as dis:
        for lo, hi in maps:
            raw.write_bytes(ctypes.string_at(lo, hi - lo))
            cmd = ["objdump", "-D", "-b", "binary", "-mi386:x86-64", f"--adjust-vma={lo:#x}", str(raw)]
            dis.write(subprocess.run(cmd, capture_output=True, text=True, check=True).stdout)
    raw.unlink()
    return len(maps)


def variants() -> dict:
    """The systems of ``realism_bench.py`` by name (its option variants and its waviness orders)."""
    from pipelines.benchmarks import realism_bench

    return {**realism_bench.variants(), **realism_bench.waviness_variants()}


def _variant_cases(name: str, model: str, batch: int) -> list:
    import dataclasses

    from pipelines.benchmarks.realism_bench import PAPER_CASE

    systems = variants()
    if name not in systems:
        raise SystemExit(f"unknown variant {name!r}; known: {', '.join(systems)}")
    op = PAPER_CASE
    return [(systems[name], dataclasses.replace(op, speed_rpm=1000 + 40 * i), model) for i in range(batch)]


def dump_symbols(out: Path) -> int:
    """Address and name of every function compiled into :func:`solver.integrate.run_blocks`' library (the
    callees it links: the centrifugal loops, friction_block, ...), one per line; returns how many."""
    from solver import integrate

    rows = []
    for cres in integrate.run_blocks.overloads.values():
        library = cres.library
        module = getattr(library, "_shared_module", None) or library._final_module  # loaded from cache / compiled
        for f in module.functions:
            if not f.is_declaration:
                rows.append((library.get_pointer_to_function(f.name), f.name))
    for name in ("NRT_incref", "NRT_decref"):
        rows.append((library.get_pointer_to_function(name) or 0, name))
    out.write_text("".join(f"{addr:#x} {name}\n" for addr, name in sorted(rows) if addr))
    return len(rows)


def _short(name: str) -> str:
    """``solver.dynamics.centrifugal_contacts`` from numba's mangled name."""
    parts, rest = [], name[3:] if name.startswith("_ZN") else name
    while rest[:1].isdigit():
        n = int(re.match(r"\d+", rest).group())
        digits = len(str(n))
        parts.append(rest[digits : digits + n])
        rest = rest[digits + n :]
    return ".".join(parts) or name


def run(directory: Path, model: str, batch: int, seconds: float, variant: str | None = None) -> None:
    import solver
    from pipelines.benchmarks.batch_bench import _cases, _packed
    from solver.batch import integrate_batch

    dt = solver.parameter_sets.FAST_DT
    settings = solver.SimulationSettings(dt=dt, t_end=4000 * dt, t_settle=2000 * dt)
    cases = _cases(model, batch) if variant is None else _variant_cases(variant, model, batch)
    packed, y0, _ = _packed(cases, settings)
    integrate_batch(packed, y0, settings)  # compile or load, before the code is dumped
    directory.mkdir(parents=True, exist_ok=True)
    n_maps = dump_code(directory / "code.dis")
    dump_symbols(directory / "symbols.txt")
    t0 = time.perf_counter()
    calls = 0
    while time.perf_counter() - t0 < seconds:
        integrate_batch(packed, y0, settings)
        calls += 1
    ns = 1e9 * (time.perf_counter() - t0) / (calls * batch * settings.n_steps)
    print(f"{model}, {variant or 'liu2021'}, B = {batch}: {ns:.1f} ns per case and step")
    print(f"{n_maps} code mappings disassembled into {directory / 'code.dis'}")


def report(directory: Path, top: int, bin_bytes: int) -> None:
    script = subprocess.run(
        ["perf", "script", "-i", str(directory / "perf.data"), "-F", "ip,dso"], capture_output=True, text=True
    ).stdout
    samples = [line.split() for line in script.splitlines() if line.strip()]
    jit = collections.Counter(int(s[0], 16) for s in samples if len(s) > 1 and "perf-" in s[1])
    n_all, n_jit = len(samples), sum(jit.values())
    print(f"{n_all} samples, {n_jit} in compiled code without symbols ({100 * n_jit / max(n_all, 1):.1f} %)")
    bins = collections.Counter()
    for ip, n in jit.items():
        bins[ip // bin_bytes] += n
    code = {}
    for line in (directory / "code.dis").read_text().splitlines():
        m = _LINE.match(line)
        if m:
            text = m.group(2).split("\t")[-1].strip()
            if not re.fullmatch(r"([0-9a-f]{2} ?)+", text):  # skip objdump's continuation bytes
                code[int(m.group(1), 16)] = text
    symbols = []
    sym_path = directory / "symbols.txt"
    if sym_path.exists():
        for line in sym_path.read_text().splitlines():
            addr, name = line.split(maxsplit=1)
            symbols.append((int(addr, 16), _short(name)))
    by_function = collections.Counter()
    for ip, n in jit.items():
        by_function[_function_of(ip, symbols)] += n
    print("by function (the compiled functions of run_blocks' library, by start address):")
    for name, n in by_function.most_common():
        print(f"  {100 * n / max(n_jit, 1):5.1f} %  {name}")
    total = 0
    for b, n in bins.most_common(top):
        total += n
        lo = b * bin_bytes
        print(f"\n[{_function_of(lo, symbols)}]", end="")
        share, cumulative = 100 * n / max(n_jit, 1), 100 * total / max(n_jit, 1)
        print(f"\n== {lo:#x}: {n} samples, {share:.1f} % (cumulative {cumulative:.1f} %)")
        for addr in sorted(a for a in code if lo <= a < lo + bin_bytes):
            print(f"  {addr:#x} {jit.get(addr, 0):6d}  {code[addr]}")


def _function_of(addr: int, symbols: list) -> str:
    """Name of the function whose start is the last one at or below ``addr`` (symbols sorted by address)."""
    name, begin = "?", 0
    for start, sym in symbols:
        if start > addr:
            break
        name, begin = sym, start
    if name.startswith("NRT_") and addr - begin > 64:  # the runtime's two tiny functions, not what follows them
        return "?"
    return name


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p_run = sub.add_parser("run", help="integrate a batch under perf and dump the compiled code")
    p_run.add_argument("directory", type=Path)
    p_run.add_argument("--model", default="none")
    p_run.add_argument("--batch", type=int, default=64)
    p_run.add_argument("--seconds", type=float, default=10.0)
    p_run.add_argument("--variant", help="a system of realism_bench.py (e.g. 'ball diameters only'); default liu2021")
    p_rep = sub.add_parser("report", help="the hottest regions of the code, instruction by instruction")
    p_rep.add_argument("directory", type=Path)
    p_rep.add_argument("--top", type=int, default=12)
    p_rep.add_argument("--bin", type=int, default=256, dest="bin_bytes")
    args = parser.parse_args(argv)
    if args.command == "run":
        run(args.directory, args.model, args.batch, args.seconds, args.variant)
    else:
        report(args.directory, args.top, args.bin_bytes)
    return 0


if __name__ == "__main__":
    sys.exit(main())
