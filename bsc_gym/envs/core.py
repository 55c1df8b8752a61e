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
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"action: expected finite values in [{space.low.min()}, "
                         f"{space.high.max()}], got {arr}")
    clipped = np.clip(arr, space.low, space.high)
    return clipped, int(np.count_nonzero(clipped != arr))
