"""An operator degraded by extra motor filters: Reddy, Dragan & Levine 2018's pilots.

Reddy et al. test shared autonomy with synthetic pilots made from a good policy by
degrading its output: a *laggy* pilot repeats its previous command with probability
p = 0.8, a *noisy* one gives a uniformly random command with p = 0.3
(:class:`~.motor.Laggy`, :class:`~.motor.Noisy`). :class:`DegradedOperator` does that
to any :class:`~.base.Operator` (for the excavator, its skilled workspace operator:
``OperatorSpec(preset="laggy")``), so a human model of a task gets the same degradations
the surrogates (:mod:`bsc_gym.rl.surrogate`) have.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .motor import MotorChain, MotorFilter


class DegradedOperator:
    """``inner``'s command passed through ``filters`` (its own random stream).

    Args:
        inner: the operator degraded.
        filters: motor filters applied after ``inner``'s own (in order).
        operator_id: its name in results.
        dt: the control period [s] (the filters' time base).
        dim: the command's axes.
    """

    def __init__(self, inner: Any, filters: list[MotorFilter], operator_id: str, *,
                 dt: float, dim: int) -> None:
        if not filters:
            raise ValueError("filters: expected at least one motor filter")
        self.inner = inner
        self.operator_id = operator_id
        self.dt = float(dt)
        self.dim = int(dim)
        self.chain = MotorChain(filters)

    def reset(self, *, seed: int | None, plan: Any) -> None:
        """Reset ``inner`` (with ``seed``) and the filters (with a stream derived from it)."""
        inner_seed, own = np.random.SeedSequence(seed).spawn(2)
        self.inner.reset(seed=int(inner_seed.generate_state(1)[0]), plan=plan)
        self.chain.reset(np.random.default_rng(own), self.dt, self.dim)

    def act(self, observation: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        """``inner``'s command for this step, degraded."""
        return self.chain(self.inner.act(observation, info)).astype(np.float32)

    def traits(self) -> dict[str, Any]:
        """``inner``'s traits and the degradation (recorded with every result)."""
        degraded = {type(f).__name__.lower() + "_p": getattr(f, "p", None)
                    for f in self.chain.filters}
        return {**self.inner.traits(), "operator_id": self.operator_id,
                "degraded": degraded, **degraded}
