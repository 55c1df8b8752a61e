"""Cold start of the excavator env: CPU seconds of a fresh process with an empty numba cache.

    python benchmarks/cold_start.py [--repeats 3] [--env-id ID] [--per-kernel]

Each run is a subprocess (``NUMBA_CACHE_DIR`` set to a fresh temporary directory, so
every numba kernel compiles) that imports :mod:`bsc_gym`, makes the env, resets it and
takes 30 steps of seeded random actions; its CPU time (user + system,
``resource.getrusage(RUSAGE_CHILDREN)``) is the figure (issue #18 aim: <= 1 s for the
excavator). Gymnasium's Hopper-v5 is measured the same way in the same run, alternating
with ours, as the reference; the median of ``--repeats`` runs is printed with the load
average. A second excavator line takes one scripted dig-and-dump cycle instead of the 30
random steps (the bucket starts above the soil, so random steps may not cut or pour; the
cycle runs every soil kernel), a third two cycles (a grid runs its soil kernels
interpreted for about one cycle, then numba compiles them: where the compilation went),
and a fourth runs the 30 steps again with the cache the first run left (a returning
user).

``--per-kernel``: instead, what each kernel's compilation costs in a fresh process
(``compile_kernels``, then one scripted cycle: every kernel it calls compiled from
the first call): CPU seconds of each numba compile event (exclusive of the nested
compiles of its callees; numba's own typing helpers are summed as ``(numba)``), the
specialisations each dispatcher holds, and the CPU share inside LLVM.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import machine_line  # noqa: E402  (CPU model and load)

STEPS = 30

#: Import, make, reset, 30 random steps (the aim's definition).
RANDOM_STEPS = """
import warnings
warnings.simplefilter("ignore")
import numpy as np
import gymnasium as gym
{imports}
env = gym.make({env_id!r})
env.reset(seed=0)
rng = np.random.default_rng(0)
for _ in range({steps}):
    env.step(rng.uniform(-1, 1, env.action_space.shape))
env.close()
"""

#: Import, make, reset, ``cycles`` scripted dig-and-dump cycles.
SCRIPTED_CYCLE = """
import warnings
warnings.simplefilter("ignore")
import gymnasium as gym
import bsc_gym
from bsc_gym.envs.excavator.scripted import follow_plan
env = gym.make({env_id!r})
env.reset(seed=0)
follow_plan(env, {cycles})
env.close()
"""

#: Each kernel's compilation in a fresh process (``--per-kernel``): numba's compile
#: events timed on the process's CPU clock.
PER_KERNEL = """
import time, warnings
warnings.simplefilter("ignore")
import gymnasium as gym
import bsc_gym
from bsc_gym.envs.excavator import compile_kernels
from bsc_gym.envs.excavator.scripted import follow_plan
from numba.core import event

class Compiles(event.Listener):
    def __init__(self):
        self.stack, self.rows = [], []
    def on_start(self, ev):
        self.stack.append([ev.data["dispatcher"], time.process_time(), 0.0])
    def on_end(self, ev):
        disp, t0, nested = self.stack.pop()
        spent = time.process_time() - t0
        if self.stack:
            self.stack[-1][2] += spent
        self.rows.append((disp, spent - nested))

class Outermost(event.Listener):
    def __init__(self):
        self.depth, self.total, self.t0 = 0, 0.0, 0.0
    def on_start(self, ev):
        self.depth += 1
        if self.depth == 1:
            self.t0 = time.process_time()
    def on_end(self, ev):
        self.depth -= 1
        if self.depth == 0:
            self.total += time.process_time() - self.t0

compiles, llvm = Compiles(), Outermost()
event.register("numba:compile", compiles)
event.register("numba:llvm_lock", llvm)
t0 = time.process_time()
compile_kernels(({version},))
env = gym.make({env_id!r})
env.reset(seed=0)
follow_plan(env, 1)
spent = time.process_time() - t0
ours = {{}}
for disp, own in compiles.rows:
    mod = disp.py_func.__module__
    key = (mod.rsplit(".", 1)[-1] + "." + disp.py_func.__name__ if mod.startswith("bsc_gym")
           else "(numba)")
    n, total, sigs = ours.get(key, (0, 0.0, 0))
    ours[key] = (n + 1, total + own, len(disp.signatures) if key != "(numba)" else 0)
