"""Calibrate the synthetic operators on the manual stage, on calibration seeds only.

    python benchmarks/calibrate_operators.py

Runs novice populations and skilled operators *unassisted* on
``bsc/ExcavatorTrenchLoad-v0`` for 3 cycles each and prints their distribution against
the dissertation's manual-stage figures: novices' mean cycle time 45-65 s (63.17 s in
§6.3, 45.53 s in §6.4) and about 0.55-0.65 kg (1.2-1.4 lb) per cycle (1.25 lb/min in
§6.3; 3.78 lb per 3 cycles in §6.4); skilled operators clearly faster with fuller
buckets. The trait distributions in ``bsc_gym/human_models/presets.py`` were chosen
with this script. Assisted performance is never a calibration target, and the seeds
below are never used for evaluation (the benchmarks draw theirs from
``bsc_gym.human_models.presets.EVALUATION_SEED_BASE`` upward).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

from bsc_gym.human_models import make_operator, novice_population, run_operator
from bsc_gym.human_models.presets import CALIBRATION_POPULATION_SEEDS, CALIBRATION_SEED_BASE

TARGETS = {"cycle_time_s": (45.0, 65.0), "kg_per_cycle": (0.55, 0.65)}


def describe(name: str, values: list[float], target: tuple[float, float] | None) -> str:
    """``name: mean sd min max`` with the target range."""
    v = np.asarray(values, dtype=float)
    text = (f"{name:22s} mean {v.mean():6.2f}  sd {v.std(ddof=1) if v.size > 1 else 0:6.2f}"
            f"  min {v.min():6.2f}  max {v.max():6.2f}")
    if target is not None:
        lo, hi = target
        verdict = "in range" if lo <= v.mean() <= hi else "OUT of range"
        text += f"   target {lo:g}-{hi:g}: {verdict}"
    return text


def run_group(env: gym.Env, operators: list, seed_base: int, cycles: int) -> dict[str, list]:
    """Per-operator mean cycle time, kg per cycle, and completion of each operator."""
    out: dict[str, list] = {"cycle_time_s": [], "kg_per_cycle": [], "completed": [],
                            "ids": []}
    for i, op in enumerate(operators):
        run = run_operator(env, op, cycles=cycles, seed=seed_base + i)
        m = run.metrics
        out["ids"].append(op.operator_id)
        out["completed"].append(m["completed_cycles"])
        if m["completed_cycles"]:
            out["cycle_time_s"].append(float(np.mean(m["cycle_times_s"])))
            out["kg_per_cycle"].append(float(np.mean(m["mass_per_cycle_kg"])))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-population", type=int, default=8)
    parser.add_argument("--cycles", type=int, default=3)
    parser.add_argument("--skilled", type=int, default=4, help="skilled runs")
    args = parser.parse_args(argv)
    env = gym.make("bsc/ExcavatorTrenchLoad-v0")
    t0 = time.perf_counter()

    novices = [op for seed in CALIBRATION_POPULATION_SEEDS
               for op in novice_population(args.per_population, seed)]
    nov = run_group(env, novices, CALIBRATION_SEED_BASE, args.cycles)
    skilled = [make_operator("skilled", seed=i) for i in range(args.skilled)]
    sk = run_group(env, skilled, CALIBRATION_SEED_BASE + 500, args.cycles)

    print(f"calibration: manual (unassisted) stage, {args.cycles} cycles per operator, "
          f"population seeds {list(CALIBRATION_POPULATION_SEEDS)}, env seeds from "
          f"{CALIBRATION_SEED_BASE}")
    done = sum(c == args.cycles for c in nov["completed"])
    print(f"novices: {len(novices)} operators, {done} finished all {args.cycles} cycles "
          "within the 600 s episode")
    print("  " + describe("cycle time [s]", nov["cycle_time_s"], TARGETS["cycle_time_s"]))
    print("  " + describe("sand per cycle [kg]", nov["kg_per_cycle"], TARGETS["kg_per_cycle"]))
    print("  " + describe("sand per minute [lb]",
                          [60 * kg / t * 2.20462 for kg, t in
                           zip(nov["kg_per_cycle"], nov["cycle_time_s"], strict=True)],
                          None) + "   (dissertation §6.3 manual: 1.25)")
    print(f"skilled: {len(skilled)} runs")
    print("  " + describe("cycle time [s]", sk["cycle_time_s"], None))
    print("  " + describe("sand per cycle [kg]", sk["kg_per_cycle"], None))
    faster = np.mean(sk["cycle_time_s"]) < 0.6 * np.mean(nov["cycle_time_s"])
    fuller = np.mean(sk["kg_per_cycle"]) > np.mean(nov["kg_per_cycle"])
    print(f"skilled clearly faster (< 0.6x novice time): {faster}; fuller buckets: {fuller}")
    print(f"({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
