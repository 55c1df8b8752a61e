"""Behaviour cloning: a policy fitted to recorded operator demonstrations.

The demonstrations are episodes of an operator (a scripted operator's, or a person's
recorded with ``bsc-gym teleop``): pairs of what the operator saw and what it did. The
clone is an SB3 PPO ``MlpPolicy`` whose Gaussian mean is fitted by mean squared error
(the deterministic action), saved as an ordinary SB3 model, so that it loads like a
trained expert (:func:`~.policies.load_policy`) and PPO can fine-tune it
(``train(..., init=path)``). Its log-std is set low (``log_std``), so a fine-tuning
PPO starts near the clone.

What is cloned is the operator's decision, not its hand: the label of a step is the
command the operator meant before its motor chain when it exposes it
(:func:`intent_of`), and the clone's input can carry the intent of the step before
(:func:`policy_input`), the phase of a cycle its observation does not show. A surrogate
(:mod:`.surrogate`) puts motor filters of its own back on the clone's intent.

A clone fitted to the demonstrator's own states alone drifts into states it never saw
and stays there (the compounding error of Ross, Gordon & Bagnell 2011).
:func:`dagger_round` therefore aggregates data the way their DAgger does: each round the
episode is driven by the demonstrator with probability ``beta`` and by the current clone
otherwise, step by step, while the demonstrator labels every visited state; the clone is
refitted on all labels so far. The demonstrator is a human model acting on its
observation, so it can label any state it is shown.
"""

from __future__ import annotations

import pathlib
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..validation import check_int
from . import require_rl


def intent_of(operator: Any, command: np.ndarray) -> np.ndarray:
    """The label of one step: what ``operator`` meant, else the command it gave.

    An operator whose decision layer comes before its motor chain exposes that layer's
    output of its last ``act`` as ``intended`` (the workspace operators,
    :attr:`~bsc_gym.human_models.trench_operator.TrenchOperator.intended`): the command
    before reaction delay, intermittent corrections, quantization, noise and dead zone.
    That is the clone's label, because those filters make the command piecewise
    constant, late and a function of the history (labels the clone's observation cannot
    explain), and a surrogate puts its own filters back (:mod:`.surrogate`). The
    scripted pilots expose none, and their command is the label.
    """
    intended = getattr(operator, "intended", None)
    return np.asarray(command if intended is None else intended, dtype=np.float32)


def policy_input(observation: np.ndarray, last_intent: np.ndarray | None) -> np.ndarray:
    """A clone's input: the observation, then (when given) the command meant a step ago.

    ``obs ++ last_intent`` for a clone that takes its last intent (zero on the first
    step), else the observation alone. The intent carries the phase of a cycle that the
    observation does not show (an excavator operator's state machine: digging, lifting,
    swinging, dumping from the same posture). The clone (:func:`clone_operator`) and
    :class:`~.surrogate.PolicyOperator` both build their input with this function; which
    form a saved policy takes is read from its observation width
    (:func:`takes_last_intent`).
    """
    obs = np.asarray(observation, dtype=np.float32).reshape(-1)
    if last_intent is None:
        return obs
    return np.concatenate([obs, np.asarray(last_intent, dtype=np.float32).reshape(-1)])


def takes_last_intent(policy: Any, obs_width: int, dim: int) -> bool:
    """Whether ``policy`` takes ``obs ++ last_intent`` (:func:`policy_input`).

    Read from its observation space: ``obs_width`` wide, the observation alone;
    ``obs_width + dim`` wide, with the last intent; anything else is an error naming
    the widths.
    """
    space = getattr(policy, "observation_space", None)
    if space is None:
        return False
    width = int(space.shape[0])
    if width == obs_width:
        return False
    if width == obs_width + dim:
        return True
    raise ConfigError(f"policy: its observation is {width} wide; expected the env's "
                      f"{obs_width} (observation alone) or {obs_width + dim} (observation "
                      f"and the last {dim}-axis intent)")


