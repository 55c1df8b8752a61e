"""An operator inside the env: the agent's action becomes an assistance signal."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from ..human_models.base import Operator


class OperatorInTheLoop(gym.Wrapper):
    """Embeds a (synthetic) operator so that an RL agent learns to assist it.

    Each step the operator acts on the previous observation; the agent's action then
    shapes what reaches the env:

    - ``assist="additive"``: action in [-1, 1]^m is added to the operator's input
      (clipped);
    - ``assist="blend"``: action ``[w, a_1..a_m]``, ``w`` in [-1, 1] mapped to a weight in
      [0, 1]: ``u = (1 - w) u_h + w a``.

    The observation is the env's observation followed by the operator's input ``u_h``
    (what a copilot can know), and ``info["u_h"]`` carries it too.

    Args:
        env: the task env (its action space a 1-D Box).
        operator: the operator; reset with the env's seed and ``plan``.
        assist: ``"additive"`` or ``"blend"``.
    """

    def __init__(self, env: gym.Env, operator: Operator, assist: str = "additive") -> None:
        super().__init__(env)
        space = env.action_space
        if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
            raise ValueError(f"env: expected a 1-D Box action space, got {space}")
        if assist not in ("additive", "blend"):
            raise ValueError(f"assist: expected 'additive' or 'blend', got {assist!r}")
        obs_space = env.observation_space
        if not isinstance(obs_space, gym.spaces.Box) or len(obs_space.shape) != 1:
            raise ValueError(f"env: expected a 1-D Box observation space, got {obs_space}")
        self.operator, self.assist = operator, assist
        m = space.shape[0]
        self._m = m
        self.action_space = gym.spaces.Box(-1.0, 1.0, (m + (assist == "blend"),),
                                           dtype=np.float32)
        self.observation_space = gym.spaces.Box(
            np.concatenate([obs_space.low, space.low]).astype(np.float32),
            np.concatenate([obs_space.high, space.high]).astype(np.float32), dtype=np.float32)
        self._obs: Any = None
        self._info: dict[str, Any] = {}
        self._u_h = np.zeros(m)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Reset the env and the operator (seeded from the env's seed)."""
        obs, info = self.env.reset(seed=seed, options=options)
        op_seed = None if seed is None else int(np.random.SeedSequence(seed).generate_state(1)[0])
        plan = getattr(self.env.unwrapped, "plan", None)
        self.operator.reset(seed=op_seed, plan=plan)
        self._obs, self._info = obs, info
        self._u_h = np.asarray(self.operator.act(obs, info), dtype=np.float64)
        return self._augment(obs), {**info, "u_h": self._u_h}

    def step(self, action: Any):
        """Combine the agent's action with the operator's input and step the env."""
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        if a.shape != self.action_space.shape or not np.all(np.isfinite(a)):
            raise ValueError(f"action: expected finite values of shape "
                             f"{self.action_space.shape}, got {action!r}")
        if self.assist == "additive":
            u = np.clip(self._u_h + a, -1.0, 1.0)
        else:
            w = 0.5 * (a[0] + 1.0)
            u = (1.0 - w) * self._u_h + w * a[1:]
        obs, reward, terminated, truncated, info = self.env.step(
            u.astype(self.env.action_space.dtype))
        u_h_applied = self._u_h
        self._u_h = np.asarray(self.operator.act(obs, info), dtype=np.float64)
        info = {**info, "u_h": u_h_applied}
        return self._augment(obs), reward, terminated, truncated, info

    def _augment(self, obs: Any) -> np.ndarray:
        return np.concatenate([np.asarray(obs, dtype=np.float32),
                               self._u_h.astype(np.float32)])
