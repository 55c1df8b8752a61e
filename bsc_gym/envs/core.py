"""Glue shared by every task env: DOF specs, the World contract, action checks, TaskEnv.

DESIGN.md: a *world* (MuJoCo simulation or a real robot) is read and commanded by a
*task env*. A world implements :class:`World`; the task env only orchestrates it and the
task's hooks, so the same task code drives the simulation and the hardware backend.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from ..shared_control._checks import FloatArray, check_real

#: Keys every task env puts in ``info`` (DESIGN.md).
INFO_KEYS = ("q", "qd", "t", "command", "events", "metrics")


@dataclass(frozen=True)
class DofSpec:
    """One controlled degree of freedom and its normalization.

    Attributes:
        name: DOF name.
        low: lower limit (physical units).
        high: upper limit.
        max_rate: largest commanded rate [units/s]; velocities are normalized by it.
        unit: physical unit of the position.
    """

    name: str
    low: float
    high: float
    max_rate: float
    unit: str = "rad"

    def __post_init__(self) -> None:
        check_real("low", self.low)
        check_real("high", self.high)
        if not self.low < self.high:
            raise ValueError(f"{self.name}: expected low < high, got {self.low} >= {self.high}")
        check_real("max_rate", self.max_rate, low=0.0, low_open=True)


class DofSet:
    """Vectorised normalization of a tuple of :class:`DofSpec`.

    ``normalize`` maps each DOF affinely from ``[low, high]`` to ``[-1, 1]`` (SPEC
    conventions); ``normalize_rate`` divides velocities by ``max_rate``.
    """

    def __init__(self, dofs: Sequence[DofSpec]) -> None:
        self.dofs = tuple(dofs)
        self.names = tuple(d.name for d in self.dofs)
        self.low = np.array([d.low for d in self.dofs])
        self.high = np.array([d.high for d in self.dofs])
        self.max_rate = np.array([d.max_rate for d in self.dofs])
        self._mid = 0.5 * (self.low + self.high)
        self._half = 0.5 * (self.high - self.low)

    def __len__(self) -> int:
        return len(self.dofs)

    def normalize(self, q: FloatArray) -> FloatArray:
        """Physical positions -> [-1, 1] over the limits."""
        return (np.asarray(q, dtype=np.float64) - self._mid) / self._half

    def denormalize(self, x: FloatArray) -> FloatArray:
        """[-1, 1] -> physical positions."""
        return self._mid + self._half * np.asarray(x, dtype=np.float64)

    def normalize_rate(self, qd: FloatArray) -> FloatArray:
        """Physical velocities -> fractions of the largest commanded rate."""
        return np.asarray(qd, dtype=np.float64) / self.max_rate


@dataclass
class State:
    """What a world reports after a reset or a control period.

    Attributes:
        t: time since reset [s].
        q: physical joint positions.
        qd: physical joint velocities.
        command: the device command that was applied (clipped, in [-1, 1]).
        sensors: named task sensors (load cells, contact forces, detections, ...).
    """

    t: float
    q: FloatArray
    qd: FloatArray
    command: FloatArray
    sensors: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Plan:
    """A task's ground-truth subgoal sequence (for human models only).

    Attributes:
        names: subgoal names, in the order of one cycle.
        q: ``(n, m)`` configurations (physical units).
        q_norm: the same, normalized to [-1, 1] (the subgoal space of ``info["q"]``).
        points: ``(n, 3)`` task-space positions [m] (the excavator's cutting edge, the
            quadrotor's centre).
    """

    names: tuple[str, ...]
    q: FloatArray
    q_norm: FloatArray
    points: FloatArray


class World(Protocol):
    """A simulated or real robot that a task env commands (DESIGN.md)."""

    dofs: DofSet
    dt: float

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> State:
        """Bring the world to its start state."""
        ...

    def apply(self, command: FloatArray) -> State:
        """Apply a device command for one control period and report the new state."""
        ...

    def close(self) -> None:
        """Release resources."""
        ...


def check_action(action: Any, space: gym.spaces.Box) -> tuple[FloatArray, int]:
    """Validate an action against a Box space; clip it into bounds.

    Returns:
        ``(clipped float64 action, number of clipped components)``.

    Raises:
        ValueError: for a wrong shape or NaN/inf, naming the value and what was expected.
    """
    try:
        arr = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"action: expected a numeric array of shape {space.shape}, got {action!r}"
        ) from exc
    if arr.shape != space.shape:
        raise ValueError(f"action: expected shape {space.shape}, got {arr.shape} ({action!r})")
    if not np.isfinite(arr).all():
        raise ValueError(f"action: expected finite values in [{space.low.min()}, "
                         f"{space.high.max()}], got {arr}")
    clipped = np.minimum(np.maximum(arr, space.low), space.high)  # np.clip, less overhead
    return clipped, int(np.count_nonzero(clipped != arr))


class TaskEnv(gym.Env):
    """Gymnasium glue shared by the task envs: the world orchestrated, the task's hooks.

    Subclasses set ``self.world`` (a :class:`World` with MuJoCo ``model``/``data``,
    ``frame_skip``, ``dt`` and ``render(width, height, camera)``), the spaces, and
    implement the hooks :meth:`_on_reset`, :meth:`_on_step`, :meth:`_observe` and
    :meth:`_metrics`; ``reset_options`` names the ``reset(options=...)`` keys they accept.
    ``info`` always carries ``q`` (normalized), ``qd``, ``t``, ``command``, ``clipped``
    (components clipped this step), ``events`` and ``metrics``, plus the reward terms.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 20}
    reset_options: tuple[str, ...] = ()
    world: Any
    action_space: gym.spaces.Box

    def _init_rendering(self, render_mode: str | None, width: int, height: int,
                        camera: str) -> None:
        from ..shared_control._checks import check_int

        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected one of "
                             f"{self.metadata['render_modes']} or None, got {render_mode!r}")
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.world.dt))}
        self.render_mode = render_mode
        self.width = check_int("width", width, low=16)
        self.height = check_int("height", height, low=16)
        self.camera = camera
        self._viewer: Any = None
        self._state: State | None = None

    # ------------------------------------------------------------ MujocoEnv-like API
    @property
    def model(self) -> Any:
        """The ``mujoco.MjModel``."""
        return self.world.model

    @property
    def data(self) -> Any:
        """The ``mujoco.MjData``."""
        return self.world.data

    @property
    def frame_skip(self) -> int:
        """Physics steps per control step."""
        return int(self.world.frame_skip)

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return float(self.world.dt)

    # ------------------------------------------------------------ hooks
    def _on_reset(self, state: State, options: dict[str, Any]) -> None:
        """Task bookkeeping after the world's reset."""
        raise NotImplementedError

    def _on_step(self, state: State, clipped: int) -> tuple[float, dict[str, float],
                                                             list[str], bool]:
        """``(reward, reward terms, events, terminated)`` of a control step."""
        raise NotImplementedError

    def _observe(self, state: State) -> np.ndarray:
        """The observation of a state."""
        raise NotImplementedError

    def _metrics(self) -> dict[str, Any]:
        """Running totals for ``info["metrics"]``."""
        raise NotImplementedError

    def _world_options(self, options: dict[str, Any]) -> dict[str, Any]:
        """What of ``reset(options=...)`` the world gets."""
        return {}

    # ------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Reset world and task; unknown ``options`` keys raise ``ValueError``."""
        super().reset(seed=seed)
        opts = dict(options or {})
        unknown = sorted(set(opts) - set(self.reset_options))
        if unknown:
            raise ValueError(f"options: unknown key(s) {unknown}; expected some of "
                             f"{list(self.reset_options)}")
        world_seed = int(self.np_random.integers(2**31))
        state = self.world.reset(seed=world_seed, options=self._world_options(opts))
        self._state = state
        self._on_reset(state, opts)
        return self._observe(state), self._info(state, [], {}, 0)

    def step(self, action: Any):
        """Apply the device command for one control period."""
        if self._state is None:
            raise RuntimeError(f"{type(self).__name__}: call reset() before step()")
        command, clipped = check_action(action, self.action_space)
        state = self.world.apply(command)
        self._state = state
        reward, terms, events, terminated = self._on_step(state, clipped)
        info = self._info(state, events, terms, clipped)
        if self.render_mode == "human":
            self.render()
        return self._observe(state), float(reward), bool(terminated), False, info

    def _info(self, state: State, events: list[str], terms: dict[str, float],
              clipped: int) -> dict[str, Any]:
        info: dict[str, Any] = {
            "q": self.world.dofs.normalize(state.q),
            "qd": self.world.dofs.normalize_rate(state.qd),
            "t": state.t,
            "command": state.command,
            "clipped": clipped,
            "events": events,
            "metrics": self._metrics(),
        }
        info.update(terms)
        return info

    def render(self) -> np.ndarray | None:
        """``rgb_array``: a ``(height, width, 3)`` frame; ``human``: a viewer window."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; set render_mode.")
            return None
        if self._state is None:
            raise RuntimeError(f"{type(self).__name__}: call reset() before render()")
        if self.render_mode == "rgb_array":
            return self.world.render(self.width, self.height, self.camera)
        import os

        if not os.environ.get("DISPLAY") and os.name != "nt":
            raise RuntimeError("render_mode='human' needs a display; use 'rgb_array'")
        import mujoco.viewer

        if self._viewer is None:
            self._viewer = mujoco.viewer.launch_passive(self.model, self.data)
        self._viewer.sync()
        return None

    def close(self) -> None:
        """Close the viewer and the renderer."""
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        self.world.close()

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_viewer"] = None
        return state
