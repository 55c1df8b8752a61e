"""The operator contract (DESIGN.md): ``reset(*, seed, plan)``, ``act(observation, info)``.

Operators are human models: they may read the task's ground-truth ``plan()`` (they know
the task). Nothing in :mod:`bsc_gym.shared_control` or :mod:`bsc_gym.wrappers` may.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Operator(Protocol):
    """A (synthetic or real) operator producing device commands in [-1, 1]."""

    operator_id: str

    def reset(self, *, seed: int | None, plan: Any) -> None:
        """Start an episode; ``plan`` is the task's Plan or a callable returning one."""
        ...

    def act(self, observation: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        """The device command for this control step."""
        ...

    def traits(self) -> dict[str, Any]:
        """The operator's parameters, recorded with every result."""
        ...
