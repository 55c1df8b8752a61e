"""Manual stage of surrogate novices next to the scripted novices, calibration seeds only.

Surrogates are calibrated the way the scripted operators are: on unassisted runs of the
calibration populations (``CALIBRATION_POPULATION_SEEDS``) from calibration env seeds
(``CALIBRATION_SEED_BASE`` + i), never on evaluation seeds. This prints, per population,
laps flown, crashes and lap time of 1-lap quadrotor runs for the scripted novices, the
surrogate novices (``surrogate_population``) and each surrogate preset, and the motor
trait variants ``--variants`` lists (how the trait ranges of
``bsc_gym.rl.surrogate.SURROGATE_DISTRIBUTIONS`` were chosen).

Usage: ``python benchmarks/calibrate_surrogates.py [--n 6] [--variants]``
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import bsc_gym  # noqa: F401
from bsc_gym.human_models.presets import (
    CALIBRATION_POPULATION_SEEDS,
    CALIBRATION_SEED_BASE,
    make_operator,
    novice_population,
)
from bsc_gym.human_models.recording import run_operator
from bsc_gym.rl.pretrained import expert_path
from bsc_gym.rl.surrogate import (
    SURROGATE_PRESETS,
    PolicyOperator,
    SurrogateTraits,
    surrogate_population,
)

VARIANTS = {"delay 0.1 s": SurrogateTraits(reaction_delay_s=0.1),
            "delay 0.2 s": SurrogateTraits(reaction_delay_s=0.2),
            "noise 0.1": SurrogateTraits(motor_noise=0.1),
            "noise 0.2": SurrogateTraits(motor_noise=0.2),
            "2 axes": SurrogateTraits(max_axes=2),
            "laggy 0.5": SurrogateTraits(laggy_p=0.5),
            "noisy 0.1": SurrogateTraits(noisy_p=0.1)}


def fly(ops, label: str) -> None:
    laps, crashes, times = [], [], []
    for i, op in enumerate(ops):
        env = gym.make("bsc/QuadrotorAcrobatics-v0", max_episode_steps=4000)
        run = run_operator(env, op, cycles=1, seed=CALIBRATION_SEED_BASE + i)
        laps.append(run.metrics["laps_completed"])
        crashes.append(run.metrics["crashes"] > 0)
        times += run.metrics["lap_times_s"]
    t = f"{np.mean(times):.1f}" if times else "-"
    print(f"{label:<34} laps {np.mean(laps):.2f}  crashed {100 * np.mean(crashes):3.0f} %  "
          f"lap time {t} s  (n = {len(ops)})")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=6)
    p.add_argument("--variants", action="store_true")
    args = p.parse_args()
    for seed in CALIBRATION_POPULATION_SEEDS:
        fly(novice_population(args.n, seed, dt=0.01, task="quadrotor"),
            f"scripted novices (pop {seed})")
        fly(surrogate_population(args.n, seed, task="quadrotor", dt=0.01),
            f"surrogate novices (pop {seed})")
    for name in SURROGATE_PRESETS:
        fly([make_operator(name, task="quadrotor", dt=0.01)] * args.n, name)
    if args.variants:
        for name, traits in VARIANTS.items():
            fly([PolicyOperator(expert_path("quadrotor"), traits, name, dt=0.01)] * args.n,
                f"variant: {name}")


if __name__ == "__main__":
    main()
