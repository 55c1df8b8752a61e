"""Behaviour cloning: a policy fitted to recorded operator demonstrations.

The demonstrations are :class:`~bsc_gym.human_models.recording.OperatorRun` episodes
(a scripted operator's, or a person's recorded with ``bsc-gym teleop``): pairs of the
observation an operator saw and the command it gave. The clone is an SB3 PPO
``MlpPolicy`` whose Gaussian mean is fitted by mean squared error (the
deterministic action), saved as an ordinary SB3 model, so that it loads like a trained
expert (:func:`~.surrogate.load_policy`) and PPO can fine-tune it
(``train(..., init=path)``). Its log-std is set low (``log_std``), so a fine-tuning
PPO starts near the clone.

A clone fitted to the demonstrator's own states alone drifts into states it never saw
and stays there (the excavator's stood still in every calibration episode: the
compounding error of Ross, Gordon & Bagnell 2011). :func:`dagger` therefore aggregates
data the way their DAgger does: each round the episode is driven by the demonstrator
with probability ``beta`` and by the current clone otherwise, step by step, while the
demonstrator labels every visited state with its own command; the clone is refitted on
all labels so far. The demonstrator is a human model acting on its observation, so it
can label any state it is shown.
"""

from __future__ import annotations

import pathlib
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..validation import check_int
from . import require_rl


