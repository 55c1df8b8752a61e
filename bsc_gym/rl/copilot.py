"""Shared-autonomy copilots trained against a population of surrogate operators.

Training (:func:`train_copilot`): each episode a member of the population (a
:class:`PopulationOperator`) flies the task inside
:class:`~bsc_gym.wrappers.OperatorInTheLoop`; the agent sees the observation and the
operator's command ``u_h`` and outputs its own action. Two kinds:

- ``reddy``: the action *is* the command (``assist="replace"``), with a
  deviation-from-operator cost ``lambda mean((u - u_h)^2)`` (lambda = 0.5) standing in
  for Reddy, Dragan & Levine 2018's choice of the feasible action closest to the
  pilot's (their copilot is a deep Q-network over discrete actions; ours is PPO over the
  continuous stick). Before PPO its policy is fitted to pass ``u_h`` through
  (:func:`identity_init`: behaviour cloning of "do what the pilot does" on the
  population's own episodes), so that, like the residual one, it starts near the pilot
  instead of a random stick (its exploration std e^-2.3 = 0.1, about what the residual
  one's 0.3 e^-1 adds);
- ``residual``: the action is added to ``u_h`` scaled by 0.3 (Schaff & Walter 2020's
  residual policy), so an untrained copilot (mean action 0, std e^-1) leaves the pilot
  nearly alone.

Both learn on the task's dense reward (:mod:`.tasks`) with PPO and the expert's
settings. Evaluation (:class:`CopilotAssist`): the trained copilot sits between an
operator and the env like the BSC wrapper does, so the same episode runner
(``run_operator``) drives manual, BSC and copilot runs.
"""

from __future__ import annotations

import pathlib
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from ..errors import ConfigError
from ..wrappers.operator_in_loop import OperatorInTheLoop, combine

#: Per kind: the ``OperatorInTheLoop`` arguments.
KINDS: dict[str, dict[str, Any]] = {
    "reddy": {"assist": "replace", "deviation_penalty": 0.5},
    "residual": {"assist": "additive", "residual_scale": 0.3},
}
#: Training population: seeds below the calibration and evaluation ranges.
TRAINING_POPULATION_SEED = 1100


def check_kind(kind: str) -> dict[str, Any]:
    """The wrapper arguments of copilot ``kind`` (a clear error for an unknown one)."""
    if kind not in KINDS:
        raise ConfigError(f"kind: expected one of {sorted(KINDS)}, got {kind!r}")
    return KINDS[kind]