def _clone_intent(clone: Any, x: np.ndarray, dim: int) -> np.ndarray:
    action, _ = clone.predict(x, deterministic=True)
    return np.clip(np.asarray(action, dtype=np.float64).reshape(dim), -1.0, 1.0)


def episode(make_env: Callable[[], Any], expert: Any, seed: int, cycles: int, *,
            last_intent: bool = False, clone: Any = None, beta: float = 1.0,
            rng: np.random.Generator | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(inputs, labels)`` of one episode the expert labels (:func:`intent_of`).

    Reset as :func:`~bsc_gym.human_models.recording.run_operator` resets (env ``seed``,
    ``options={"cycles": cycles}``, the operator's seed derived from it). Each step the
    expert acts on the observation; the input is :func:`policy_input` of the observation
    and (``last_intent``) the expert's intent a step ago. Without ``clone`` the expert
    drives; with one, the env receives the expert's command with probability ``beta``,
    else the clone's intent (the clone runs every step, on its own last intent, as a
    :class:`~.surrogate.PolicyOperator` does).
    """
    from ..human_models.recording import plan_source

    env = make_env()
    dim = int(env.action_space.shape[0])
    obs, info = env.reset(seed=int(seed), options={"cycles": cycles})
    expert.reset(seed=int(np.random.SeedSequence(int(seed)).generate_state(1)[0]),
                 plan=plan_source(env))
    meant = np.zeros(dim, dtype=np.float32)
    own = np.zeros(dim)
    xs, ys = [], []
    done = False
    while not done:
        command = np.asarray(expert.act(obs, info), dtype=np.float32)
        xs.append(policy_input(obs, meant if last_intent else None))
        meant = intent_of(expert, command)
        ys.append(meant)
        action = command
        if clone is not None:
            own = _clone_intent(clone, policy_input(obs, own if last_intent else None), dim)
            assert rng is not None
            if rng.random() >= beta:
                action = own.astype(np.float32)
        obs, _, term, trunc, info = env.step(action)
        done = term or trunc
    env.close()
    return np.stack(xs), np.stack(ys)


def _stacked(parts: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """The episodes' ``(inputs, labels)`` one after the other."""
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def demonstrations(make_env: Callable[[], Any], operators: Sequence[Any],
                   seeds: Sequence[int], cycles: int = 1, *, last_intent: bool = False
                   ) -> tuple[np.ndarray, np.ndarray]:
    """``(inputs, labels)`` of each operator driving once per seed (:func:`episode`)."""
    return _stacked([episode(make_env, op, int(s), cycles, last_intent=last_intent)
                     for op in operators for s in seeds])


def dagger_round(make_env: Callable[[], Any], expert: Any, clone: Any, seeds: Sequence[int],
                 cycles: int, beta: float, *, seed: int = 0, last_intent: bool = False
                 ) -> tuple[np.ndarray, np.ndarray]:
    """One DAgger round: ``(inputs, expert labels)`` on mixed-control episodes.

    Each step the expert labels the observation (:func:`intent_of`); the env receives
    its command with probability ``beta``, else the clone's deterministic intent
    (:func:`episode`).
    """
    rng = np.random.default_rng(seed)
    return _stacked([episode(make_env, expert, int(s), cycles, last_intent=last_intent,
                             clone=clone, beta=beta, rng=rng) for s in seeds])


def _input_env(env: Any, last_intent: bool) -> Any:
    """``env`` with the observation space of the clone's input (:func:`policy_input`)."""
    if not last_intent:
        return env
    import gymnasium as gym

    space = env.observation_space
    dim = int(env.action_space.shape[0])
    low = np.concatenate([space.low, -np.ones(dim)]).astype(np.float32)
    high = np.concatenate([space.high, np.ones(dim)]).astype(np.float32)
    zeros = np.zeros(dim, dtype=np.float32)
    return gym.wrappers.TransformObservation(env, lambda o: policy_input(o, zeros),
                                             gym.spaces.Box(low, high, dtype=np.float32))


def behaviour_clone(make_env: Callable[[], Any], observations: np.ndarray,
                    commands: np.ndarray, out: pathlib.Path, *, epochs: int = 20,
                    batch_size: int = 512, learning_rate: float = 1e-3, seed: int = 0,
                    net_arch: Sequence[int] = (64, 64), log_std: float = -1.5,
                    last_intent: bool = False) -> dict[str, Any]:
    """Fit a PPO policy's mean action to ``commands``; save it as ``out`` (a .zip).

    ``observations`` are the policy's inputs (:func:`policy_input`): the env's
    observations, or (``last_intent``) those followed by the last intent, and the saved
    policy's observation space is widened to match (how :func:`takes_last_intent`
    tells the forms apart).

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
    env = _input_env(make_env(), last_intent)
    if y.shape[1] != env.action_space.shape[0] or x.shape[1] != env.observation_space.shape[0]:
        raise ConfigError(f"demonstrations: input/command widths {x.shape[1]}/"
                          f"{y.shape[1]} do not match the policy's "
                          f"{env.observation_space.shape}/{env.action_space.shape}"
                          f"{' (observation and last intent)' if last_intent else ''}")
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
                   seed: int = 0, dagger_rounds: int | None = None,
                   last_intent: bool | None = None) -> dict[str, Any]:
    """``bsc-gym train bc``: clone a scripted preset of ``task`` from its demonstrations.

    Records ``cycles`` cycles of the task's own operator of that preset
    (``OperatorSpec(preset=preset, task=task).build(dt)``: the bundle's default family,
    for the excavator the workspace operators, who pick their own dig and dump points and
    never read ``plan()``; for the quadrotor the scripted pilot) per seed on the task's RL
    env (dense reward, a long episode so the cycles fit), fits a policy
    (:func:`behaviour_clone`) and saves it to ``out`` (a .zip). Then ``dagger_rounds``
    rounds of :func:`dagger_round` (default: the task's ``RLTask.dagger_rounds``), round
    ``r`` with ``beta = 0.5^r`` on the same seeds, each refitting on all labels so far.

    The labels are the operator's intent (:func:`intent_of`). ``last_intent`` (default:
    whether the operator exposes its intent, as the workspace operators do) makes the
    clone's input the observation and its last intent (:func:`policy_input`). On the
    excavator both are needed for a clone that digs (calibration seeds 5000-5005,
    180 s, ``benchmarks/calibrate_surrogates.py --task excavator``): fitted to the
    commands after the skilled operator's motor chain, on the observation alone, it
    stood still in every episode, with or without DAgger; to its intent, on the
    observation alone, it completed 1 cycle and then stood still, and DAgger made it
    worse (0 cycles); with the last intent as well, 1-2 cycles before DAgger and 3 on
    every seed after one round (12.7 s, 2.3-2.4 kg, as its demonstrator). More rounds
    made it worse (2 rounds: 1-2 cycles; 3 rounds: 0), so the shipped clone is made
    with ``--dagger 1``. The quadrotor clone (its pilot exposes no intent) is fitted as
    before.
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
    history = hasattr(op, "intended") if last_intent is None else bool(last_intent)
    x, y = demonstrations(long_env, [op], seeds, cycles, last_intent=history)
    rounds = t.dagger_rounds if dagger_rounds is None else check_int(
        "dagger_rounds", dagger_rounds, low=0)
    fit = behaviour_clone(task_env_factory(t), x, y, pathlib.Path(out), epochs=epochs,
                          seed=seed, last_intent=history)
    from .policies import load_policy

    for r in range(1, rounds + 1):
        xr, yr = dagger_round(long_env, op, load_policy(out), seeds, cycles, 0.5 ** r,
                              seed=seed + r, last_intent=history)
        x, y = np.concatenate([x, xr]), np.concatenate([y, yr])
        fit = behaviour_clone(task_env_factory(t), x, y, pathlib.Path(out), epochs=epochs,
                              seed=seed, last_intent=history)
    return {"task": task, "preset": preset, "seeds": [int(s) for s in seeds],
            "cycles": cycles, "dagger_rounds": rounds,
            "last_intent": history, **fit}
