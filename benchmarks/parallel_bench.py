"""The parallel benchmark against the sequential one, in the same run.

    python benchmarks/parallel_bench.py [--operators N] [--cycles N] [--repeats R]

Runs ``bsc-gym bench seed-6.3`` from an empty output folder, once sequentially and once
with 2 loky workers, interleaved ``--repeats`` times, each in a fresh subprocess (so every
repeat pays the workers' start-up and an empty store; the numba cache stays warm, as it
is for any user after the first episode). Measured per repeat:
- wall time of the subprocess (``time.perf_counter`` around it);
- CPU time of the subprocess and everything it started: ``RUSAGE_CHILDREN`` of this
  process before and after it (the workers are reaped by the subprocess before it exits,
  so their CPU is in it), i.e. what a profile would account per process, summed.
Printed: the medians, loky / sequential (aim for the wall time: <= 0.6x on 2 idle
cores), and the load average at the start, which says whether the cores were idle.
Both runs' reports are compared: they must be identical.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def bench_once(backend: str, out: Path, operators: int | None, cycles: int | None
               ) -> tuple[float, float]:
    """(wall [s], CPU of the process tree [s]) of one fresh ``bsc-gym bench seed-6.3``."""
    cmd = [sys.executable, "-m", "bsc_gym.cli", "bench", "seed-6.3", "--out", str(out),
           "--backend", backend, "--jobs", "2", "--quiet"]
    if operators:
        cmd += ["--operators", str(operators)]
    if cycles:
        cmd += ["--cycles", str(cycles)]
    cpu0, t0 = _children_cpu(), time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0, _children_cpu() - cpu0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--operators", type=int, default=None, help="default: the experiment's")
    parser.add_argument("--cycles", type=int, default=None, help="default: the experiment's")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    load = os.getloadavg()
    print(f"load average at start: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} "
          f"({os.cpu_count()} cores)")
    results: dict[str, list[tuple[float, float]]] = {"sequential": [], "loky": []}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            for backend in ("sequential", "loky") if r % 2 == 0 else ("loky", "sequential"):
                out = Path(tmp) / f"{backend}-{r}"
                results[backend].append(bench_once(backend, out, args.operators, args.cycles))
                print(f"  repeat {r} {backend:10s}: wall {results[backend][-1][0]:6.1f} s, "
                      f"CPU {results[backend][-1][1]:6.1f} s", flush=True)
        same = all((Path(tmp) / f"{b}-{r}" / "report.md").read_text()
                   == (Path(tmp) / "sequential-0" / "report.md").read_text()
                   for b in results for r in range(args.repeats))
    med = {b: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v))
           for b, v in results.items()}
    (sw, sc), (lw, lc) = med["sequential"], med["loky"]
    print(f"seed-6.3, sequential: wall {sw:.1f} s, CPU {sc:.1f} s (median of {args.repeats})")
    print(f"seed-6.3, 2 loky workers: wall {lw:.1f} s, CPU {lc:.1f} s")
    print(f"  -> loky / sequential: wall {lw / sw:.2f}x (aim <= 0.6x on 2 idle cores), "
          f"CPU {lc / sc:.2f}x; reports identical: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