for key, (n, total, sigs) in sorted(ours.items(), key=lambda kv: -kv[1][1]):
    what = f"{{sigs}} specialisation(s)" if key != "(numba)" else f"{{n}} helpers"
    print(f"  {{key:34s}} {{total:5.2f}} s  {{what}}")
own = sum(v[1] for v in ours.values())
print(f"  compile events {{own:.2f}} s of {{spent:.2f}} s (numba import, make, reset, the "
      f"cycle); inside LLVM {{llvm.total:.2f}} s ({{llvm.total / own:.0%}})")
"""


def child_cpu(code: str, cache_dir: str | None = None) -> float:
    """CPU seconds (user + system) of ``python -c code`` with ``NUMBA_CACHE_DIR`` set.

    ``cache_dir`` None: a fresh empty temporary directory (removed afterwards).
    """
    env = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix="numba-cold-") as fresh:
        env["NUMBA_CACHE_DIR"] = cache_dir if cache_dir is not None else fresh
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([sys.executable, "-c", code], env=env, check=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--env-id", default="bsc/ExcavatorTrenchLoad-v0")
    parser.add_argument("--per-kernel", action="store_true",
                        help="each kernel's compile cost instead (one fresh process)")
    args = parser.parse_args(argv)

    if args.per_kernel:
        print(f"{args.env_id}: compile CPU per kernel, empty numba cache ({machine_line()}):",
              flush=True)
        version = int(args.env_id.rsplit("-v", 1)[1])
        cpu = child_cpu(PER_KERNEL.format(env_id=args.env_id, version=version))
        print(f"  the whole process: {cpu:.2f} s CPU")
        return 0
    ours = RANDOM_STEPS.format(imports="import bsc_gym", env_id=args.env_id, steps=STEPS)
    hopper = RANDOM_STEPS.format(imports="", env_id="Hopper-v5", steps=STEPS)
    cycle = SCRIPTED_CYCLE.format(env_id=args.env_id, cycles=1)
    cycles2 = SCRIPTED_CYCLE.format(env_id=args.env_id, cycles=2)
    runs: dict[str, list[float]] = {"ours": [], "hopper": [], "cycle": [], "cycles2": [],
                                    "warm": []}
    with tempfile.TemporaryDirectory(prefix="numba-warm-") as warm:
        child_cpu(ours, warm)  # fills the cache the "warm" runs reuse
        for _ in range(args.repeats):  # interleaved, so load changes hit all alike
            runs["ours"].append(child_cpu(ours))
            runs["hopper"].append(child_cpu(hopper))
            runs["cycle"].append(child_cpu(cycle))
            runs["cycles2"].append(child_cpu(cycles2))
            runs["warm"].append(child_cpu(ours, warm))
    med = {k: statistics.median(v) for k, v in runs.items()}
    print(f"cold start, CPU s (median of {args.repeats}; {machine_line()}):")
    print(f"{args.env_id}: import + make + reset + {STEPS} random steps, empty numba cache: "
          f"{med['ours']:.2f} s (aim <= 1 s); Hopper-v5 the same: {med['hopper']:.2f} s "
          f"-> {med['ours'] / med['hopper']:.1f}x Hopper's")
    print(f"{args.env_id}: import + make + reset + 1 scripted dig-and-dump cycle, empty "
          f"cache: {med['cycle']:.2f} s (aim for the first dig <= 1 s)")
    print(f"{args.env_id}: import + make + reset + 2 scripted cycles, empty cache: "
          f"{med['cycles2']:.2f} s (the soil kernels compile in the second)")
    print(f"{args.env_id}: import + make + reset + {STEPS} random steps, warm cache: "
          f"{med['warm']:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