def demonstrations(make_env: Callable[[], Any], operators: Sequence[Any],
                   seeds: Sequence[int], cycles: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """``(observations, commands)`` of each operator flown once per seed."""
    from ..human_models.recording import run_operator

    obs, act = [], []
    for op in operators:
        for seed in seeds:
            env = make_env()
            run = run_operator(env, op, cycles=cycles, seed=int(seed))
            env.close()
            k = run.steps
            obs.append(np.asarray(run.observations[:k], dtype=np.float32))
            act.append(np.asarray(run.u[:k], dtype=np.float32))
    return np.concatenate(obs), np.concatenate(act)


def dagger_round(make_env: Callable[[], Any], expert: Any, clone: Any, seeds: Sequence[int],
                 cycles: int, beta: float, *, seed: int = 0
                 ) -> tuple[np.ndarray, np.ndarray]:
    """One DAgger round: ``(observations, expert commands)`` on mixed-control episodes.

    Each step the expert (an operator) gives its command for the observation; the env
    receives it with probability ``beta``, else the clone's deterministic action.
    """
    from ..human_models.recording import plan_source

    rng = np.random.default_rng(seed)
    obs_out, act_out = [], []
    for s in seeds:
        env = make_env()
        obs, info = env.reset(seed=int(s), options={"cycles": cycles})
        expert.reset(seed=int(np.random.SeedSequence(int(s)).generate_state(1)[0]),
                     plan=plan_source(env))
        done = False
        while not done:
            label = np.asarray(expert.act(obs, info), dtype=np.float32)
            obs_out.append(np.asarray(obs, dtype=np.float32))
            act_out.append(label)
            if rng.random() < beta:
                action = label
            else:
                action, _ = clone.predict(np.asarray(obs, dtype=np.float32),
                                          deterministic=True)
            obs, _, term, trunc, info = env.step(np.asarray(action, dtype=np.float32))
            done = term or trunc
        env.close()
    return np.stack(obs_out), np.stack(act_out)


def behaviour_clone(make_env: Callable[[], Any], observations: np.ndarray,
                    commands: np.ndarray, out: pathlib.Path, *, epochs: int = 20,
                    batch_size: int = 512, learning_rate: float = 1e-3, seed: int = 0,
                    net_arch: Sequence[int] = (64, 64), log_std: float = -1.5
                    ) -> dict[str, Any]:
    """Fit a PPO policy's mean action to ``commands``; save it as ``out`` (a .zip).

    Returns:
        ``{"samples", "epochs", "train_mse", "command_var", "path"}`` (``command_var``:
        the commands' variance, the MSE of predicting their mean).
    """
    require_rl("behaviour cloning")
    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(1)  # small batches: threads only contend on a shared machine
    x = np.asarray(observations, dtype=np.float32)
    y = np.asarray(commands, dtype=np.float32)
    if x.ndim != 2 or y.ndim != 2 or len(x) != len(y) or len(x) == 0:
        raise ConfigError(f"observations/commands: expected (K, n) and (K, m) arrays with "
                          f"K >= 1, got {x.shape} and {y.shape}")
    env = make_env()
    if y.shape[1] != env.action_space.shape[0] or x.shape[1] != env.observation_space.shape[0]:
        raise ConfigError(f"demonstrations: observation/command widths {x.shape[1]}/"
                          f"{y.shape[1]} do not match the env's {env.observation_space.shape}"
                          f"/{env.action_space.shape}")
    model = PPO("MlpPolicy", env, seed=seed, device="cpu", verbose=0,
                policy_kwargs={"net_arch": list(net_arch), "log_std_init": log_std})
    policy = model.policy
    opt = torch.optim.Adam(policy.parameters(), lr=learning_rate)
    rng = np.random.default_rng(seed)
    xt, yt = torch.as_tensor(x), torch.as_tensor(np.clip(y, -1.0, 1.0))
    loss_value = float("nan")
    for _ in range(epochs):
        order = rng.permutation(len(x))
        for start in range(0, len(x), batch_size):
            idx = torch.as_tensor(order[start:start + batch_size])
            mean = policy.get_distribution(xt[idx]).distribution.mean  # type: ignore[union-attr]
            loss = torch.mean((mean - yt[idx]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        mean = policy.get_distribution(xt).distribution.mean  # type: ignore[union-attr]
        loss_value = float(torch.mean((mean - yt) ** 2))
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    model.save(out, exclude=["rollout_buffer"])
    env.close()
    return {"samples": len(x), "epochs": epochs, "train_mse": loss_value,
            "command_var": float(np.mean(np.var(np.clip(y, -1.0, 1.0), axis=0))),
            "path": str(out)}


#: Demonstration seeds of the shipped clones (training seeds: below the calibration base
#: 5000 and the evaluation seeds, never used to evaluate).
DEMO_SEEDS = tuple(range(1000, 1020))


def clone_operator(task: str, out: pathlib.Path, *, preset: str = "skilled",
                   seeds: Sequence[int] = DEMO_SEEDS, cycles: int = 2, epochs: int = 80,
                   seed: int = 0, dagger_rounds: int | None = None) -> dict[str, Any]:
    """``bsc-gym train bc``: clone a scripted preset of ``task`` from its demonstrations.

    Records ``cycles`` cycles of the task's own operator of that preset
    (``OperatorSpec(preset=preset, task=task).build(dt)``: the bundle's default family,
    for the excavator the workspace operators, who pick their own dig and dump points and
    never read ``plan()``; for the quadrotor the scripted pilot) per seed on the task's RL
    env (dense reward, a long episode so the cycles fit), fits a policy
    (:func:`behaviour_clone`) and saves it to ``out`` (a .zip). Then ``dagger_rounds``
    rounds of :func:`dagger` (default: the task's ``RLTask.dagger_rounds``), round ``r``
    with ``beta = 0.5^r`` on the same seeds, each refitting on all labels so far.
    """
    import gymnasium as gym

    import bsc_gym  # noqa: F401

    from ..human_models.spec import OperatorSpec
    from .tasks import rl_task
    from .train import task_env_factory

    t = rl_task(task)
    env = gym.make(t.env_id)
    dt = float(env.unwrapped.dt)  # type: ignore[attr-defined]
    env.close()
    long_env = lambda: gym.make(t.env_id, task={"reward": "dense"},  # noqa: E731
                                max_episode_steps=4 * cycles * t.episode_steps)
    op = OperatorSpec(preset=preset, task=task).build(dt)
    x, y = demonstrations(long_env, [op], seeds, cycles)
    rounds = t.dagger_rounds if dagger_rounds is None else check_int(
        "dagger_rounds", dagger_rounds, low=0)
    fit = behaviour_clone(task_env_factory(t), x, y, pathlib.Path(out), epochs=epochs,
                          seed=seed)
    from .surrogate import load_policy

    for r in range(1, rounds + 1):
        xr, yr = dagger_round(long_env, op, load_policy(out), seeds, cycles, 0.5 ** r,
                              seed=seed + r)
        x, y = np.concatenate([x, xr]), np.concatenate([y, yr])
        fit = behaviour_clone(task_env_factory(t), x, y, pathlib.Path(out), epochs=epochs,
                              seed=seed)
    return {"task": task, "preset": preset, "seeds": [int(s) for s in seeds],
            "cycles": cycles, "dagger_rounds": rounds, **fit}