class PopulationOperator:
    """An operator that is a different member of ``members`` each episode.

    The member is drawn from the reset seed, so a seeded episode is reproducible.
    """

    def __init__(self, members: Sequence[Any], operator_id: str = "population") -> None:
        if not members:
            raise ConfigError("members: expected at least one operator")
        self.members = list(members)
        self.operator_id = operator_id
        self.current = self.members[0]
        dims: set[int] = {int(m.dim) for m in self.members if getattr(m, "dim", None)}
        if len(dims) > 1:
            raise ConfigError(f"members: operators of different dimensions {sorted(dims)}")
        if dims:
            self.dim = dims.pop()

    def reset(self, *, seed: int | None, plan: Any) -> None:
        """Pick this episode's member and reset it."""
        rng = np.random.default_rng(seed)
        self.current = self.members[int(rng.integers(len(self.members)))]
        self.current.reset(seed=None if seed is None else int(rng.integers(2**31)), plan=plan)

    def act(self, observation: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        """The current member's command."""
        return self.current.act(observation, info)

    def traits(self) -> dict[str, Any]:
        """The members' ids."""
        return {"kind": "population", "members": [m.operator_id for m in self.members]}


class RandomCopilot:
    """A copilot whose action is uniformly random in [-1, 1] (a control condition).

    Run as a ``residual`` copilot it perturbs the operator's command by at most the
    residual scale, as an untrained residual copilot with a wide policy would: what a
    learned residual copilot must beat for its effect to be learned, not noise. Its
    stream restarts from each reset's seed (:meth:`reseed`), so a seeded run repeats.
    """

    def __init__(self, dim: int) -> None:
        self.dim = int(dim)
        self._rng = np.random.default_rng(0)

    def reseed(self, seed: int | None) -> None:
        """Restart the stream from ``seed``."""
        self._rng = np.random.default_rng(seed)

    def predict(self, observation: Any, deterministic: bool = True) -> tuple[Any, None]:
        """A uniform action (``deterministic`` is ignored: it is the control's point)."""
        return self._rng.uniform(-1.0, 1.0, self.dim).astype(np.float32), None


class CopilotAssist(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """A trained copilot between an operator (the action) and the env.

    ``step(u_h)``: the copilot sees ``[obs, u_h]`` (as in training), outputs ``a``
    (deterministic), and ``combine(assist, u_h, a, residual_scale)`` reaches the env;
    ``info["u_h"]`` and ``info["copilot_action"]`` record both.

    Args:
        env: the task env.
        policy: the copilot: an SB3 model or its path, ``"random"`` (a
            :class:`RandomCopilot` of the env's action size) or a :class:`RandomCopilot`.
            A path or ``"random"`` is recorded in the env's spec, so ``gym.make`` of
            ``env.spec`` rebuilds the wrapper.
        kind: ``"reddy"`` or ``"residual"`` (the combination it was trained with).
    """

    def __init__(self, env: gym.Env, policy: Any, kind: str) -> None:
        from .policies import load_policy

        recorded = str(policy) if isinstance(policy, (str, pathlib.Path)) else policy
        gym.utils.RecordConstructorArgs.__init__(self, policy=recorded, kind=kind)
        gym.Wrapper.__init__(self, env)
        self.kind = kind
        self.args = check_kind(kind)
        shape = env.action_space.shape
        assert shape is not None  # a Box (check_kind's envs)
        self.policy = RandomCopilot(shape[0]) if policy == "random" else load_policy(policy)
        self._obs: Any = None

    def reset(self, **kwargs: Any) -> Any:
        """Reset the env; remember the observation the copilot will see."""
        obs, info = self.env.reset(**kwargs)
        if isinstance(self.policy, RandomCopilot):
            seed = kwargs.get("seed")
            self.policy.reseed(None if seed is None else int(
                np.random.SeedSequence([int(seed), 0xC0]).generate_state(1)[0]))
        self._obs = obs
        return obs, info

    def step(self, action: Any) -> Any:
        """Assist the operator's command ``action``."""
        u_h = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        seen = np.concatenate([np.asarray(self._obs, dtype=np.float32),
                               u_h.astype(np.float32)])
        a, _ = self.policy.predict(seen, deterministic=True)
        u = combine(self.args["assist"], u_h, np.asarray(a, dtype=np.float64),
                    self.args.get("residual_scale", 1.0))
        obs, reward, terminated, truncated, info = self.env.step(
            u.astype(self.env.action_space.dtype))
        self._obs = obs
        return obs, reward, terminated, truncated, {**info, "u_h": u_h,
                                                    "copilot_action": np.asarray(a)}


def training_population(task: str, dt: float, n: int = 8,
                        seed: int = TRAINING_POPULATION_SEED) -> list[Any]:
    """Who a copilot of ``task`` trains against: ``n`` novices of population ``seed``.

    Surrogate novices, or the task's scripted novices where its ``RLTask`` says so
    (:data:`.tasks.TASKS`, ``copilot_operators``, with the reason).
    """
    from ..human_models.spec import OperatorSpec
    from .surrogate import surrogate_population
    from .tasks import rl_task

    if rl_task(task).copilot_operators == "scripted":
        return [OperatorSpec(population_seed=seed, index=i, task=task).build(dt)
                for i in range(n)]
    return surrogate_population(n, seed, task=task, dt=dt)


def copilot_env_factory(task: str, kind: str, members: Sequence[Any] | None = None,
                        n: int = 8) -> Any:
    """Builds the copilot's training env: the task's RL env with the population in it."""
    from .tasks import rl_task
    from .train import task_env_factory

    t = rl_task(task)
    args = check_kind(kind)
    base = task_env_factory(t)

    def make() -> gym.Env:
        env = base()
        pop = members if members is not None else training_population(
            task, float(env.unwrapped.dt), n)
        return OperatorInTheLoop(env, PopulationOperator(pop), **args)

    return make


def identity_init(make_env: Any, out: pathlib.Path, episodes: int = 8, seed: int = 0
                  ) -> pathlib.Path:
    """A policy that outputs the operator's command it sees (``obs[-m:]``).

    Saved to ``out``: the starting point of a ``replace`` copilot.
    """
    from .bc import behaviour_clone

    xs = []
    for k in range(episodes):
        env = make_env()
        obs, _ = env.reset(seed=seed + k)
        done = False
        while not done:
            xs.append(np.asarray(obs, dtype=np.float32))
            m = env.action_space.shape[0]
            obs, _, term, trunc, _ = env.step(np.asarray(obs[-m:], dtype=np.float32))
            done = term or trunc
        env.close()
    x = np.stack(xs)
    behaviour_clone(make_env, x, x[:, -m:], out, epochs=20, seed=seed, log_std=-2.3)
    return out


def train_copilot(task: str, kind: str, steps: int, out: pathlib.Path, *,
                  n_envs: int | None = None, seed: int = 0, resume: bool = False,
                  population: int = 8) -> dict[str, Any]:
    """``bsc-gym train copilot``: PPO on the copilot env of ``task`` and ``kind``."""
    from .tasks import rl_task
    from .train import train

    t = rl_task(task)
    if t.copilot_hyper is None and t.algo != "PPO":
        raise ConfigError(f"task {task!r}: its RLTask names no PPO settings for copilots")
    hyper = dict(t.copilot_hyper if t.copilot_hyper is not None else t.hyper)
    make = copilot_env_factory(task, kind, n=population)
    out = pathlib.Path(out)
    init = None
    if kind == "reddy" and not resume:
        out.mkdir(parents=True, exist_ok=True)
        init = identity_init(make, out / "identity_init.zip", seed=seed)
    return train(make, "PPO", hyper, steps, out, n_envs=n_envs or t.n_envs, seed=seed,
                 resume=resume, init=init)
