"""Running operators on task envs and recording demonstrations."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from ..shared_control._checks import check_int
from ..shared_control.learning import Demonstration
from .base import Operator


@dataclass
class OperatorRun:
    """One episode of an operator on an env.

    Attributes:
        t: ``(K,)`` time stamps [s] of the recorded steps.
        q: ``(K, m)`` normalized configurations (``info["q"]``) before each action.
        u: ``(K, m)`` the operator's commands.
        events: ``K`` strings, the env's events of each step joined by ``;``.
        metrics: the env's final ``info["metrics"]``.
        terminated: whether the episode ended by its own rule (e.g. the cycle count).
        steps: steps taken.
        observations: ``(K + 1, ...)`` observations, the reset one first.
        rewards: ``(K,)`` rewards.
        truncated: whether the episode was truncated.
    """

    t: np.ndarray
    q: np.ndarray
    u: np.ndarray
    events: list[str]
    metrics: dict[str, Any]
    terminated: bool
    steps: int
    observations: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rewards: np.ndarray = field(default_factory=lambda: np.zeros(0))
    truncated: bool = False


def _plan_source(env: gym.Env) -> Any:
    base: Any = env.unwrapped
    return base.plan if hasattr(base, "plan") else None


def run_operator(
    env: gym.Env,
    operator: Operator,
    *,
    cycles: int,
    seed: int,
    max_steps: int | None = None,
    on_step: Callable[[np.ndarray, np.ndarray, dict[str, Any]], None] | None = None,
    options: dict[str, Any] | None = None,
) -> OperatorRun:
    """Reset ``env`` (seed, ``options={"cycles": cycles, **options}``); ``operator`` drives.

    The operator gets its own seed derived from ``seed``, and the env's ``plan`` (it is
    a human model). Stops when the episode terminates or truncates, or at ``max_steps``.
    """
    check_int("cycles", cycles, low=1)
    obs, info = env.reset(seed=seed, options={"cycles": cycles, **(options or {})})
    operator.reset(seed=int(np.random.SeedSequence(seed).generate_state(1)[0]),
                   plan=_plan_source(env))
    ts, qs, us, events, observations, rewards = [], [], [], [], [obs], []
    limit = max_steps if max_steps is not None else 10**9
    terminated = truncated = False
    steps = 0
    while steps < limit:
        action = operator.act(obs, info)
        ts.append(info["t"])
        qs.append(np.asarray(info["q"], dtype=np.float64))
        us.append(np.asarray(action, dtype=np.float64))
        obs, reward, terminated, truncated, info = env.step(action)
        events.append(";".join(info["events"]))
        observations.append(obs)
        rewards.append(float(reward))
        steps += 1
        if on_step is not None:
            on_step(obs, action, info)
        if terminated or truncated:
            break
    return OperatorRun(np.array(ts), np.array(qs), np.array(us), events,
                       info["metrics"], bool(terminated), steps, np.array(observations),
                       np.array(rewards), bool(truncated))


def record_demonstration(env: gym.Env, operator: Operator, cycles: int, seed: int, *,
                         minari_dataset_id: str | None = None) -> Demonstration:
    """Record ``cycles`` cycles of ``operator`` as a :class:`Demonstration` (t, q, u, events).

    With ``minari_dataset_id`` (needs the ``minari`` extra) the same episode is also
    written as a Minari dataset (arrow format) that offline-RL code can open with
    ``minari.load_dataset(minari_dataset_id)``.
    """
    run = run_operator(env, operator, cycles=cycles, seed=seed)
    if run.steps < 2:
        raise ValueError(f"cycles: the operator produced {run.steps} step(s), need >= 2")
    if minari_dataset_id is not None:
        export_minari(env, run, minari_dataset_id, operator, seed)
    return Demonstration(t=run.t, q=run.q, u=run.u, events=tuple(run.events))


def export_minari(env: gym.Env, run: OperatorRun, dataset_id: str, operator: Operator,
                  seed: int) -> Any:
    """Write one recorded episode as a Minari dataset; returns the ``MinariDataset``."""
    try:
        import minari
        from minari.data_collector.episode_buffer import EpisodeBuffer
    except ImportError as exc:  # pragma: no cover - depends on the extra
        raise ImportError("Minari export needs minari: pip install 'bsc_gym[minari]'") from exc
    terminations = [False] * run.steps
    truncations = [False] * run.steps
    terminations[-1], truncations[-1] = run.terminated, run.truncated or not run.terminated
    episode = EpisodeBuffer(
        id=0, seed=seed, observations=list(run.observations.astype(np.float32)),
        actions=list(run.u.astype(np.float32)), rewards=list(run.rewards),
        terminations=terminations, truncations=truncations)
    with warnings.catch_warnings():  # no permalink / e-mail to give for local datasets
        warnings.filterwarnings("ignore", message=r"`(code_permalink|author_email)`")
        return minari.create_dataset_from_buffers(
            dataset_id=dataset_id, buffer=[episode], env=env, eval_env=env,
            algorithm_name=f"bsc_gym scripted operator {operator.operator_id}",
            author="bsc_gym", description=f"operator {operator.operator_id}, seed {seed}",
            data_format="arrow")
