"""An operator inside the env: the agent's action becomes an assistance signal."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from ..envs.core import check_action
from ..human_models.base import Operator


def _operator_spec(value: Any) -> Any:
    """``value`` (an ``OperatorSpec`` or a mapping of its fields) as an ``OperatorSpec``."""
    from ..human_models.spec import OperatorSpec

    if isinstance(value, OperatorSpec):
        return value
    fields = {f.name for f in dataclasses.fields(OperatorSpec)}
    data = dict(value)
    unknown = sorted(set(data) - fields)
    if unknown:
        raise ValueError(f"operator: unknown OperatorSpec field(s) {unknown}; expected some "
                         f"of {sorted(fields)}")
    if "overrides" in data:
        data["overrides"] = tuple(tuple(pair) for pair in data["overrides"])
    return OperatorSpec(**data)


def _declared_dim(operator: Any) -> int | None:
    """The action dimension an operator declares (``dim`` or ``layout.dim``), if any."""
    for owner in (operator, getattr(operator, "layout", None)):
        dim = getattr(owner, "dim", None)
        if isinstance(dim, (int, np.integer)) and not isinstance(dim, bool):
            return int(dim)
    return None


#: How the agent's action combines with the operator's input (see :func:`combine`).
ASSISTS = ("additive", "blend", "replace")


def combine(assist: str, u_h: np.ndarray, a: np.ndarray, residual_scale: float = 1.0
            ) -> np.ndarray:
    """The command that reaches the env from the operator's ``u_h`` and the agent's ``a``.

    - ``additive`` (a residual copilot, Schaff & Walter 2020):
      ``u = clip(u_h + s a, -1, 1)`` with ``s = residual_scale``, so an untrained copilot
      (``a`` near 0) leaves the operator alone;
    - ``blend``: ``a = [w, a_1..a_m]``, ``w`` in [-1, 1] mapped to [0, 1]:
      ``u = (1 - w) u_h + w a_{1..m}``;
    - ``replace`` (a Reddy, Dragan & Levine 2018 copilot: it sees ``u_h`` and outputs the
      command itself): ``u = a``.
    """
    if assist == "additive":
        return np.clip(u_h + residual_scale * a, -1.0, 1.0)
    if assist == "blend":
        w = 0.5 * (a[0] + 1.0)
        return (1.0 - w) * u_h + w * a[1:]
    if assist == "replace":
        return np.clip(a, -1.0, 1.0)
    raise ValueError(f"assist: expected one of {list(ASSISTS)}, got {assist!r}")


class OperatorInTheLoop(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Embeds a (synthetic) operator so that an RL agent learns to assist it.

    Each step the operator acts on the previous observation; the agent's action then
    shapes what reaches the env:

    - ``assist="additive"``: action in [-1, 1]^m is added to the operator's input
      (clipped);
    - ``assist="blend"``: action ``[w, a_1..a_m]``, ``w`` in [-1, 1] mapped to a weight in
      [0, 1]: ``u = (1 - w) u_h + w a``;
    - ``assist="replace"``: the action is the command (a Reddy-style copilot that sees
      ``u_h`` in its observation); see :func:`combine`.

    With ``residual_scale`` s < 1 an additive copilot's action is scaled before it is
    added (``u = clip(u_h + s a)``), so a freshly initialised policy (PPO's Gaussian has
    std 1 at the start) perturbs the operator by about s, not by a whole stick range.
    ``deviation_penalty`` lambda > 0 subtracts ``lambda * mean((u - u_h)^2)`` from the
    reward each step (``info["reward_deviation"]``, next to the env's own reward terms): Reddy et
    al.'s preference for commands close to the pilot's, as a soft cost.

    The observation is the env's observation followed by the operator's input ``u_h``
    (what a copilot can know), and ``info["u_h"]`` carries it too (a fresh array).

    Reconstruction: pass the operator as an
    :class:`~bsc_gym.human_models.spec.OperatorSpec` (or a dict of its fields, e.g.
    ``{"preset": "novice", "task": "quadrotor"}``); the wrapper builds it with the env's
    ``dt`` and records the dict, so ``gym.make(env.spec)`` rebuilds the same stack and
    ``env.spec.to_json()`` works. An :class:`~bsc_gym.human_models.Operator` *instance*
    is used as given and recorded as a deep copy taken at construction: ``gym.make``
    of such a spec works in the same process (every env made from that spec shares
    that one copy) but the spec is not JSON-serialisable.

    Example:
        >>> import gymnasium as gym
        >>> from bsc_gym.wrappers import OperatorInTheLoop
        >>> env = OperatorInTheLoop(gym.make("bsc_gym:bsc/ExcavatorTrenchLoad-v0"),
        ...                         {"preset": "skilled"})
        >>> obs, info = env.reset(seed=0)
        >>> obs.shape, info["u_h"].shape
        ((23,), (4,))
        >>> again = gym.make(env.spec)  # the same stack, from the recorded spec
        >>> again.observation_space == env.observation_space
        True

    Args:
        env: the task env (its action space a 1-D Box).
        operator: the operator, or its ``OperatorSpec`` / dict form; reset with the env's
            seed and ``plan``. Its action dimension must equal the env's.
        assist: ``"additive"``, ``"blend"`` or ``"replace"``.
        residual_scale: s in (0, 1] of the additive assist (1: the action as is).
        deviation_penalty: lambda >= 0 of the deviation-from-operator cost.

    Raises:
        ValueError: for a bad ``env``, ``assist``, ``residual_scale``,
            ``deviation_penalty`` or ``operator``, and (here or on the first ``reset``)
            when the operator's action dimension differs from the env's or it cannot read
            the env's observation.
    """

    def __init__(self, env: gym.Env, operator: Operator | Mapping[str, Any] | Any,
                 assist: str = "additive", residual_scale: float = 1.0,
                 deviation_penalty: float = 0.0) -> None:
        from ..human_models.spec import OperatorSpec
        from ..validation import check_real

        spec = None
        if isinstance(operator, (Mapping, OperatorSpec)):
            spec = _operator_spec(operator)
        elif not callable(getattr(operator, "act", None)) or \
                not callable(getattr(operator, "reset", None)):
            raise ValueError(f"operator: expected an Operator (reset/act), an OperatorSpec or "
                             f"a dict of its fields, got {type(operator).__name__}")
        recorded = operator if spec is None else {
            f.name: [list(p) for p in getattr(spec, f.name)] if f.name == "overrides"
            else getattr(spec, f.name) for f in dataclasses.fields(spec)}
        gym.utils.RecordConstructorArgs.__init__(self, operator=recorded, assist=assist,
                                                 residual_scale=residual_scale,
                                                 deviation_penalty=deviation_penalty)
        gym.Wrapper.__init__(self, env)
        space = env.action_space
        if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
            raise ValueError(f"env: expected a 1-D Box action space, got {space}")
        if assist not in ASSISTS:
            raise ValueError(f"assist: expected one of {list(ASSISTS)}, got {assist!r}")
        self.residual_scale = check_real("residual_scale", residual_scale, low=0.0, high=1.0,
                                         low_open=True)
        self.deviation_penalty = check_real("deviation_penalty", deviation_penalty, low=0.0)
        obs_space = env.observation_space
        if not isinstance(obs_space, gym.spaces.Box) or len(obs_space.shape) != 1:
            raise ValueError(f"env: expected a 1-D Box observation space, got {obs_space}")
        if spec is not None:
            dt = getattr(env.unwrapped, "dt", None)
            if dt is None:
                raise ValueError("env: expected env.unwrapped.dt to build the operator")
            operator = spec.build(float(dt))
        m = int(space.shape[0])
        declared = _declared_dim(operator)
        if declared is not None and declared != m:
            raise ValueError(self._mismatch(operator, f"has {declared} axes"))
        self.operator: Any = operator
        self.assist = assist
        self._m = m
        self.action_space = gym.spaces.Box(-1.0, 1.0, (m + (assist == "blend"),),
                                           dtype=np.float32)
        self.observation_space = gym.spaces.Box(
            np.concatenate([obs_space.low, space.low]).astype(np.float32),
            np.concatenate([obs_space.high, space.high]).astype(np.float32), dtype=np.float32)
        self._obs: Any = None
        self._info: dict[str, Any] = {}
        self._u_h = np.zeros(m)

    def _mismatch(self, operator: Any, what: str) -> str:
        oid = getattr(operator, "operator_id", type(operator).__name__)
        m = self._m if hasattr(self, "_m") else int(np.prod(self.env.action_space.shape or ()))
        return (f"operator {oid!r}: dimension mismatch: it {what} but the env's action space "
                f"has {m} (is it an operator for this task?)")

    def _act(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        try:
            raw = self.operator.act(obs, info)
        except (ValueError, IndexError) as exc:  # numpy shape errors inside the operator
            shape = np.shape(obs)
            raise ValueError(self._mismatch(
                self.operator, f"failed on the env's observation of shape {shape} ({exc})"
            )) from exc
        u_h = np.asarray(raw, dtype=np.float64)
        if u_h.shape != (self._m,):
            raise ValueError(self._mismatch(self.operator, f"produced an action of shape "
                                                           f"{u_h.shape}"))
        return u_h

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Reset the env and the operator (seeded from the env's seed)."""
        obs, info = self.env.reset(seed=seed, options=options)
        op_seed = None if seed is None else int(np.random.SeedSequence(seed).generate_state(1)[0])
        plan = getattr(self.env.unwrapped, "plan", None)
        self.operator.reset(seed=op_seed, plan=plan)
        self._obs, self._info = obs, info
        self._u_h = self._act(obs, info)
        return self._augment(obs), {**info, "u_h": self._u_h.copy()}

    def step(self, action: Any):
        """Combine the agent's action with the operator's input and step the env."""
        space = self.action_space
        assert isinstance(space, gym.spaces.Box)
        a, _ = check_action(action, space)
        u = combine(self.assist, self._u_h, a, self.residual_scale)
        obs, reward, terminated, truncated, info = self.env.step(
            u.astype(self.env.action_space.dtype))
        u_h_applied = self._u_h.copy()
        self._u_h = self._act(obs, info)
        info = {**info, "u_h": u_h_applied}
        if self.deviation_penalty > 0.0:
            cost = -self.deviation_penalty * float(np.mean((u - u_h_applied) ** 2))
            info["reward_deviation"] = cost
            reward = float(reward) + cost
        return self._augment(obs), reward, terminated, truncated, info

    def _augment(self, obs: Any) -> np.ndarray:
        return np.concatenate([np.asarray(obs, dtype=np.float32),
                               self._u_h.astype(np.float32)])
