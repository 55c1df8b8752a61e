"""Reproduce the dissertation's §6.5 transition-learning experiment (Figs. 6.16-6.18).

Six subgoals, ``Q = 0.5``, uniform start (3.10). A scripted operator repeats the cycle
1 -> 2 -> ... -> 6 -> 1; in some cycles it scoops twice, 1 -> 2 -> 3 -> 2 -> 3 -> 4 -> ...
Closed loop (default): the operator drives the kinematic toy robot through a
:class:`BSCController` with online learning, so a transition counts only when the
controller itself detects the visit and had predicted it, and beta comes from the DADE
angles of the operator's first noisy action after leaving a subgoal (3.14). ``--direct``
skips the robot: each transition is fed to the learner with the DADE angles of one noisy
action from the subgoal just left.

    python benchmarks/transition_learning.py --out results/

prints the final matrix and the row-3 entry back to subgoal 2 (the dissertation reports
0.5 to the next subgoal everywhere and 0.281 from 3 back to 2), and writes
``transition_learning.png`` (evolution of rows 1 and 3, final matrix) and
``transition_learning.csv`` (every update) to ``--out``.
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np

from bsc_gym.benchmark import plots
from bsc_gym.shared_control import BSCConfig, BSCController, SubgoalModel
from bsc_gym.shared_control.intent import TransitionLearner, dade_angles
from bsc_gym.toy import ToyOperator, ToyOperatorConfig, run_toy

# Six subgoals of a trench-and-load cycle in normalized (swing, boom, stick, bucket):
# approach, penetrate, scoop, lift, swing to truck, dump.
SUBGOALS = np.array(
    [
        [0.00, 0.40, -0.50, 0.30],
        [0.00, -0.30, -0.20, 0.50],
        [0.00, -0.45, 0.40, -0.40],
        [0.00, 0.50, 0.30, -0.60],
        [0.80, 0.50, 0.10, -0.60],
        [0.80, 0.30, -0.30, 0.60],
    ]
)


def route(cycles: int, repeat: set[int]) -> list[int]:
    """Subgoal indices (0-based) visited over ``cycles`` cycles, scooping twice in ``repeat``."""
    out = [0]
    for c in range(1, cycles + 1):
        legs = [1, 2, 1, 2, 3, 4, 5, 0] if c in repeat else [1, 2, 3, 4, 5, 0]
        out.extend(legs)
    return out


def closed_loop(
    path: list[int], big_q: float, noise: float, seed: int
) -> list[tuple[int, int, np.ndarray]]:
    """Run the operator through the controller; return (i, j, matrix) after every update."""
    cfg = BSCConfig(mode="bsc", transitions="learned", learn_from="uniform", Q=big_q)
    ctrl = BSCController(SubgoalModel.from_means(SUBGOALS, spread=0.02), cfg)
    behaviour = ToyOperatorConfig(precision=0.03, noise=noise, dwell_s=0.3)
    run = run_toy(ToyOperator(SUBGOALS, path, behaviour, seed=seed), SUBGOALS[path[0]],
                  controller=ctrl, max_steps=200_000)
    if not run.completed:
        raise RuntimeError("the operator did not finish its route")
    learner = ctrl.learner
    assert learner is not None
    return [(u.i, u.j, t) for u, t in zip(learner.history, learner.replay(), strict=True)]


def direct(
    path: list[int], big_q: float, noise: float, seed: int
) -> list[tuple[int, int, np.ndarray]]:
    """Feed each transition of ``path`` to the learner with one noisy first action."""
    rng = np.random.default_rng(seed)
    learner = TransitionLearner(len(SUBGOALS), big_q)
    history = []
    for i, j in zip(path[:-1], path[1:], strict=True):
        x = SUBGOALS[i]
        action = (SUBGOALS[j] - x) / np.max(np.abs(SUBGOALS[j] - x))
        action = np.clip(action * (1 + noise * rng.standard_normal(action.size)), -1, 1)
        learner.update(i, j, dade_angles(action, x, SUBGOALS))
        history.append((i, j, learner.matrix.copy()))
    return history


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=10)
    parser.add_argument("--repeat", default="2,4",
                        help="cycles (1-based) in which the operator scoops twice")
    parser.add_argument("--Q", type=float, default=0.5)
    parser.add_argument("--noise", type=float, default=0.3,
                        help="signal-dependent noise of the operator's input")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--direct", action="store_true",
                        help="update the learner directly instead of through the robot")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results"))
    args = parser.parse_args(argv)

    repeat = {int(c) for c in args.repeat.split(",") if c.strip()}
    path = route(args.cycles, repeat)
    runner = direct if args.direct else closed_loop
    history = runner(path, args.Q, args.noise, args.seed)
    expected = sum(1 for i, j in zip(path[:-1], path[1:], strict=True) if i != j)
    final = history[-1][2] if history else np.full((6, 6), 1 / 6)

    np.set_printoptions(precision=3, suppress=True)
    mode = "direct" if args.direct else "closed loop (toy robot + BSCController)"
    print(f"§6.5 transition learning, {mode}: {args.cycles} cycles, double scoop in cycles "
          f"{sorted(repeat)}, Q = {args.Q}, noise = {args.noise}, seed = {args.seed}")
    print(f"updates recorded: {len(history)} of {expected} transitions driven")
    print("final transition matrix (rows: from subgoal 1..6, columns: to 1..6):")
    print(final)
    nxt = [final[i, (i + 1) % 6] for i in range(6)]
    print("to the next subgoal:", " ".join(f"{v:.3f}" for v in nxt),
          "(dissertation: 0.5 each)")
    print(f"row 3 back to subgoal 2: {final[2, 1]:.3f} (dissertation: 0.281); "
          f"largest other entry of row 3: {np.max(np.delete(final[2], [1, 3])):.3f}")

    args.out.mkdir(parents=True, exist_ok=True)
    rows = [(k, i + 1, j + 1, *t.ravel()) for k, (i, j, t) in enumerate(history)]
    header = "update,from,to," + ",".join(f"T{r + 1}{c + 1}" for r in range(6) for c in range(6))
    np.savetxt(args.out / "transition_learning.csv", np.array(rows, dtype=float),
               delimiter=",", header=header, comments="", fmt="%.6g")
    plots.transition_evolution([t for _, _, t in history], [i for i, _, _ in history],
                               [0, 2], args.out / "transition_learning.png")
    print(f"wrote {args.out / 'transition_learning.png'} and "
          f"{args.out / 'transition_learning.csv'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
